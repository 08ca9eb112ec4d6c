//! Boundary conditions (method.md §4): mirror (image) walls and repulsive boundary particles.

pub mod mirror;
pub mod repulsive;

pub use mirror::{Images, MirrorWalls, Slip, Wall};
pub use repulsive::{RepulsiveParams, RepulsiveWall};

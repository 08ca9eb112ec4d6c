//! The neighbour search (method.md §2 sums run over the neighbours within the support): the
//! cell grid and its stencils ([`grid`]), and the neighbour set of a force evaluation built
//! on it ([`set`]) with what it holds of each source ([`fields`]).

pub mod fields;
pub mod grid;
pub mod set;

pub use fields::{Dummies, Hot, ImageParams, NO_FLUID, Source, ViscHot};
pub use grid::*;
pub use set::{POSITION_PADDING, SourceSet};

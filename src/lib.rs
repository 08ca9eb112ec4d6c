//! rheosph: a weakly-compressible SPH (WCSPH) solver for slamming and non-Newtonian
//! free-surface flows, after the method of Gerdabi & Nikseresht (2018), written out in `docs/method.md`.
//!
//! Build a case ([`case::load`]), make a [`sim::Simulation`] from it and step it, or run it
//! end to end with outputs ([`run::run_case`]).

#![warn(missing_docs)]

pub mod analysis;
pub mod balance;
pub mod bench;
pub mod body;
pub mod boundary;
pub mod case;
pub mod checkpoint;
pub mod density;
pub mod dim;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod eos;
pub mod extrusion;
pub mod integrate;
pub mod kernel;
pub mod mesh;
pub mod neighbors;
pub mod output;
pub mod particle_rows;
pub mod particles;
pub mod physics;
pub mod polygon;
pub mod real;
pub mod real3;
pub mod reference;
pub mod reproduce;
pub mod rheology;
pub mod run;
pub mod scatter;
pub mod sim;
pub mod space;

//! The SPH terms of method.md §2 and §7, one file each and written once over [`crate::real::Real`],
//! and the neighbour passes that assemble them.
//!
//! Layers, each using only those above it:
//! - [`lanes`]: the lane type and the machinery of the lane-wise passes;
//! - [`params`]: the evaluation's parameters and constants; [`pair`]: what a pair term is;
//! - the terms: [`continuity`], [`xsph`], [`density_diffusion`], [`velocity_gradient`],
//!   [`artificial_viscosity`], [`momentum`], [`viscous`];
//! - the neighbour fields in lanes: [`lane_fields`]; the fluid index of a slot: `slots`;
//!   what the lane passes need of a space: [`lane_space`];
//! - the passes: [`reference`] (scalar, the reference the others are tested against),
//!   [`symmetric`] (lanes, each pair once: the default) and [`viscous_pass`] (the viscous
//!   term in lanes, each pair once).

pub mod artificial_viscosity;
pub mod continuity;
pub mod density_diffusion;
pub mod lane_fields;
pub mod lane_space;
pub mod lanes;
pub mod momentum;
pub mod pair;
pub mod params;
pub mod reference;
pub mod riemann;
pub mod shifting;
mod slots;
pub mod symmetric;
pub mod symmetric_shares;
pub mod velocity_gradient;
pub mod viscous;
pub mod viscous_pass;
pub mod xsph;

pub use params::{MomentumParams, PairConstants, RatesParams};

//! The SPH terms of method.md §2, one unit each, and the fused neighbour passes that assemble them.
//!
//! Each term is a small `#[inline(always)]` function of one pair (or one particle), carrying
//! its equation in `docs/method.md`; [`passes`] loops over the neighbours once per stage and sums them.

pub mod artificial_viscosity;
pub mod continuity;
pub mod density_diffusion;
pub mod fast;
pub mod fast_sym;
pub mod momentum;
pub mod passes;
pub mod sources;
pub mod velocity_gradient;
pub mod viscous;
pub mod viscous_fast;
pub mod xsph;

pub use passes::{MomentumParams, RatesParams};
pub use sources::{ImageParams, Source, SourceSet};

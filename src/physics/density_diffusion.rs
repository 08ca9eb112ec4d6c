//! δ-SPH density diffusion (Molteni & Colagrossi 2009, with the hydrostatic correction of
//! Fourtakas et al. 2019) — the modern alternative the paper's account of density correction invites (method.md §3); off by
//! default (`numerics.delta_sph = 0`), since the paper relies on MLS re-initialisation.
//!
//! Dρ_i/Dt += δ h c0 · 2 Σ_j V_j [ (ρ_i − ρ_j) − (ρ_i − ρ_j)_H ] (r_ij · ∇_i W_ij)/(|r_ij|² + η²)
//!
//! where (ρ_i − ρ_j)_H = ρ0 g·r_ij / c0² is the difference a hydrostatic column has
//! between the two positions (linearised Tait), so that a fluid at rest feels no diffusion.

use crate::dim::Vector;

/// Contribution of neighbour j, without the factor δ h c0 (kg/m³/s per (m/s · m)).
#[inline(always)]
pub fn density_diffusion_term(
    vol_j: f64,
    rho_diff: f64,
    hydro_diff: f64,
    r_ij: Vector,
    r2_eta2: f64,
    grad_w: Vector,
) -> f64 {
    2.0 * vol_j * (rho_diff - hydro_diff) * r_ij.dot(grad_w) / r2_eta2
}

//! method.md §7 viscous stress: the per-particle state (D, |D|, μ, τ) and the two pair forms of
//! (1/ρ) ∇·τ.

use super::sources::SourceSet;
use crate::dim::{Tensor, Vector};
use crate::particles::Fluid;
use crate::rheology::{Law, PairMean, Rheology, StressForm, deformation, magnitude};
use rayon::prelude::*;

/// Largest effective viscosity and kinematic viscosity of one evaluation.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ViscousExtremes {
    /// max μ (Pa·s).
    pub mu_max: f64,
    /// max μ/ρ (m²/s), for the method.md §2 viscous time-step criterion.
    pub nu_max: f64,
}

/// Sets μ_i = μ(|D_i|) (capped) from the velocity gradient of the last first pass,
/// D = ∇u + ∇uᵀ (method.md §7); τ_i = μ_i D_i follows ([`Fluid::tau_of`]). Returns the extremes
/// (exact maxima, so independent of the thread count). The densities are those of `src`,
/// the evaluation's neighbour set ([`SourceSet::fluid_state`]: the fluid's arrays may hold
/// the derivatives).
pub fn viscous_state(
    rheology: &Rheology,
    law: &Law,
    src: &SourceSet,
    fluid: &mut Fluid,
) -> ViscousExtremes {
    let grad = &fluid.vel_grad;
    fluid
        .mu
        .par_iter_mut()
        .enumerate()
        .with_min_len(2048)
        .map(|(i, mu)| {
            let d = deformation(&grad[i]);
            *mu = rheology.viscosity(law, magnitude(&d));
            ViscousExtremes {
                mu_max: *mu,
                nu_max: *mu / src.fluid_state(i).1.rho,
            }
        })
        .reduce(ViscousExtremes::default, |a, b| ViscousExtremes {
            mu_max: a.mu_max.max(b.mu_max),
            nu_max: a.nu_max.max(b.nu_max),
        })
}

/// What one particle brings to the viscous pair term.
#[derive(Debug, Clone, Copy)]
pub struct ViscousI {
    /// τ_i/ρ_i².
    pub tau_rho2: Tensor,
    /// μ_i (Pa·s).
    pub mu: f64,
    /// ρ_i (kg/m³).
    pub rho: f64,
}

/// Contribution of neighbour j to (1/ρ ∇·τ)_i (m/s²).
///
/// - [`StressForm::Tau`] (method.md §7, the paper's): m_j (τ_i/ρ_i² + τ_j/ρ_j²)·∇_i W_ij.
/// - [`StressForm::Morris`]: m_j (μ_i + μ_j)/(ρ_i ρ_j) (r_ij·∇_i W_ij)/(r² + η²) u_ij.
/// - [`StressForm::MorrisSpec`]: the Morris term plus the same factor times
///   (u_ij·∇_i W_ij) r_ij, as the paper prints it (method.md §7).
///
/// In the Morris forms μ_i + μ_j = 2 × the arithmetic mean; with [`PairMean::Harmonic`] it
/// is replaced by 2 × the harmonic mean, 4 μ_i μ_j/(μ_i + μ_j) (equal for equal μ).
/// `r2_eta2` = r² + η²; with η = 0 a pair at r = 0 (a particle on a mirror wall and its
/// image) contributes nothing instead of 0/0.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn viscous_term(
    (form, mean): (StressForm, PairMean),
    i: &ViscousI,
    m_j: f64,
    rho_j: f64,
    mu_j: f64,
    tau_rho2_j: &Tensor,
    u_ij: Vector,
    r_ij: Vector,
    r2_eta2: f64,
    grad_w: Vector,
) -> Vector {
    match form {
        StressForm::Tau => (i.tau_rho2 + *tau_rho2_j) * grad_w * m_j,
        _ if r2_eta2 <= 0.0 => Vector::ZERO,
        StressForm::Morris => {
            let f = m_j * pair_sum(mean, i.mu, mu_j) / (i.rho * rho_j * r2_eta2);
            u_ij * (f * r_ij.dot(grad_w))
        }
        StressForm::MorrisSpec => {
            let f = m_j * pair_sum(mean, i.mu, mu_j) / (i.rho * rho_j * r2_eta2);
            (u_ij * r_ij.dot(grad_w) + r_ij * u_ij.dot(grad_w)) * f
        }
    }
}

/// μ_i + μ_j (arithmetic) or 4 μ_i μ_j/(μ_i + μ_j) (harmonic) (Pa·s).
#[inline(always)]
fn pair_sum(mean: PairMean, mu_i: f64, mu_j: f64) -> f64 {
    match mean {
        PairMean::Arithmetic => mu_i + mu_j,
        PairMean::Harmonic => {
            let s = mu_i + mu_j;
            if s > 0.0 { 4.0 * mu_i * mu_j / s } else { 0.0 }
        }
    }
}

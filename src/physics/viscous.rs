//! method.md §7 viscous stress: the per-particle state (7.2)–(7.4) (D, |D|, μ, τ) and the pair
//! forms (7.5)–(7.7) of (1/ρ) ∇·τ.

use super::pair::{PairTerm, Partner};
use crate::neighbors::SourceSet;
use crate::particles::Derivatives;
use crate::real::{Real, RealSym, RealVector};
use crate::rheology::{Law, PairMean, Rheology, StressForm, deformation, magnitude};
use crate::space::Space;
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
pub fn viscous_state<S: Space>(
    rheology: &Rheology,
    law: &Law,
    src: &SourceSet<S>,
    fluid: &mut Derivatives<S>,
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

/// The extremes of [`viscous_state`] over the rows set in `rows` alone (a distributed rank's
/// own particles; exact maxima).
pub fn viscous_extremes_of<S: Space>(
    src: &SourceSet<S>,
    mu: &[f64],
    rows: &[bool],
) -> ViscousExtremes {
    mu.iter()
        .zip(rows)
        .enumerate()
        .filter(|(_, (_, own))| **own)
        .fold(ViscousExtremes::default(), |e, (i, (&mu, _))| {
            ViscousExtremes {
                mu_max: e.mu_max.max(mu),
                nu_max: e.nu_max.max(mu / src.fluid_state(i).1.rho),
            }
        })
}

/// What one particle brings to the viscous pair term.
#[derive(Debug, Clone, Copy)]
pub struct ViscousSide<V: RealVector> {
    /// τ/ρ² (m⁵/(kg s²) per component).
    pub tau_rho2: V::Sym,
    /// μ (Pa·s).
    pub mu: V::Real,
    /// ρ (kg/m³).
    pub rho: V::Real,
}

/// The pair value of (1/ρ ∇·τ): particle i receives m_j times it, particle j the opposite
/// with m_i (every form is antisymmetric in the pair: r_ji = −r_ij, u_ji = −u_ij,
/// ∇_j W_ji = −∇_i W_ij).
///
/// - [`StressForm::Tau`] (method.md (7.5), the paper's): (τ_i/ρ_i² + τ_j/ρ_j²)·∇_i W_ij.
/// - [`StressForm::Morris`] (7.6): μ̄_ij/(ρ_i ρ_j) (r_ij·∇_i W_ij)/(r² + η²) u_ij.
/// - [`StressForm::MorrisSpec`] (7.7): the Morris term plus the same factor times
///   (u_ij·∇_i W_ij) r_ij, as the paper prints it.
///
/// In the Morris forms μ̄_ij = μ_i + μ_j (2 × the arithmetic mean) or, with
/// [`PairMean::Harmonic`], 4 μ_i μ_j/(μ_i + μ_j) (2 × the harmonic mean; 0 where both are 0).
#[derive(Debug, Clone, Copy)]
pub struct Viscous<V>(V);

impl<V: RealVector> Viscous<V> {
    /// The pair value, given the form and mean, both particles' [`ViscousSide`], u_ij, r_ij,
    /// r² + η² (`r2_eta2` > 0: the passes leave out pairs at r = 0) and ∇_i W_ij.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn pair(
        (form, mean): (StressForm, PairMean),
        i: &ViscousSide<V>,
        j: &ViscousSide<V>,
        u_ij: V,
        r_ij: V,
        r2_eta2: V::Real,
        grad_w: V,
    ) -> Self {
        if form == StressForm::Tau {
            return Self((i.tau_rho2 + j.tau_rho2).apply(grad_w));
        }
        let mu_sum = match mean {
            PairMean::Arithmetic => i.mu + j.mu,
            PairMean::Harmonic => {
                // The quotient taken unconditionally and selected (no branch in lanes).
                let zero = V::Real::splat(0.0);
                let s = i.mu + j.mu;
                s.if_gt(zero, V::Real::splat(4.0) * i.mu * j.mu / s, zero)
            }
        };
        let fac = mu_sum / (i.rho * j.rho * r2_eta2);
        let rg = r_ij.dot(grad_w);
        if form == StressForm::Morris {
            Self(u_ij * (fac * rg))
        } else {
            let ug = u_ij.dot(grad_w);
            Self((u_ij * rg + r_ij * ug) * fac)
        }
    }
}

impl<V: RealVector> PairTerm<V::Real> for Viscous<V> {
    type Share = V;
    const PARTNER: Partner = Partner::Opposite;
    /// m_j × the pair value (m/s²).
    #[inline(always)]
    fn share(&self, m: V::Real) -> V {
        self.0 * m
    }
}

//! method.md §3 density re-initialisation: first-order MLS, with Shepard as the fallback.
//!
//! The MLS moment matrix is built in coordinates scaled by h, so its entries are of order
//! one and its condition number is a property of the neighbourhood, not of the units. A
//! particle falls back to the zeroth-order (Shepard) form when det A ≤ 0 or when the 1-norm
//! condition number ‖A‖₁‖A⁻¹‖₁ exceeds `max_condition` (case key
//! `numerics.mls_max_condition`): in the bulk it is about 2–3, at a flat free surface
//! about 10–20, and it diverges for a particle with few or collinear neighbours (a splash).

use crate::kernel::Kernel;
use crate::neighbors::SourceSet;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The re-initialisation method (`numerics.density_reinit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DensityReinit {
    /// method.md §3 first-order MLS (Shepard fallback where ill-conditioned).
    #[default]
    Mls,
    /// Zeroth-order Shepard filter everywhere.
    Shepard,
    /// No re-initialisation.
    None,
}

/// Result of one re-initialisation.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReinitStats {
    /// Particles that fell back to Shepard.
    pub shepard_fallbacks: usize,
}

/// Re-initialised densities, written to `out` (one per fluid particle of the fluid `src` was
/// built from, at the positions the set holds).
pub fn reinit_density<K: Kernel>(
    kernel: &K,
    method: DensityReinit,
    max_condition: f64,
    src: &SourceSet,
    out: &mut [f64],
) -> ReinitStats {
    let radius = kernel.radius();
    let inv_h = 1.0 / kernel.h();
    let fallbacks: usize = out
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .map(|(i, rho_out)| {
            let xi = src.fluid_state(i).0;
            // A = Σ W V Ã (symmetric, six entries), b = Σ m W (1, x̂, ẑ).
            let mut a = [0.0f64; 6]; // a00 a01 a02 a11 a12 a22
            let mut b = [0.0f64; 3];
            src.for_each_hot_neighbor(xi, radius, |s, rij, r2| {
                let w = kernel.w(r2.sqrt());
                let (x, z) = (rij.x * inv_h, rij.y * inv_h);
                let vw = w * s.m / s.rho;
                a[0] += vw;
                a[1] += vw * x;
                a[2] += vw * z;
                a[3] += vw * x * x;
                a[4] += vw * x * z;
                a[5] += vw * z * z;
                let mw = w * s.m;
                b[0] += mw;
                b[1] += mw * x;
                b[2] += mw * z;
            });
            let shepard = b[0] / a[0];
            if method == DensityReinit::Shepard {
                *rho_out = shepard;
                return 0;
            }
            match mls_first_row(&a, max_condition) {
                Some(beta) => {
                    *rho_out = beta[0] * b[0] + beta[1] * b[1] + beta[2] * b[2];
                    0
                }
                None => {
                    *rho_out = shepard;
                    1
                }
            }
        })
        .sum();
    ReinitStats {
        shepard_fallbacks: fallbacks,
    }
}

/// (β0, β1x, β1z) = A⁻¹ (1, 0, 0)ᵀ for the symmetric 3×3 `a`, or `None` where A is singular or
/// its 1-norm condition number exceeds `max_condition`.
pub fn mls_first_row(a: &[f64; 6], max_condition: f64) -> Option<[f64; 3]> {
    let [a00, a01, a02, a11, a12, a22] = *a;
    // Cofactors of the symmetric matrix.
    let c00 = a11 * a22 - a12 * a12;
    let c01 = a02 * a12 - a01 * a22;
    let c02 = a01 * a12 - a02 * a11;
    let c11 = a00 * a22 - a02 * a02;
    let c12 = a01 * a02 - a00 * a12;
    let c22 = a00 * a11 - a01 * a01;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    if det.is_nan() || det <= 0.0 || det.is_infinite() {
        return None;
    }
    let inv = 1.0 / det;
    let norm_a = (a00.abs() + a01.abs() + a02.abs())
        .max(a01.abs() + a11.abs() + a12.abs())
        .max(a02.abs() + a12.abs() + a22.abs());
    let norm_inv = (c00.abs() + c01.abs() + c02.abs())
        .max(c01.abs() + c11.abs() + c12.abs())
        .max(c02.abs() + c12.abs() + c22.abs())
        * inv;
    if norm_a * norm_inv > max_condition {
        return None;
    }
    Some([c00 * inv, c01 * inv, c02 * inv])
}

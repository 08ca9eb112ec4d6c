//! method.md §3 density re-initialisation: first-order MLS, with Shepard as the fallback.
//!
//! The MLS moment matrix is built in coordinates scaled by h, so its entries are of order
//! one and its condition number is a property of the neighbourhood, not of the units (3×3
//! in the plane, solved in closed form; 4×4 in 3D, by Cholesky). A particle falls back to
//! the zeroth-order (Shepard) form when det A ≤ 0 or when the 1-norm condition number
//! ‖A‖₁‖A⁻¹‖₁ exceeds `max_condition` (case key `numerics.mls_max_condition`): in the bulk
//! it is about 2–3, at a flat free surface about 10–20, and it diverges for a particle with
//! few or collinear neighbours (a splash).

use crate::kernel::Kernel;
use crate::neighbors::SourceSet;
use crate::space::{D2, D3, Space};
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

/// The MLS of a space (method.md (3.1)–(3.2)): its basis and the solve of its moment
/// matrix, 3×3 in the plane, 4×4 in 3D.
pub trait MlsSpace: Space {
    /// The sums A (upper triangle) and b of one particle.
    type Moments: MomentSums;
    /// Adds a neighbour at offset `r_over_h` (r_ij/h) with V W = `vw` and m W = `mw`.
    fn add(m: &mut Self::Moments, r_over_h: Self::Vector, vw: f64, mw: f64);
    /// The MLS density (3.1), or `None` where A is singular or its condition number exceeds
    /// `max_condition`.
    fn mls(m: &Self::Moments, max_condition: f64) -> Option<f64>;
}

/// What the re-initialisation reads of a particle's moment sums whatever the basis.
pub trait MomentSums: Copy + Send {
    /// No neighbours yet.
    const ZERO: Self;
    /// The Shepard density (3.3) Σ m W / Σ V W.
    fn shepard(&self) -> f64;
}

/// The moment sums of a basis of `N` functions (`M` = N(N+1)/2 entries of A).
#[derive(Clone, Copy)]
pub struct Moments<const N: usize, const M: usize> {
    a: [f64; M],
    b: [f64; N],
}

impl<const N: usize, const M: usize> MomentSums for Moments<N, M> {
    const ZERO: Self = Self {
        a: [0.0; M],
        b: [0.0; N],
    };

    #[inline(always)]
    fn shepard(&self) -> f64 {
        self.b[0] / self.a[0]
    }
}

impl<const N: usize, const M: usize> Moments<N, M> {
    /// β·b, summed from the first term on.
    #[inline(always)]
    fn apply(&self, beta: [f64; N]) -> f64 {
        let first = beta[0] * self.b[0];
        beta.iter()
            .zip(&self.b)
            .skip(1)
            .fold(first, |r, (x, y)| r + x * y)
    }
}

impl MlsSpace for D2 {
    type Moments = Moments<3, 6>;
    #[inline(always)]
    fn add(m: &mut Self::Moments, r: Self::Vector, vw: f64, mw: f64) {
        add_mls_moments(&mut m.a, &mut m.b, [1.0, r.x, r.y], vw, mw);
    }
    #[inline(always)]
    fn mls(m: &Self::Moments, max_condition: f64) -> Option<f64> {
        mls_first_row(&m.a, max_condition).map(|beta| m.apply(beta))
    }
}

impl MlsSpace for D3 {
    type Moments = Moments<4, 10>;
    #[inline(always)]
    fn add(m: &mut Self::Moments, r: Self::Vector, vw: f64, mw: f64) {
        add_mls_moments(&mut m.a, &mut m.b, [1.0, r.x, r.y, r.z], vw, mw);
    }
    #[inline(always)]
    fn mls(m: &Self::Moments, max_condition: f64) -> Option<f64> {
        mls_first_row_4(&m.a, max_condition).map(|beta| m.apply(beta))
    }
}

/// Re-initialised densities, written to `out` (one per fluid particle of the fluid `src` was
/// built from, at the positions the set holds).
pub fn reinit_density<K: Kernel, S: MlsSpace>(
    kernel: &K,
    method: DensityReinit,
    max_condition: f64,
    src: &SourceSet<S>,
    out: &mut [f64],
) -> ReinitStats {
    reinit_density_counting(kernel, method, max_condition, src, out, None)
}

/// [`reinit_density`], its Shepard fallbacks counted only where `counted` is set (all
/// particles where it is `None`): a rank of a distributed run counts its own particles, not
/// its halo.
pub fn reinit_density_counting<K: Kernel, S: MlsSpace>(
    kernel: &K,
    method: DensityReinit,
    max_condition: f64,
    src: &SourceSet<S>,
    out: &mut [f64],
    counted: Option<&[bool]>,
) -> ReinitStats {
    let radius = kernel.radius();
    let inv_h = 1.0 / kernel.h();
    let fallbacks: usize = out
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .map(|(i, rho_out)| {
            let xi = src.fluid_state(i).0;
            // A = Σ W V p pᵀ, b = Σ m W p, p = (1, r_ij/h).
            let mut m = S::Moments::ZERO;
            src.for_each_hot_neighbor(xi, radius, |s, rij, r2| {
                let w = kernel.w(r2.sqrt());
                S::add(&mut m, rij * inv_h, w * s.m / s.rho, w * s.m);
            });
            let shepard = m.shepard();
            if method == DensityReinit::Shepard {
                *rho_out = shepard;
                return 0;
            }
            match S::mls(&m, max_condition) {
                Some(rho) => {
                    *rho_out = rho;
                    0
                }
                None => {
                    *rho_out = shepard;
                    usize::from(counted.is_none_or(|c| c[i]))
                }
            }
        })
        .sum();
    ReinitStats {
        shepard_fallbacks: fallbacks,
    }
}

/// Adds one neighbour to the method.md (3.2) moment sums of a particle: A += V W p pᵀ (its
/// upper triangle `a`, row by row) and b += m W p, for the basis p = (1, x̂, ẑ) in the plane
/// or (1, x̂, ŷ, ẑ) in 3D (the offset scaled by 1/h; `vw` = V W, `mw` = m W). `M` is
/// N(N+1)/2.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub fn add_mls_moments<const N: usize, const M: usize>(
    a: &mut [f64; M],
    b: &mut [f64; N],
    p: [f64; N],
    vw: f64,
    mw: f64,
) {
    debug_assert_eq!(M, N * (N + 1) / 2);
    let mut k = 0;
    for i in 0..N {
        for j in i..N {
            a[k] += vw * p[i] * p[j];
            k += 1;
        }
    }
    for i in 0..N {
        b[i] += mw * p[i];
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

/// (β0, β1x, β1y, β1z) = A⁻¹ (1, 0, 0, 0)ᵀ for the symmetric 4×4 moment matrix of 3D MLS
/// (`a`: its upper triangle row by row, as [`add_mls_moments`] sums it), or `None` where A
/// is not positive definite or its 1-norm condition number exceeds `max_condition` (the
/// same test as [`mls_first_row`]). A is a sum of V W p pᵀ with positive weights, so a
/// Cholesky factorisation exists exactly when it is non-singular; A⁻¹ follows from it
/// column by column, and its first column is β (A is symmetric).
// Index loops read as the matrix algebra they are.
#[allow(clippy::needless_range_loop)]
pub fn mls_first_row_4(a: &[f64; 10], max_condition: f64) -> Option<[f64; 4]> {
    const N: usize = 4;
    let mut m = [[0.0f64; N]; N];
    let mut k = 0;
    for i in 0..N {
        for j in i..N {
            m[i][j] = a[k];
            m[j][i] = a[k];
            k += 1;
        }
    }
    // A = L Lᵀ.
    let mut l = [[0.0f64; N]; N];
    for j in 0..N {
        let mut d = m[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return None;
        }
        l[j][j] = d.sqrt();
        for i in j + 1..N {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / l[j][j];
        }
    }
    // Column c of A⁻¹: L y = e_c, then Lᵀ x = y.
    let mut inv = [[0.0f64; N]; N];
    for (c, col) in inv.iter_mut().enumerate() {
        let mut y = [0.0f64; N];
        for i in 0..N {
            let mut s = if i == c { 1.0 } else { 0.0 };
            for k in 0..i {
                s -= l[i][k] * y[k];
            }
            y[i] = s / l[i][i];
        }
        for i in (0..N).rev() {
            let mut s = y[i];
            for k in i + 1..N {
                s -= l[k][i] * col[k];
            }
            col[i] = s / l[i][i];
        }
    }
    let norm = |x: &[[f64; N]; N]| {
        (0..N)
            .map(|c| x[c].iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let condition = norm(&m) * norm(&inv);
    if condition.is_nan() || condition > max_condition {
        return None;
    }
    Some(inv[0])
}

//! The SPEC §7 physical viscous term in lanes: the second pass of a viscous evaluation when
//! no term needs the switch.
//!
//! A viscous evaluation needs ∇u of every particle before any viscous force (μ and τ
//! follow from it), so it runs as two passes. Without the SPEC §2 switch the first pass
//! is the lane-wise fused pass ([`super::fast::fused_fast`]: continuity, XSPH, ∇u, δ-SPH,
//! pressure and artificial viscosity), and this pass adds the viscous term
//! ([`super::viscous::viscous_term`], every stress form and pair mean) to its
//! acceleration. The scalar passes ([`super::passes::rates`] and
//! [`super::passes::momentum`]) compute the same sums with the pressure and viscous terms
//! added pair by pair; here the viscous sum is a sum of its own, in lanes, so the two
//! differ by the order of the additions (test `fast_pass_matches_the_scalar_pass`).
//!
//! Each particle gathers its neighbours within the support (r > 0: the term vanishes at
//! r = 0, as the scalar pass skips it) in batches ([`Nb`]) and evaluates them [`LANES`] at
//! a time from [`ViscHot`], one cache line a source with u_j, ρ_j, m_j, μ_j and τ_j/ρ_j²
//! (images with their mirrored stress, dummies with none). The baseline and AVX2 copies do the same IEEE
//! operations, so they give identical results, and each particle sums its own pairs in a
//! fixed order, so the result does not depend on the number of threads.

use super::fast::{BATCH, L, LANES, LaneKernel, Nb, hsum, lane, uses_avx2};
use super::fast_sym::scan_group_any;
use super::sources::{SourceSet, ViscHot};
use crate::dim::{Tensor, Vector};
use crate::particles::Fluid;
use crate::rheology::{PairMean, StressForm};
use rayon::prelude::*;

/// Minimum number of particles a thread takes at once.
const PAR_CHUNK: usize = 256;

/// [`StressForm`] as a compile-time constant.
const TAU: u8 = 0;
const MORRIS: u8 = 1;
const MORRIS_SPEC: u8 = 2;

/// The particle whose viscous sum is gathered (the scalar pass's `ViscousI` and u_i).
#[derive(Clone, Copy)]
struct Me {
    x: Vector,
    u: Vector,
    rho: f64,
    mu: f64,
    tau_rho2: Tensor,
}

/// Lane accumulators of the viscous acceleration.
#[derive(Clone, Copy, Default)]
struct Acc {
    x: L,
    y: L,
}

/// The viscous terms of the lanes `j .. j + LANES` of the batch (straight-line code, so
/// that the lanes become one vector; padding lanes hold the null source, which adds
/// exactly zero).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn lanes<K: LaneKernel, const FORM: u8, const HARMONIC: bool>(
    k: &K,
    eta2: f64,
    me: &Me,
    pts: &[ViscHot],
    nb: &Nb,
    j: usize,
    acc: &mut Acc,
) {
    let (rx, ry, r2) = (lane(&nb.rx, j), lane(&nb.ry, j), lane(&nb.r2, j));
    let s: [&ViscHot; LANES] = std::array::from_fn(|l| &pts[nb.slot[j + l] as usize]);
    let (_, f) = k.w_and_f_lanes(&r2);
    for l in 0..LANES {
        let sj = s[l];
        let gx = rx[l] * f[l];
        let gy = ry[l] * f[l];
        let (ax, ay) = if FORM == TAU {
            // m_j (τ_i/ρ_i² + τ_j/ρ_j²)·∇W, the tensor applied as glam does (columns).
            let ti = &me.tau_rho2;
            let tx = (ti.x_axis.x + sj.txx) * gx + (ti.y_axis.x + sj.txy) * gy;
            let ty = (ti.x_axis.y + sj.txy) * gx + (ti.y_axis.y + sj.tyy) * gy;
            (tx * sj.m, ty * sj.m)
        } else {
            let uij_x = me.u.x - sj.vel.x;
            let uij_y = me.u.y - sj.vel.y;
            let mu_sum = if HARMONIC {
                // The quotient taken unconditionally and selected (no branch in the lanes).
                let s = me.mu + sj.mu;
                let q = 4.0 * me.mu * sj.mu / s;
                if s > 0.0 { q } else { 0.0 }
            } else {
                me.mu + sj.mu
            };
            let fac = sj.m * mu_sum / (me.rho * sj.rho * (r2[l] + eta2));
            let rg = rx[l] * gx + ry[l] * gy;
            if FORM == MORRIS {
                let q = fac * rg;
                (uij_x * q, uij_y * q)
            } else {
                let ug = uij_x * gx + uij_y * gy;
                (
                    (uij_x * rg + rx[l] * ug) * fac,
                    (uij_y * rg + ry[l] * ug) * fac,
                )
            }
        };
        acc.x[l] += ax;
        acc.y[l] += ay;
    }
}

/// Evaluates the first `nb.n` pairs of the batch (padded to whole lanes with the null
/// source) and empties it.
#[inline(always)]
fn flush<K: LaneKernel, const FORM: u8, const HARMONIC: bool>(
    k: &K,
    eta2: f64,
    me: &Me,
    pts: &[ViscHot],
    pad_r2: f64,
    nb: &mut Nb,
    acc: &mut Acc,
) {
    let end = nb.pad_to_lanes(pts.len() as u32 - 1, pad_r2);
    let mut j = 0;
    while j < end {
        lanes::<K, FORM, HARMONIC>(k, eta2, me, pts, nb, j, acc);
        j += LANES;
    }
    nb.n = 0;
}

/// The viscous acceleration of one particle. The candidates are scanned [`LANES`] at a
/// time ([`scan_group_any`], in its AVX2 copy where `SIMD`), which keeps the same
/// candidates in the same order and flushes the batch at the same points, so the sums are
/// the same.
#[inline(always)]
fn particle<K: LaneKernel, const FORM: u8, const HARMONIC: bool, const SIMD: bool>(
    k: &K,
    eta2: f64,
    src: &SourceSet,
    me: &Me,
    nb: &mut Nb,
) -> Vector {
    let spos_padded = src.sorted_positions_padded();
    let pts = src.visc_hot();
    let radius = k.radius();
    let r2max = radius * radius;
    let pad_r2 = 0.25 * r2max;
    let mut acc = Acc::default();
    nb.n = 0;
    // A loop, not a closure: a closure would not be compiled with the caller's AVX2.
    for run in src.grid.candidate_rows(me.x) {
        let mut t = run.start;
        while t < run.end {
            if nb.n > BATCH - LANES {
                flush::<K, FORM, HARMONIC>(k, eta2, me, pts, pad_r2, nb, &mut acc);
            }
            // r = 0 (the particle itself, an image on a wall) adds nothing: the zero lanes
            // the scan returns are left out.
            // SAFETY: SIMD is only set in the AVX2 copy; the batch has room for LANES more.
            unsafe { scan_group_any::<SIMD>(me.x, spos_padded, t, run.end, r2max, nb) };
            t += LANES;
        }
    }
    if nb.n > 0 {
        flush::<K, FORM, HARMONIC>(k, eta2, me, pts, pad_r2, nb, &mut acc);
    }
    Vector::new(hsum(&acc.x), hsum(&acc.y))
}

/// [`particle`] with the form and the mean chosen at compile time.
#[inline(always)]
fn particle_any<K: LaneKernel, const SIMD: bool>(
    k: &K,
    visc: (StressForm, PairMean),
    eta2: f64,
    src: &SourceSet,
    me: &Me,
    nb: &mut Nb,
) -> Vector {
    let h = visc.1 == PairMean::Harmonic;
    match (visc.0, h) {
        (StressForm::Tau, _) => particle::<K, TAU, false, SIMD>(k, eta2, src, me, nb),
        (StressForm::Morris, true) => particle::<K, MORRIS, true, SIMD>(k, eta2, src, me, nb),
        (StressForm::Morris, false) => particle::<K, MORRIS, false, SIMD>(k, eta2, src, me, nb),
        (StressForm::MorrisSpec, true) => {
            particle::<K, MORRIS_SPEC, true, SIMD>(k, eta2, src, me, nb)
        }
        (StressForm::MorrisSpec, false) => {
            particle::<K, MORRIS_SPEC, false, SIMD>(k, eta2, src, me, nb)
        }
    }
}

/// [`particle_any`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn particle_avx2<K: LaneKernel>(
    k: &K,
    visc: (StressForm, PairMean),
    eta2: f64,
    src: &SourceSet,
    me: &Me,
    nb: &mut Nb,
) -> Vector {
    particle_any::<K, true>(k, visc, eta2, src, me, nb)
}

/// Adds the SPEC §7 viscous acceleration Σ_j (the [`super::viscous::viscous_term`] of the
/// pair) to `fluid.acc`, on a neighbour set built with the packed sources and refreshed
/// with μ and τ ([`SourceSet::refresh_viscous`]); `fluid.mu` and `fluid.vel_grad` hold
/// this evaluation's μ_i and ∇u_i (τ_i from them: [`Fluid::tau_of`]). `eta2` = η² of the Morris forms (m²); `avx2` picks the AVX2
/// copy (only honoured where the processor has it).
pub fn add_viscous<K: LaneKernel>(
    k: &K,
    src: &SourceSet,
    visc: (StressForm, PairMean),
    eta2: f64,
    fluid: &mut Fluid,
    avx2: bool,
) {
    let nf = fluid.len();
    assert!(
        src.visc_hot().len() == src.len() + 1 && fluid.mu.len() == nf && fluid.vel_grad.len() == nf,
        "the viscous pass needs the packed sources and this evaluation's μ and τ"
    );
    let avx2 = avx2 && uses_avx2();
    let mut out = std::mem::take(&mut fluid.acc);
    let f = &*fluid;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(PAR_CHUNK)
        .for_each_init(Nb::default, |nb, (i, acc)| {
            let rho = f.rho[i];
            let me = Me {
                x: f.pos[i],
                u: f.vel[i],
                rho,
                mu: f.mu[i],
                tau_rho2: f.tau_of(i) * (1.0 / (rho * rho)),
            };
            #[cfg(target_arch = "x86_64")]
            let a = if avx2 {
                // SAFETY: `avx2` is only true where the processor has AVX2.
                unsafe { particle_avx2(k, visc, eta2, src, &me, nb) }
            } else {
                particle_any::<K, false>(k, visc, eta2, src, &me, nb)
            };
            #[cfg(not(target_arch = "x86_64"))]
            let a = particle_any::<K, false>(k, visc, eta2, src, &me, nb);
            *acc += a;
        });
    fluid.acc = out;
}

//! The method.md §7 physical viscous term in lanes: the second pass of a viscous evaluation when
//! no term needs the switch.
//!
//! A viscous evaluation needs ∇u of every particle before any viscous force (μ and τ
//! follow from it), so it runs as two passes. Without the method.md §2 switch the first pass
//! is the lane-wise fused pass with ∇u ([`super::fast_sym::fused_symmetric`], or
//! [`super::fast::fused_fast`] with `--pass gather`: continuity, XSPH, ∇u, δ-SPH,
//! pressure and artificial viscosity), and this pass adds the viscous term
//! ([`super::viscous::viscous_term`], every stress form and pair mean) to its
//! acceleration. The scalar passes ([`super::passes::rates`] and
//! [`super::passes::momentum`]) compute the same sums with the pressure and viscous terms
//! added pair by pair; here the viscous sum is a sum of its own, in lanes, so the two
//! differ by the order of the additions (test `fast_pass_matches_the_scalar_pass`).
//!
//! The pairs within the support (r > 0: the term vanishes at r = 0, as the scalar pass
//! skips it) are taken in batches ([`Nb`]) and evaluated [`LANES`] at a time from
//! [`ViscHot`], one cache line a source with u_j, ρ_j, m_j, μ_j and τ_j/ρ_j² (images with
//! their mirrored stress, dummies with none). Two passes do this:
//!
//! - [`add_viscous_symmetric`], the default: every form of the term is antisymmetric in the
//!   pair with the masses swapped, so each pair is evaluated once, by the particle that
//!   comes first in the cell order, over its half stencil, and the second particle's share
//!   is added to it directly, in the strips of two colours of the symmetric fused pass
//!   (half the candidate scan and half the pair arithmetic of the gather);
//! - [`add_viscous`] (`--pass gather`): each particle gathers all its pairs.
//!
//! The baseline and AVX2 copies do the same IEEE operations, so they give identical
//! results, and every sum is taken in one order whatever the number of threads.

use super::fast::{BATCH, L, LANES, LaneKernel, Nb, SCAN, hsum, lane, uses_avx2};
use super::fast_sym::{FluidOfSlot, NOT_FLUID, Scatter, assert_built_for, scan_group_any};
use super::sources::{SourceSet, ViscHot};
use crate::dim::Vector;
use crate::particles::Fluid;
use crate::rheology::{PairMean, StressForm};
use rayon::prelude::*;

/// Minimum number of particles a thread takes at once.
const PAR_CHUNK: usize = 256;

/// [`StressForm`] as a compile-time constant.
const TAU: u8 = 0;
const MORRIS: u8 = 1;
const MORRIS_PRINTED: u8 = 2;

/// The particle whose viscous sum is taken (the scalar pass's `ViscousI` and u_i), with
/// τ_i/ρ_i² by its three components (it is symmetric, see [`ViscHot`]).
#[derive(Clone, Copy)]
struct Me {
    x: Vector,
    u: Vector,
    rho: f64,
    mu: f64,
    /// m_i (read by the symmetric pass only).
    m: f64,
    txx: f64,
    txy: f64,
    tyy: f64,
}

impl Me {
    /// The source in sorted slot `s`, as the viscous line holds it.
    #[inline(always)]
    fn of_slot(spos: &[Vector], pts: &[ViscHot], s: usize) -> Self {
        let v = &pts[s];
        Self {
            x: spos[s],
            u: v.vel,
            rho: v.rho,
            mu: v.mu,
            m: v.m,
            txx: v.txx,
            txy: v.txy,
            tyy: v.tyy,
        }
    }
}

/// Lane accumulators of the viscous acceleration.
#[derive(Clone, Copy, Default)]
struct Acc {
    x: L,
    y: L,
}

/// The [`ViscHot`] fields of the neighbours `nb.slot[j .. j + LANES]`, one lane each (so
/// that the lane arithmetic reads whole vectors).
struct ViscLanes {
    ux: L,
    uy: L,
    rho: L,
    m: L,
    mu: L,
    txx: L,
    txy: L,
    tyy: L,
}

impl ViscLanes {
    #[inline(always)]
    fn gather(pts: &[ViscHot], nb: &Nb, j: usize) -> Self {
        let v: [&ViscHot; LANES] = std::array::from_fn(|l| &pts[nb.slot[j + l] as usize]);
        Self {
            ux: std::array::from_fn(|l| v[l].vel.x),
            uy: std::array::from_fn(|l| v[l].vel.y),
            rho: std::array::from_fn(|l| v[l].rho),
            m: std::array::from_fn(|l| v[l].m),
            mu: std::array::from_fn(|l| v[l].mu),
            txx: std::array::from_fn(|l| v[l].txx),
            txy: std::array::from_fn(|l| v[l].txy),
            tyy: std::array::from_fn(|l| v[l].tyy),
        }
    }
}

/// The method.md §7 viscous terms of the pairs (i, j) of the lanes `j .. j + LANES` without their
/// mass factor: the term of i is this times m_j, that of j this times −m_i (the τ form
/// m_j (τ_i/ρ_i² + τ_j/ρ_j²)·∇_i W_ij and both Morris forms are antisymmetric in the pair
/// with the masses swapped: r_ji = −r_ij, u_ji = −u_ij, ∇_j W_ji = −∇_i W_ij). Padding
/// lanes hold the null source (no mass, ρ = 1), whose term is finite.
#[inline(always)]
fn unit_terms<K: LaneKernel, const FORM: u8, const HARMONIC: bool>(
    k: &K,
    eta2: f64,
    me: &Me,
    sj: &ViscLanes,
    nb: &Nb,
    j: usize,
) -> (L, L) {
    let (rx, ry, r2) = (lane(&nb.rx, j), lane(&nb.ry, j), lane(&nb.r2, j));
    let (_, f) = k.w_and_f_lanes(&r2);
    let mut ax = [0.0; LANES];
    let mut ay = [0.0; LANES];
    for l in 0..LANES {
        let gx = rx[l] * f[l];
        let gy = ry[l] * f[l];
        (ax[l], ay[l]) = if FORM == TAU {
            // (τ_i/ρ_i² + τ_j/ρ_j²)·∇W, the tensor applied as glam does (columns).
            let tx = (me.txx + sj.txx[l]) * gx + (me.txy + sj.txy[l]) * gy;
            let ty = (me.txy + sj.txy[l]) * gx + (me.tyy + sj.tyy[l]) * gy;
            (tx, ty)
        } else {
            let uij_x = me.u.x - sj.ux[l];
            let uij_y = me.u.y - sj.uy[l];
            let mu_sum = if HARMONIC {
                // The quotient taken unconditionally and selected (no branch in the lanes).
                let s = me.mu + sj.mu[l];
                let q = 4.0 * me.mu * sj.mu[l] / s;
                if s > 0.0 { q } else { 0.0 }
            } else {
                me.mu + sj.mu[l]
            };
            let fac = mu_sum / (me.rho * sj.rho[l] * (r2[l] + eta2));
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
    }
    (ax, ay)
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
    let sj = ViscLanes::gather(pts, nb, j);
    let (ax, ay) = unit_terms::<K, FORM, HARMONIC>(k, eta2, me, &sj, nb, j);
    for l in 0..LANES {
        acc.x[l] += ax[l] * sj.m[l];
        acc.y[l] += ay[l] * sj.m[l];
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

/// The viscous acceleration of one particle. The candidates are scanned [`SCAN`] at a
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
            if nb.n > BATCH - SCAN {
                flush::<K, FORM, HARMONIC>(k, eta2, me, pts, pad_r2, nb, &mut acc);
            }
            // r = 0 (the particle itself, an image on a wall) adds nothing: the zero lanes
            // the scan returns are left out.
            // SAFETY: SIMD is only set in the AVX2 copy; the batch has room for SCAN more.
            unsafe { scan_group_any::<SIMD>(me.x, spos_padded, t, run.end, r2max, nb) };
            t += SCAN;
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
            particle::<K, MORRIS_PRINTED, true, SIMD>(k, eta2, src, me, nb)
        }
        (StressForm::MorrisSpec, false) => {
            particle::<K, MORRIS_PRINTED, false, SIMD>(k, eta2, src, me, nb)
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

/// Adds the method.md §7 viscous acceleration Σ_j (the [`super::viscous::viscous_term`] of the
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
            // The particle's own state from the set (the fluid's arrays may hold the
            // derivatives: [`Fluid::lend_state`]).
            let (x, h) = src.fluid_state(i);
            let rho = h.rho;
            let t = f.tau_of(i) * (1.0 / (rho * rho));
            let me = Me {
                x,
                u: h.vel,
                rho,
                mu: f.mu[i],
                m: f.mass[i],
                txx: t.x_axis.x,
                txy: t.y_axis.x,
                tyy: t.y_axis.y,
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

/// The second particles' terms of one batch of forward neighbours ([`Nb`]): x, then y.
struct Shares([[f64; BATCH]; 2]);

impl Default for Shares {
    fn default() -> Self {
        Self([[0.0; BATCH]; 2])
    }
}

/// What every batch of [`add_viscous_symmetric`] reads besides the particle and its
/// batch: the kernel, η², the neighbour set with its viscous line, the fluid's
/// acceleration and the fluid index of each slot.
struct SymPass<'a, K> {
    k: &'a K,
    eta2: f64,
    src: &'a SourceSet,
    pts: &'a [ViscHot],
    /// The support radius squared, and the squared distance of the padding lanes.
    r2max: f64,
    pad_r2: f64,
    acc: Scatter<Vector>,
    fluid_of_slot: FluidOfSlot<'a>,
}

/// [`lanes`] for both particles of each pair: the first's terms into the lane accumulators,
/// the second's into `shares`.
#[inline(always)]
fn lanes_sym<K: LaneKernel, const FORM: u8, const HARMONIC: bool>(
    k: &K,
    eta2: f64,
    me: &Me,
    pts: &[ViscHot],
    (nb, shares): (&Nb, &mut Shares),
    j: usize,
    acc: &mut Acc,
) {
    let sj = ViscLanes::gather(pts, nb, j);
    let (ax, ay) = unit_terms::<K, FORM, HARMONIC>(k, eta2, me, &sj, nb, j);
    let mut o = [[0.0; LANES]; 2];
    for l in 0..LANES {
        acc.x[l] += ax[l] * sj.m[l];
        acc.y[l] += ay[l] * sj.m[l];
        o[0][l] = -(ax[l] * me.m);
        o[1][l] = -(ay[l] * me.m);
    }
    shares.0[0][j..j + LANES].copy_from_slice(&o[0]);
    shares.0[1][j..j + LANES].copy_from_slice(&o[1]);
}

/// Evaluates the first `nb.n` pairs (padding the last lanes), adds the second particles'
/// terms to them and empties the batch.
#[inline(always)]
fn flush_sym<K: LaneKernel, const FORM: u8, const HARMONIC: bool>(
    p: &SymPass<K>,
    me: &Me,
    (nb, shares): (&mut Nb, &mut Shares),
    acc: &mut Acc,
) {
    let n = nb.n;
    let end = nb.pad_to_lanes(p.pts.len() as u32 - 1, p.pad_r2);
    let mut j = 0;
    while j < end {
        lanes_sym::<K, FORM, HARMONIC>(p.k, p.eta2, me, p.pts, (nb, shares), j, acc);
        j += LANES;
    }
    for q in 0..n {
        let fj = p.fluid_of_slot.get(nb.slot[q] as usize);
        if fj != NOT_FLUID {
            let a = Vector::new(shares.0[0][q], shares.0[1][q]);
            // SAFETY: fj is a fluid index of a particle in this strip or the next, which no
            // strip of the same colour touches.
            unsafe { p.acc.add(fj as usize, a) };
        }
    }
    nb.n = 0;
}

/// [`flush_sym`] compiled for AVX2 as a function of its own: inlined into the strip loop,
/// the lane arithmetic is not vectorised (docs/performance.md), compiled on its own it
/// is; one call per batch of up to [`BATCH`] pairs.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn flush_sym_avx2<K: LaneKernel, const FORM: u8, const HARMONIC: bool>(
    p: &SymPass<K>,
    me: &Me,
    batch: (&mut Nb, &mut Shares),
    acc: &mut Acc,
) {
    flush_sym::<K, FORM, HARMONIC>(p, me, batch, acc)
}

/// [`flush_sym_avx2`] where `SIMD`, [`flush_sym`] otherwise.
///
/// # Safety
/// With `SIMD`, the processor must have AVX2.
#[inline(always)]
unsafe fn flush_sym_any<K: LaneKernel, const FORM: u8, const HARMONIC: bool, const SIMD: bool>(
    p: &SymPass<K>,
    me: &Me,
    batch: (&mut Nb, &mut Shares),
    acc: &mut Acc,
) {
    #[cfg(target_arch = "x86_64")]
    if SIMD {
        // SAFETY: as the caller guarantees.
        return unsafe { flush_sym_avx2::<K, FORM, HARMONIC>(p, me, batch, acc) };
    }
    flush_sym::<K, FORM, HARMONIC>(p, me, batch, acc)
}

/// All viscous pairs whose first particle (in cell order) lies in strip `strip`, over each
/// cell's [`crate::neighbors::HalfStencil`], the candidates scanned as [`particle`] scans
/// them (r = 0 left out).
#[inline(always)]
fn strip<K: LaneKernel, const FORM: u8, const HARMONIC: bool, const SIMD: bool>(
    p: &SymPass<K>,
    strip: usize,
    (nb, shares): &mut (Nb, Shares),
) {
    let grid = &p.src.grid;
    let spos = p.src.sorted_positions();
    let spos_padded = p.src.sorted_positions_padded();
    for (s, stencil) in grid.strip_slots(strip) {
        let me = Me::of_slot(spos, p.pts, s);
        let mut acc = Acc::default();
        nb.n = 0;
        for dz in 0..stencil.rows() {
            let run = stencil.run(grid, s, dz);
            let mut t = run.start;
            while t < run.end {
                if nb.n > BATCH - SCAN {
                    // SAFETY: SIMD is only set in the AVX2 copy.
                    let batch = (&mut *nb, &mut *shares);
                    unsafe { flush_sym_any::<K, FORM, HARMONIC, SIMD>(p, &me, batch, &mut acc) };
                }
                // SAFETY: SIMD is only set in the AVX2 copy; the batch has room
                // for SCAN more.
                unsafe { scan_group_any::<SIMD>(me.x, spos_padded, t, run.end, p.r2max, nb) };
                t += SCAN;
            }
        }
        if nb.n > 0 {
            // SAFETY: as above.
            let batch = (&mut *nb, &mut *shares);
            unsafe { flush_sym_any::<K, FORM, HARMONIC, SIMD>(p, &me, batch, &mut acc) };
        }
        let fi = p.fluid_of_slot.get(s);
        if fi != NOT_FLUID {
            // SAFETY: fi is a fluid particle of this strip.
            unsafe {
                p.acc
                    .add(fi as usize, Vector::new(hsum(&acc.x), hsum(&acc.y)))
            };
        }
    }
}

/// [`strip`] with the form and the mean chosen at compile time.
#[inline(always)]
fn strip_any<K: LaneKernel, const SIMD: bool>(
    p: &SymPass<K>,
    visc: (StressForm, PairMean),
    s: usize,
    nb: &mut (Nb, Shares),
) {
    let h = visc.1 == PairMean::Harmonic;
    match (visc.0, h) {
        (StressForm::Tau, _) => strip::<K, TAU, false, SIMD>(p, s, nb),
        (StressForm::Morris, true) => strip::<K, MORRIS, true, SIMD>(p, s, nb),
        (StressForm::Morris, false) => strip::<K, MORRIS, false, SIMD>(p, s, nb),
        (StressForm::MorrisSpec, true) => strip::<K, MORRIS_PRINTED, true, SIMD>(p, s, nb),
        (StressForm::MorrisSpec, false) => strip::<K, MORRIS_PRINTED, false, SIMD>(p, s, nb),
    }
}

/// [`strip_any`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn strip_avx2<K: LaneKernel>(
    p: &SymPass<K>,
    visc: (StressForm, PairMean),
    s: usize,
    nb: &mut (Nb, Shares),
) {
    strip_any::<K, true>(p, visc, s, nb)
}

/// [`add_viscous`] with each pair evaluated once: the pair's first particle in the cell
/// order computes the term over its half stencil and adds the second particle's share
/// (the term with the masses swapped and the sign flipped) to it directly, as the
/// symmetric fused pass does ([`super::fast_sym`]), with the same strips in two colours,
/// so the sums are taken in one order for any number of threads. Reads only the sorted
/// positions and the viscous line ([`SourceSet::refresh_viscous`]).
pub fn add_viscous_symmetric<K: LaneKernel>(
    k: &K,
    src: &SourceSet,
    visc: (StressForm, PairMean),
    eta2: f64,
    fluid: &mut Fluid,
    avx2: bool,
) {
    let nf = fluid.len();
    assert!(
        src.visc_hot().len() == src.len() + 1 && fluid.acc.len() == nf,
        "the viscous pass needs this evaluation's viscous line"
    );
    assert_built_for(src, nf);
    let avx2 = avx2 && uses_avx2();
    let radius = k.radius();
    let r2max = radius * radius;
    let p = SymPass {
        k,
        eta2,
        src,
        pts: src.visc_hot(),
        r2max,
        pad_r2: 0.25 * r2max,
        acc: Scatter::new(&mut fluid.acc),
        fluid_of_slot: FluidOfSlot {
            order: src.grid.order(),
            n_fluid: nf,
        },
    };
    src.grid
        .for_each_strip_coloured(|nb: &mut (Nb, Shares), s| {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: `avx2` is only true where the processor has AVX2.
                unsafe { strip_avx2(&p, visc, s, nb) }
            } else {
                strip_any::<K, false>(&p, visc, s, nb)
            }
            #[cfg(not(target_arch = "x86_64"))]
            strip_any::<K, false>(&p, visc, s, nb);
        });
}

//! The fused pass of [`super::passes::fused`] (method.md §2: continuity, XSPH, δ-SPH diffusion,
//! pressure and artificial viscosity) with each pair evaluated once.
//!
//! The velocity gradient is left out unless asked for (`grad_u`): without physical
//! viscosity no term of the step reads it, so it is computed only when an output asks for
//! it ([`super::velocity_gradient::from_sources`], on the same neighbour set), and
//! `fluid.vel_grad` is not written. With physical viscosity (and no switch) this pass,
//! with ∇u, is the first of the two passes ([`super::viscous_fast`] adds the viscous term):
//! ∇u's pair term −V_j u_ij ⊗ ∇W is symmetric in the pair with V_j swapped for V_i.
//!
//! Every method.md §2 pair term is symmetric or antisymmetric in the pair: with
//! r_ji = −r_ij, u_ji = −u_ij and ∇_j W_ji = −∇_i W_ij, particle j's term follows from
//! particle i's by swapping m_i for m_j (V_i for V_j) and, for XSPH, δ-SPH and the
//! pressure and artificial-viscosity force, flipping the sign. So each pair is computed once, by the
//! particle that comes first in the cell order, over a half stencil (the rest of its own
//! cell row, and the whole rows above it), and added to both particles. That halves the
//! candidate scan and the pair arithmetic of the gather pass ([`super::fast`]), at the
//! price of a scattered write to the second particle.
//!
//! **Determinism.** The additions a particle receives come from other particles' pairs,
//! so their order must not depend on the threads. The cell rows are cut into strips as
//! thick as the stencil's reach (a strip's pairs only write to that strip and the next),
//! and the strips are processed in two fixed colours, even then odd: strips of one colour
//! never write to the same particle, each strip runs in cell order on one thread, and the
//! colours run one after the other. Every sum is then taken in one order for any number of
//! threads (test `repeat_runs_and_thread_counts_give_identical_results`). The lane
//! arithmetic is the gather pass's ([`LaneKernel`], the same IEEE operations in the AVX2 and
//! baseline copies), so the two copies give bit-identical results here too.

use super::fast::{BATCH, Ctx, HotLanes, L, LANES, LaneKernel, Nb, SCAN, hsum, lane, uses_avx2};
use super::passes::{MomentumParams, RatesParams};
use super::sources::{Hot, SourceSet};
use crate::boundary::RepulsiveWall;
use crate::dim::{Tensor, Vector};
use crate::particles::Fluid;
use rayon::prelude::*;

/// Marks a sorted slot that is not a fluid particle (an image or a dummy).
pub(super) const NOT_FLUID: u32 = u32::MAX;

/// The particle whose pairs are evaluated.
#[derive(Clone, Copy)]
struct Me {
    x: Vector,
    u: Vector,
    rho: f64,
    p_rho2: f64,
    c: f64,
    m: f64,
    vol: f64,
    floor: f64,
}

/// Lane accumulators of the first particle of the pairs (δ-SPH diffusion is folded into
/// `drho` pair by pair).
#[derive(Clone, Copy, Default)]
struct Acc {
    drho: L,
    xs_x: L,
    xs_y: L,
    a_x: L,
    a_y: L,
    g00: L,
    g10: L,
    g01: L,
    g11: L,
}

/// The second particle's terms of a batch, one array per field: the first five always,
/// the four of ∇u with `GRAD_U`.
const J_FIELDS: usize = 9;
const J_DRHO: usize = 0;
const J_XS_X: usize = 1;
const J_XS_Y: usize = 2;
const J_A_X: usize = 3;
const J_A_Y: usize = 4;
const J_G00: usize = 5;
const J_G10: usize = 6;
const J_G01: usize = 7;
const J_G11: usize = 8;

/// The fields of [`Shares`] in use.
const fn j_fields(grad_u: bool) -> usize {
    if grad_u { J_FIELDS } else { J_G00 }
}

/// The second particles' terms of one batch of forward neighbours ([`Nb`]), one array per
/// field, filled by [`lanes`] and added to the fluid by [`flush`].
struct Shares([[f64; BATCH]; J_FIELDS]);

impl Default for Shares {
    fn default() -> Self {
        Self([[0.0; BATCH]; J_FIELDS])
    }
}

/// One of the fluid's arrays, added to through a raw pointer by the strips of one colour
/// at a time (see the module documentation for why no two threads touch the same
/// particle); the pass that makes it holds the array borrowed mutably while the strips run.
#[derive(Clone, Copy)]
pub(super) struct Scatter<T> {
    ptr: *mut T,
    n: usize,
}

// SAFETY: the pointer is only dereferenced by strips of one colour, which write to
// disjoint particles, while the pass that made it holds the array borrowed mutably.
unsafe impl<T: Send> Send for Scatter<T> {}
unsafe impl<T: Send> Sync for Scatter<T> {}

impl<T: Copy + std::ops::AddAssign> Scatter<T> {
    /// The array `v`, which the caller must not touch while the strips run.
    pub(super) fn new(v: &mut [T]) -> Self {
        Self {
            ptr: v.as_mut_ptr(),
            n: v.len(),
        }
    }

    /// Adds `x` to entry `i`.
    ///
    /// # Safety
    /// `i` is below the array's length, and no other thread touches entry `i` meanwhile.
    #[inline(always)]
    pub(super) unsafe fn add(&self, i: usize, x: T) {
        debug_assert!(i < self.n);
        // SAFETY: in bounds and unshared, as the caller guarantees.
        unsafe { *self.ptr.add(i) += x };
    }

    /// Sets entry `i` to `x`.
    ///
    /// # Safety
    /// As [`Scatter::add`].
    #[inline(always)]
    pub(super) unsafe fn set(&self, i: usize, x: T) {
        debug_assert!(i < self.n);
        // SAFETY: in bounds and unshared, as the caller guarantees.
        unsafe { *self.ptr.add(i) = x };
    }
}

/// The fluid's output arrays of the fused pass.
#[derive(Clone, Copy)]
struct Out {
    drho: Scatter<f64>,
    xs: Scatter<Vector>,
    acc: Scatter<Vector>,
    /// ∇u (empty without `GRAD_U`).
    grad: Scatter<Tensor>,
}

impl Out {
    /// Adds one particle's terms.
    ///
    /// # Safety
    /// As [`Scatter::add`].
    #[inline(always)]
    unsafe fn add(&self, i: usize, drho: f64, xs: Vector, a: Vector) {
        // SAFETY: as the caller guarantees.
        unsafe {
            self.drho.add(i, drho);
            self.xs.add(i, xs);
            self.acc.add(i, a);
        }
    }

    /// Adds one particle's ∇u term (components 00, 10, 01, 11).
    ///
    /// # Safety
    /// As [`Scatter::add`] (so ∇u must be held).
    #[inline(always)]
    unsafe fn add_grad(&self, i: usize, g: [f64; 4]) {
        let g = Tensor::from_cols(Vector::new(g[0], g[1]), Vector::new(g[2], g[3]));
        // SAFETY: as the caller guarantees.
        unsafe { self.grad.add(i, g) };
    }
}

/// The method.md §2 pair terms of one set of lanes, for both particles: the first's into the
/// lane accumulators, the second's into `shares`.
#[inline(always)]
fn lanes<K: LaneKernel, const DIFFUSE: bool, const AV: bool, const GRAD_U: bool>(
    k: &K,
    ctx: &Ctx,
    me: &Me,
    hot: &[Hot],
    (nb, shares): (&Nb, &mut Shares),
    j: usize,
    acc: &mut Acc,
) {
    let (rx, ry, r2) = (lane(&nb.rx, j), lane(&nb.ry, j), lane(&nb.r2, j));
    let HotLanes {
        ux,
        uy,
        rho,
        m: ms,
        vol,
        p_rho2,
        c: cs,
        floor,
    } = HotLanes::gather(hot, nb, j, ctx.wall_floor);
    let (w, f) = k.w_and_f_lanes(&r2);
    let mut o = [[0.0; LANES]; J_FIELDS];
    for l in 0..LANES {
        let gx = rx[l] * f[l];
        let gy = ry[l] * f[l];
        let uij_x = me.u.x - ux[l];
        let uij_y = me.u.y - uy[l];
        let m = ms[l];
        // Continuity: m_j u_ij·∇W for i, m_i u_ij·∇W for j.
        let ug = uij_x * gx + uij_y * gy;
        let mut di = m * ug;
        let mut dj = me.m * ug;
        // XSPH: ±m W u_ij / ρ̄.
        let rho_mean = 0.5 * (me.rho + rho[l]);
        let inv_rho_mean = 1.0 / rho_mean;
        let wr = w[l] * inv_rho_mean;
        let si = m * wr;
        let sj = me.m * wr;
        acc.xs_x[l] += uij_x * si;
        acc.xs_y[l] += uij_y * si;
        o[J_XS_X][l] = -(uij_x * sj);
        o[J_XS_Y][l] = -(uij_y * sj);
        let inv_r2e = 1.0 / (r2[l] + ctx.eta2);
        // δ-SPH density diffusion, hydrostatic-corrected: ±2 V ψ_ij (r·∇W)/(r² + η²).
        if DIFFUSE {
            let r_dot_g = rx[l] * gx + ry[l] * gy;
            let hydro = ctx.hydro.x * rx[l] + ctx.hydro.y * ry[l];
            let d = 2.0 * ((me.rho - rho[l]) - hydro) * r_dot_g * inv_r2e;
            di += ctx.delta_hc * (vol[l] * d);
            dj -= ctx.delta_hc * (me.vol * d);
        }
        acc.drho[l] += di;
        o[J_DRHO][l] = dj;
        // Velocity gradient: −V u_ij ⊗ ∇W for both (V_j for i, V_i for j).
        if GRAD_U {
            let o00 = uij_x * gx;
            let o10 = uij_y * gx;
            let o01 = uij_x * gy;
            let o11 = uij_y * gy;
            acc.g00[l] -= vol[l] * o00;
            acc.g10[l] -= vol[l] * o10;
            acc.g01[l] -= vol[l] * o01;
            acc.g11[l] -= vol[l] * o11;
            o[J_G00][l] = -(me.vol * o00);
            o[J_G10][l] = -(me.vol * o10);
            o[J_G01][l] = -(me.vol * o01);
            o[J_G11][l] = -(me.vol * o11);
        }
        // Artificial viscosity (k_i = k_j = 1).
        let pi = if AV {
            let ur = uij_x * rx[l] + uij_y * ry[l];
            let mu = if ur < 0.0 { ctx.h * ur * inv_r2e } else { 0.0 };
            let c_mean = 0.5 * (me.c + cs[l]);
            (-ctx.alpha * c_mean * mu + ctx.beta * mu * mu) * inv_rho_mean
        } else {
            0.0
        };
        // Pressure: the pair's floor is the larger of the two (−∞ for fluid particles).
        let p_sum = (me.p_rho2 + p_rho2[l]).max(floor[l].max(me.floor)) + pi;
        let si = m * p_sum;
        let sj = me.m * p_sum;
        acc.a_x[l] -= gx * si;
        acc.a_y[l] -= gy * si;
        o[J_A_X][l] = gx * sj;
        o[J_A_Y][l] = gy * sj;
    }
    for (field, v) in o.iter().enumerate().take(j_fields(GRAD_U)) {
        shares.0[field][j..j + LANES].copy_from_slice(v);
    }
}

/// Evaluates the first `nb.n` pairs (padding the last lanes) and adds the second
/// particles' terms to them.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn flush<K: LaneKernel, const DIFFUSE: bool, const AV: bool, const GRAD_U: bool>(
    k: &K,
    ctx: &Ctx,
    me: &Me,
    hot: &[Hot],
    pad_r2: f64,
    (nb, shares): (&mut Nb, &mut Shares),
    acc: &mut Acc,
    out: &Out,
    fluid_of_slot: &FluidOfSlot,
) {
    let n = nb.n;
    let end = nb.pad_to_lanes(hot.len() as u32 - 1, pad_r2);
    let mut j = 0;
    while j < end {
        lanes::<K, DIFFUSE, AV, GRAD_U>(k, ctx, me, hot, (nb, shares), j, acc);
        j += LANES;
    }
    for q in 0..n {
        let fj = fluid_of_slot.get(nb.slot[q] as usize);
        if fj != NOT_FLUID {
            let t = &shares.0;
            // SAFETY: fj is a fluid index of a particle in this strip or the next, which
            // no strip of the same colour touches.
            unsafe {
                out.add(
                    fj as usize,
                    t[J_DRHO][q],
                    Vector::new(t[J_XS_X][q], t[J_XS_Y][q]),
                    Vector::new(t[J_A_X][q], t[J_A_Y][q]),
                );
                if GRAD_U {
                    let g = [t[J_G00][q], t[J_G10][q], t[J_G01][q], t[J_G11][q]];
                    out.add_grad(fj as usize, g);
                }
            };
        }
    }
    nb.n = 0;
}

/// All pairs whose first particle lies in strip `strip` (cell rows
/// `strip·reach .. (strip + 1)·reach`).
#[inline(always)]
fn strip<
    K: LaneKernel,
    const DIFFUSE: bool,
    const AV: bool,
    const SIMD_SCAN: bool,
    const GRAD_U: bool,
>(
    k: &K,
    ctx: &Ctx,
    src: &SourceSet,
    n_fluid: usize,
    strip: usize,
    out: &Out,
    (nb, shares): &mut (Nb, Shares),
) {
    let grid = &src.grid;
    let spos = src.sorted_positions();
    let spos_padded = src.sorted_positions_padded();
    let hot = src.hot_padded();
    let order = grid.order();
    let radius = k.radius();
    let r2max = radius * radius;
    let pad_r2 = 0.25 * r2max;
    let w0 = k.w(0.0);
    let fluid_of_slot = FluidOfSlot { order, n_fluid };
    for (s, stencil) in grid.strip_slots(strip) {
        let fi = fluid_of_slot.get(s);
        let hs = &hot[s];
        let me = Me {
            x: spos[s],
            u: hs.vel,
            rho: hs.rho,
            p_rho2: hs.p_rho2,
            c: hs.c(),
            m: hs.m,
            vol: hs.vol(),
            floor: hs.p_sum_floor(ctx.wall_floor),
        };
        let mut acc = Acc::default();
        let mut xs_zero = Vector::ZERO;
        nb.n = 0;
        for dz in 0..stencil.rows() {
            let run = stencil.run(grid, s, dz);
            // Groups of SCAN candidates; the batch is flushed at the same points
            // by both scans, so the lanes (and the sums) are the same.
            let mut t = run.start;
            while t < run.end {
                if nb.n > BATCH - SCAN {
                    flush::<K, DIFFUSE, AV, GRAD_U>(
                        k,
                        ctx,
                        &me,
                        hot,
                        pad_r2,
                        (&mut *nb, &mut *shares),
                        &mut acc,
                        out,
                        &fluid_of_slot,
                    );
                }
                // SAFETY: SIMD_SCAN is only set in the AVX2 copy; the batch has
                // room for SCAN more (flushed above).
                let zero = unsafe {
                    scan_group_any::<SIMD_SCAN>(me.x, spos_padded, t, run.end, r2max, nb)
                };
                if zero != 0 {
                    for l in 0..SCAN {
                        if zero & (1 << l) == 0 {
                            continue;
                        }
                        // An image on top of a particle lying exactly on a mirror
                        // wall: XSPH is the only term that does not vanish (∇W = 0,
                        // r_ij = 0).
                        let slot = t + l;
                        let ht = &hot[slot];
                        let uij = me.u - ht.vel;
                        let wr = w0 / (0.5 * (me.rho + ht.rho));
                        xs_zero += uij * (ht.m * wr);
                        let fj = fluid_of_slot.get(slot);
                        if fj != NOT_FLUID {
                            // SAFETY: as in `flush`.
                            unsafe {
                                out.add(fj as usize, 0.0, -(uij * (me.m * wr)), Vector::ZERO)
                            };
                        }
                    }
                }
                t += SCAN;
            }
        }
        if nb.n > 0 {
            flush::<K, DIFFUSE, AV, GRAD_U>(
                k,
                ctx,
                &me,
                hot,
                pad_r2,
                (&mut *nb, &mut *shares),
                &mut acc,
                out,
                &fluid_of_slot,
            );
        }
        if fi != NOT_FLUID {
            let xs = Vector::new(hsum(&acc.xs_x), hsum(&acc.xs_y)) + xs_zero;
            let a = Vector::new(hsum(&acc.a_x), hsum(&acc.a_y));
            // SAFETY: fi is a fluid particle of this strip.
            unsafe { out.add(fi as usize, hsum(&acc.drho), xs, a) };
            if GRAD_U {
                let g = [
                    hsum(&acc.g00),
                    hsum(&acc.g10),
                    hsum(&acc.g01),
                    hsum(&acc.g11),
                ];
                // SAFETY: as above; `grad` is set with GRAD_U.
                unsafe { out.add_grad(fi as usize, g) };
            }
        }
    }
}

/// [`strip`] with the diffusion and artificial-viscosity terms chosen at compile time.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn strip_any<K: LaneKernel, const SIMD_SCAN: bool, const GRAD_U: bool>(
    k: &K,
    ctx: &Ctx,
    src: &SourceSet,
    n_fluid: usize,
    s: usize,
    out: &Out,
    nb: &mut (Nb, Shares),
) {
    let (src, n) = (src, n_fluid);
    match (ctx.diffuse, ctx.use_av) {
        (true, true) => strip::<K, true, true, SIMD_SCAN, GRAD_U>(k, ctx, src, n, s, out, nb),
        (true, false) => strip::<K, true, false, SIMD_SCAN, GRAD_U>(k, ctx, src, n, s, out, nb),
        (false, true) => strip::<K, false, true, SIMD_SCAN, GRAD_U>(k, ctx, src, n, s, out, nb),
        (false, false) => strip::<K, false, false, SIMD_SCAN, GRAD_U>(k, ctx, src, n, s, out, nb),
    }
}

/// [`strip_any`] compiled for AVX2, with the AVX2 candidate scan.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn strip_avx2<K: LaneKernel, const GRAD_U: bool>(
    k: &K,
    ctx: &Ctx,
    src: &SourceSet,
    n_fluid: usize,
    s: usize,
    out: &Out,
    nb: &mut (Nb, Shares),
) {
    strip_any::<K, true, GRAD_U>(k, ctx, src, n_fluid, s, out, nb)
}

/// Checks that `src` was built for a fluid of `nf` particles: the fluid indices it maps
/// slots to are written to without bounds checks by the passes of each pair once.
pub(super) fn assert_built_for(src: &SourceSet, nf: usize) {
    assert_eq!(
        src.len() - src.n_images() - src.n_dummies(),
        nf,
        "the neighbour set was built for another fluid"
    );
}

/// Fluid index of a sorted slot, [`NOT_FLUID`] for images and dummies.
#[derive(Clone, Copy)]
pub(super) struct FluidOfSlot<'a> {
    pub(super) order: &'a [u32],
    pub(super) n_fluid: usize,
}

impl FluidOfSlot<'_> {
    #[inline(always)]
    pub(super) fn get(&self, slot: usize) -> u32 {
        let idx = self.order[slot];
        if (idx as usize) < self.n_fluid {
            idx
        } else {
            NOT_FLUID
        }
    }
}

/// Pushes the candidates `t .. min(t + SCAN, end)` that lie inside the support (r² <
/// `r2max`, r² > 0) onto the batch, in order; returns the lanes at r² = 0 as bits.
#[inline(always)]
fn scan_group(x: Vector, spos: &[Vector], t: usize, end: usize, r2max: f64, nb: &mut Nb) -> u32 {
    let mut zero = 0;
    for l in 0..SCAN.min(end - t) {
        let slot = t + l;
        let rij = x - spos[slot];
        let r2 = rij.length_squared();
        if r2 >= r2max {
            continue;
        }
        if r2 > 0.0 {
            nb.push(slot, rij, r2);
        } else {
            zero |= 1 << l;
        }
    }
    zero
}

/// [`scan_group_avx2`] where `SIMD`, [`scan_group`] otherwise (the same batch either way),
/// on the padded sorted positions ([`SourceSet::sorted_positions_padded`]).
///
/// # Safety
/// With `SIMD`, the processor must have AVX2 (the caller is its AVX2 copy); in any case
/// `nb.n ≤ BATCH − SCAN`.
#[inline(always)]
pub(super) unsafe fn scan_group_any<const SIMD: bool>(
    x: Vector,
    spos_padded: &[Vector],
    t: usize,
    end: usize,
    r2max: f64,
    nb: &mut Nb,
) -> u32 {
    #[cfg(target_arch = "x86_64")]
    if SIMD {
        // SAFETY: as the caller guarantees; `spos_padded` holds SCAN entries after the
        // sources.
        return unsafe { scan_group_avx2(x, spos_padded, t, end, r2max, nb) };
    }
    scan_group(x, spos_padded, t, end, r2max, nb)
}

/// For the lane mask `m` (bit l: lane l is kept), the 32-bit lane indices that move the
/// kept lanes of a vector of four f64 (`F64`) or of four u32 (`U32`) to its front, in order.
const fn compress_tables() -> ([[i32; 8]; 16], [[i32; 8]; 16]) {
    let mut f64t = [[0i32; 8]; 16];
    let mut u32t = [[0i32; 8]; 16];
    let mut m = 0;
    while m < 16 {
        let mut out = 0;
        let mut l: i32 = 0;
        while l < 4 {
            if m & (1 << l) != 0 {
                f64t[m][2 * out] = 2 * l;
                f64t[m][2 * out + 1] = 2 * l + 1;
                u32t[m][out] = l;
                out += 1;
            }
            l += 1;
        }
        m += 1;
    }
    (f64t, u32t)
}

static COMPRESS: ([[i32; 8]; 16], [[i32; 8]; 16]) = compress_tables();

/// [`scan_group`] in AVX2: the four distances at once, the kept lanes moved to the front
/// of each vector by a table lookup and stored whole (the batch has room: the caller
/// flushes before fewer than [`SCAN`] entries are left). The same IEEE operations as
/// [`scan_group`] (x·x + y·y, no fused multiply–add), so the same batch.
///
/// # Safety
/// The processor must have AVX2, `spos` must hold SCAN entries after `end`, and
/// `nb.n ≤ BATCH − SCAN`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn scan_group_avx2(
    x: Vector,
    spos: &[Vector],
    t: usize,
    end: usize,
    r2max: f64,
    nb: &mut Nb,
) -> u32 {
    use std::arch::x86_64::*;
    debug_assert!(t + SCAN <= spos.len() && nb.n <= BATCH - SCAN);
    // SAFETY: as the caller guarantees.
    unsafe {
        let p = spos.as_ptr().add(t) as *const f64;
        let p0 = _mm256_loadu_pd(p);
        let p1 = _mm256_loadu_pd(p.add(4));
        // (x0 x2 x1 x3) → (x0 x1 x2 x3).
        let xs = _mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_unpacklo_pd(p0, p1));
        let ys = _mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_unpackhi_pd(p0, p1));
        let rx = _mm256_sub_pd(_mm256_set1_pd(x.x), xs);
        let ry = _mm256_sub_pd(_mm256_set1_pd(x.y), ys);
        let r2 = _mm256_add_pd(_mm256_mul_pd(rx, rx), _mm256_mul_pd(ry, ry));
        let valid = (1u32 << (end - t).min(SCAN)) - 1;
        let lt = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r2, _mm256_set1_pd(r2max))) as u32;
        let pos = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(r2, _mm256_setzero_pd())) as u32;
        let hit = lt & pos & valid;
        if hit != 0 {
            let n = nb.n;
            let perm = _mm256_loadu_si256(COMPRESS.0[hit as usize].as_ptr() as *const __m256i);
            let pack =
                |v: __m256d| _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), perm));
            _mm256_storeu_pd(nb.rx.as_mut_ptr().add(n), pack(rx));
            _mm256_storeu_pd(nb.ry.as_mut_ptr().add(n), pack(ry));
            _mm256_storeu_pd(nb.r2.as_mut_ptr().add(n), pack(r2));
            let perm32 = _mm256_loadu_si256(COMPRESS.1[hit as usize].as_ptr() as *const __m256i);
            let slots = _mm256_add_epi32(
                _mm256_set1_epi32(t as i32),
                _mm256_setr_epi32(0, 1, 2, 3, 0, 0, 0, 0),
            );
            let packed = _mm256_permutevar8x32_epi32(slots, perm32);
            _mm_storeu_si128(
                nb.slot.as_mut_ptr().add(n) as *mut __m128i,
                _mm256_castsi256_si128(packed),
            );
            nb.n = n + hit.count_ones() as usize;
        }
        lt & !pos & valid
    }
}

/// The fused pass with each pair evaluated once (same preconditions and outputs as
/// [`super::passes::fused`], but for ∇u, written only with `grad_u`); `avx2` picks the
/// AVX2 copy (only honoured where the processor has it).
#[allow(clippy::too_many_arguments)]
pub fn fused_symmetric<K: LaneKernel>(
    k: &K,
    src: &SourceSet,
    rp: &RatesParams,
    mp: &MomentumParams,
    walls: Option<&RepulsiveWall>,
    fluid: &mut Fluid,
    avx2: bool,
    grad_u: bool,
) {
    if grad_u {
        run::<K, true>(k, src, rp, mp, walls, fluid, avx2)
    } else {
        run::<K, false>(k, src, rp, mp, walls, fluid, avx2)
    }
}

/// [`fused_symmetric`] with ∇u chosen at compile time.
fn run<K: LaneKernel, const GRAD_U: bool>(
    k: &K,
    src: &SourceSet,
    rp: &RatesParams,
    mp: &MomentumParams,
    walls: Option<&RepulsiveWall>,
    fluid: &mut Fluid,
    avx2: bool,
) {
    assert!(
        !(rp.av.balsara && mp.use_av) && mp.viscous.is_none(),
        "the fused pass needs k_j = 1 and no physical viscosity"
    );
    let avx2 = avx2 && uses_avx2();
    let ctx = Ctx::new(k.h(), rp, mp, src.wall_floor());
    let nf = fluid.len();
    assert!(
        fluid.drho.len() == nf && fluid.drdt.len() == nf && fluid.acc.len() == nf,
        "fluid arrays of unequal length"
    );
    assert_built_for(src, nf);
    fluid.drho.par_iter_mut().for_each(|x| *x = 0.0);
    fluid.drdt.par_iter_mut().for_each(|x| *x = Vector::ZERO);
    fluid.acc.par_iter_mut().for_each(|x| *x = Vector::ZERO);
    let grad = if GRAD_U {
        assert_eq!(fluid.vel_grad.len(), nf, "∇u asked for but not held");
        fluid
            .vel_grad
            .par_iter_mut()
            .for_each(|x| *x = Tensor::ZERO);
        Scatter::new(&mut fluid.vel_grad)
    } else {
        Scatter::new(&mut [])
    };
    // drdt holds the XSPH sum until the end.
    let out = Out {
        drho: Scatter::new(&mut fluid.drho),
        xs: Scatter::new(&mut fluid.drdt),
        acc: Scatter::new(&mut fluid.acc),
        grad,
    };
    src.grid
        .for_each_strip_coloured(|nb: &mut (Nb, Shares), s| {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: `avx2` is only true where the processor has AVX2.
                unsafe { strip_avx2::<K, GRAD_U>(k, &ctx, src, nf, s, &out, nb) }
            } else {
                strip_any::<K, false, GRAD_U>(k, &ctx, src, nf, s, &out, nb)
            }
            #[cfg(not(target_arch = "x86_64"))]
            strip_any::<K, false, GRAD_U>(k, &ctx, src, nf, s, &out, nb);
        });
    // The position from the set (the fluid's array may hold dr/dt: [`Fluid::lend_state`]).
    let vel = &fluid.vel;
    fluid
        .drdt
        .par_iter_mut()
        .zip(fluid.acc.par_iter_mut())
        .enumerate()
        .with_min_len(4096)
        .for_each(|(i, (drdt, acc))| {
            *drdt = vel[i] - *drdt * ctx.xsph_eps;
            let mut a = *acc;
            if let Some(w) = walls {
                a += w.acceleration(src.fluid_state(i).0);
            }
            *acc = a + ctx.gravity;
        });
}

//! The fused pass of [`super::passes::fused`] (method.md §2: continuity, XSPH, ∇u, δ-SPH
//! diffusion, pressure and artificial viscosity) written for throughput.
//!
//! Each particle first collects its neighbours within the support from the cell-ordered
//! positions (a scalar distance test over the candidate rows, 16 bytes a candidate), then
//! evaluates them [`LANES`] at a time: the pair terms are computed on `[f64; LANES]` arrays
//! in straight-line code that the compiler turns into vector instructions. Two copies of
//! the loop are compiled, one for the x86-64 baseline (SSE2) and one with AVX2 chosen at
//! run time when the processor has it; both perform the same IEEE operations in the same
//! order (no fused multiply–add), so they give bit-identical results. Each particle's sums
//! run over its own neighbour list in cell order, so the result does not depend on the
//! number of threads. They differ from the scalar pass only in the order of the additions
//! (per lane, then across lanes) and, for the Gaussian, in exp (a polynomial, relative error
//! below [`EXP_LANES_REL_ERROR`]): the test `fast_pass_matches_the_scalar_pass` bounds the
//! difference.

use super::fast_sym::scan_group_any;
use super::passes::{MomentumParams, RatesParams};
use super::sources::{Hot, SourceSet};
use crate::boundary::RepulsiveWall;
use crate::dim::{Tensor, Vector};
use crate::eos::Tait;
use crate::kernel::{CubicSpline, Gaussian, Kernel, WendlandC2};
use crate::particles::Fluid;
use rayon::prelude::*;

/// Pair lanes evaluated together.
pub const LANES: usize = 4;
pub(super) type L = [f64; LANES];

/// Candidates tested together by the neighbour scan ([`super::fast_sym::scan_group_any`]).
pub(super) const SCAN: usize = 4;

/// Bound on the relative error of [`exp_lanes`], and so of the Gaussian's W and F in the
/// lane-wise passes.
pub const EXP_LANES_REL_ERROR: f64 = 3e-10;

/// Minimum number of particles a thread takes at once.
const PAR_CHUNK: usize = 256;

/// W and F = (dW/dr)/r for `LANES` squared distances inside the support.
pub trait LaneKernel: Kernel {
    /// (W, F) lane by lane; every `r2` lies inside the support.
    #[inline(always)]
    fn w_and_f_lanes(&self, r2: &L) -> (L, L) {
        let mut w = [0.0; LANES];
        let mut f = [0.0; LANES];
        for l in 0..LANES {
            (w[l], f[l]) = self.w_and_f(r2[l]);
        }
        (w, f)
    }
}

impl LaneKernel for WendlandC2 {
    #[inline(always)]
    fn w_and_f_lanes(&self, r2: &L) -> (L, L) {
        let (norm, inv_h) = self.coefficients();
        let fc = -5.0 * norm * inv_h * inv_h;
        let mut w = [0.0; LANES];
        let mut f = [0.0; LANES];
        for l in 0..LANES {
            let q = r2[l].sqrt() * inv_h;
            let t = 1.0 - 0.5 * q;
            let t3 = t * t * t;
            w[l] = norm * t3 * t * (2.0 * q + 1.0);
            f[l] = t3 * fc;
        }
        (w, f)
    }
}

impl LaneKernel for Gaussian {
    #[inline(always)]
    fn w_and_f_lanes(&self, r2: &L) -> (L, L) {
        let (norm, inv_h, ca) = self.coefficients();
        let inv_h2 = inv_h * inv_h;
        let mut x = [0.0; LANES];
        for l in 0..LANES {
            x[l] = -r2[l] * inv_h2;
        }
        let e = exp_lanes(&x);
        let mut w = [0.0; LANES];
        let mut f = [0.0; LANES];
        for l in 0..LANES {
            let en = norm * e[l];
            w[l] = en - norm * ca;
            f[l] = -2.0 * inv_h2 * en;
        }
        (w, f)
    }
}

impl LaneKernel for CubicSpline {}

/// exp(x) for x in [−745, 0] lane by lane, in operations that vectorise: x = k ln 2 + r with
/// |r| ≤ ln 2 / 2 (k by the round-to-nearest of adding 1.5·2⁵²), exp(r) by its Taylor
/// polynomial of degree 8, 2^k from the exponent bits. Relative error below
/// [`EXP_LANES_REL_ERROR`] (the truncation, at most (ln 2 / 2)⁹/9! · √2 = 2.8e-10; test
/// `lane_exp_is_accurate`), well inside the 1e-6 relative error allowed a cheaper kernel
/// evaluation; degree 12, exact to rounding, is slower (docs/performance.md, stop 20).
#[inline(always)]
pub fn exp_lanes(x: &L) -> L {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // ln 2 split so that k·LN2_HI is exact for |k| < 2¹¹.
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    let mut out = [0.0; LANES];
    for l in 0..LANES {
        let xl = x[l].max(-708.0);
        let t = xl * LOG2E + MAGIC;
        let k = t - MAGIC;
        let kbits = t.to_bits().wrapping_sub(MAGIC.to_bits());
        let r = (xl - k * LN2_HI) - k * LN2_LO;
        // Horner, 1/n! coefficients.
        let mut p = 1.0 / 40_320.0;
        p = p * r + 1.0 / 5_040.0;
        p = p * r + 1.0 / 720.0;
        p = p * r + 1.0 / 120.0;
        p = p * r + 1.0 / 24.0;
        p = p * r + 1.0 / 6.0;
        p = p * r + 0.5;
        p = p * r + 1.0;
        p = p * r + 1.0;
        let scale = f64::from_bits(kbits.wrapping_add(1023) << 52);
        out[l] = p * scale;
    }
    out
}

/// Per-evaluation constants.
#[derive(Clone, Copy)]
pub(super) struct Ctx {
    pub(super) h: f64,
    pub(super) eta2: f64,
    pub(super) diffuse: bool,
    pub(super) delta_hc: f64,
    /// ρ0 g / c0² (the δ-SPH hydrostatic correction per metre of r_ij).
    pub(super) hydro: Vector,
    pub(super) use_av: bool,
    pub(super) alpha: f64,
    pub(super) beta: f64,
    pub(super) xsph_eps: f64,
    pub(super) gravity: Vector,
    /// The images' and dummies' pressure-sum floor ([`SourceSet::wall_floor`]).
    pub(super) wall_floor: f64,
}

impl Ctx {
    /// The constants of one evaluation with smoothing length `h` (m).
    pub(super) fn new(h: f64, rp: &RatesParams, mp: &MomentumParams, wall_floor: f64) -> Self {
        Self {
            h,
            eta2: (rp.av.eta_over_h * h).powi(2),
            diffuse: rp.delta > 0.0,
            delta_hc: rp.delta * h * rp.c0,
            hydro: rp.gravity * (rp.rho0 / (rp.c0 * rp.c0)),
            use_av: mp.use_av,
            alpha: mp.av.alpha,
            beta: mp.av.beta,
            xsph_eps: rp.xsph_eps,
            gravity: mp.gravity,
            wall_floor,
        }
    }
}

/// The particle whose sums are gathered.
#[derive(Clone, Copy)]
struct Me {
    x: Vector,
    u: Vector,
    rho: f64,
    p_rho2: f64,
    c: f64,
}

/// Lane accumulators.
#[derive(Clone, Copy, Default)]
struct Acc {
    drho: L,
    xs_x: L,
    xs_y: L,
    g00: L,
    g10: L,
    g01: L,
    g11: L,
    diff: L,
    a_x: L,
    a_y: L,
}

/// Neighbours gathered before the lane loop runs over them; a particle with more
/// neighbours runs the loop once per batch.
pub(super) const BATCH: usize = 128;

/// One batch of a particle's neighbours within the support: the slot and the offset
/// r_ij = x_i − x_j, padded to whole lanes with the set's null source (no mass, no volume:
/// it contributes exactly zero) at a harmless distance inside the support.
pub(super) struct Nb {
    pub(super) slot: [u32; BATCH],
    pub(super) rx: [f64; BATCH],
    pub(super) ry: [f64; BATCH],
    pub(super) r2: [f64; BATCH],
    pub(super) n: usize,
}

impl Default for Nb {
    fn default() -> Self {
        Self {
            slot: [0; BATCH],
            rx: [0.0; BATCH],
            ry: [0.0; BATCH],
            r2: [0.0; BATCH],
            n: 0,
        }
    }
}

impl Nb {
    /// Appends the neighbour in `slot` at offset `rij` (r² = `r2`); the batch must have room.
    #[inline(always)]
    pub(super) fn push(&mut self, slot: usize, rij: Vector, r2: f64) {
        let n = self.n;
        self.slot[n] = slot as u32;
        self.rx[n] = rij.x;
        self.ry[n] = rij.y;
        self.r2[n] = r2;
        self.n = n + 1;
    }

    /// Fills the batch up to whole lanes with the `null` source at squared distance
    /// `pad_r2` (inside the support); returns the padded length. `n` is unchanged.
    #[inline(always)]
    pub(super) fn pad_to_lanes(&mut self, null: u32, pad_r2: f64) -> usize {
        let mut end = self.n;
        while !end.is_multiple_of(LANES) {
            self.slot[end] = null;
            self.rx[end] = pad_r2.sqrt();
            self.ry[end] = 0.0;
            self.r2[end] = pad_r2;
            end += 1;
        }
        end
    }
}

/// The [`Hot`] fields of the neighbours `nb.slot[j .. j + LANES]`, one lane each.
pub(super) struct HotLanes {
    pub(super) ux: L,
    pub(super) uy: L,
    pub(super) rho: L,
    pub(super) m: L,
    pub(super) vol: L,
    pub(super) p_rho2: L,
    pub(super) c: L,
    pub(super) floor: L,
}

impl HotLanes {
    #[inline(always)]
    pub(super) fn gather(hot: &[Hot], nb: &Nb, j: usize, wall_floor: f64) -> Self {
        let h: [&Hot; LANES] = std::array::from_fn(|l| &hot[nb.slot[j + l] as usize]);
        let rho: L = std::array::from_fn(|l| h[l].rho);
        let m: L = std::array::from_fn(|l| h[l].m);
        let c: L = std::array::from_fn(|l| h[l].c_signed());
        Self {
            ux: std::array::from_fn(|l| h[l].vel.x),
            uy: std::array::from_fn(|l| h[l].vel.y),
            rho,
            m,
            // Hot::vol, Hot::c and Hot::p_sum_floor lane-wise.
            vol: std::array::from_fn(|l| m[l] / rho[l]),
            p_rho2: std::array::from_fn(|l| h[l].p_rho2),
            c: std::array::from_fn(|l| c[l].abs()),
            floor: std::array::from_fn(|l| {
                if c[l].is_sign_negative() {
                    wall_floor
                } else {
                    f64::NEG_INFINITY
                }
            }),
        }
    }
}

#[inline(always)]
pub(super) fn lane(v: &[f64; BATCH], j: usize) -> L {
    v[j..j + LANES].try_into().expect("j + LANES ≤ BATCH")
}

/// The method.md §2 pair terms of one set of lanes (the same formulas as the scalar pass).
#[inline(always)]
fn lanes<K: LaneKernel, const DIFFUSE: bool, const AV: bool>(
    k: &K,
    ctx: &Ctx,
    me: &Me,
    hot: &[Hot],
    nb: &Nb,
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
    for l in 0..LANES {
        let gx = rx[l] * f[l];
        let gy = ry[l] * f[l];
        let uij_x = me.u.x - ux[l];
        let uij_y = me.u.y - uy[l];
        let m = ms[l];
        // Continuity.
        acc.drho[l] += m * (uij_x * gx + uij_y * gy);
        // XSPH.
        let rho_mean = 0.5 * (me.rho + rho[l]);
        let inv_rho_mean = 1.0 / rho_mean;
        let s = m * w[l] * inv_rho_mean;
        acc.xs_x[l] += uij_x * s;
        acc.xs_y[l] += uij_y * s;
        // Velocity gradient: outer(−u_ij V_j, ∇W).
        let vx = -uij_x * vol[l];
        let vy = -uij_y * vol[l];
        acc.g00[l] += vx * gx;
        acc.g10[l] += vy * gx;
        acc.g01[l] += vx * gy;
        acc.g11[l] += vy * gy;
        let inv_r2e = 1.0 / (r2[l] + ctx.eta2);
        // δ-SPH density diffusion, hydrostatic-corrected.
        if DIFFUSE {
            let r_dot_g = rx[l] * gx + ry[l] * gy;
            let hydro = ctx.hydro.x * rx[l] + ctx.hydro.y * ry[l];
            acc.diff[l] += 2.0 * vol[l] * ((me.rho - rho[l]) - hydro) * r_dot_g * inv_r2e;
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
        let p_sum = (me.p_rho2 + p_rho2[l]).max(floor[l]);
        let s = -m * (p_sum + pi);
        acc.a_x[l] += gx * s;
        acc.a_y[l] += gy * s;
    }
}

#[inline(always)]
pub(super) fn hsum(v: &L) -> f64 {
    let mut s = 0.0;
    for x in v {
        s += *x;
    }
    s
}

/// Outputs of one particle.
struct Out {
    drho: f64,
    drdt: Vector,
    grad_u: Tensor,
    acc: Vector,
}

/// Runs the lane loop over the first `nb.n` neighbours (padding the last lanes).
#[inline(always)]
fn flush<K: LaneKernel, const DIFFUSE: bool, const AV: bool>(
    k: &K,
    ctx: &Ctx,
    me: &Me,
    hot: &[Hot],
    pad_r2: f64,
    nb: &mut Nb,
    acc: &mut Acc,
) {
    let end = nb.pad_to_lanes(hot.len() as u32 - 1, pad_r2);
    let mut j = 0;
    while j < end {
        lanes::<K, DIFFUSE, AV>(k, ctx, me, hot, nb, j, acc);
        j += LANES;
    }
    nb.n = 0;
}

/// One particle's sums. The candidates are scanned [`SCAN`] at a time (the symmetric
/// pass's scan, [`scan_group_any`], in its AVX2 copy where `SIMD`: the same candidates in
/// the same order, the batch flushed at the same points, so the same sums).
#[inline(always)]
fn particle<K: LaneKernel, const DIFFUSE: bool, const AV: bool, const SIMD: bool>(
    k: &K,
    ctx: &Ctx,
    src: &SourceSet,
    me: &Me,
    r2max: f64,
    nb: &mut Nb,
) -> Out {
    let spos_padded = src.sorted_positions_padded();
    let hot = src.hot_padded();
    let pad_r2 = 0.25 * r2max;
    let w0 = k.w(0.0);
    let mut acc = Acc::default();
    let mut xs_zero = Vector::ZERO;
    nb.n = 0;
    // A loop, not a closure: a closure would not be compiled with the caller's AVX2.
    for run in src.grid.candidate_rows(me.x) {
        let mut t = run.start;
        while t < run.end {
            if nb.n > BATCH - SCAN {
                flush::<K, DIFFUSE, AV>(k, ctx, me, hot, pad_r2, nb, &mut acc);
            }
            // SAFETY: SIMD is only set in the AVX2 copy; the batch has room for SCAN more.
            let zero = unsafe { scan_group_any::<SIMD>(me.x, spos_padded, t, run.end, r2max, nb) };
            if zero != 0 {
                for l in 0..SCAN {
                    if zero & (1 << l) != 0 {
                        // The particle itself (u_ij = 0, no contribution) or an image on top
                        // of a particle lying exactly on a mirror wall, for which XSPH is
                        // the only term that does not vanish (∇W = 0, r_ij = 0).
                        let s = &hot[t + l];
                        let uij = me.u - s.vel;
                        xs_zero += uij * (s.m * w0 / (0.5 * (me.rho + s.rho)));
                    }
                }
            }
            t += SCAN;
        }
    }
    if nb.n > 0 {
        flush::<K, DIFFUSE, AV>(k, ctx, me, hot, pad_r2, nb, &mut acc);
    }
    let drho = hsum(&acc.drho);
    let xs = Vector::new(hsum(&acc.xs_x), hsum(&acc.xs_y)) + xs_zero;
    let diff = hsum(&acc.diff);
    Out {
        drho: drho + ctx.delta_hc * diff,
        drdt: me.u - xs * ctx.xsph_eps,
        grad_u: Tensor::from_cols(
            Vector::new(hsum(&acc.g00), hsum(&acc.g10)),
            Vector::new(hsum(&acc.g01), hsum(&acc.g11)),
        ),
        acc: Vector::new(hsum(&acc.a_x), hsum(&acc.a_y)),
    }
}

/// The pass; `avx2` must only be true where the processor has AVX2.
#[allow(clippy::too_many_arguments)]
fn run<K: LaneKernel>(
    k: &K,
    src: &SourceSet,
    eos: &Tait,
    rp: &RatesParams,
    mp: &MomentumParams,
    walls: Option<&RepulsiveWall>,
    fluid: &mut Fluid,
    avx2: bool,
) {
    let ctx = Ctx::new(k.h(), rp, mp, src.wall_floor());
    let radius = k.radius();
    let r2max = radius * radius;
    // Each particle's own state from the set (the fluid's arrays may hold the
    // derivatives: [`Fluid::lend_state`]).
    fluid
        .drho
        .par_iter_mut()
        .zip(fluid.drdt.par_iter_mut())
        .zip(fluid.vel_grad.par_iter_mut())
        .zip(fluid.switch.par_iter_mut())
        .zip(fluid.acc.par_iter_mut())
        .enumerate()
        .with_min_len(PAR_CHUNK)
        .for_each_init(
            Nb::default,
            |buf, (i, ((((drho, drdt), grad_u), switch), acc))| {
                let (x, h) = src.fluid_state(i);
                let me = Me {
                    x,
                    u: h.vel,
                    rho: h.rho,
                    p_rho2: eos.pressure(h.rho) / (h.rho * h.rho),
                    c: eos.sound_speed(h.rho),
                };
                #[cfg(target_arch = "x86_64")]
                let o = if avx2 {
                    // SAFETY: `avx2` is only true where the processor has AVX2.
                    unsafe { particle_avx2(k, &ctx, src, &me, r2max, buf) }
                } else {
                    particle_any::<K, false>(k, &ctx, src, &me, r2max, buf)
                };
                #[cfg(not(target_arch = "x86_64"))]
                let o = particle_any::<K, false>(k, &ctx, src, &me, r2max, buf);
                *drho = o.drho;
                *drdt = o.drdt;
                *grad_u = o.grad_u;
                *switch = 1.0;
                let mut a = o.acc;
                if let Some(w) = walls {
                    a += w.acceleration(me.x);
                }
                *acc = a + ctx.gravity;
            },
        );
}

/// [`particle`] with the diffusion and artificial-viscosity terms of `ctx` chosen at
/// compile time.
#[inline(always)]
fn particle_any<K: LaneKernel, const SIMD: bool>(
    k: &K,
    ctx: &Ctx,
    src: &SourceSet,
    me: &Me,
    r2max: f64,
    buf: &mut Nb,
) -> Out {
    match (ctx.diffuse, ctx.use_av) {
        (true, true) => particle::<K, true, true, SIMD>(k, ctx, src, me, r2max, buf),
        (true, false) => particle::<K, true, false, SIMD>(k, ctx, src, me, r2max, buf),
        (false, true) => particle::<K, false, true, SIMD>(k, ctx, src, me, r2max, buf),
        (false, false) => particle::<K, false, false, SIMD>(k, ctx, src, me, r2max, buf),
    }
}

/// [`particle_any`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn particle_avx2<K: LaneKernel>(
    k: &K,
    ctx: &Ctx,
    src: &SourceSet,
    me: &Me,
    r2max: f64,
    buf: &mut Nb,
) -> Out {
    particle_any::<K, true>(k, ctx, src, me, r2max, buf)
}

/// Whether this processor runs the AVX2 copy of the loop.
pub fn uses_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The fused pass (same preconditions and outputs as [`super::passes::fused`]); `avx2`
/// picks the AVX2 copy (only honoured where the processor has it).
#[allow(clippy::too_many_arguments)]
pub fn fused_fast<K: LaneKernel>(
    k: &K,
    src: &SourceSet,
    eos: &Tait,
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
    run(k, src, eos, rp, mp, walls, fluid, avx2 && uses_avx2())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_exp_is_accurate() {
        let mut worst = 0.0f64;
        for i in 0..=20_000 {
            let x = -12.0 * i as f64 / 20_000.0;
            let e = exp_lanes(&[x; LANES])[0];
            worst = worst.max((e / x.exp() - 1.0).abs());
        }
        eprintln!("lane exp: worst relative error {worst:.3e}");
        assert!(
            worst < EXP_LANES_REL_ERROR,
            "worst relative error {worst:e}"
        );
        assert_eq!(exp_lanes(&[0.0; LANES])[0], 1.0);
    }
}

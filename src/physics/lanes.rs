//! The lane machinery of the lane-wise passes: the lane type [`F64s`] (a [`Real`], so the
//! terms and kernels written once serve it), the batch of neighbours a particle evaluates
//! [`LANES`] at a time, the candidate scan that fills it (baseline and AVX2) and the run-time
//! choice of the AVX2 copies.
//!
//! The lane arithmetic is straight-line code on `[f64; LANES]` that the compiler turns into
//! vector instructions. The baseline (SSE2) and AVX2 copies of a pass perform the same IEEE
//! operations in the same order (no fused multiply–add), so they give bit-identical results.

use crate::dim::Vector;
use crate::real::{Real, RealVector};
use crate::space::{Coords, D2, D3, Space};
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// Pair lanes evaluated together.
pub const LANES: usize = 4;

/// Candidates tested together by the neighbour scan ([`scan_group_any`]); the neighbour
/// set pads its sorted positions for it.
pub const SCAN: usize = 4;
const _: () = assert!(SCAN <= crate::neighbors::POSITION_PADDING);

/// Bound on the relative error of the lane `exp` ([`Real::exp`] of [`F64s`]), and so of the
/// Gaussian's W and F in the lane-wise passes.
pub const EXP_LANES_REL_ERROR: f64 = 3e-10;

/// [`LANES`] values of `f64`, operated on lane by lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(transparent)]
pub struct F64s(pub [f64; LANES]);

impl F64s {
    /// The sum of the lanes, in lane order.
    #[inline(always)]
    pub fn sum(self) -> f64 {
        let mut s = 0.0;
        for x in self.0 {
            s += x;
        }
        s
    }
    /// Lane by lane, `f` of the lane index (a plain loop: it vectorises where
    /// `std::array::from_fn` may not).
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut o = [0.0; LANES];
        for (l, x) in o.iter_mut().enumerate() {
            *x = f(l);
        }
        Self(o)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F64s {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: Self) -> Self {
                Self::from_fn(|l| self.0[l] $op b.0[l])
            }
        }
    };
}

macro_rules! lane_assign {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F64s {
            #[inline(always)]
            fn $f(&mut self, b: Self) {
                for l in 0..LANES {
                    self.0[l] = self.0[l] $op b.0[l];
                }
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);
lane_assign!(AddAssign, add_assign, +);
lane_assign!(SubAssign, sub_assign, -);

impl Neg for F64s {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::from_fn(|l| -self.0[l])
    }
}

impl Real for F64s {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([x; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self::from_fn(|l| self.0[l].sqrt())
    }
    #[inline(always)]
    fn exp(self) -> Self {
        exp_lanes(self)
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        Self::from_fn(|l| self.0[l].max(b.0[l]))
    }
    #[inline(always)]
    fn if_lt(self, b: Self, then: Self, otherwise: Self) -> Self {
        Self::from_fn(|l| {
            if self.0[l] < b.0[l] {
                then.0[l]
            } else {
                otherwise.0[l]
            }
        })
    }
    #[inline(always)]
    fn if_gt(self, b: Self, then: Self, otherwise: Self) -> Self {
        Self::from_fn(|l| {
            if self.0[l] > b.0[l] {
                then.0[l]
            } else {
                otherwise.0[l]
            }
        })
    }
}

/// exp(x) for x in [−745, 0] lane by lane, in operations that vectorise: x = k ln 2 + r with
/// |r| ≤ ln 2 / 2 (k by the round-to-nearest of adding 1.5·2⁵²), exp(r) by its Taylor
/// polynomial of degree 8, 2^k from the exponent bits. Relative error below
/// [`EXP_LANES_REL_ERROR`] (the truncation, at most (ln 2 / 2)⁹/9! · √2 = 2.8e-10; test
/// `lane_exp_is_accurate`), well inside the 1e-6 relative error allowed a cheaper kernel
/// evaluation; degree 12, exact to rounding, is slower (docs/performance.md, stop 20).
#[inline(always)]
fn exp_lanes(x: F64s) -> F64s {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // ln 2 split so that k·LN2_HI is exact for |k| < 2¹¹.
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    F64s::from_fn(|l| {
        let xl = x.0[l].max(-708.0);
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
        p * scale
    })
}

/// Neighbours gathered before the lane loop runs over them; a particle with more
/// neighbours runs the loop once per batch.
pub const BATCH: usize = 128;

/// One batch of a particle's neighbours within the support: the slot and the offset
/// r_ij = x_i − x_j (its z only in 3D), padded to whole lanes with the set's null source (no mass, no volume:
/// it contributes exactly zero) at a harmless distance inside the support.
pub struct Batch {
    /// Sorted slot of each neighbour.
    pub slot: [u32; BATCH],
    /// x of r_ij (m).
    pub rx: [f64; BATCH],
    /// y of r_ij (m): the vertical in the plane.
    pub ry: [f64; BATCH],
    /// z of r_ij (m), 3D only.
    pub rz: [f64; BATCH],
    /// |r_ij|² (m²).
    pub r2: [f64; BATCH],
    /// Neighbours held.
    pub n: usize,
}

impl Default for Batch {
    fn default() -> Self {
        Self {
            slot: [0; BATCH],
            rx: [0.0; BATCH],
            ry: [0.0; BATCH],
            rz: [0.0; BATCH],
            r2: [0.0; BATCH],
            n: 0,
        }
    }
}

impl Batch {
    /// Appends the neighbour in `slot` at offset `rij` of the space `S` (r² = `r2`); the
    /// batch must have room.
    #[inline(always)]
    pub fn push<S: Space>(&mut self, slot: usize, rij: S::Vector, r2: f64) {
        let n = self.n;
        self.slot[n] = slot as u32;
        self.rx[n] = rij[0];
        self.ry[n] = rij[1];
        if S::DIM == 3 {
            self.rz[n] = rij[2];
        }
        self.r2[n] = r2;
        self.n = n + 1;
    }

    /// Fills the batch up to whole lanes with the `null` source at squared distance
    /// `pad_r2` (inside the support); returns the padded length. `n` is unchanged.
    #[inline(always)]
    pub fn pad_to_lanes(&mut self, null: u32, pad_r2: f64) -> usize {
        let mut end = self.n;
        while !end.is_multiple_of(LANES) {
            self.slot[end] = null;
            self.rx[end] = pad_r2.sqrt();
            self.ry[end] = 0.0;
            self.rz[end] = 0.0;
            self.r2[end] = pad_r2;
            end += 1;
        }
        end
    }

    /// (r_ij, r²) of the lanes `j .. j + LANES`, r_ij in the space `S`.
    #[inline(always)]
    pub fn offsets<S: Space>(&self, j: usize) -> (S::Vec<F64s>, F64s) {
        let lane = |v: &[f64; BATCH]| F64s(v[j..j + LANES].try_into().expect("j + LANES ≤ BATCH"));
        let axes = [&self.rx, &self.ry, &self.rz];
        (S::Vec::<F64s>::from_fn(|d| lane(axes[d])), lane(&self.r2))
    }
}

/// Whether this processor runs the AVX2 copies of the lane-wise passes.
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

/// Pushes the candidates `t .. min(t + SCAN, end)` that lie inside the support (r² <
/// `r2max`, r² > 0) onto the batch, in order; returns the lanes at r² = 0 as bits.
#[inline(always)]
pub fn scan_group<S: Space>(
    x: S::Vector,
    spos: &[S::Vector],
    t: usize,
    end: usize,
    r2max: f64,
    nb: &mut Batch,
) -> u32 {
    let mut zero = 0;
    for l in 0..SCAN.min(end - t) {
        let slot = t + l;
        let rij = x - spos[slot];
        let r2 = rij.length_squared();
        if r2 >= r2max {
            continue;
        }
        if r2 > 0.0 {
            nb.push::<S>(slot, rij, r2);
        } else {
            zero |= 1 << l;
        }
    }
    zero
}

/// [`scan_group_avx2`] where `SIMD`, [`scan_group`] otherwise (the same batch either way),
/// on the plane's padded sorted positions
/// ([`crate::neighbors::SourceSet::sorted_positions_padded`]).
///
/// # Safety
/// With `SIMD`, the processor must have AVX2 (the caller is its AVX2 copy); in any case
/// `nb.n ≤ BATCH − SCAN`.
#[inline(always)]
pub unsafe fn scan_group_any<const SIMD: bool>(
    x: Vector,
    spos_padded: &[Vector],
    t: usize,
    end: usize,
    r2max: f64,
    nb: &mut Batch,
) -> u32 {
    #[cfg(target_arch = "x86_64")]
    if SIMD {
        // SAFETY: as the caller guarantees; `spos_padded` holds SCAN entries after the
        // sources.
        return unsafe { scan_group_avx2(x, spos_padded, t, end, r2max, nb) };
    }
    scan_group::<D2>(x, spos_padded, t, end, r2max, nb)
}

/// [`scan_group_any`] in space: [`scan_group_avx2_3d`] where `SIMD`, [`scan_group`]
/// otherwise.
///
/// # Safety
/// As [`scan_group_any`].
#[inline(always)]
pub unsafe fn scan_group_any_3d<const SIMD: bool>(
    x: glam::DVec3,
    spos_padded: &[glam::DVec3],
    t: usize,
    end: usize,
    r2max: f64,
    nb: &mut Batch,
) -> u32 {
    #[cfg(target_arch = "x86_64")]
    if SIMD {
        // SAFETY: as the caller guarantees.
        return unsafe { scan_group_avx2_3d(x, spos_padded, t, end, r2max, nb) };
    }
    scan_group::<D3>(x, spos_padded, t, end, r2max, nb)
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

/// The lanes of the four r² of candidates `t ..` (those before `end`) inside the support
/// (0 < r² < `r2max`), and those at r² = 0, as bits.
///
/// # Safety
/// The processor must have AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn classify(r2: std::arch::x86_64::__m256d, r2max: f64, t: usize, end: usize) -> (u32, u32) {
    use std::arch::x86_64::*;
    // SAFETY: as the caller guarantees.
    unsafe {
        let valid = (1u32 << (end - t).min(SCAN)) - 1;
        let lt = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r2, _mm256_set1_pd(r2max))) as u32;
        let pos = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(r2, _mm256_setzero_pd())) as u32;
        (lt & pos & valid, lt & !pos & valid)
    }
}

/// Pushes the lanes `hit` (bit l: candidate t + l is kept) of the offsets `r` (x, y and,
/// in 3D, z) and `r2` onto the batch, moved to the front of each vector by a table lookup
/// and stored whole (the batch has room: the caller flushes before fewer than [`SCAN`]
/// entries are left).
///
/// # Safety
/// The processor must have AVX2 and `nb.n ≤ BATCH − SCAN`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn push_hits<const D: usize>(
    nb: &mut Batch,
    t: usize,
    hit: u32,
    r: [std::arch::x86_64::__m256d; D],
    r2: std::arch::x86_64::__m256d,
) {
    use std::arch::x86_64::*;
    // SAFETY: as the caller guarantees.
    unsafe {
        let n = nb.n;
        let perm = _mm256_loadu_si256(COMPRESS.0[hit as usize].as_ptr() as *const __m256i);
        let pack =
            |v: __m256d| _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), perm));
        _mm256_storeu_pd(nb.rx.as_mut_ptr().add(n), pack(r[0]));
        _mm256_storeu_pd(nb.ry.as_mut_ptr().add(n), pack(r[1]));
        if D == 3 {
            _mm256_storeu_pd(nb.rz.as_mut_ptr().add(n), pack(r[D - 1]));
        }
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
}

/// [`scan_group`] in AVX2: the four distances at once, the kept lanes pushed by
/// [`push_hits`]. The same IEEE operations as [`scan_group`] (x·x + y·y, no fused
/// multiply–add), so the same batch.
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
    nb: &mut Batch,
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
        let (hit, zero) = classify(r2, r2max, t, end);
        if hit != 0 {
            push_hits(nb, t, hit, [rx, ry], r2);
        }
        zero
    }
}

/// [`scan_group_avx2`] in space: the four positions (twelve coordinates) in three loads,
/// each axis gathered by two blends and one permutation; r² = x·x + y·y + z·z in
/// [`scan_group`]'s order, so the same batch.
///
/// # Safety
/// As [`scan_group_avx2`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn scan_group_avx2_3d(
    x: glam::DVec3,
    spos: &[glam::DVec3],
    t: usize,
    end: usize,
    r2max: f64,
    nb: &mut Batch,
) -> u32 {
    use std::arch::x86_64::*;
    debug_assert!(t + SCAN <= spos.len() && nb.n <= BATCH - SCAN);
    // SAFETY: as the caller guarantees.
    unsafe {
        let p = spos.as_ptr().add(t) as *const f64;
        // p0 = (x0 y0 z0 x1), p1 = (y1 z1 x2 y2), p2 = (z2 x3 y3 z3).
        let p0 = _mm256_loadu_pd(p);
        let p1 = _mm256_loadu_pd(p.add(4));
        let p2 = _mm256_loadu_pd(p.add(8));
        // (x0 x3 x2 x1) → (x0 x1 x2 x3).
        let xs = _mm256_blend_pd::<0b0010>(_mm256_blend_pd::<0b0100>(p0, p1), p2);
        let xs = _mm256_permute4x64_pd::<0b01_10_11_00>(xs);
        // (y1 y0 y3 y2) → (y0 y1 y2 y3).
        let ys = _mm256_blend_pd::<0b0100>(_mm256_blend_pd::<0b1001>(p0, p1), p2);
        let ys = _mm256_permute4x64_pd::<0b10_11_00_01>(ys);
        // (z2 z1 z0 z3) → (z0 z1 z2 z3).
        let zs = _mm256_blend_pd::<0b1001>(_mm256_blend_pd::<0b0010>(p0, p1), p2);
        let zs = _mm256_permute4x64_pd::<0b11_00_01_10>(zs);
        let rx = _mm256_sub_pd(_mm256_set1_pd(x.x), xs);
        let ry = _mm256_sub_pd(_mm256_set1_pd(x.y), ys);
        let rz = _mm256_sub_pd(_mm256_set1_pd(x.z), zs);
        let r2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(rx, rx), _mm256_mul_pd(ry, ry)),
            _mm256_mul_pd(rz, rz),
        );
        let (hit, zero) = classify(r2, r2max, t, end);
        if hit != 0 {
            push_hits(nb, t, hit, [rx, ry, rz], r2);
        }
        zero
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_exp_is_accurate() {
        let mut worst = 0.0f64;
        for i in 0..=20_000 {
            let x = -12.0 * i as f64 / 20_000.0;
            let e = F64s::splat(x).exp().0[0];
            worst = worst.max((e / x.exp() - 1.0).abs());
        }
        eprintln!("lane exp: worst relative error {worst:.3e}");
        assert!(
            worst < EXP_LANES_REL_ERROR,
            "worst relative error {worst:e}"
        );
        assert_eq!(F64s::splat(0.0).exp().0[0], 1.0);
    }

    /// An AVX2 scan with r²_max = 0.8, AVX2 known to be present.
    #[cfg(target_arch = "x86_64")]
    type AvxScan<V> = fn(V, &[V], usize, usize, &mut Batch) -> u32;

    /// The AVX2 scan gives the scalar scan's batch bit for bit, in the plane and in space:
    /// the same kept candidates in the same order, the same offsets and r², the same lanes
    /// at r² = 0.
    #[cfg(target_arch = "x86_64")]
    fn scans_agree<S: Space>(avx2: AvxScan<S::Vector>) {
        if !uses_avx2() {
            return;
        }
        // A pseudo-random cloud around x, a point on top of it, and SCAN of padding.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let x = S::Vector::splat(0.25);
        let mut spos: Vec<S::Vector> = (0..61)
            .map(|_| {
                let mut v = S::Vector::ZERO;
                for d in 0..S::DIM {
                    v[d] = 0.25 + next();
                }
                v
            })
            .collect();
        spos[17] = x;
        let end = spos.len();
        spos.extend(std::iter::repeat_n(S::Vector::ZERO, SCAN));
        let (mut a, mut b) = (Batch::default(), Batch::default());
        let (mut za, mut zb) = (Vec::new(), Vec::new());
        let mut t = 0;
        while t < end {
            if a.n > BATCH - SCAN {
                (a.n, b.n) = (0, 0);
            }
            za.push(scan_group::<S>(x, &spos, t, end, 0.8, &mut a));
            // `spos` holds SCAN entries after `end`.
            zb.push(avx2(x, &spos, t, end, &mut b));
            assert_eq!(a.n, b.n, "{}D: batch lengths at candidate {t}", S::DIM);
            for q in 0..a.n {
                assert_eq!(a.slot[q], b.slot[q]);
                assert_eq!(a.r2[q].to_bits(), b.r2[q].to_bits());
                assert_eq!(a.rx[q].to_bits(), b.rx[q].to_bits());
                assert_eq!(a.ry[q].to_bits(), b.ry[q].to_bits());
                if S::DIM == 3 {
                    assert_eq!(a.rz[q].to_bits(), b.rz[q].to_bits());
                }
            }
            t += SCAN;
        }
        assert_eq!(za, zb);
        assert!(
            za.iter().any(|&z| z != 0),
            "the point on top of x is reported"
        );
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn avx2_scan_is_the_scalar_scan_in_2d_and_3d() {
        // SAFETY (both): `scans_agree` returns before the scan where AVX2 is missing.
        scans_agree::<D2>(|x, s, t, e, nb| unsafe { scan_group_avx2(x, s, t, e, 0.8, nb) });
        scans_agree::<D3>(|x, s, t, e, nb| unsafe { scan_group_avx2_3d(x, s, t, e, 0.8, nb) });
    }

    #[test]
    fn lane_arithmetic_is_the_scalar_arithmetic_lane_by_lane() {
        let a = F64s([1.5, -2.25, 3.0e-7, 9.0]);
        let b = F64s([0.3, 7.0, -1.0e5, 2.0]);
        for l in 0..LANES {
            let (x, y) = (a.0[l], b.0[l]);
            assert_eq!((a + b).0[l], x + y);
            assert_eq!((a - b).0[l], x - y);
            assert_eq!((a * b).0[l], x * y);
            assert_eq!((a / b).0[l], x / y);
            assert_eq!((-a).0[l], -x);
            assert_eq!(a.max(b).0[l], x.max(y));
            assert_eq!(a.if_lt(b, a, b).0[l], if x < y { x } else { y });
            assert_eq!(a.if_gt(b, a, b).0[l], if x > y { x } else { y });
        }
        assert_eq!(a.sum(), ((1.5 + -2.25) + 3.0e-7) + 9.0);
    }
}

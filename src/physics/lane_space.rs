//! What the lane-wise pass of each pair once ([`super::symmetric`]) needs of a space: the
//! forward half stencil of a slot and the strips it runs over in two colours (the plane's
//! strips of cell rows, the space's slabs of cell planes), the candidate scan (AVX2 in both)
//! and the size of the second particles' shares.

use super::lanes::{Batch, scan_group_any, scan_group_any_3d};
use super::symmetric_shares::{ShareFields, Shares, j_fields};
use crate::neighbors::{CellGrid, HalfStencil, HalfStencil3};
use crate::space::{D2, D3, Space};
use std::ops::Range;

/// A space the lane-wise passes run in.
pub trait LaneSpace: Space {
    /// The forward half stencil of one cell.
    type Stencil: Copy;
    /// The second particles' shares of a batch, every field of [`j_fields`] with ∇u.
    type Shares: ShareFields;

    /// The slots of strip `strip` ([`CellGrid::for_each_strip_coloured`]) in cell order,
    /// each with its cell's forward half stencil.
    fn strip_slots(
        grid: &CellGrid<Self>,
        strip: usize,
    ) -> impl Iterator<Item = (usize, Self::Stencil)>;

    /// Runs of cells the stencil scans.
    fn runs(st: &Self::Stencil) -> usize;

    /// The slots slot `s` pairs with in run `k` of its stencil: every pair within reach
    /// once over all runs, by the slot that comes first in the cell order.
    fn run(st: &Self::Stencil, grid: &CellGrid<Self>, s: usize, k: usize) -> Range<usize>;

    /// Pushes the candidates `t .. min(t + SCAN, end)` within the support onto the batch
    /// and returns the lanes at r² = 0 as bits ([`super::lanes::scan_group`], in AVX2
    /// where `SIMD`).
    ///
    /// # Safety
    /// With `SIMD`, the processor must have AVX2; `spos_padded` holds the padding after
    /// the sources, and `nb.n ≤ BATCH − SCAN`.
    unsafe fn scan<const SIMD: bool>(
        x: Self::Vector,
        spos_padded: &[Self::Vector],
        t: usize,
        end: usize,
        r2max: f64,
        nb: &mut Batch,
    ) -> u32;
}

impl LaneSpace for D2 {
    type Stencil = HalfStencil;
    type Shares = Shares<{ j_fields(2, true) }>;

    #[inline(always)]
    fn strip_slots(grid: &CellGrid, strip: usize) -> impl Iterator<Item = (usize, HalfStencil)> {
        grid.strip_slots(strip)
    }

    #[inline(always)]
    fn runs(st: &HalfStencil) -> usize {
        st.rows()
    }

    #[inline(always)]
    fn run(st: &HalfStencil, grid: &CellGrid, s: usize, k: usize) -> Range<usize> {
        st.run(grid, s, k)
    }

    #[inline(always)]
    unsafe fn scan<const SIMD: bool>(
        x: glam::DVec2,
        spos_padded: &[glam::DVec2],
        t: usize,
        end: usize,
        r2max: f64,
        nb: &mut Batch,
    ) -> u32 {
        // SAFETY: as the caller guarantees.
        unsafe { scan_group_any::<SIMD>(x, spos_padded, t, end, r2max, nb) }
    }
}

impl LaneSpace for D3 {
    type Stencil = HalfStencil3;
    type Shares = Shares<{ j_fields(3, true) }>;

    #[inline(always)]
    fn strip_slots(
        grid: &CellGrid<D3>,
        strip: usize,
    ) -> impl Iterator<Item = (usize, HalfStencil3)> {
        grid.slab_slots(strip)
    }

    #[inline(always)]
    fn runs(st: &HalfStencil3) -> usize {
        st.runs()
    }

    #[inline(always)]
    fn run(st: &HalfStencil3, grid: &CellGrid<D3>, s: usize, k: usize) -> Range<usize> {
        st.run(grid, s, k)
    }

    #[inline(always)]
    unsafe fn scan<const SIMD: bool>(
        x: glam::DVec3,
        spos_padded: &[glam::DVec3],
        t: usize,
        end: usize,
        r2max: f64,
        nb: &mut Batch,
    ) -> u32 {
        // SAFETY: as the caller guarantees.
        unsafe { scan_group_any_3d::<SIMD>(x, spos_padded, t, end, r2max, nb) }
    }
}

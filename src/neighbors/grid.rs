//! Cell-linked list neighbour search (method.md §2 sums run over neighbours within the support).
//!
//! Points are binned in square cells of side radius/s (s = `numerics.cells_per_support`),
//! then counting-sorted by cell (x fastest), so the (2s+1)² cells around a point form 2s+1
//! contiguous runs of the sorted order. s = 2 tests about 30 % fewer candidates than s = 1.
//! Binning, key computation and the counting sort (one range of cells a thread) run in
//! parallel. Queries only read, so any number of threads may query at once, each particle
//! gathering its own sums (no writes to shared data, no locks).

use crate::particles::resize_tight;
use crate::space::{Coords, D2, Space};
use rayon::prelude::*;

/// The slots of one strip of cell rows in cell order, each with its cell's half stencil
/// ([`CellGrid::strip_slots`]).
pub struct StripSlots<'a> {
    grid: &'a CellGrid,
    /// The next cell to enter, and the row after the strip's last.
    cx: usize,
    cz: usize,
    z_end: usize,
    /// The rest of the current cell's slots, and that cell's stencil.
    cell: std::ops::Range<usize>,
    stencil: HalfStencil,
}

impl Iterator for StripSlots<'_> {
    type Item = (usize, HalfStencil);

    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(s) = self.cell.next() {
                return Some((s, self.stencil));
            }
            if self.cz >= self.z_end {
                return None;
            }
            let (nx, c) = (self.grid.dims[0], self.cz * self.grid.dims[0] + self.cx);
            self.cell = self.grid.slots_of_cells(c, c + 1);
            if !self.cell.is_empty() {
                self.stencil = self.grid.half_stencil(self.cx, self.cz);
            }
            self.cx += 1;
            if self.cx == nx {
                self.cx = 0;
                self.cz += 1;
            }
        }
    }
}

/// The forward half of the stencil of one cell ([`CellGrid::half_stencil`]): what a pass
/// that evaluates each pair once scans for a slot of that cell.
#[derive(Clone, Copy, Default)]
pub struct HalfStencil {
    /// First and last cell column of the stencil.
    x0: usize,
    x1: usize,
    /// The cell's row and the number of rows scanned (its own and those above it).
    cz: usize,
    rows: usize,
    /// The slot after the last of the stencil's cells in the cell's own row.
    own_end: usize,
}

impl HalfStencil {
    /// Rows of cells scanned: the cell's own row, then the rows above it within reach.
    #[inline(always)]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The slots that slot `s` of the cell pairs with in row `dz` of the stencil: in its own
    /// row (dz = 0) the slots after it up to the stencil's last column, above it (dz > 0)
    /// the stencil's whole row. Over all rows and all slots every pair of slots within
    /// reach of each other is visited once, by the one that comes first in the cell order.
    #[inline(always)]
    pub fn run(&self, grid: &CellGrid, s: usize, dz: usize) -> std::ops::Range<usize> {
        if dz == 0 {
            s + 1..self.own_end
        } else {
            let r = (self.cz + dz) * grid.dims[0];
            grid.slots_of_cells(r + self.x0, r + self.x1 + 1)
        }
    }
}

/// A cell grid over a set of points of the space `S`, rebuilt whenever the points move.
/// Binning and sorting are written for any space; the queries (rows of cells, the half
/// stencil, the strips) for the plane.
#[derive(Debug, Default, Clone)]
pub struct CellGrid<S: Space = D2> {
    cell_size: f64,
    inv_cell: f64,
    reach: isize,
    origin: S::Vector,
    dims: S::Cell,
    /// `cell_start[c]..cell_start[c + 1]` are the sorted slots of cell `c`.
    cell_start: Vec<u32>,
    /// `order[slot]` is the index, in the input slice, of the point in that sorted slot.
    order: Vec<u32>,
    keys: Vec<u32>,
    /// The box the layout covers, if given ([`CellGrid::set_bounds`]); the points' own
    /// bounding box otherwise.
    bounds: Option<(S::Vector, S::Vector)>,
}

impl<S: Space> CellGrid<S> {
    /// Bins `points` for queries of radius `radius` (m), in cells of side `radius/per_radius`.
    /// Reuses the buffers of earlier builds.
    pub fn build(&mut self, points: &[S::Vector], radius: f64, per_radius: usize) {
        self.build_parts(&[points], radius, per_radius);
    }

    /// [`CellGrid::build`] over the concatenation of `parts` (input index runs through the
    /// parts in order), without copying them into one array.
    pub fn build_parts(&mut self, parts: &[&[S::Vector]], radius: f64, per_radius: usize) {
        let mut keys = std::mem::take(&mut self.keys);
        resize_tight(&mut keys, parts.iter().map(|p| p.len()).sum(), 0);
        self.build_parts_with_keys(parts, radius, per_radius, &mut keys);
        self.keys = keys;
    }

    /// [`CellGrid::build_parts`] with the points' cell keys in `keys`, a buffer the caller
    /// lends, at least as long as the points (its contents are overwritten and of no use
    /// after the build): the neighbour set lends its sorted positions' buffer, which it
    /// fills only after the sort, so the grid holds no key array of its own.
    pub fn build_parts_with_keys(
        &mut self,
        parts: &[&[S::Vector]],
        radius: f64,
        per_radius: usize,
        keys: &mut [u32],
    ) {
        let (lo, hi) = self.bounds.unwrap_or_else(|| {
            parts
                .iter()
                .filter(|p| !p.is_empty())
                .map(|p| bounding_box(p))
                .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
                .unwrap_or((S::Vector::ZERO, S::Vector::splat(1.0)))
        });
        self.lay_out(lo, hi, radius, per_radius);
        let (origin, inv, dims) = (self.origin, self.inv_cell, self.dims);
        let total: usize = parts.iter().map(|p| p.len()).sum();
        assert!(
            keys.len() >= total,
            "key buffer of {} for {total} points",
            keys.len()
        );
        let keys = &mut keys[..total];
        let mut rest = &mut keys[..];
        for part in parts {
            let (keys, tail) = rest.split_at_mut(part.len());
            part.par_iter()
                .zip(keys.par_iter_mut())
                .with_min_len(4096)
                .for_each(|(p, k)| *k = cell_key(*p, origin, inv, dims.as_ref()));
            rest = tail;
        }

        let ncell: usize = dims.as_ref().iter().product();
        self.cell_start.clear();
        resize_tight(&mut self.cell_start, ncell + 1, 0);
        resize_tight(&mut self.order, total, 0);
        counting_sort(keys, &mut self.cell_start, &mut self.order);
    }

    /// Fixes the box the next builds lay their cells over (`None`: each build's own points'
    /// bounding box). A distributed run gives every rank the box of all ranks' points, so
    /// that every rank has the same cells (docs/distributed.md).
    pub fn set_bounds(&mut self, bounds: Option<(S::Vector, S::Vector)>) {
        self.bounds = bounds;
    }

    /// Cells of side `radius/per_radius` over the box `lo`..`hi`, with a margin of empty
    /// cells on each side that keeps queries near the edges in range.
    pub fn lay_out(&mut self, lo: S::Vector, hi: S::Vector, radius: f64, per_radius: usize) {
        assert!(radius > 0.0 && radius.is_finite() && per_radius >= 1);
        let cell_size = radius / per_radius as f64;
        self.reach = per_radius as isize;
        self.cell_size = cell_size;
        self.inv_cell = 1.0 / cell_size;
        self.origin = lo - S::Vector::splat(cell_size * per_radius as f64);
        let extent = hi - self.origin;
        for d in 0..S::DIM {
            self.dims.as_mut()[d] = (extent[d] * self.inv_cell).floor() as usize + 1 + per_radius;
        }
        let ncell: usize = self.dims.as_ref().iter().product();
        assert!(
            ncell < u32::MAX as usize,
            "neighbour grid would need {ncell} cells: the particles spread over too large a region"
        );
    }

    /// The cell key of `p` in the current layout (x fastest: the column along x is the key
    /// modulo the first of [`CellGrid::dims`]).
    pub fn key_of(&self, p: S::Vector) -> u32 {
        cell_key(p, self.origin, self.inv_cell, self.dims.as_ref())
    }

    /// Heap bytes of the grid's arrays.
    pub fn heap_bytes(&self) -> usize {
        use crate::particles::vec_bytes;
        vec_bytes(&self.cell_start) + vec_bytes(&self.order) + vec_bytes(&self.keys)
    }

    /// Sorted order: `order()[slot]` is the input index of the point in `slot`.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Side of a cell (m).
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// Cells along each axis (x first).
    pub fn dims(&self) -> S::Cell {
        self.dims
    }

    /// Cells a query reaches on each side of its own (`cells_per_support`).
    pub fn reach(&self) -> usize {
        self.reach as usize
    }

    /// Sorted slots of the cells `c0..c1` (cell index x + n_x z in the plane, x + n_x (y +
    /// n_y z) in 3D; the cells of a row, and consecutive rows, are contiguous in the sorted
    /// order).
    #[inline(always)]
    pub fn slots_of_cells(&self, c0: usize, c1: usize) -> std::ops::Range<usize> {
        self.cell_start[c0] as usize..self.cell_start[c1] as usize
    }

    /// Calls `f(range)` for each run of cells along x within the query radius of `x`'s
    /// cell, in any space: the (2s+1)^(DIM−1) rows of the cells within `reach` along the
    /// other axes, each a contiguous range of sorted slots (x runs fastest in the key).
    /// Candidates only: the caller tests the distance.
    #[inline(always)]
    pub fn for_each_candidate_run(&self, x: S::Vector, mut f: impl FnMut(std::ops::Range<usize>)) {
        let rel = (x - self.origin) * self.inv_cell;
        let dims = self.dims.as_ref();
        let r = self.reach;
        // The first and last cell along each axis (at most three axes).
        debug_assert!(S::DIM <= 3);
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for d in 0..S::DIM {
            let (n, i) = (dims[d] as isize, cell_index(rel[d], dims[d] as isize));
            lo[d] = (i - r).max(0) as usize;
            hi[d] = (i + r).min(n - 1) as usize;
        }
        // An odometer over the axes after x: `at[d]` is the row's cell along axis d.
        let mut at = lo;
        loop {
            let (mut row, mut stride) = (0, dims[0]);
            for d in 1..S::DIM {
                row += at[d] * stride;
                stride *= dims[d];
            }
            f(self.slots_of_cells(row + lo[0], row + hi[0] + 1));
            let mut d = 1;
            loop {
                if d == S::DIM {
                    return;
                }
                if at[d] < hi[d] {
                    at[d] += 1;
                    break;
                }
                at[d] = lo[d];
                d += 1;
            }
        }
    }

    /// Calls `f(slot)` for every sorted slot in the cells within the query radius of `x`'s
    /// cell ([`CellGrid::for_each_candidate_run`], run by run). Candidates only: the caller
    /// tests the distance. `x` need not be one of the binned points.
    #[inline(always)]
    pub fn for_each_candidate(&self, x: S::Vector, mut f: impl FnMut(usize)) {
        self.for_each_candidate_run(x, |run| run.for_each(&mut f));
    }

    /// Calls `f(strip)` for every strip of `reach` cell layers along the last axis (rows of
    /// the plane, planes of a 3D grid), in two colours (the even strips, then the odd
    /// ones), the strips of one colour in parallel with one `T` a thread. A pass over the
    /// half stencils of a strip's cells ([`CellGrid::half_stencil`], in 3D
    /// [`CellGrid::half_stencil_3d`]) writes only to that strip and the next, so strips of
    /// one colour never write to the same slot, and each strip runs in cell order on one
    /// thread: the sums come out in one order for any number of threads.
    pub fn for_each_strip_coloured<T: Default + Send>(&self, f: impl Fn(&mut T, usize) + Sync) {
        let reach = self.reach as usize;
        let n_strips = self.dims.as_ref()[S::DIM - 1].div_ceil(reach);
        for colour in 0..2 {
            let count = (n_strips + 1 - colour) / 2;
            (0..count)
                .into_par_iter()
                .with_max_len(1)
                .for_each_init(T::default, |state, q| f(state, 2 * q + colour));
        }
    }
}

impl CellGrid<D2> {
    /// The forward half of the stencil of cell (`cx`, `cz`): the rest of its own row of
    /// cells and the whole rows above it, `reach` cells to each side.
    #[inline(always)]
    pub fn half_stencil(&self, cx: usize, cz: usize) -> HalfStencil {
        let [nx, nz] = self.dims;
        let reach = self.reach as usize;
        let x1 = (cx + reach).min(nx - 1);
        let row = cz * nx;
        HalfStencil {
            x0: cx.saturating_sub(reach),
            x1,
            cz,
            rows: (cz + reach).min(nz - 1) - cz + 1,
            own_end: self.slots_of_cells(row + x1 + 1, row + x1 + 1).start,
        }
    }

    /// The slots of strip `strip` ([`CellGrid::for_each_strip_coloured`]: its `reach` cell
    /// rows) in cell order, each with its cell's [`CellGrid::half_stencil`]: the first
    /// particles of the pairs a strip evaluates, an iterator for loops that must not run in
    /// a closure.
    #[inline(always)]
    pub fn strip_slots(&self, strip: usize) -> StripSlots<'_> {
        let reach = self.reach as usize;
        let z0 = strip * reach;
        StripSlots {
            grid: self,
            cx: 0,
            cz: z0,
            z_end: (z0 + reach).min(self.dims[1]),
            cell: 0..0,
            stencil: HalfStencil::default(),
        }
    }
}

/// ⌊v⌋ clamped to `0..n`. For v ≥ 0 the truncating cast is the floor; anything below 0
/// (and NaN) clamps to 0 either way, so this is `(v.floor() as isize).clamp(0, n − 1)`
/// without the call to `floor` that the x86-64 baseline needs.
#[inline(always)]
fn cell_index(v: f64, n: isize) -> isize {
    (v.max(0.0) as isize).min(n - 1)
}

/// Stable counting sort of the points by cell: `cell_start` (zeroed, one more entry than
/// there are cells) gets each cell's first slot and the total at its end, and `order` (one
/// entry a point) the input index of the point in each slot, points of one cell in input order.
///
/// The cells are cut into as many contiguous ranges as there are threads, and each range is
/// sorted by one thread: it reads all the keys, counts those in its range, and places them
/// from the last to the first at its cells' ends less one (which leaves each cell's start
/// behind). The ranges' slots are contiguous too, so the threads write disjoint parts of both
/// arrays, and the result is the same for any number of threads.
fn counting_sort(keys: &[u32], cell_start: &mut [u32], order: &mut [u32]) {
    let ncell = cell_start.len() - 1;
    let (counts, last) = cell_start.split_at_mut(ncell);
    let ranges = rayon::current_num_threads().clamp(1, ncell.max(1));
    let per = ncell.div_ceil(ranges).max(1);
    let mut chunks: Vec<(u32, &mut [u32])> = counts
        .chunks_mut(per)
        .enumerate()
        .map(|(r, c)| ((r * per) as u32, c))
        .collect();
    // Counts, and each range's number of points.
    let totals: Vec<u32> = chunks
        .par_iter_mut()
        .map(|(lo, cells)| {
            let (lo, n) = (*lo, cells.len() as u32);
            for &k in keys {
                if k.wrapping_sub(lo) < n {
                    cells[(k - lo) as usize] += 1;
                }
            }
            cells.iter().sum()
        })
        .collect();
    let mut slices = Vec::with_capacity(chunks.len());
    let mut rest = order;
    let mut base = 0u32;
    for &t in &totals {
        let (mine, tail) = rest.split_at_mut(t as usize);
        slices.push((base, mine));
        rest = tail;
        base += t;
    }
    last[0] = base;
    chunks
        .par_iter_mut()
        .zip(slices.par_iter_mut())
        .for_each(|((lo, cells), (base, slots))| {
            let (lo, n, base) = (*lo, cells.len() as u32, *base);
            let mut end = base;
            for c in cells.iter_mut() {
                end += *c;
                *c = end;
            }
            for (i, &k) in keys.iter().enumerate().rev() {
                if k.wrapping_sub(lo) < n {
                    let c = &mut cells[(k - lo) as usize];
                    *c -= 1;
                    slots[(*c - base) as usize] = i as u32;
                }
            }
        });
}

#[inline(always)]
/// The key of `p`'s cell: Σ_d i_d Π_{e<d} n_e for cell coordinates i_d of `dims` = n_d (x
/// fastest).
fn cell_key<V: Coords>(p: V, origin: V, inv: f64, dims: &[usize]) -> u32 {
    let rel = (p - origin) * inv;
    let (mut key, mut stride) = (0, 1);
    for (d, &n) in dims.iter().enumerate() {
        key += cell_index(rel[d], n as isize) as usize * stride;
        stride *= n;
    }
    key as u32
}

/// Axis-aligned bounding box of a point set (a unit box at the origin for an empty set).
pub fn bounding_box<V: Coords>(points: &[V]) -> (V, V) {
    if points.is_empty() {
        return (V::ZERO, V::splat(1.0));
    }
    points
        .par_iter()
        .with_min_len(8192)
        .fold(
            || (V::splat(f64::INFINITY), V::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        )
        .reduce(
            || (V::splat(f64::INFINITY), V::splat(f64::NEG_INFINITY)),
            |(a, b), (c, d)| (a.min(c), b.max(d)),
        )
}

#[cfg(test)]
mod tests {
    use super::{cell_index, counting_sort};

    /// The counting sort equals a stable sort of the input indices by key, for any number
    /// of threads (ranges of cells), including ranges with no points and more threads than
    /// the work needs.
    #[test]
    fn counting_sort_is_stable_and_thread_independent() {
        let ncell = 1000;
        // Keys clustered in runs (as after a reorder) with scattered ones between.
        let keys: Vec<u32> = (0..20_000u32)
            .map(|i| {
                let h = i.wrapping_mul(2_654_435_761) >> 7;
                if h % 5 == 0 {
                    h % ncell
                } else {
                    (i / 37) % 600
                }
            })
            .collect();
        let mut want: Vec<u32> = (0..keys.len() as u32).collect();
        want.sort_by_key(|&i| keys[i as usize]);
        for threads in [1, 2, 3, 7] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut start = vec![0u32; ncell as usize + 1];
            let mut order = vec![0u32; keys.len()];
            pool.install(|| counting_sort(&keys, &mut start, &mut order));
            assert_eq!(order, want, "{threads} threads");
            for c in 0..ncell as usize {
                let run = &order[start[c] as usize..start[c + 1] as usize];
                assert!(
                    run.iter().all(|&i| keys[i as usize] == c as u32),
                    "cell {c}"
                );
            }
            assert_eq!(start[ncell as usize] as usize, keys.len());
        }
    }

    #[test]
    fn cell_index_is_the_clamped_floor() {
        let n = 37;
        for k in -5000..50_000 {
            let v = k as f64 * 1.7e-3 - 0.3;
            assert_eq!(
                cell_index(v, n),
                (v.floor() as isize).clamp(0, n - 1),
                "{v}"
            );
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 1e300] {
            assert_eq!(
                cell_index(v, n),
                (v.floor() as isize).clamp(0, n - 1),
                "{v}"
            );
        }
    }
}

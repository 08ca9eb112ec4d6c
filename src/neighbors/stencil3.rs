//! The half stencil of a 3D cell grid (issue 27): what a pass that evaluates each pair once
//! scans for a particle of a cell, and the slabs of cell planes it runs over in two colours
//! ([`CellGrid::for_each_strip_coloured`]), the 3D counterparts of the plane's
//! [`CellGrid::half_stencil`] and [`CellGrid::strip_slots`].

use super::grid::CellGrid;
use crate::space::D3;

/// The forward half of the stencil of one cell of a 3D grid ([`CellGrid::half_stencil_3d`]):
/// the rest of the cell's own row along x, the rows after it in its own plane, and the
/// rows of the planes above it, `reach` cells to each side.
#[derive(Clone, Copy, Default)]
pub struct HalfStencil3 {
    /// First and last cell column (x) of the stencil.
    x0: usize,
    x1: usize,
    /// The cell's row (y) and plane (z).
    cy: usize,
    cz: usize,
    /// Rows after the cell's own in its plane.
    own_rows: usize,
    /// First and last row (y) in the planes above, and the number of those planes.
    y0: usize,
    y1: usize,
    planes: usize,
    /// The slot after the last of the stencil's cells in the cell's own row.
    own_end: usize,
}

impl HalfStencil3 {
    /// Runs of cells scanned: the rest of the own row, the rows after it in the own plane,
    /// then every row of each plane above.
    #[inline(always)]
    pub fn runs(&self) -> usize {
        1 + self.own_rows + self.planes * (self.y1 - self.y0 + 1)
    }

    /// The slots that slot `s` of the cell pairs with in run `k` of the stencil
    /// (`k < runs()`): for k = 0 the slots after it in its own row, then whole rows. Over
    /// all runs and all slots every pair of slots within reach of each other is visited
    /// once, by the one that comes first in the cell order.
    #[inline(always)]
    pub fn run(&self, grid: &CellGrid<D3>, s: usize, k: usize) -> std::ops::Range<usize> {
        if k == 0 {
            return s + 1..self.own_end;
        }
        let [nx, ny, _] = grid.dims();
        let (y, z) = if k <= self.own_rows {
            (self.cy + k, self.cz)
        } else {
            let k = k - 1 - self.own_rows;
            let width = self.y1 - self.y0 + 1;
            (self.y0 + k % width, self.cz + 1 + k / width)
        };
        let row = (z * ny + y) * nx;
        grid.slots_of_cells(row + self.x0, row + self.x1 + 1)
    }
}

/// The slots of one slab of a 3D grid in cell order, each with its cell's half stencil
/// ([`CellGrid::slab_slots`]).
pub struct SlabSlots<'a> {
    grid: &'a CellGrid<D3>,
    /// The next cell to enter (its linear index) and the cell after the slab's last.
    c: usize,
    c_end: usize,
    /// The rest of the current cell's slots, and that cell's stencil.
    cell: std::ops::Range<usize>,
    stencil: HalfStencil3,
}

impl Iterator for SlabSlots<'_> {
    type Item = (usize, HalfStencil3);

    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(s) = self.cell.next() {
                return Some((s, self.stencil));
            }
            if self.c >= self.c_end {
                return None;
            }
            let c = self.c;
            self.c += 1;
            self.cell = self.grid.slots_of_cells(c, c + 1);
            if !self.cell.is_empty() {
                let [nx, ny, _] = self.grid.dims();
                let (cx, cy, cz) = (c % nx, (c / nx) % ny, c / (nx * ny));
                self.stencil = self.grid.half_stencil_3d(cx, cy, cz);
            }
        }
    }
}

impl CellGrid<D3> {
    /// The forward half of the stencil of cell (`cx`, `cy`, `cz`): the rest of its own row,
    /// the rows after it in its plane, and the planes above it, `reach` cells to each side.
    #[inline(always)]
    pub fn half_stencil_3d(&self, cx: usize, cy: usize, cz: usize) -> HalfStencil3 {
        let [nx, ny, nz] = self.dims();
        let reach = self.reach();
        let x1 = (cx + reach).min(nx - 1);
        let row = (cz * ny + cy) * nx;
        HalfStencil3 {
            x0: cx.saturating_sub(reach),
            x1,
            cy,
            cz,
            own_rows: (cy + reach).min(ny - 1) - cy,
            y0: cy.saturating_sub(reach),
            y1: (cy + reach).min(ny - 1),
            planes: (cz + reach).min(nz - 1) - cz,
            own_end: self.slots_of_cells(row + x1 + 1, row + x1 + 1).start,
        }
    }

    /// The slots of slab `slab` ([`CellGrid::for_each_strip_coloured`]: its `reach` cell
    /// planes) in cell order, each with its cell's [`CellGrid::half_stencil_3d`].
    #[inline(always)]
    pub fn slab_slots(&self, slab: usize) -> SlabSlots<'_> {
        let [nx, ny, nz] = self.dims();
        let reach = self.reach();
        let plane = nx * ny;
        let z0 = (slab * reach).min(nz);
        SlabSlots {
            grid: self,
            c: z0 * plane,
            c_end: (z0 + reach).min(nz) * plane,
            cell: 0..0,
            stencil: HalfStencil3::default(),
        }
    }
}

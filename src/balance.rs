//! Where the slabs of a distributed run's ranks are cut (docs/distributed.md, "Balance"):
//! the cell columns along x of the reordering grid, weighted by the candidate pairs their
//! particles test.

use crate::neighbors::CellGrid;
use crate::particles::Fluid;
use crate::space::Space;

/// Particles in each cell column of `grid` (this rank's).
pub fn column_counts<S: Space>(fluid: &Fluid<S>, grid: &CellGrid<S>) -> Vec<u64> {
    let nx = grid.dims().as_ref()[0];
    let mut counts = vec![0u64; nx];
    for &p in &fluid.pos {
        counts[grid.key_of(p) as usize % nx] += 1;
    }
    counts
}

/// The cost of each cell column of `grid` from this rank's particles: the sum over the
/// column's cells c of n_c (1 + Σ_{c'} n_c'), c' the cells within the grid's reach of c
/// (the cells a cell-list search visits), n the particles a cell. A particle's force
/// evaluation costs about its candidate neighbours, so where the fluid is thin (a free
/// surface, a spreading front) a column of as many particles costs less. A rank that holds
/// only its own particles misses the neighbours across its cuts: the columns at a cut are
/// underweighted by at most half their stencil, which moves a cut by less than a column.
pub fn column_costs<S: Space>(fluid: &Fluid<S>, grid: &CellGrid<S>) -> Vec<u64> {
    let dims = grid.dims();
    let dims = dims.as_ref();
    let mut cells = vec![0u64; dims.iter().product()];
    for &p in &fluid.pos {
        cells[grid.key_of(p) as usize] += 1;
    }
    let mut near = cells.clone();
    for axis in 0..dims.len() {
        near = box_sum(&near, dims, axis, grid.reach());
    }
    let nx = dims[0];
    let mut costs = vec![0u64; nx];
    for (c, (&n, &m)) in cells.iter().zip(&near).enumerate() {
        costs[c % nx] += n * (1 + m);
    }
    costs
}

/// The sum of `v` (cells of `dims`, x fastest) over the window of ± `reach` cells along
/// `axis` (cut at the grid's ends).
fn box_sum(v: &[u64], dims: &[usize], axis: usize, reach: usize) -> Vec<u64> {
    let stride: usize = dims[..axis].iter().product();
    let n = dims[axis];
    let mut out = vec![0u64; v.len()];
    let mut prefix = vec![0u64; n + 1];
    for outer in (0..v.len()).step_by(stride * n) {
        for start in outer..outer + stride {
            for k in 0..n {
                prefix[k + 1] = prefix[k] + v[start + k * stride];
            }
            for k in 0..n {
                let (lo, hi) = (k.saturating_sub(reach), (k + reach + 1).min(n));
                out[start + k * stride] = prefix[hi] - prefix[lo];
            }
        }
    }
    out
}

/// Column cuts: rank r of `ranks` owns the columns `cuts[r]..cuts[r + 1]`, each rank about
/// the same share of `weights` (one a column).
pub fn cuts(weights: &[u64], ranks: usize) -> Vec<usize> {
    let total: u64 = weights.iter().sum();
    let mut cuts = vec![0usize; ranks + 1];
    cuts[ranks] = weights.len();
    let (mut acc, mut c) = (0u64, 0usize);
    for (r, cut) in cuts.iter_mut().enumerate().take(ranks).skip(1) {
        let target = (u128::from(total) * r as u128 / ranks as u128) as u64;
        while c < weights.len() && acc + weights[c] <= target {
            acc += weights[c];
            c += 1;
        }
        *cut = c;
    }
    cuts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_sum_equals_the_direct_window_sum() {
        // 5 × 4 cells, x fastest, reach 1 along the second axis.
        let dims = [5usize, 4];
        let v: Vec<u64> = (0..20).map(|i| (i * 7 % 5) as u64).collect();
        let out = box_sum(&v, &dims, 1, 1);
        for z in 0..4usize {
            for x in 0..5usize {
                let direct: u64 = (z.saturating_sub(1)..(z + 2).min(4))
                    .map(|zz| v[x + 5 * zz])
                    .sum();
                assert_eq!(out[x + 5 * z], direct, "cell ({x}, {z})");
            }
        }
    }

    #[test]
    fn cuts_share_the_weights_evenly() {
        assert_eq!(cuts(&[1, 1, 1, 1, 1, 1], 3), vec![0, 2, 4, 6]);
        // One heavy column takes a rank alone.
        assert_eq!(cuts(&[1, 1, 10, 1, 1], 2), vec![0, 2, 5]);
    }
}

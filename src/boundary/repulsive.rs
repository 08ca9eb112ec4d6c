//! method.md §4 repulsive boundary particles (Monaghan 1994, Lennard-Jones form).
//!
//! Boundary particles sit along polylines at a fixed spacing. They take no part in the SPH
//! sums; a boundary particle at distance r < r0 from a fluid particle pushes it with
//! f(r) = D0 [ (r0/r)^p1 − (r0/r)^p2 ] r/|r|² (per unit mass).

use crate::dim::Vector;
use crate::neighbors::CellGrid;
use crate::space::{Coords, D2, Space};
use serde::{Deserialize, Serialize};

/// Parameters of the repulsive force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RepulsiveParams {
    /// Strength D0 (m²/s²): an acceleration times a length, of the order of the square of
    /// the largest velocity (method.md §11 D3).
    pub d0: f64,
    /// Cut-off distance r0 (m), the initial particle spacing in the paper.
    pub r0: f64,
    /// Repulsive exponent p1 (–).
    pub p1: i32,
    /// Attractive exponent p2 (–).
    pub p2: i32,
}

impl RepulsiveParams {
    /// method.md §4: acceleration of a fluid particle at offset `r` (fluid minus boundary) from one
    /// boundary particle.
    #[inline(always)]
    pub fn acceleration<V: Coords>(&self, r: V) -> V {
        let r2 = r.length_squared();
        if r2 >= self.r0 * self.r0 || r2 == 0.0 {
            return V::ZERO;
        }
        let q = self.r0 / r2.sqrt();
        r * (self.d0 * (q.powi(self.p1) - q.powi(self.p2)) / r2)
    }
}

/// A set of repulsive boundary particles with their neighbour grid, in the space `S`
/// (placed along polylines and queried in the plane).
#[derive(Debug, Clone)]
pub struct RepulsiveWall<S: Space = D2> {
    /// Particle positions (m).
    pub pos: Vec<S::Vector>,
    /// Unit normals, pointing to the fluid side.
    pub normal: Vec<S::Vector>,
    /// Force parameters.
    pub params: RepulsiveParams,
    grid: CellGrid<S>,
    sorted: Vec<S::Vector>,
}

impl RepulsiveWall<D2> {
    /// Places particles along each polyline at spacing close to `spacing` (m), each segment
    /// divided into a whole number of intervals, vertices included once. Normals are the
    /// segment normals rotated +90° from the direction of travel (left-hand side): list
    /// the points so the fluid is on the left.
    pub fn from_polylines(
        polylines: &[(Vec<Vector>, bool)],
        spacing: f64,
        params: RepulsiveParams,
    ) -> Self {
        let mut pos = Vec::new();
        let mut normal = Vec::new();
        for (pts, closed) in polylines {
            let mut segs: Vec<(Vector, Vector)> = pts.windows(2).map(|w| (w[0], w[1])).collect();
            if *closed && pts.len() > 2 {
                segs.push((pts[pts.len() - 1], pts[0]));
            }
            for (s, &(a, b)) in segs.iter().enumerate() {
                let d = b - a;
                let len = d.length();
                if len == 0.0 {
                    continue;
                }
                let n = ((len / spacing).round() as usize).max(1);
                let t = d / len;
                let nrm = Vector::new(-t.y, t.x);
                // Every segment places its interior points and its end vertex; only the
                // first segment of an open line places its start vertex too, so shared
                // vertices appear once.
                let first = usize::from(s != 0 || *closed);
                for k in first..=n {
                    pos.push(a + d * (k as f64 / n as f64));
                    normal.push(nrm);
                }
            }
        }
        Self::from_points(pos, normal, params)
    }
}

impl<S: Space> RepulsiveWall<S> {
    /// Total repulsive acceleration on a fluid particle at `x` (m/s²).
    #[inline]
    pub fn acceleration(&self, x: S::Vector) -> S::Vector {
        let mut a = S::Vector::ZERO;
        if self.sorted.is_empty() {
            return a;
        }
        self.grid.for_each_candidate(x, |slot| {
            a += self.params.acceleration(x - self.sorted[slot]);
        });
        a
    }

    /// A wall of the given particles (world positions) and normals.
    pub fn from_points(
        pos: Vec<S::Vector>,
        normal: Vec<S::Vector>,
        params: RepulsiveParams,
    ) -> Self {
        let mut wall = Self {
            pos,
            normal,
            params,
            grid: CellGrid::default(),
            sorted: Vec::new(),
        };
        wall.rebuild();
        wall
    }

    /// Rebuilds the neighbour grid (after the particles moved).
    pub fn rebuild(&mut self) {
        if self.pos.is_empty() {
            return;
        }
        self.grid.build(&self.pos, self.params.r0, 1);
        self.sorted.clear();
        self.sorted
            .extend(self.grid.order().iter().map(|&i| self.pos[i as usize]));
    }
}

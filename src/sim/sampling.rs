//! Field values at fixed points, for the pressure sensors (method.md (9.5)) and the
//! water-level gauges (method.md (9.6)).

use super::{SimSpace, Simulation};
use crate::kernel::Kernel;
use crate::with_kernel;
use std::collections::HashMap;

/// The two sums a fixed point's values come from, on the last evaluation's neighbour set.
#[derive(Debug, Clone, Copy, Default)]
struct PointSums {
    /// Σ_j (p_j − P0) W V_j / Σ_j W V_j over every source (Pa).
    pressure: f64,
    /// Σ_j W V_j over the fluid and its images (–).
    wet: f64,
}

/// The sums of a distributed run's fixed points, by the bits of their coordinates, as
/// their owners computed them ([`Simulation::sample_field_points`]).
pub(super) type SharedSums = HashMap<[u64; 3], (f64, f64)>;

fn key<S: SimSpace>(x: S::Vector) -> [u64; 3] {
    let mut k = [0u64; 3];
    for (d, slot) in k.iter_mut().enumerate().take(S::DIM) {
        *slot = x[d].to_bits();
    }
    k
}

impl<S: SimSpace> Simulation<S> {
    /// The gauge pressure at `x` (Pa) on the last evaluation's neighbour set (the state of
    /// the step's second evaluation, n + ½), method.md (9.5): the kernel-normalised sum
    /// p(x) = Σ_j (p_j − P0) W(x − x_j) V_j / Σ_j W(x − x_j) V_j over every source within
    /// the support (fluid particles, their mirror images, a body's dummies), p_j = ρ_j² ·
    /// (p/ρ²)_j as the momentum pass reads it. At a mirror wall the images complete the
    /// kernel, on a body's face its dummies. Where the fluid's and images' part of
    /// Σ_j W V_j is below `min_kernel_sum` the point is dry: 0 (the dummies, there whether
    /// or not fluid is near, are not counted: about ½ on a wet body face, 1 on a wet mirror
    /// wall). Before the first evaluation there is no neighbour set: 0.
    pub fn pressure_at(&self, x: S::Vector, min_kernel_sum: f64) -> f64 {
        let s = self.point_sums(x);
        if s.wet >= min_kernel_sum {
            s.pressure
        } else {
            0.0
        }
    }

    /// The kernel sum φ(x) = Σ_j W(x − x_j) V_j over the fluid and its images within the
    /// support (method.md (9.6); a body's dummies left out, so a body is not water): about
    /// 1 inside the fluid and at a mirror wall, ½ on a flat free surface, 0 in the air. 0
    /// before the first evaluation.
    pub fn kernel_sum_at(&self, x: S::Vector) -> f64 {
        self.point_sums(x).wet
    }

    /// The points of the sensors and gauges, which a distributed run's ranks read for
    /// rank 0 ([`Simulation::sample_field_points`]); nothing to do in a single process.
    pub fn set_field_points(&mut self, points: Vec<S::Vector>) {
        if self.domain.is_some() {
            self.distributed.field_points = points;
        }
    }

    /// A distributed run (all ranks call it): each fixed point's sums from the rank that
    /// owns it in the last halo, shared so that [`Simulation::pressure_at`] and
    /// [`Simulation::kernel_sum_at`] give one process's values. Nothing in a single process.
    pub fn sample_field_points(&mut self) {
        let Some(d) = &self.domain else {
            return;
        };
        let points = &self.distributed.field_points;
        let owners = d.point_owners();
        let first = owners.len().saturating_sub(points.len());
        if points.is_empty() || owners.len() < points.len() {
            // No halo yet (a run's start): no neighbour set to read.
            self.distributed.shared_sums = None;
            return;
        }
        let rank = d.rank().0 as u32;
        let mut v: Vec<f64> = Vec::with_capacity(2 * points.len());
        for (k, &x) in points.iter().enumerate() {
            let s = if owners[first + k] == rank {
                self.local_point_sums(x)
            } else {
                PointSums::default()
            };
            v.extend([s.pressure, s.wet]);
        }
        d.share(first, &mut v, 2);
        let sums = points
            .iter()
            .zip(v.chunks_exact(2))
            .map(|(&x, s)| (key::<S>(x), (s[0], s[1])))
            .collect();
        self.distributed.shared_sums = Some(sums);
    }

    /// The sums at `x`: a distributed run's shared ones, else this process's.
    fn point_sums(&self, x: S::Vector) -> PointSums {
        match &self.distributed.shared_sums {
            Some(shared) if self.domain.is_some() => {
                let &(pressure, wet) = shared
                    .get(&key::<S>(x))
                    .expect("a distributed run reads only the points it was given");
                PointSums { pressure, wet }
            }
            _ => self.local_point_sums(x),
        }
    }

    /// The sums at `x` on this process's neighbour set (zero before the first evaluation).
    fn local_point_sums(&self, x: S::Vector) -> PointSums {
        if self.sources.is_empty() {
            return PointSums::default();
        }
        let p0 = self.eos.p0;
        with_kernel!(S, self.case.numerics.kernel, self.h(), k => {
            let (mut sum_w, mut sum_wet, mut sum_p) = (0.0, 0.0, 0.0);
            self.sources.for_each_source_near(x, k.radius(), |h, r2, dummy| {
                let wv = k.w_and_f(r2).0 * h.vol();
                sum_w += wv;
                if !dummy {
                    sum_wet += wv;
                }
                sum_p += (h.p_rho2 * h.rho * h.rho - p0) * wv;
            });
            PointSums { pressure: sum_p / sum_w, wet: sum_wet }
        })
    }
}

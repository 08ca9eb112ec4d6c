//! Field values at fixed points, for the pressure sensors (method.md (9.5)) and the
//! water-level gauges (method.md (9.6)).

use super::{SimSpace, Simulation};
use crate::kernel::Kernel;
use crate::with_kernel;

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
        if self.sources.is_empty() {
            return 0.0;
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
            if sum_wet >= min_kernel_sum { sum_p / sum_w } else { 0.0 }
        })
    }

    /// The kernel sum φ(x) = Σ_j W(x − x_j) V_j over the fluid and its images within the
    /// support (method.md (9.6); a body's dummies left out, so a body is not water): about
    /// 1 inside the fluid and at a mirror wall, ½ on a flat free surface, 0 in the air. 0
    /// before the first evaluation.
    pub fn kernel_sum_at(&self, x: S::Vector) -> f64 {
        if self.sources.is_empty() {
            return 0.0;
        }
        with_kernel!(S, self.case.numerics.kernel, self.h(), k => {
            let mut sum_w = 0.0;
            self.sources.for_each_source_near(x, k.radius(), |h, r2, dummy| {
                if !dummy {
                    sum_w += k.w_and_f(r2).0 * h.vol();
                }
            });
            sum_w
        })
    }
}

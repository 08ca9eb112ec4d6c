//! method.md §7 SPH gradient of the velocity, (∂u_a/∂x_b)_i = Σ_j (m_j/ρ_j)(u_j − u_i)_a (∇_i W_ij)_b,
//! used for the Balsara-type switch (method.md §2) and the deformation tensor (method.md §7).

use super::sources::SourceSet;
use crate::dim::{Tensor, Vector, outer};
use crate::kernel::Kernel;
use rayon::prelude::*;

/// Contribution of neighbour j to ∇u_i (1/s).
#[inline(always)]
pub fn velocity_gradient_term(volume_j: f64, u_ji: Vector, grad_w: Vector) -> Tensor {
    outer(u_ji * volume_j, grad_w)
}

/// ∇u of every fluid particle from the neighbour set alone (the velocities the set holds,
/// images and dummies included): what the gather passes compute in the evaluation that
/// used `src`, for the passes that leave it out ([`super::fast_sym`]). `n_fluid` is the
/// number of fluid particles the set was built from; the result is in fluid order.
pub fn from_sources<K: Kernel>(k: &K, src: &SourceSet, n_fluid: usize) -> Vec<Tensor> {
    let slot_of = src.fluid_slots();
    assert_eq!(
        slot_of.len(),
        n_fluid,
        "the neighbour set was built for another fluid"
    );
    let (spos, hot) = (src.sorted_positions(), src.hot_padded());
    let radius = k.radius();
    slot_of
        .par_iter()
        .with_min_len(1024)
        .map(|&s| {
            let (x, ui) = (spos[s as usize], hot[s as usize].vel);
            let mut g = Tensor::ZERO;
            src.for_each_hot_neighbor(x, radius, |h, rij, r2| {
                if r2 > 0.0 {
                    let grad_w = rij * k.w_and_f(r2).1;
                    g += velocity_gradient_term(h.vol(), h.vel - ui, grad_w);
                }
            });
            g
        })
        .collect()
}

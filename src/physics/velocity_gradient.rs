//! method.md (7.1) SPH gradient of the velocity, (∂u_a/∂x_b)_i = Σ_j V_j (u_j − u_i)_a (∇_i W_ij)_b,
//! used for the Balsara-type switch (method.md §2) and the deformation tensor (method.md §7).

use super::pair::{PairTerm, Partner};
use crate::kernel::Kernel;
use crate::neighbors::SourceSet;
use crate::real::{RealTensor, RealVector};
use crate::space::Space;
use rayon::prelude::*;

/// The pair value u_ji ⊗ ∇_i W_ij (1/(m s)); particle i receives V_j times it, particle j
/// V_i times it (symmetric: u_ij ⊗ ∇_j W_ji = u_ji ⊗ ∇_i W_ij).
#[derive(Debug, Clone, Copy)]
pub struct VelocityGradient<V: RealVector>(pub V::Tensor);

impl<V: RealVector> VelocityGradient<V> {
    /// The pair value of a pair with u_ij = `u_ij` and ∇_i W_ij = `grad_w`.
    #[inline(always)]
    pub fn pair(u_ij: V, grad_w: V) -> Self {
        Self(V::Tensor::outer(-u_ij, grad_w))
    }
}

impl<V: RealVector> PairTerm<V::Real> for VelocityGradient<V> {
    type Share = V::Tensor;
    const PARTNER: Partner = Partner::Same;
    /// V_j u_ji ⊗ ∇_i W_ij (1/s).
    #[inline(always)]
    fn share(&self, vol: V::Real) -> V::Tensor {
        self.0.scaled_by(vol)
    }
}

/// ∇u of every fluid particle from the neighbour set alone (the velocities the set holds,
/// images and dummies included): what the gather passes compute in the evaluation that
/// used `src`, for the passes that leave it out ([`super::symmetric`]). `n_fluid` is the
/// number of fluid particles the set was built from; the result is in fluid order.
pub fn from_sources<K: Kernel, S: Space>(
    k: &K,
    src: &SourceSet<S>,
    n_fluid: usize,
) -> Vec<S::Tensor> {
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
            let mut g = <<S::Vec<f64> as RealVector>::Tensor as RealTensor>::zero();
            src.for_each_hot_neighbor(x, radius, |h, rij, r2| {
                if r2 > 0.0 {
                    let grad_w = S::real(rij * k.w_and_f(r2).1);
                    g += VelocityGradient::pair(S::real(ui - h.vel), grad_w).share(h.vol());
                }
            });
            S::tensor(g)
        })
        .collect()
}

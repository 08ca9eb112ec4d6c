//! SPEC §7 SPH gradient of the velocity, (∂u_a/∂x_b)_i = Σ_j (m_j/ρ_j)(u_j − u_i)_a (∇_i W_ij)_b,
//! used for the Balsara-type switch (SPEC §2) and the deformation tensor (SPEC §7).

use crate::dim::{Tensor, Vector, outer};

/// Contribution of neighbour j to ∇u_i (1/s).
#[inline(always)]
pub fn velocity_gradient_term(volume_j: f64, u_ji: Vector, grad_w: Vector) -> Tensor {
    outer(u_ji * volume_j, grad_w)
}

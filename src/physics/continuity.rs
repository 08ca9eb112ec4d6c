//! method.md §2 continuity: Dρ_i/Dt = Σ_j m_j u_ij · ∇_i W_ij.

use crate::dim::Vector;

/// Contribution of neighbour j to Dρ_i/Dt (kg/m³/s).
#[inline(always)]
pub fn continuity_term(m_j: f64, u_ij: Vector, grad_w: Vector) -> f64 {
    m_j * u_ij.dot(grad_w)
}

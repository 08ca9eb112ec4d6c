//! method.md §2 momentum, pressure part: −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij.

use crate::dim::Vector;

/// Contribution of neighbour j to Du_i/Dt from pressure and the artificial viscosity Π_ij
/// (m/s²): −m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇_i W_ij, given `p_sum` = p_i/ρ_i² + p_j/ρ_j².
#[inline(always)]
pub fn pressure_term(m_j: f64, p_sum: f64, pi_ij: f64, grad_w: Vector) -> Vector {
    grad_w * (-m_j * (p_sum + pi_ij))
}

//! method.md §2 particle motion with XSPH: dr_i/dt = u_i − ε Σ_j m_j u_ij / ρ̄_ij · W_ij.

use crate::dim::Vector;

/// Σ-term of neighbour j, without the factor −ε (m/s).
#[inline(always)]
pub fn xsph_term(m_j: f64, u_ij: Vector, rho_mean: f64, w: f64) -> Vector {
    u_ij * (m_j * w / rho_mean)
}

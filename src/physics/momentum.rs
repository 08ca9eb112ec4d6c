//! method.md §2 momentum (2.5), pressure and artificial-viscosity part:
//! −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇_i W_ij.

use super::pair::{PairTerm, Partner};
use crate::real::{Real, Vec2};

/// The pair value: ∇_i W_ij and P_ij = max(p_i/ρ_i² + p_j/ρ_j², floor) + Π_ij; particle i
/// receives −m_j P_ij ∇_i W_ij, particle j the opposite with m_i (∇_j W_ji = −∇_i W_ij).
/// The floor bounds the pressure sum of a pair with a wall source from below (0 keeps a
/// wall from pulling fluid under tension; −∞ for fluid pairs).
#[derive(Debug, Clone, Copy)]
pub struct Momentum<T> {
    grad_w: Vec2<T>,
    p: T,
}

impl<T: Real> Momentum<T> {
    /// The pair value from p_i/ρ_i², p_j/ρ_j², the pair's floor, Π_ij and ∇_i W_ij.
    #[inline(always)]
    pub fn pair(p_rho2_i: T, p_rho2_j: T, floor: T, pi_ij: T, grad_w: Vec2<T>) -> Self {
        Self {
            grad_w,
            p: (p_rho2_i + p_rho2_j).max(floor) + pi_ij,
        }
    }
}

impl<T: Real> PairTerm<T> for Momentum<T> {
    type Share = Vec2<T>;
    const PARTNER: Partner = Partner::Opposite;
    /// −m_j P_ij ∇_i W_ij (m/s²).
    #[inline(always)]
    fn share(&self, m: T) -> Vec2<T> {
        -(self.grad_w * (m * self.p))
    }
}

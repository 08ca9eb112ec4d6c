//! method.md §2 artificial viscosity with the Balsara-type switch.

use crate::dim::{Tensor, Vector, double_dot_self, trace};
use serde::{Deserialize, Serialize};

/// Parameters of Π_ij (case section `[viscosity]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArtificialViscosity {
    /// Linear coefficient α_π (–).
    pub alpha: f64,
    /// Quadratic coefficient β_π (–).
    pub beta: f64,
    /// η = eta_over_h · h (–): regularises μ_ij at small separations.
    pub eta_over_h: f64,
    /// Apply the switch k_i (otherwise k_i = 1).
    pub balsara: bool,
    /// The ε of the switch's denominator term ε c_i/h (–); the paper: 1e−4.
    pub balsara_eps: f64,
}

impl Default for ArtificialViscosity {
    fn default() -> Self {
        Self {
            alpha: 0.04,
            beta: 0.0,
            eta_over_h: 0.1,
            balsara: true,
            balsara_eps: 1e-4,
        }
    }
}

/// method.md §2 switch k_i = |∇·u_i| / (|∇·u_i| + sqrt(S_i : S_i) + ε c_i/h), with S_i the
/// shear-rate tensor ½(∇u + ∇uᵀ) of the particle itself (method.md §11 D2).
#[inline(always)]
pub fn balsara_switch(grad_u: &Tensor, c_i: f64, h: f64, eps: f64) -> f64 {
    let div = trace(grad_u).abs();
    let s = (*grad_u + grad_u.transpose()) * 0.5;
    div / (div + double_dot_self(&s).sqrt() + eps * c_i / h)
}

/// The pair quantities Π_ij depends on.
#[derive(Debug, Clone, Copy)]
pub struct AvPair {
    /// u_ij = u_i − u_j (m/s).
    pub u_ij: Vector,
    /// r_ij = r_i − r_j (m).
    pub r_ij: Vector,
    /// |r_ij|² (m²).
    pub r2: f64,
    /// (k_i + k_j)/2 (–).
    pub k_mean: f64,
    /// (c_i + c_j)/2 (m/s).
    pub c_mean: f64,
    /// (ρ_i + ρ_j)/2 (kg/m³).
    pub rho_mean: f64,
}

/// method.md §2 Π_ij = (−α c̄ μ_ij + β μ_ij²)/ρ̄ for approaching pairs (u_ij·r_ij < 0), else 0,
/// with μ_ij = h k̄ (u_ij·r_ij)/(|r_ij|² + η²). Returns Π_ij (m⁵/(kg s²)).
#[inline(always)]
pub fn artificial_viscosity_pi(av: &ArtificialViscosity, h: f64, pair: &AvPair) -> f64 {
    let ur = pair.u_ij.dot(pair.r_ij);
    if ur >= 0.0 {
        return 0.0;
    }
    let eta = av.eta_over_h * h;
    let mu = h * pair.k_mean * ur / (pair.r2 + eta * eta);
    (-av.alpha * pair.c_mean * mu + av.beta * mu * mu) / pair.rho_mean
}

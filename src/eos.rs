//! Equation of state and the hydrostatic initial state (SPEC §2 "Equation of state", §5).

use serde::{Deserialize, Serialize};

/// Tait equation of state, SPEC §2:
/// p = κ [ (ρ/ρ0)^γ − (1 − D1) ] + P0,  κ = ρ0 c0²/γ.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Tait {
    /// Reference density ρ0 (kg/m³).
    pub rho0: f64,
    /// Reference sound speed c0 (m/s).
    pub c0: f64,
    /// Polytropic exponent γ (–).
    pub gamma: f64,
    /// Background pressure P0 (Pa).
    pub p0: f64,
    /// Density offset D1 (–).
    pub d1: f64,
}

impl Tait {
    /// κ = ρ0 c0²/γ (Pa).
    #[inline]
    pub fn kappa(&self) -> f64 {
        self.rho0 * self.c0 * self.c0 / self.gamma
    }

    #[inline]
    fn ratio_pow(&self, ratio: f64, e: f64) -> f64 {
        // γ = 7 is the usual exponent; powi is exact and cheaper there.
        if e == e.trunc() && e.abs() < 16.0 {
            ratio.powi(e as i32)
        } else {
            ratio.powf(e)
        }
    }

    /// Pressure from density (SPEC §2).
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.kappa() * (self.ratio_pow(rho / self.rho0, self.gamma) - (1.0 - self.d1)) + self.p0
    }

    /// Density from pressure: the inverse of [`Tait::pressure`].
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        self.rho0 * (((p - self.p0) / self.kappa()) + (1.0 - self.d1)).powf(1.0 / self.gamma)
    }

    /// Sound speed c = sqrt(dp/dρ) = c0 (ρ/ρ0)^((γ−1)/2).
    #[inline]
    pub fn sound_speed(&self, rho: f64) -> f64 {
        let r = rho / self.rho0;
        let e = 0.5 * (self.gamma - 1.0);
        self.c0 * self.ratio_pow(r, e)
    }

    /// SPEC §5 hydrostatic state at depth `depth` (m) below the free surface under gravity
    /// magnitude `g` (m/s²): returns (p, ρ) with p = P0 + ρ0 g depth and
    /// ρ = ρ0 ((1 − D1) + γ g depth / c0²)^(1/γ).
    pub fn hydrostatic(&self, depth: f64, g: f64) -> (f64, f64) {
        let p = self.p0 + self.rho0 * g * depth;
        let rho = self.rho0
            * ((1.0 - self.d1) + self.gamma * g * depth / (self.c0 * self.c0))
                .powf(1.0 / self.gamma);
        (p, rho)
    }
}

//! Equation of state and the hydrostatic initial state (method.md §2 "Equation of state", §5).

use serde::{Deserialize, Serialize};

/// Tait equation of state, method.md §2:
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
    /// Pressure floor (Pa): p = max(p_Tait, p_min). −∞ (the default) leaves method.md §2's
    /// equation as it is; `fluid.p_min` in the case file.
    #[serde(default = "no_floor")]
    pub p_min: f64,
}

fn no_floor() -> f64 {
    f64::NEG_INFINITY
}

/// x^n by binary powering, the same multiplications in the same order as `f64::powi`'s
/// runtime routine (`__powidf2`), written out so that it inlines into the particle loops.
#[inline(always)]
fn powi_inline(mut x: f64, n: i32) -> f64 {
    let mut b = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if b & 1 == 1 {
            r *= x;
        }
        b >>= 1;
        if b == 0 {
            break;
        }
        x *= x;
    }
    if n < 0 { 1.0 / r } else { r }
}

impl Tait {
    /// κ = ρ0 c0²/γ (Pa).
    #[inline]
    pub fn kappa(&self) -> f64 {
        self.rho0 * self.c0 * self.c0 / self.gamma
    }

    #[inline]
    fn ratio_pow(&self, ratio: f64, e: f64) -> f64 {
        // γ = 7 is the usual exponent; powi is exact and cheaper there. Its two exponents
        // (7 for the pressure, 3 for the sound speed) are spelled out as constants, so
        // that the multiplications unroll in the particle loops (the same ones, in the
        // same order).
        if e == 7.0 {
            powi_inline(ratio, 7)
        } else if e == 3.0 {
            powi_inline(ratio, 3)
        } else if Self::uses_powi(e) {
            powi_inline(ratio, e as i32)
        } else {
            ratio.powf(e)
        }
    }

    /// Pressure from density (method.md §2), bounded below by `p_min` (no bound at −∞).
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.pressure_at_ratio(rho / self.rho0)
    }

    /// [`Tait::pressure`] at ρ/ρ0 = `r`.
    #[inline(always)]
    fn pressure_at_ratio(&self, r: f64) -> f64 {
        let p = self.kappa() * (self.ratio_pow(r, self.gamma) - (1.0 - self.d1)) + self.p0;
        // Not f64::max: a NaN pressure stays NaN (the guards then name it).
        if p < self.p_min { self.p_min } else { p }
    }

    /// [`Tait::sound_speed`] at ρ/ρ0 = `r`.
    #[inline(always)]
    fn sound_speed_at_ratio(&self, r: f64) -> f64 {
        self.c0 * self.ratio_pow(r, 0.5 * (self.gamma - 1.0))
    }

    /// Density from pressure: the inverse of [`Tait::pressure`].
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        self.rho0 * (((p - self.p0) / self.kappa()) + (1.0 - self.d1)).powf(1.0 / self.gamma)
    }

    /// Whether [`Tait::ratio_pow`] raises to `e` by repeated multiplication: `e` is a small
    /// whole number ((e as i32) as f64 == e, a cast instead of a call to trunc).
    #[inline]
    fn uses_powi(e: f64) -> bool {
        e.abs() < 16.0 && (e as i32) as f64 == e
    }

    /// Whether [`Tait::sound_speed`] is non-decreasing in ρ in floating point as well: its
    /// exponent (γ − 1)/2 ≥ 0 is a whole number, so it is a product of positive numbers
    /// (each rounding is monotone). With `powf` (libm, not correctly rounded) that is not
    /// guaranteed.
    pub fn sound_speed_is_monotone(&self) -> bool {
        let e = 0.5 * (self.gamma - 1.0);
        e >= 0.0 && Self::uses_powi(e)
    }

    /// ([`Tait::pressure`], [`Tait::sound_speed`]) at ρ, bit for bit, with ρ/ρ0 divided
    /// once.
    #[inline(always)]
    pub fn pressure_and_sound_speed(&self, rho: f64) -> (f64, f64) {
        let r = rho / self.rho0;
        (self.pressure_at_ratio(r), self.sound_speed_at_ratio(r))
    }

    /// Sound speed c = sqrt(dp/dρ) = c0 (ρ/ρ0)^((γ−1)/2).
    #[inline]
    pub fn sound_speed(&self, rho: f64) -> f64 {
        self.sound_speed_at_ratio(rho / self.rho0)
    }

    /// method.md §5 hydrostatic state at depth `depth` (m) below the free surface under gravity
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

#[cfg(test)]
mod tests {
    use super::{Tait, powi_inline};

    fn mud(p_min: f64) -> Tait {
        Tait {
            rho0: 1200.0,
            c0: 20.0,
            gamma: 7.0,
            p0: 0.0,
            d1: 0.0,
            p_min,
        }
    }

    /// The pressure and sound speed taken together equal the two functions bit for bit:
    /// γ = 7 (unrolled powers), 2 (a power and a root), 1.4 (two powf), with and without
    /// the floor.
    #[test]
    fn pressure_and_sound_speed_equal_the_two_functions() {
        for gamma in [7.0, 2.0, 1.4] {
            for p_min in [f64::NEG_INFINITY, 0.0] {
                let eos = Tait {
                    gamma,
                    p_min,
                    ..mud(p_min)
                };
                for k in 0..2000 {
                    let rho = 1100.0 + 0.173 * k as f64;
                    let (p, c) = eos.pressure_and_sound_speed(rho);
                    assert_eq!(
                        p.to_bits(),
                        eos.pressure(rho).to_bits(),
                        "γ {gamma} ρ {rho}"
                    );
                    assert_eq!(
                        c.to_bits(),
                        eos.sound_speed(rho).to_bits(),
                        "γ {gamma} ρ {rho}"
                    );
                }
            }
        }
    }

    #[test]
    fn pressure_floor_bounds_tension_only() {
        let (free, floored) = (mud(f64::NEG_INFINITY), mud(0.0));
        for k in 0..400 {
            let rho = 1000.0 + k as f64;
            let p = free.pressure(rho);
            // Above ρ0 the floor changes nothing, bit for bit; below it p = p_min.
            let want = if rho >= 1200.0 { p } else { 0.0 };
            assert_eq!(floored.pressure(rho).to_bits(), want.to_bits(), "ρ = {rho}");
        }
        // The lowest Tait pressure is −κ; a floor below it changes nothing.
        assert_eq!(free.pressure(1.0), mud(-1e9).pressure(1.0));
        // A NaN density stays visible to the guards.
        assert!(floored.pressure(f64::NAN).is_nan());
        assert!(free.pressure(f64::NAN).is_nan());
    }

    #[test]
    fn inline_powi_matches_powi_bit_for_bit() {
        for n in -15..16 {
            for k in 0..2000 {
                let x = 0.5 + k as f64 * 7.3e-4;
                assert_eq!(powi_inline(x, n).to_bits(), x.powi(n).to_bits(), "{x}^{n}");
            }
        }
    }
}

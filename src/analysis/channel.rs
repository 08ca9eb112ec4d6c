//! Exact channel (plane Poiseuille) flows driven by a body force, and the SPH profile to
//! compare with them (validation/README.md §5).
//!
//! Plates at y = 0 and y = L = 2H (the tank's floor and lid), body force per unit mass F
//! along x, so the driving force per volume is G = ρ0 F and the shear stress is G|s| at
//! distance s = y − H from the centre line.

use crate::case::{Case, ChannelExact};
use crate::rheology::Law;
use std::f64::consts::PI;

/// Number of terms of the start-up series (validation/README.md uses 200).
pub const SERIES_TERMS: usize = 200;

/// An exact solution u(y, t).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ChannelSolution {
    /// Newtonian start-up from rest (Morris, Fox & Zhu 1997):
    /// u = F y(L − y)/(2ν) − Σ_n 4FL²/(νπ³(2n+1)³) sin((2n+1)πy/L) e^{−(2n+1)²π²νt/L²}.
    Transient {
        /// Body force per unit mass (m/s²).
        f: f64,
        /// Plate distance (m).
        l: f64,
        /// Kinematic viscosity (m²/s).
        nu: f64,
    },
    /// Steady Herschel–Bulkley slit flow τ = τ0 + K γ̇ⁿ (τ0 = 0: power law; n = 1:
    /// Bingham; both: Newtonian), Chhabra & Richardson (2008) ch. 3:
    /// u = n/(n+1) K^{−1/n} G^{−1} [(GH − τ0)^{(n+1)/n} − (G|s| − τ0)^{(n+1)/n}] for |s| ≥ y0,
    /// the plug speed for |s| < y0 = τ0/G.
    Steady {
        /// Driving force per volume G = ρ0 F (Pa/m).
        g: f64,
        /// Half the plate distance (m).
        h: f64,
        /// Consistency K (Pa·sⁿ).
        k: f64,
        /// Flow index n (–).
        n: f64,
        /// Yield stress τ0 (Pa).
        tau0: f64,
    },
}

impl ChannelSolution {
    /// The solution a channel case is compared with; `Err` names why there is none.
    pub fn for_case(case: &Case) -> Result<Self, String> {
        let ch = case
            .channel
            .as_ref()
            .ok_or_else(|| "the case has no [channel] table".to_string())?;
        let f = case.gravity_components()[0];
        let l = case.tank.height;
        let rho0 = case.fluid.rho0;
        let law = case.rheology.law();
        let (k, n, tau0) = match law {
            Law::Newtonian { mu } => (mu, 1.0, 0.0),
            Law::PowerLaw { k, n } => (k, n, 0.0),
            Law::Bilinear { mu_h, tau_y, n, .. } | Law::Papanastasiou { mu_h, tau_y, n, .. } => {
                (mu_h, n, tau_y)
            }
            other => return Err(format!("no exact channel solution for {other:?}")),
        };
        Ok(match ch.exact {
            ChannelExact::Transient => {
                if n != 1.0 || tau0 != 0.0 {
                    return Err("the start-up series is Newtonian only".into());
                }
                ChannelSolution::Transient { f, l, nu: k / rho0 }
            }
            ChannelExact::Steady => ChannelSolution::Steady {
                g: rho0 * f,
                h: 0.5 * l,
                k,
                n,
                tau0,
            },
        })
    }

    /// Velocity at height `y` above the lower plate and time `t` (m/s).
    pub fn velocity(&self, y: f64, t: f64) -> f64 {
        match *self {
            ChannelSolution::Transient { f, l, nu } => {
                let mut u = f * y * (l - y) / (2.0 * nu);
                for j in 0..SERIES_TERMS {
                    let m = (2 * j + 1) as f64;
                    u -= 4.0 * f * l * l / (nu * PI.powi(3) * m.powi(3))
                        * (m * PI * y / l).sin()
                        * (-(m * m) * PI * PI * nu * t / (l * l)).exp();
                }
                u
            }
            ChannelSolution::Steady { g, h, k, n, tau0 } => {
                let s = (y - h).abs().min(h);
                let e = (n + 1.0) / n;
                let c = n / (n + 1.0) * k.powf(-1.0 / n) / g;
                let wall = (g * h - tau0).max(0.0).powf(e);
                let here = (g * s - tau0).max(0.0).powf(e);
                c * (wall - here)
            }
        }
    }

    /// The reference speed errors are normalised by: the steady centre-line speed
    /// (transient: F L²/(8ν); steady: the centre or plug speed).
    pub fn reference_speed(&self) -> f64 {
        match *self {
            ChannelSolution::Transient { f, l, nu } => f * l * l / (8.0 * nu),
            ChannelSolution::Steady { h, .. } => self.velocity(h, f64::INFINITY),
        }
    }

    /// Plug half-width y0 = τ0/G (m), for yield-stress fluids.
    pub fn plug_half_width(&self) -> Option<f64> {
        match *self {
            ChannelSolution::Steady { g, h, tau0, .. } if tau0 > 0.0 => Some((tau0 / g).min(h)),
            _ => None,
        }
    }
}

/// One bin of an SPH velocity profile.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProfileBin {
    /// Bin centre above the lower plate (m).
    pub y: f64,
    /// Mean streamwise velocity of the particles in the bin (m/s).
    pub u: f64,
    /// Fraction of the bin's particles whose stress magnitude is at most τ_y (unyielded).
    pub unyielded: f64,
}

/// Bins particles (heights `y`, streamwise speeds `u`, stress magnitudes `tau`) into layers
/// of thickness `dy` between 0 and `l`; empty layers are left out.
pub fn profile(y: &[f64], u: &[f64], tau: &[f64], tau_y: f64, l: f64, dy: f64) -> Vec<ProfileBin> {
    let nb = (l / dy).round().max(1.0) as usize;
    let mut sum = vec![(0.0, 0usize, 0usize); nb];
    for ((&yi, &ui), &ti) in y.iter().zip(u).zip(tau) {
        let b = ((yi / dy).floor().max(0.0) as usize).min(nb - 1);
        sum[b].0 += ui;
        sum[b].1 += 1;
        sum[b].2 += usize::from(ti <= tau_y);
    }
    sum.iter()
        .enumerate()
        .filter(|(_, s)| s.1 > 0)
        .map(|(b, s)| ProfileBin {
            y: (b as f64 + 0.5) * dy,
            u: s.0 / s.1 as f64,
            unyielded: s.2 as f64 / s.1 as f64,
        })
        .collect()
}

/// L2 error sqrt(mean_k (u_k − u_exact(y_k))²) of a profile, over `u_ref` (–).
pub fn l2_error(bins: &[ProfileBin], exact: &ChannelSolution, t: f64, u_ref: f64) -> f64 {
    let n = bins.len().max(1) as f64;
    let s: f64 = bins
        .iter()
        .map(|b| (b.u - exact.velocity(b.y, t)).powi(2))
        .sum();
    (s / n).sqrt() / u_ref
}

/// Half the total thickness of the layers in which most particles are unyielded
/// (stress magnitude ≤ τ_y) (m).
pub fn unyielded_half_width(bins: &[ProfileBin], dy: f64) -> f64 {
    0.5 * dy * bins.iter().filter(|b| b.unyielded > 0.5).count() as f64
}

/// Plug half-width of a velocity profile (m): half the distance between the two heights,
/// either side of the fastest layer, where u falls to (1 − `tol`) of the largest speed
/// (linear interpolation between layer centres). For the exact Bingham profile with
/// y0/H = 0.5 and tol = 0.01 this lies 0.1 (H − y0) outside y0.
pub fn plug_half_width(bins: &[ProfileBin], tol: f64) -> f64 {
    let Some((k_max, top)) = bins
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.u.total_cmp(&b.1.u))
    else {
        return 0.0;
    };
    let level = (1.0 - tol) * top.u;
    let crossing = |range: &mut dyn Iterator<Item = usize>| -> f64 {
        let mut prev = k_max;
        for k in range {
            if bins[k].u < level {
                let (a, b) = (&bins[prev], &bins[k]);
                return a.y + (level - a.u) / (b.u - a.u) * (b.y - a.y);
            }
            prev = k;
        }
        bins[prev].y
    };
    let hi = crossing(&mut (k_max + 1..bins.len()));
    let lo = crossing(&mut (0..k_max).rev());
    0.5 * (hi - lo)
}

/// The exact steady slit flow of the law *as the run uses it* (the bilinear switch with its
/// α, the viscosity cap), where [`ChannelSolution::Steady`] is the ideal Herschel–Bulkley
/// law: the difference between the two is the regularisation's own error, the rest of the
/// SPH error is discretisation. Built by inverting τ(γ̇) = μ(γ̇) γ̇ = G|s| for γ̇ at each
/// distance s from the centre line (bisection; τ is non-decreasing in γ̇, with a jump at
/// the bilinear switch, where γ̇ stays at the switch rate) and integrating γ̇ from the wall.
#[derive(Debug, Clone)]
pub struct ModelProfile {
    h: f64,
    /// u at s = k·h/n, k = 0..=n.
    u: Vec<f64>,
}

impl ModelProfile {
    /// Intervals of the tabulated profile.
    const INTERVALS: usize = 4000;

    /// The model profile of a steady channel case; `None` for transient ones.
    pub fn for_case(case: &Case) -> Option<Self> {
        let ChannelSolution::Steady { g, h, .. } = ChannelSolution::for_case(case).ok()? else {
            return None;
        };
        let rheology = &case.rheology;
        let law = rheology.law();
        let stress = |d: f64| rheology.viscosity(&law, d) * d;
        // γ̇ with τ(γ̇) = σ: the smallest rate whose stress reaches σ.
        let rate = |sigma: f64| -> f64 {
            if sigma <= 0.0 {
                return 0.0;
            }
            let mut hi = 1.0;
            while stress(hi) < sigma && hi < 1e12 {
                hi *= 2.0;
            }
            let mut lo = 0.0;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if stress(mid) < sigma {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let n = Self::INTERVALS;
        let ds = h / n as f64;
        let gd: Vec<f64> = (0..=n).map(|k| rate(g * k as f64 * ds)).collect();
        // u(s) = ∫_s^h γ̇ ds', trapezoidal from the wall inwards.
        let mut u = vec![0.0; n + 1];
        for k in (0..n).rev() {
            u[k] = u[k + 1] + 0.5 * (gd[k] + gd[k + 1]) * ds;
        }
        Some(Self { h, u })
    }

    /// Velocity at height `y` above the lower plate (m/s).
    pub fn velocity(&self, y: f64) -> f64 {
        let s = ((y - self.h).abs() / self.h).min(1.0) * Self::INTERVALS as f64;
        let k = (s.floor() as usize).min(Self::INTERVALS - 1);
        let w = s - k as f64;
        (1.0 - w) * self.u[k] + w * self.u[k + 1]
    }

    /// L2 error of a profile against this one, over `u_ref` (–).
    pub fn l2_error(&self, bins: &[ProfileBin], u_ref: f64) -> f64 {
        let n = bins.len().max(1) as f64;
        let s: f64 = bins
            .iter()
            .map(|b| (b.u - self.velocity(b.y)).powi(2))
            .sum();
        (s / n).sqrt() / u_ref
    }
}

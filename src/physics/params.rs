//! The parameters of a force evaluation: what the case sets ([`RatesParams`],
//! [`MomentumParams`]) and the per-evaluation constants every pass derives from them once
//! ([`PairConstants`]).

use super::artificial_viscosity::ArtificialViscosity;
use crate::rheology::{PairMean, StressForm};
use crate::space::{D2, Space};
use serde::{Deserialize, Serialize};

/// The dissipation of the pair terms (`numerics.dissipation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Dissipation {
    /// The artificial viscosity (2.6) and δ-SPH (3.4), as `numerics.artificial_viscosity` and
    /// `numerics.delta_sph` set them (the paper's method: Π_ij alone).
    #[default]
    Artificial,
    /// The low-dissipation Riemann solver's (2.13)–(2.14) in their place.
    Riemann,
}

/// Parameters of pass 1 (continuity, XSPH, ∇u, δ-SPH).
#[derive(Debug, Clone, Copy)]
pub struct RatesParams<S: Space = D2> {
    /// XSPH ε (–).
    pub xsph_eps: f64,
    /// Artificial viscosity and switch parameters.
    pub av: ArtificialViscosity,
    /// δ of the density diffusion (0: off).
    pub delta: f64,
    /// Reference sound speed c0 (m/s) of the diffusion term.
    pub c0: f64,
    /// Reference density (kg/m³).
    pub rho0: f64,
    /// Gravity (m/s²), for the diffusion term's hydrostatic correction.
    pub gravity: S::Vector,
    /// The Riemann dissipation's limiter η (method.md (2.14)); `None`: the artificial terms.
    pub riemann: Option<f64>,
}

/// Parameters of pass 2 (pressure, artificial and physical viscosity).
#[derive(Debug, Clone, Copy)]
pub struct MomentumParams<S: Space = D2> {
    /// Artificial viscosity (switch through `av.balsara`).
    pub av: ArtificialViscosity,
    /// Use the artificial viscosity at all.
    pub use_av: bool,
    /// Gravity g (m/s²).
    pub gravity: S::Vector,
    /// method.md §7 physical viscous stress: its form and pair mean (`None`: no physical
    /// viscosity).
    pub viscous: Option<(StressForm, PairMean)>,
    /// η² of the Morris forms (m²): `rheology.eta_over_h` × h, squared.
    pub eta2: f64,
}

/// The constants of one evaluation with smoothing length `h`, derived once from the
/// parameters.
#[derive(Debug, Clone, Copy)]
pub struct PairConstants<S: Space = D2> {
    /// Smoothing length (m).
    pub h: f64,
    /// η² of the artificial viscosity and the diffusion (m²).
    pub eta2: f64,
    /// δ-SPH on.
    pub diffuse: bool,
    /// δ h c0 (m²/s).
    pub delta_hc: f64,
    /// ρ0 g / c0² (the δ-SPH hydrostatic correction per metre of r_ij, kg/m⁴).
    pub hydro: S::Vector,
    /// Artificial viscosity on.
    pub use_av: bool,
    /// Artificial viscosity and switch parameters.
    pub av: ArtificialViscosity,
    /// XSPH ε (–).
    pub xsph_eps: f64,
    /// Gravity (m/s²).
    pub gravity: S::Vector,
    /// The Riemann dissipation (2.13)–(2.14) in place of δ-SPH and Π_ij.
    pub riemann: bool,
    /// Its limiter η (–).
    pub riemann_eta: f64,
    /// ρ0 g (Pa/m), the hydrostatic pressure difference per metre of r_ij in (2.13).
    pub rho0_g: S::Vector,
    /// The images' and dummies' pressure-sum floor
    /// ([`crate::neighbors::SourceSet::wall_floor`]).
    pub wall_floor: f64,
}

impl<S: Space> PairConstants<S> {
    /// The constants of one evaluation with smoothing length `h` (m).
    pub fn new(h: f64, rp: &RatesParams<S>, mp: &MomentumParams<S>, wall_floor: f64) -> Self {
        Self {
            h,
            eta2: (rp.av.eta_over_h * h).powi(2),
            diffuse: rp.delta > 0.0,
            delta_hc: rp.delta * h * rp.c0,
            hydro: rp.gravity * (rp.rho0 / (rp.c0 * rp.c0)),
            use_av: mp.use_av,
            av: mp.av,
            xsph_eps: rp.xsph_eps,
            gravity: mp.gravity,
            riemann: rp.riemann.is_some(),
            riemann_eta: rp.riemann.unwrap_or(0.0),
            rho0_g: rp.gravity * rp.rho0,
            wall_floor,
        }
    }
}

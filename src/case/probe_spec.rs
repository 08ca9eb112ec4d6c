//! The case-file keys of the fixed-point probes: the pressure sensors (`[sensors]`) and the
//! water-level gauges (`[gauges]`), with the units of the measured records they are
//! compared with.

use serde::{Deserialize, Serialize};

/// The columns and units of a probe's measured record.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReferenceUnits {
    /// Scaled by the probe's `scale_height` H: time `t_sqrt_g_over_H`, pressure
    /// `p<name>_over_rho_g_H`, level `h<name>_over_H`.
    #[default]
    Scaled,
    /// SI: time `t_s` (s), pressure `P<name>_Pa` (gauge, Pa), level `H<name>_m` (m).
    Si,
}

impl ReferenceUnits {
    fn is_scaled(&self) -> bool {
        *self == Self::Scaled
    }
}

/// Pressure sensors (`[sensors]`): the kernel-normalised pressure at fixed points
/// (method.md (9.5)), e.g. on the wall a dam break hits, sampled after the first step at or
/// past every multiple of `sample_every`; written to `pressure.csv` and compared with a
/// measured record in `pressure_<name>.png` (and, with `impact_window` and `plateau_window`,
/// zoomed on them in `pressure_<name>_impact.png`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// Sensor positions (m), inside the tank or on its walls or a body's surface: [x, z]
    /// in 2D, [x, y, z] in 3D.
    pub points: Vec<Vec<f64>>,
    /// One name per point, used in column names (`p<name>`).
    pub names: Vec<String>,
    /// Sampling interval (s).
    #[serde(default = "default_sensor_every")]
    pub sample_every: f64,
    /// The length H of the scales t √(g/H) and p/(ρ0 g H) (m).
    pub scale_height: f64,
    /// Σ_j W V_j below which a sensor reads dry, 0 Pa (–): about 1 where the kernel is full
    /// (inside the fluid, or on a mirror wall with its images), less at a free surface.
    #[serde(default = "half")]
    pub min_kernel_sum: f64,
    /// A measured record ([`crate::reference`]), with the columns of `reference_units`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    /// The columns and units of `reference`: `"scaled"` (`t_sqrt_g_over_H`,
    /// `p<name>_over_rho_g_H`) or `"si"` (`t_s`, `P<name>_Pa`).
    #[serde(default, skip_serializing_if = "ReferenceUnits::is_scaled")]
    pub reference_units: ReferenceUnits,
    /// The summary's `arrival`: the first time the reading exceeds this p/(ρ0 g H), computed
    /// and measured (–), the time the flow reaches the sensor; absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arrival_level: Option<f64>,
    /// A scatter band over repeated experiments ([`crate::reference`]): columns
    /// `t_sqrt_g_over_H`, `p<name>_p02p5_over_rho_g_H` and `p<name>_p97p5_over_rho_g_H`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<String>,
    /// Width in t √(g/H) of the centred moving average whose largest value the summary
    /// gives as `peak_averaged`, for the computed series and the measured record alike (–);
    /// 0: no averaged peak.
    #[serde(default)]
    pub peak_window: f64,
    /// [start, end] in t √(g/H) within which `peak_averaged` is sought (–); absent: the
    /// whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub impact_window: Option<[f64; 2]>,
    /// [start, end] in t √(g/H) over which the summary gives the mean pressure `plateau`,
    /// computed and measured (–); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plateau_window: Option<[f64; 2]>,
}

fn half() -> f64 {
    0.5
}

fn default_sensor_every() -> f64 {
    1e-4
}

/// Water-level gauges (`[gauges]`): the wetted length of vertical lines through the tank,
/// as a resistive wire gauge reads it (method.md (9.6)), sampled after the first step at or
/// past every multiple of `sample_every`; written to `levels.csv` and compared with a
/// measured record in `level_<name>.png`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Gauges {
    /// Where each vertical line stands (m): [x] in 2D, [x, y] in 3D.
    pub points: Vec<Vec<f64>>,
    /// One name per point, used in column names (`h<name>`).
    pub names: Vec<String>,
    /// Sampling interval (s).
    #[serde(default = "default_gauge_every")]
    pub sample_every: f64,
    /// The length H of the scales t √(g/H) and h/H (m), e.g. the initial water depth.
    pub scale_height: f64,
    /// The kernel sum φ = Σ_j W V_j at and above which a point of the line counts as wet
    /// (–): ½ is a flat free surface.
    #[serde(default = "half")]
    pub wet_kernel_sum: f64,
    /// Spacing of the points sampled along each line, over dx (–).
    #[serde(default = "default_gauge_step")]
    pub step_over_dx: f64,
    /// A measured record ([`crate::reference`]), with the columns of `reference_units`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    /// The columns and units of `reference`: `"scaled"` (`t_sqrt_g_over_H`,
    /// `h<name>_over_H`) or `"si"` (`t_s`, `H<name>_m`).
    #[serde(default, skip_serializing_if = "ReferenceUnits::is_scaled")]
    pub reference_units: ReferenceUnits,
}

fn default_gauge_every() -> f64 {
    2e-3
}

fn default_gauge_step() -> f64 {
    0.25
}

//! Output files: series and front CSV, VTU snapshots with a PVD collection, summary JSON,
//! plots. Every file is written to a temporary name and renamed, so a reader never sees a
//! half-written file.

pub mod plot;
pub mod vtk;

use anyhow::{Context, Result};
use serde::Serialize;
use std::path::Path;

/// Writes `contents` to `path` through a temporary file in the same folder.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, contents).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
    Ok(())
}

/// One row of `series.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct SeriesRow {
    /// Time (s).
    pub t: f64,
    /// Last time step (s).
    pub dt: f64,
    /// Steps taken.
    pub step: u64,
    /// ½ Σ m u² (J/m).
    pub kinetic_energy: f64,
    /// Largest particle speed (m/s).
    pub max_speed: f64,
    /// Smallest ρ/ρ0.
    pub rho_min_ratio: f64,
    /// Largest ρ/ρ0.
    pub rho_max_ratio: f64,
    /// Images of the last evaluation.
    pub images: usize,
    /// Shepard fallbacks at the last re-initialisation.
    pub shepard_fallbacks: usize,
    /// Particles reflected back across a mirror wall since the previous row.
    pub wall_reflections: usize,
    /// Largest effective viscosity μ of the last evaluation (Pa·s; 0 without physical
    /// viscosity).
    pub max_viscosity: f64,
}

/// One row of `profile.csv` (channel flows).
#[derive(Debug, Clone, Serialize)]
pub struct ProfileRow {
    /// Time (s).
    pub t: f64,
    /// Height above the lower plate (m).
    pub y: f64,
    /// Mean SPH streamwise velocity of the layer (m/s).
    pub u_sph: f64,
    /// Exact velocity (m/s).
    pub u_exact: f64,
}

/// Channel-flow errors in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelSummary {
    /// Profile times (s).
    pub times: Vec<f64>,
    /// L2 error of each profile over `u_ref` (–).
    pub l2_error: Vec<f64>,
    /// Reference speed: steady centre-line or plug speed (m/s).
    pub u_ref: f64,
    /// Plug half-width of the last profile, SPH (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plug_half_width_sph: Option<f64>,
    /// Plug half-width τ_y/G, exact (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plug_half_width_exact: Option<f64>,
}

/// One row of `front.csv` (SPEC §9).
#[derive(Debug, Clone, Serialize)]
pub struct FrontRow {
    /// Time (s).
    pub t: f64,
    /// Front position from the back wall (m).
    pub x_front: f64,
    /// T* = t sqrt(g/H0).
    #[serde(rename = "T_star")]
    pub t_star: f64,
    /// X* = (x − L0)/H0.
    #[serde(rename = "X_star")]
    pub x_star: f64,
}

/// Serialises rows to CSV text.
pub fn csv_text<T: Serialize>(rows: &[T]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    Ok(w.into_inner()?)
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Case name.
    pub case: String,
    /// Fluid particles.
    pub particles: usize,
    /// Repulsive boundary particles.
    pub boundary_particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated end time (s).
    pub t_end: f64,
    /// Requested end time (s).
    pub t_end_requested: f64,
    /// Wall-clock time of the time loop (s).
    pub wall_s: f64,
    /// Fluid particles × steps / wall time.
    pub particle_steps_per_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// "ok" or why the run stopped.
    pub status: String,
    /// rheosph version.
    pub version: String,
    /// Initial spacing (m).
    pub dx: f64,
    /// Relative change of total mass over the run.
    pub mass_change: f64,
    /// Dam-break front error against the first reference file (max relative |ΔZ|/Z).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_max_rel_error: Option<f64>,
    /// Dam-break front RMS relative error against the first reference file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_rms_rel_error: Option<f64>,
    /// Channel-flow profile errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub channel: Option<ChannelSummary>,
}

//! Output files: series and front CSV, VTU snapshots with a PVD collection, summary JSON,
//! plots. Every file is written to a temporary name and renamed, so a reader never sees a
//! half-written file.

pub mod body;
pub mod body_3d;
mod body_plots;
mod body_references;
mod body_summary;
pub mod channel;
pub mod front;
pub mod gauges;
pub mod plane;
pub mod plot;
pub mod probe;
pub mod sensors;
pub mod vtk;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use crate::analysis::front::{FrontRow, fill_front_speed};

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

/// The `summary.json` in `dir`, if there is a readable one (finished or not).
pub fn read_summary(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// The resolved case a run wrote to `dir/case.toml`, if it is there and valid.
pub fn read_case(dir: &Path) -> Option<crate::case::Case> {
    let text = std::fs::read_to_string(dir.join("case.toml")).ok()?;
    crate::case::load_str("case.toml", &text, &[])
        .ok()
        .map(|c| c.0)
}

/// The `status` of the `summary.json` in `dir`.
pub fn read_status(dir: &Path) -> Option<String> {
    read_summary(dir)?["status"].as_str().map(str::to_string)
}

/// One row of `series.csv`.
#[derive(Debug, Clone, Serialize, Deserialize)]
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
    /// Steady cases: the exact velocity of the law as the run uses it (bilinear switch, cap),
    /// `analysis::channel::ModelProfile`; empty for transient ones (m/s).
    pub u_model: Option<f64>,
}

/// Channel-flow errors in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelSummary {
    /// Profile times (s).
    pub times: Vec<f64>,
    /// L2 error of each profile over `u_ref` (–).
    pub l2_error: Vec<f64>,
    /// Steady cases: L2 error of each profile against the exact profile of the law as run
    /// (the discretisation error alone) (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l2_error_model: Option<Vec<f64>>,
    /// Steady cases: L2 difference, on the same layers, between the law as run and the ideal
    /// law (the regularisation's own error) (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_vs_exact_l2: Option<f64>,
    /// Reference speed: steady centre-line or plug speed (m/s).
    pub u_ref: f64,
    /// Plug half-width of the last profile, SPH: where u falls to (1 − plug_tolerance) of
    /// the centre speed (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plug_half_width_sph: Option<f64>,
    /// Half-width of the band of unyielded particles (stress ≤ τ_y) of the last profile (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unyielded_half_width_sph: Option<f64>,
    /// Plug half-width τ_y/G, exact (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plug_half_width_exact: Option<f64>,
    /// The SPH measure (u falls to (1 − plug_tolerance) of the centre speed) applied to the
    /// exact profile of the law as run on the same layers (m). The bilinear law's plug
    /// creeps (G y²/(2 α μ_H)), so a velocity tolerance finds its edge inside τ_y/G; this
    /// is the value the SPH plug half-width converges to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plug_half_width_model: Option<f64>,
}

/// One row of `dambreak_rest.csv`: the free-surface height of the final state against the
/// static yield-stress profile.
#[derive(Debug, Clone, Serialize)]
pub struct RestRow {
    /// Distance from the back wall (m).
    pub x: f64,
    /// Surface height of the SPH fluid: top particle of the column of width dx, + dx/2 (m).
    pub h_sph: f64,
    /// Static profile sqrt(2 τ_y (x_f − x)/(ρ0 g)) (m).
    pub h_static: f64,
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
#[derive(Debug, Clone, Serialize, Default)]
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
    /// Dam breaks: V* over the last speed window (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_final_speed: Option<f64>,
    /// Dam breaks: X* at the end (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_final_x_star: Option<f64>,
    /// Yield-stress dam breaks: RMS of (h_sph − h_static)/H0 over the deposit (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rest_profile_rms: Option<f64>,
    /// Yield-stress dam breaks: max |h_sph − h_static|/H0 over the deposit (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rest_profile_max: Option<f64>,
    /// Yield-stress dam breaks: RMS of (h_sph − h_static)/H0 within H0/2 of the front (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rest_profile_rms_front: Option<f64>,
    /// Channel-flow profile errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub channel: Option<ChannelSummary>,
    /// Body force, motion and pressure figures.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body: Option<body::BodySummary>,
    /// Pressure-sensor figures (`[sensors]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensors: Option<Vec<sensors::SensorSummary>>,
    /// Water-level gauge figures (`[gauges]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gauges: Option<Vec<gauges::GaugeSummary>>,
    /// A distributed run's decomposition figures (docs/distributed.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distributed: Option<DistributedSummary>,
}

/// What a distributed run spent on its decomposition (`summary.json`'s `distributed`).
#[derive(Debug, Clone, Copy, Serialize, Default)]
pub struct DistributedSummary {
    /// MPI ranks.
    pub ranks: usize,
    /// Wall time of the halo exchanges per step (s), the largest over the ranks.
    pub halo_s_per_step: f64,
    /// Wall time of the migrations at the reorderings per step (s), the largest over the
    /// ranks.
    pub migration_s_per_step: f64,
    /// Halo particles a rank receives per exchange, the mean over the ranks.
    pub halo_particles_per_exchange: f64,
    /// The halo over the rank's own particles (the mean over the ranks).
    pub halo_fraction: f64,
    /// The slowest rank's time in the force passes (`rates` + `forces` of the stage
    /// times) over the fastest's: 1 when the cuts balance the work ([`crate::balance`]).
    pub force_pass_imbalance: f64,
}

/// Plots X* against T* (method.md §9) of several finished dam-break runs in one PNG, and V*
/// against T* in a second one next to it (`<stem>_speed.png`). Each folder must hold a
/// `front.csv`; the legend uses the case name of its `summary.json` (or the folder name).
pub fn plot_fronts(dirs: &[std::path::PathBuf], out: &Path) -> Result<()> {
    use plot::{Plot, Series, Style};
    let mut xs = Vec::new();
    let mut vs = Vec::new();
    for d in dirs {
        let file = d.join("front.csv");
        let mut rdr = csv::Reader::from_path(&file).with_context(|| {
            format!(
                "reading {} (is it a finished dam-break run?)",
                file.display()
            )
        })?;
        let head = rdr.headers()?.clone();
        let col = |name: &str| {
            head.iter()
                .position(|h| h == name)
                .with_context(|| format!("{} has no column `{name}`", file.display()))
        };
        let (ct, cx, cv) = (col("T_star")?, col("X_star")?, col("V_star")?);
        let (mut px, mut pv) = (Vec::new(), Vec::new());
        for rec in rdr.records() {
            let rec = rec?;
            let num = |c: usize| -> Result<f64> {
                rec[c]
                    .parse::<f64>()
                    .with_context(|| format!("{}: `{}` is not a number", file.display(), &rec[c]))
            };
            px.push((num(ct)?, num(cx)?));
            pv.push((num(ct)?, num(cv)?));
        }
        let label = std::fs::read_to_string(d.join("summary.json"))
            .ok()
            .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
            .and_then(|v| v.get("case").and_then(|c| c.as_str()).map(String::from))
            .unwrap_or_else(|| d.display().to_string());
        xs.push(Series::new(label.clone(), px, Style::Line));
        vs.push(Series::new(label, pv, Style::Line));
    }
    Plot {
        title: "Dam-break fronts".into(),
        x_label: "T* = t sqrt(g/H0)  (–)".into(),
        y_label: "X* = (x_front − L0)/H0  (–)".into(),
        series: xs,
    }
    .write_png(out)?;
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("fronts");
    Plot {
        title: "Dam-break mean front speed".into(),
        x_label: "T* = t sqrt(g/H0)  (–)".into(),
        y_label: "V* = ΔX*/ΔT*  (–)".into(),
        series: vs,
    }
    .write_png(&out.with_file_name(format!("{stem}_speed.png")))
}

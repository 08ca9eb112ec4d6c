//! The body's pictures taken while a run goes: C_p against Z_f and Z_c with the
//! generalised-Wagner distribution (method.md §9), and the pressure field around the body
//! (the paper's Fig. 14).

use super::body::{CpRow, time_tag};
use super::plot::{Plot, Series, Style};
use crate::analysis::wedge::{WedgeEntry, similarity_peak};
use crate::case::{BodyMotion, BodyShape, Case};
use crate::sim::Simulation;
use anyhow::Result;
use std::path::Path;

/// Cp against Z_f and against Z_c at one time, with the generalised-Wagner distribution for
/// the current speed while its wetted half-width is below the knuckles, and for a
/// constant-speed wedge the exact similarity solution's peak where it is tabulated.
pub(super) fn cp_plots(
    case: &Case,
    t: f64,
    rows: &[CpRow],
    z_d: f64,
    v: f64,
    dir: &Path,
) -> Result<()> {
    let spec = case.body.as_ref().expect("a body case");
    let tag = time_tag(t);
    let theory = (spec.shape == BodyShape::Wedge && z_d > 0.0 && v > 0.0)
        .then(|| WedgeEntry::new(spec.deadrise_deg, v, case.fluid.rho0))
        .filter(|w| w.c_over_vt_wagner() * z_d < 0.5 * spec.breadth);
    for (axis, label, shift) in [
        ("Zf", "Z_f = z / z_D  (–)", 0.0),
        ("Zc", "Z_c = (z − z_keel) / z_D  (–)", 1.0),
    ] {
        let mut plot = Plot {
            title: format!(
                "{}: Cp at t = {t} s (z_D = {:.3} m, V = {v:.2} m/s, dx = {} m)",
                case.name, z_d, case.numerics.dx
            ),
            x_label: "Cp = (p − P0) / (½ ρ0 V²)  (–)".into(),
            y_label: label.into(),
            series: vec![Series::new(
                "rheosph",
                rows.iter()
                    .map(|r| (r.cp, if axis == "Zf" { r.zf } else { r.zc }))
                    .collect(),
                Style::Markers,
            )],
        };
        if let Some(w) = &theory {
            let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
                (0..=200)
                    .map(|j| 0.995 * j as f64 / 200.0)
                    .map(|s| (f(s), w.z_over_vt(s) + shift))
                    .collect()
            };
            plot.series.push(Series::new(
                "generalised Wagner (constant V)",
                curve(&|s| w.cp_gen_wagner(s).max(0.0)),
                Style::Line,
            ));
            if let Some((cp, z)) = (spec.motion == BodyMotion::Prescribed)
                .then(|| similarity_peak(spec.deadrise_deg))
                .flatten()
            {
                plot.series.push(Series::new(
                    "exact peak (similarity solution, Zhao & Faltinsen 1993)",
                    vec![(cp, z + shift)],
                    Style::Markers,
                ));
            }
        }
        plot.write_png(&dir.join(format!("cp_{tag}_{axis}.png")))?;
    }
    Ok(())
}

/// the paper's Fig. 14: the pressure field and free surface around the body at time `t`.
pub(super) fn write_field(sim: &Simulation, t: f64, dir: &Path) -> Result<()> {
    let Some(b) = &sim.body else {
        return Ok(());
    };
    let spec = sim.case.body.as_ref().expect("a body case");
    let half = spec.breadth.max(0.2);
    let (xc, zs) = (b.pos.x, b.free_surface);
    let extent = (
        xc - 1.5 * half,
        xc + 1.5 * half,
        zs - 1.2 * half,
        zs + 0.6 * half,
    );
    let (mut pts, mut vals) = (Vec::new(), Vec::new());
    for (x, p) in sim.fluid.pos.iter().zip(&sim.fluid.pressures(&sim.eos)) {
        if x.x >= extent.0 && x.x <= extent.1 && x.y >= extent.2 && x.y <= extent.3 {
            pts.push((x.x, x.y));
            vals.push(*p);
        }
    }
    let outline: Vec<(f64, f64)> = (0..b.local.len())
        .map(|k| b.wall_pos(k))
        .map(|x| (x.x, x.y))
        .collect();
    super::plot::particle_field_png(
        &dir.join(format!("field_{}.png", time_tag(t))),
        sim.case.numerics.dx,
        &format!(
            "{}: pressure and free surface at t = {:.4} s",
            sim.case.name, sim.t
        ),
        "p (Pa)",
        &pts,
        &vals,
        &outline,
        extent,
    )
}

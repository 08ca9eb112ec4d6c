//! The dam-break probe (method.md §9): the surge front at every output time, compared at
//! the end with the reference tables of `dambreak.reference` (`front.csv`, `front.png`),
//! and for a yield-stress fluid the final surface against the static profile
//! (`dambreak_rest.csv`, `dambreak_rest.png`).

use super::plot::{Plot, Series, Style};
use super::probe::Probe;
use super::{FrontRow, RestRow, Summary, csv_text, fill_front_speed, write_atomic};
use crate::analysis::front::{FrontError, front_error, to_martin_moyce};
use crate::case::Case;
use crate::reference::Table;
use crate::sim::{FluidFigures, Simulation};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The front rows taken so far (none without `[dambreak]`) and, once finished, the errors
/// against each reference table.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct FrontProbe {
    /// `front.csv` rows.
    pub rows: Vec<FrontRow>,
    /// Front errors against each reference file, filled by [`Probe::finish`].
    #[serde(skip)]
    pub errors: Vec<(String, Option<FrontError>)>,
}

impl FrontProbe {
    /// The probe of `sim`'s case, with the row of the start.
    pub fn new(sim: &Simulation) -> Self {
        Self {
            rows: front_row(sim).into_iter().collect(),
            errors: Vec::new(),
        }
    }
}

impl Probe for FrontProbe {
    /// The front is found among all the particles' x.
    fn row_needs_fluid(&self) -> bool {
        true
    }
    fn row(&mut self, sim: &Simulation, _figures: &FluidFigures) {
        self.rows.extend(front_row(sim));
    }

    fn finish(&mut self, sim: &Simulation, dir: &Path, summary: &mut Summary) -> Result<()> {
        let case = &sim.case;
        let Some(db) = &case.dambreak else {
            return Ok(());
        };
        fill_front_speed(&mut self.rows, db.speed_window);
        write_atomic(&dir.join("front.csv"), &csv_text(&self.rows)?)?;
        self.errors = front_analysis(case, db, &self.rows, dir)?;
        let first = self.errors.first().and_then(|e| e.1);
        summary.front_max_rel_error = first.map(|e| e.max_rel);
        summary.front_rms_rel_error = first.map(|e| e.rms_rel);
        summary.front_final_speed = self.rows.last().map(|r| r.v_star);
        summary.front_final_x_star = self.rows.last().map(|r| r.x_star);
        if case.rheology.model.has_yield_stress() && case.rheology.tau_y.unwrap_or(0.0) > 0.0 {
            let (rms, max, rms_front) = rest_profile(sim, db, dir)?;
            summary.rest_profile_rms = Some(rms);
            summary.rest_profile_max = Some(max);
            summary.rest_profile_rms_front = Some(rms_front);
        }
        Ok(())
    }
}

/// The front row of the current state (method.md §9 variables), for a dam-break case.
fn front_row(sim: &Simulation) -> Option<FrontRow> {
    let db = sim.case.dambreak.as_ref()?;
    let x = sim.front_x();
    let g = sim.case.gravity_magnitude();
    Some(FrontRow {
        t: sim.t,
        x_front: x,
        t_star: sim.t * (g / db.h0).sqrt(),
        x_star: (x - db.l0) / db.h0,
        v_star: 0.0,
    })
}

/// The final free surface of a yield-stress slump against the static profile of a
/// Bingham layer on a horizontal bed, ρ g h dh/dx = −τ_y, i.e. h² = 2 τ_y (x_f − x)/(ρ g)
/// (Liu & Mei 1989, J. Fluid Mech. 207:505; Coussot 1997, *Mudflow rheology and
/// dynamics*, ch. 5), with x_f the SPH front. Writes `dambreak_rest.csv` and
/// `dambreak_rest.png`; returns the RMS and max of |h_sph − h_static|/H0 over the deposit
/// and the RMS within H0/2 of the front. The static profile is the steepest a yield stress
/// holds; an inertial collapse may stop flatter, so the near-front figure is the test.
fn rest_profile(
    sim: &Simulation,
    db: &crate::case::DamBreak,
    dir: &Path,
) -> Result<(f64, f64, f64)> {
    let case = &sim.case;
    let dx = case.numerics.dx;
    let x_f = sim.front_x();
    let tau_y = case.rheology.tau_y.unwrap_or(0.0);
    let rho_g = case.fluid.rho0 * case.gravity_magnitude();
    let nb = (x_f / dx).ceil().max(1.0) as usize;
    let mut top = vec![f64::NEG_INFINITY; nb];
    for p in &sim.fluid.pos {
        let b = (p.x / dx).floor();
        if b >= 0.0 && (b as usize) < nb {
            top[b as usize] = top[b as usize].max(p.y);
        }
    }
    let rows: Vec<RestRow> = top
        .iter()
        .enumerate()
        .filter(|(_, h)| h.is_finite())
        .map(|(b, &h)| {
            let x = (b as f64 + 0.5) * dx;
            RestRow {
                x,
                h_sph: h + 0.5 * dx,
                h_static: (2.0 * tau_y * (x_f - x).max(0.0) / rho_g).sqrt(),
            }
        })
        .collect();
    write_atomic(&dir.join("dambreak_rest.csv"), &csv_text(&rows)?)?;
    let n = rows.len().max(1) as f64;
    let d: Vec<f64> = rows
        .iter()
        .map(|r| (r.h_sph - r.h_static).abs() / db.h0)
        .collect();
    let rms = (d.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    let max = d.iter().copied().fold(0.0, f64::max);
    let near: Vec<f64> = rows
        .iter()
        .zip(&d)
        .filter(|(r, _)| x_f - r.x <= 0.5 * db.h0)
        .map(|(_, e)| e * e)
        .collect();
    let rms_front = (near.iter().sum::<f64>() / near.len().max(1) as f64).sqrt();
    Plot {
        title: format!("{}: final surface at t = {:.3} s", case.name, sim.t),
        x_label: "x, distance from the back wall (m)".into(),
        y_label: "surface height h (m)".into(),
        series: vec![
            Series::new(
                "rheosph",
                rows.iter().map(|r| (r.x, r.h_sph)).collect(),
                Style::Markers,
            ),
            Series::new(
                "static yield-stress profile h² = 2 τ_y (x_f − x)/(ρ g)",
                rows.iter().map(|r| (r.x, r.h_static)).collect(),
                Style::Line,
            ),
        ],
    }
    .write_png(&dir.join("dambreak_rest.png"))?;
    Ok((rms, max, rms_front))
}

/// The front against each reference table (method.md §9), with `front.png`.
fn front_analysis(
    case: &Case,
    db: &crate::case::DamBreak,
    front: &[FrontRow],
    dir: &Path,
) -> Result<Vec<(String, Option<FrontError>)>> {
    if db.reference.is_empty() {
        // No data to compare with: the method.md §9 variables.
        Plot {
            title: format!("{}: surge front (dx = {} m)", case.name, case.numerics.dx),
            x_label: "T* = t sqrt(g/H0)  (–)".into(),
            y_label: "X* = (x_front − L0)/H0  (–)".into(),
            series: vec![Series::new(
                "rheosph",
                front.iter().map(|r| (r.t_star, r.x_star)).collect(),
                Style::Line,
            )],
        }
        .write_png(&dir.join("front.png"))?;
        return Ok(Vec::new());
    }
    let g = case.gravity_magnitude();
    let samples: Vec<(f64, f64)> = front.iter().map(|r| (r.t, r.x_front)).collect();
    let mm = to_martin_moyce(&samples, db.l0, db.h0, g);
    let mut plot = Plot {
        title: format!("{}: surge front (dx = {} m)", case.name, case.numerics.dx),
        x_label: "T = t sqrt(g H0) / L0  (–)".into(),
        y_label: "Z = x_front / L0  (–)".into(),
        series: vec![Series::new("rheosph", mm.clone(), Style::Line)],
    };
    let mut errors = Vec::new();
    for (k, file) in db.reference.iter().enumerate() {
        let table = Table::load(file)?;
        let pts: Vec<(f64, f64)> = table
            .column("T")?
            .into_iter()
            .zip(table.column("Z")?)
            .collect();
        errors.push((file.clone(), front_error(&mm, &pts)));
        // Draw the reference only a little past the simulated time, so the plot stays readable.
        let t_max = mm.last().map_or(f64::INFINITY, |p| p.0);
        let pts: Vec<(f64, f64)> = pts.into_iter().filter(|p| p.0 <= 1.15 * t_max).collect();
        plot.series.push(Series::new(
            file.trim_end_matches(".csv"),
            pts,
            if k == 0 {
                Style::Markers
            } else {
                Style::Crosses
            },
        ));
    }
    plot.write_png(&dir.join("front.png"))?;
    Ok(errors)
}

//! Outputs of a 3D run with a rigid body (method.md §6, (6.7)–(6.8)): `body.csv` with the
//! three components of the force on the whole body, the force on the measuring section
//! and the moment; at each `body.cp_times`, the Cp along the section line at mid-length
//! (`cp_t<time>.csv` and its plots, as in 2D) and the pressure on the whole surface
//! (`surface_t<time>.vtu`); the force and velocity plots against the drop test; the body
//! figures of `summary.json`.

use super::body::BodySummary;
use super::body::{CpRow, References, contact, cp_times, peak_of, time_tag};
use super::body_plots::cp_plots;
use super::plot::{Plot, Series, Style};
use super::probe::{Need, Probe, is_due};
use super::{Summary, csv_text, write_atomic};
use crate::analysis::signal::{centred_moving_average, noise_rms};
use crate::body::Body;
use crate::case::BodyShape;
use crate::sim::{FluidFigures, Simulation};
use crate::space::D3;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One row of a 3D `body.csv`: loads on the whole body (doubled from the simulated half
/// on a symmetry plane), by `body.force_method` unless the column says which.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SolidBodyRow {
    /// Time from the start of the simulation (s).
    pub t: f64,
    /// Reference point x (m).
    pub x: f64,
    /// Reference point y, the body's mid-length (m).
    pub y: f64,
    /// Reference point z (m).
    pub z: f64,
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Velocity z (m/s, negative downward).
    pub vz: f64,
    /// Fluid force on the body, x (N).
    pub fx: f64,
    /// Fluid force on the body, y (N).
    pub fy: f64,
    /// Fluid force on the body, z (N).
    pub fz: f64,
    /// fz averaged over `body.filter_window` centred on t (N), filled at the end.
    pub fz_filtered: f64,
    /// (6.8) vertical force on the measuring section, `body.section_length` about the
    /// mid-length (N).
    pub fz_section: f64,
    /// fz_section averaged over `body.filter_window` (N), filled at the end.
    pub fz_section_filtered: f64,
    /// (6.3) pressure force on the body, z (N).
    pub fz_pressure: f64,
    /// (6.4) interaction force on the body, z (N).
    pub fz_interaction: f64,
    /// (6.8) by the pressure force (N).
    pub fz_section_pressure: f64,
    /// (6.8) by the interaction force (N).
    pub fz_section_interaction: f64,
    /// (6.7) moment about the reference point, x (N m).
    pub mx: f64,
    /// (6.7) moment, y (N m).
    pub my: f64,
    /// (6.7) moment, z (N m).
    pub mz: f64,
    /// Keel depth below the undisturbed free surface z_D (m; negative before impact).
    pub penetration: f64,
    /// Fluid particles inside the body (should stay 0).
    pub fluid_inside: usize,
}

/// What a 3D run with a body collects while it runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SolidBodyProbe {
    /// `body.csv` rows.
    pub rows: Vec<SolidBodyRow>,
    cp_times: Vec<f64>,
    next_cp: usize,
    /// (time, largest Cp on the section line, its Z_f) of every Cp file.
    cp_max: Vec<(f64, f64, f64)>,
}

impl SolidBodyProbe {
    /// The probe of a 3D case with a body.
    pub fn new(case: &crate::case::Case) -> Option<Self> {
        Some(Self {
            rows: Vec::new(),
            cp_times: cp_times(case)?,
            next_cp: 0,
            cp_max: Vec::new(),
        })
    }

    /// The surface pressure at time `t` and, for a body entering the water (downward speed
    /// and depth positive, so that Cp and Z_f are defined), the Cp along the section line.
    fn write_cp(&mut self, sim: &Simulation<D3>, b: &Body<D3>, t: f64, dir: &Path) -> Result<()> {
        let z_d = b.penetration();
        let v = -b.vel.z;
        let (p0, rho0) = (sim.case.fluid.p0, sim.case.fluid.rho0);
        let q = 0.5 * rho0 * v * v;
        let tag = time_tag(t);
        let entering = v > 0.0 && z_d > 0.0;
        let cp: Vec<f64> = b
            .wall_p
            .iter()
            .map(|p| if entering { (p - p0) / q } else { f64::NAN })
            .collect();
        let points: Vec<[f64; 3]> = (0..b.local.len())
            .map(|k| b.wall_pos(k).to_array())
            .collect();
        let normals: Vec<[f64; 3]> = b.normal.iter().map(|n| n.to_array()).collect();
        super::vtk::write_surface_vtu(
            &dir.join(format!("surface_{tag}.vtu")),
            &format!("rheosph {} body surface t={}", sim.case.name, sim.t),
            &points,
            &normals,
            &[("pressure", &b.wall_p), ("Cp", &cp), ("dS", &b.ds)],
        )?;
        let stem = format!("plane_{tag}");
        super::plane::write_plane(sim, dir, &stem, super::plane::View::Body, true)?;
        if !entering {
            return Ok(());
        }
        let (keel_x, keel_z) = (b.pos.x + keel_offset_x(b), b.free_surface - z_d);
        let mut rows = Vec::new();
        for k in b.section_line() {
            if b.samples[k] == 0 {
                continue;
            }
            let x = b.wall_pos(k);
            let z = x.z - b.free_surface;
            rows.push(CpRow {
                x: x.x - keel_x,
                z,
                zf: z / z_d,
                zc: (x.z - keel_z) / z_d,
                p: b.wall_p[k],
                cp: (b.wall_p[k] - p0) / q,
            });
        }
        write_atomic(&dir.join(format!("cp_{tag}.csv")), &csv_text(&rows)?)?;
        let best = rows.iter().max_by(|a, b| a.cp.total_cmp(&b.cp));
        self.cp_max
            .push(best.map_or((sim.t, f64::NAN, f64::NAN), |r| (sim.t, r.cp, r.zf)));
        if rows.is_empty() {
            return Ok(());
        }
        cp_plots(&sim.case, t, &rows, z_d, v, dir)
    }

    /// Writes `body.csv` and the plots, and returns the summary figures.
    fn summarise(&mut self, sim: &Simulation<D3>, dir: &Path) -> Result<BodySummary> {
        let spec = sim.case.body.as_ref().expect("a body case");
        let col =
            |f: &dyn Fn(&SolidBodyRow) -> f64| -> Vec<f64> { self.rows.iter().map(f).collect() };
        let t = col(&|r| r.t);
        let fz = col(&|r| r.fz);
        let fs = col(&|r| r.fz_section);
        let (whole_f, section_f) = (
            centred_moving_average(&t, &fz, spec.filter_window),
            centred_moving_average(&t, &fs, spec.filter_window),
        );
        for ((r, a), b) in self.rows.iter_mut().zip(whole_f).zip(section_f) {
            (r.fz_filtered, r.fz_section_filtered) = (a, b);
        }
        write_atomic(&dir.join("body.csv"), &csv_text(&self.rows)?)?;
        let col =
            |f: &dyn Fn(&SolidBodyRow) -> f64| -> Vec<f64> { self.rows.iter().map(f).collect() };
        let mut s = BodySummary {
            cp_max: self.cp_max.clone(),
            ..Default::default()
        };
        let vz = col(&|r| r.vz);
        if let Some((t0, v0)) = contact(&t, &col(&|r| r.penetration), &vz) {
            s.impact_time = Some(t0);
            s.impact_speed = Some(v0);
        }
        (s.peak_fz, s.peak_fz_time) = peak_of(&t, &fz);
        (s.peak_fz_filtered, s.peak_fz_filtered_time) = peak_of(&t, &col(&|r| r.fz_filtered));
        s.peak_fz_section = peak_of(&t, &fs).0;
        let (psf, psf_t) = peak_of(&t, &col(&|r| r.fz_section_filtered));
        (s.peak_fz_section_filtered, s.peak_fz_section_filtered_time) = (Some(psf), Some(psf_t));
        // The measured peak is the section's on an extruded body, the whole body's on a mesh.
        let (peak, peak_t) = if spec.shape == BodyShape::Mesh {
            (s.peak_fz_filtered, s.peak_fz_filtered_time)
        } else {
            (psf, psf_t)
        };
        s.fz_noise_rms_over_peak = s
            .impact_time
            .and_then(|t0| noise_rms(&t, &fz, spec.noise_window, t0, s.peak_fz));
        let fx_max = self.rows.iter().fold(0.0f64, |m, r| m.max(r.fx.abs()));
        s.max_abs_fx_over_peak_fz = if s.peak_fz > 0.0 {
            fx_max / s.peak_fz
        } else {
            0.0
        };
        s.impulse_z = t
            .windows(2)
            .zip(fz.windows(2))
            .map(|(t, f)| 0.5 * (f[0] + f[1]) * (t[1] - t[0]))
            .sum();
        s.final_speed = vz.last().map_or(0.0, |v| -v);
        s.max_fluid_inside = self.rows.iter().map(|r| r.fluid_inside).max().unwrap_or(0);
        let refs = References::load(spec, sim.gravity_magnitude())?;
        if let Some(t0) = s.impact_time {
            (s.peak_time_error, s.peak_force_error) = refs.peak_errors(t0, peak_t, peak).unzip();
            let speed: Vec<f64> = vz.iter().map(|v| -v).collect();
            s.velocity_max_error_20ms = refs.speed_error_20ms(&t, &speed, t0);
        }
        self.plots(sim, &s, &refs, dir)?;
        Ok(s)
    }

    fn plots(
        &self,
        sim: &Simulation<D3>,
        s: &BodySummary,
        refs: &References,
        dir: &Path,
    ) -> Result<()> {
        let case = &sim.case;
        let spec = case.body.as_ref().expect("a body case");
        let (name, dx, section) = (&case.name, case.numerics.dx, spec.section_length);
        let t0 = s.impact_time.unwrap_or(0.0);
        let pts =
            |f: &dyn Fn(&SolidBodyRow) -> f64| self.rows.iter().map(|r| (r.t, f(r))).collect();
        let average = format!("{} ms moving average", 1e3 * spec.filter_window);
        let series = match spec.length {
            // A mesh body: the whole body's force, as an accelerometer drop measures it.
            None if spec.shape == BodyShape::Mesh => vec![
                Series::new("rheosph, whole body", pts(&|r| r.fz), Style::Line),
                Series::new(
                    format!("rheosph, whole body, {average}"),
                    pts(&|r| r.fz_filtered),
                    Style::Line,
                ),
            ],
            length => vec![
                Series::new(
                    format!("rheosph, the {section} m section at mid-length (6.8)"),
                    pts(&|r| r.fz_section),
                    Style::Line,
                ),
                Series::new(
                    format!("rheosph, the section, {average}"),
                    pts(&|r| r.fz_section_filtered),
                    Style::Line,
                ),
                Series::new(
                    format!("rheosph, whole body × {section} m / body length, {average}"),
                    pts(&|r| r.fz_filtered * section / length.unwrap_or(1.0)),
                    Style::Line,
                ),
            ],
        };
        let mut fz = Plot {
            title: format!("{name}: vertical force, 3D (dx = {dx} m)"),
            x_label: "t, from the start of the simulation (s)".into(),
            y_label: "F_z (N)".into(),
            series,
        };
        if let Some((t, f)) = &refs.force {
            let label = refs.force_label.clone().unwrap_or_else(|| {
                "experiment, Zhao et al. 1996, the 0.2 m section (eye-digitised ±250 N)".into()
            });
            // The measurements over the simulated time only.
            let end = self.rows.last().map_or(f64::INFINITY, |r| r.t);
            fz.series.push(Series::new(
                label,
                t.iter()
                    .map(|t| t + t0)
                    .zip(f.iter().copied())
                    .filter(|(t, _)| *t <= end)
                    .collect(),
                Style::Markers,
            ));
        }
        fz.write_png(&dir.join("force_vertical.png"))?;
        let mut vz = Plot {
            title: format!("{name}: downward velocity, 3D (dx = {dx} m)"),
            x_label: "t, from the start of the simulation (s)".into(),
            y_label: "−v_z (m/s)".into(),
            series: vec![Series::new("rheosph", pts(&|r| -r.vz), Style::Line)],
        };
        vz.series.extend(refs.velocity_series(t0));
        vz.write_png(&dir.join("velocity_vertical.png"))
    }
}

/// The keel's x relative to the reference point (m): the section's lowest vertex.
fn keel_offset_x(b: &Body<D3>) -> f64 {
    b.section
        .iter()
        .min_by(|a, c| a.y.total_cmp(&c.y))
        .map_or(0.0, |v| v.x)
}

impl Probe<D3> for SolidBodyProbe {
    fn next_time(&self) -> Option<f64> {
        self.cp_times.get(self.next_cp).copied()
    }
    /// `body.csv` rows exactly `time.output_every` apart.
    fn lands_on_output_times(&self) -> bool {
        true
    }
    /// A Cp file reads only the body's wall pressures.
    fn need(&self, t: f64, slack: f64) -> Need {
        match self.cp_times.get(self.next_cp) {
            Some(&ct) if is_due(ct, t, slack) => Need::Points,
            _ => Need::Nothing,
        }
    }
    fn sample(&mut self, sim: &Simulation<D3>, dir: &Path, slack: f64) -> Result<()> {
        let Some(b) = &sim.body else {
            return Ok(());
        };
        while let Some(&t) = self.cp_times.get(self.next_cp) {
            if sim.t < t - slack {
                break;
            }
            self.write_cp(sim, b, t, dir)?;
            self.next_cp += 1;
        }
        Ok(())
    }
    fn row(&mut self, sim: &Simulation<D3>, figures: &FluidFigures) {
        let Some(b) = &sim.body else {
            return;
        };
        use crate::case::ForceMethod::{Interaction, Pressure};
        let spec = sim.case.body.as_ref().expect("a body case");
        let (method, len) = (spec.force_method, spec.section_length);
        let f = b.whole_force(method);
        let m = b.moment(method);
        self.rows.push(SolidBodyRow {
            t: sim.t,
            x: b.pos.x,
            y: b.pos.y,
            z: b.pos.z,
            vx: b.vel.x,
            vy: b.vel.y,
            vz: b.vel.z,
            fx: f.x,
            fy: f.y,
            fz: f.z,
            fz_filtered: f.z,
            fz_section: b.section_force(method, len).z,
            fz_section_filtered: 0.0,
            fz_pressure: b.whole_force(Pressure).z,
            fz_interaction: b.whole_force(Interaction).z,
            fz_section_pressure: b.section_force(Pressure, len).z,
            fz_section_interaction: b.section_force(Interaction, len).z,
            mx: m.x,
            my: m.y,
            mz: m.z,
            penetration: b.penetration(),
            fluid_inside: figures.fluid_inside,
        });
    }
    fn finish(&mut self, sim: &Simulation<D3>, dir: &Path, summary: &mut Summary) -> Result<()> {
        summary.body = Some(self.summarise(sim, dir)?);
        Ok(())
    }
}

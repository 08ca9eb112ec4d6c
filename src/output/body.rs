//! Outputs of a run with a rigid body (method.md §6, §9, §10.2): `body.csv`, the
//! `cp_t<time>.csv` pressure coefficients, the pressure-field picture, the force, velocity
//! and Cp plots with the experiment and the analytic references, and the body figures of
//! `summary.json`.

use super::body_plots::{cp_plots, write_field};
pub(super) use super::body_references::References;
pub use super::body_summary::BodySummary;
use super::plot::{Plot, Series, Style};
use super::probe::{Need, Probe, is_due};
use super::{Summary, csv_text, write_atomic};
use crate::analysis::signal::{centred_moving_average, noise_rms, noise_rms_until};
use crate::analysis::wedge::{WedgeEntry, pooled_peak, similarity_peak, speed_under_force};
use crate::case::{BodyMotion, BodyShape, Case};
use crate::sim::{FluidFigures, Simulation};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One row of `body.csv`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BodyRow {
    /// Time from the start of the simulation (s).
    pub t: f64,
    /// Reference point x (the wedge's keel) (m).
    pub x: f64,
    /// Reference point z (m).
    pub z: f64,
    /// Horizontal velocity (m/s).
    pub vx: f64,
    /// Vertical velocity (m/s, negative downward).
    pub vz: f64,
    /// Horizontal fluid force by `body.force_method` (N per metre of length).
    pub fx: f64,
    /// Vertical fluid force by `body.force_method` (N/m).
    pub fz: f64,
    /// fz × `body.section_length` (N), as the drop test measured it.
    pub fz_section: f64,
    /// fz averaged over `body.filter_window` centred on t (N/m), filled at the end.
    pub fz_filtered: f64,
    /// method.md §6 pressure force, horizontal (N/m).
    pub fx_pressure: f64,
    /// method.md §6 pressure force, vertical (N/m).
    pub fz_pressure: f64,
    /// Reaction to the fluid–body forces (repulsion, dummy pairs), horizontal (N/m).
    pub fx_interaction: f64,
    /// Reaction to the fluid–body forces (repulsion, dummy pairs), vertical (N/m).
    pub fz_interaction: f64,
    /// Keel depth below the undisturbed free surface z_D (m; negative before impact).
    pub penetration: f64,
    /// Fluid particles inside the body (should stay 0).
    pub fluid_inside: usize,
}

/// One row of `cp_t<time>.csv`: a wetted body wall particle (method.md §9).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CpRow {
    /// Horizontal distance from the keel (m).
    pub x: f64,
    /// Height above the undisturbed free surface (m).
    pub z: f64,
    /// Z_f = z / z_D (–).
    #[serde(rename = "Zf")]
    pub zf: f64,
    /// Z_c = (z − z_k)/z_D (–).
    #[serde(rename = "Zc")]
    pub zc: f64,
    /// Wall pressure p_M (Pa).
    pub p: f64,
    /// C_p = (p − P0)/(½ ρ0 V_w²) (–).
    #[serde(rename = "Cp")]
    pub cp: f64,
}

/// What a run with a body collects while it runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BodyProbe {
    /// `body.csv` rows.
    pub rows: Vec<BodyRow>,
    cp_times: Vec<f64>,
    next_cp: usize,
    field_time: Option<f64>,
    /// (time, the (z/(V t), Cp) of each wetted wall particle) of every Cp file.
    profiles: Vec<(f64, Vec<[f64; 2]>)>,
}

impl Probe for BodyProbe {
    fn next_time(&self) -> Option<f64> {
        self.next_cp_or_field_time()
    }
    /// `body.csv` rows exactly `time.output_every` apart.
    fn lands_on_output_times(&self) -> bool {
        true
    }
    /// The field picture reads the fluid, a Cp file only the body's wall pressures.
    fn need(&self, t: f64, slack: f64) -> Need {
        if self.field_time.is_some_and(|ft| is_due(ft, t, slack)) {
            Need::Fluid
        } else if self
            .cp_times
            .get(self.next_cp)
            .is_some_and(|&ct| is_due(ct, t, slack))
        {
            Need::Points
        } else {
            Need::Nothing
        }
    }
    fn sample(&mut self, sim: &Simulation, dir: &Path, slack: f64) -> Result<()> {
        self.sample_due(sim, dir, slack)
    }
    fn row(&mut self, sim: &Simulation, figures: &FluidFigures) {
        self.body_row(sim, figures)
    }
    fn finish(&mut self, sim: &Simulation, dir: &Path, summary: &mut Summary) -> Result<()> {
        summary.body = Some(self.summarise(sim, dir)?);
        Ok(())
    }
}

/// The body's `cp_times` up to `t_end`, sorted, each once (none without a body).
pub(super) fn cp_times(case: &Case) -> Option<Vec<f64>> {
    let mut t: Vec<f64> = case.body.as_ref()?.cp_times.clone();
    t.retain(|&t| t <= case.time.t_end);
    t.sort_by(f64::total_cmp);
    t.dedup();
    Some(t)
}

/// A time as it appears in file names: `0.0223` → `t0.0223`.
pub fn time_tag(t: f64) -> String {
    let s = format!("{t:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("t{s}")
}

impl BodyProbe {
    /// The probe of a case with a body.
    pub fn new(case: &Case) -> Option<Self> {
        let b = case.body.as_ref()?;
        Some(Self {
            rows: Vec::new(),
            cp_times: cp_times(case)?,
            next_cp: 0,
            field_time: b.field_time.filter(|&t| t <= case.time.t_end),
            profiles: Vec::new(),
        })
    }

    /// The next time the loop must land on exactly (a Cp or field time).
    fn next_cp_or_field_time(&self) -> Option<f64> {
        let cp = self.cp_times.get(self.next_cp).copied();
        match (cp, self.field_time) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// A `body.csv` row of the current state.
    fn body_row(&mut self, sim: &Simulation, figures: &FluidFigures) {
        let Some(b) = &sim.body else {
            return;
        };
        let f = b.force();
        let section = sim.case.body.as_ref().map_or(1.0, |s| s.section_length);
        self.rows.push(BodyRow {
            t: sim.t,
            x: b.pos.x,
            z: b.pos.y,
            vx: b.vel.x,
            vz: b.vel.y,
            fx: f.x,
            fz: f.y,
            fz_section: f.y * section,
            fz_filtered: f.y,
            fx_pressure: b.force_pressure.x,
            fz_pressure: b.force_pressure.y,
            fx_interaction: b.force_interaction.x,
            fz_interaction: b.force_interaction.y,
            penetration: b.penetration(),
            fluid_inside: figures.fluid_inside,
        });
    }

    /// Writes the Cp file or the field picture due at the current time.
    fn sample_due(&mut self, sim: &Simulation, dir: &Path, slack: f64) -> Result<()> {
        while let Some(&t) = self.cp_times.get(self.next_cp) {
            if sim.t < t - slack {
                break;
            }
            self.write_cp(sim, t, dir)?;
            self.next_cp += 1;
        }
        if let Some(t) = self.field_time
            && sim.t >= t - slack
        {
            write_field(sim, t, dir)?;
            self.field_time = None;
        }
        Ok(())
    }

    fn write_cp(&mut self, sim: &Simulation, t: f64, dir: &Path) -> Result<()> {
        let Some(b) = &sim.body else {
            return Ok(());
        };
        let (zs, keel) = (b.free_surface, b.keel());
        let z_d = b.penetration();
        let v = -b.vel.y;
        let (p0, rho0) = (sim.case.fluid.p0, sim.case.fluid.rho0);
        let q = 0.5 * rho0 * v * v;
        let mut rows = Vec::new();
        for k in 0..b.local.len() {
            if b.samples[k] == 0 {
                continue;
            }
            let x = b.wall_pos(k);
            let z = x.y - zs;
            rows.push(CpRow {
                x: x.x - keel.x,
                z,
                zf: z / z_d,
                zc: (x.y - keel.y) / z_d,
                p: b.wall_p[k],
                // No C_p for a body at rest (no ½ ρ0 V² to scale by): NaN.
                cp: if q > 0.0 {
                    (b.wall_p[k] - p0) / q
                } else {
                    f64::NAN
                },
            });
        }
        write_atomic(
            &dir.join(format!("cp_{}.csv", time_tag(t))),
            &csv_text(&rows)?,
        )?;
        let profile = rows.iter().map(|r| [r.zf, r.cp]).collect();
        self.profiles.push((sim.t, profile));
        if rows.iter().any(|r| r.cp.is_finite()) {
            cp_plots(&sim.case, t, &rows, z_d, v, dir)?;
        }
        Ok(())
    }

    /// Writes `body.csv` and the plots, and returns the summary figures.
    fn summarise(&mut self, sim: &Simulation, dir: &Path) -> Result<BodySummary> {
        let case = &sim.case;
        let spec = case.body.as_ref().expect("a body case");
        let t: Vec<f64> = self.rows.iter().map(|r| r.t).collect();
        let fz: Vec<f64> = self.rows.iter().map(|r| r.fz).collect();
        let filtered = centred_moving_average(&t, &fz, spec.filter_window);
        for (r, f) in self.rows.iter_mut().zip(filtered) {
            r.fz_filtered = f;
        }
        write_atomic(&dir.join("body.csv"), &csv_text(&self.rows)?)?;
        let section = spec.section_length;
        let rows = &self.rows;
        let mut s = BodySummary {
            cp_max: self.profiles.iter().map(largest_cp).collect(),
            ..Default::default()
        };
        let zd: Vec<f64> = rows.iter().map(|r| r.penetration).collect();
        let vz: Vec<f64> = rows.iter().map(|r| r.vz).collect();
        if let Some((t, v)) = contact(&t, &zd, &vz) {
            s.impact_time = Some(t);
            s.impact_speed = Some(v);
        }
        let fx_max = rows.iter().fold(0.0f64, |m, r| m.max(r.fx.abs()));
        let (peak, peak_t) = peak_of(&t, &fz);
        s.peak_fz = peak;
        s.peak_fz_time = peak_t;
        let filtered: Vec<f64> = rows.iter().map(|r| r.fz_filtered).collect();
        let (peak_f, peak_ft) = peak_of(&t, &filtered);
        s.peak_fz_filtered = peak_f;
        s.peak_fz_filtered_time = peak_ft;
        s.peak_fz_section = peak * section;
        s.fz_noise_rms_over_peak = s
            .impact_time
            .and_then(|t0| noise_rms(&t, &fz, spec.noise_window, t0, peak));
        let fzi: Vec<f64> = rows.iter().map(|r| r.fz_interaction).collect();
        let peak_i = fzi.iter().copied().fold(0.0, f64::max);
        s.fz_interaction_noise_rms_over_peak = s
            .impact_time
            .and_then(|t0| noise_rms(&t, &fzi, spec.noise_window, t0, peak_i));
        s.max_abs_fx_over_peak_fz = if peak > 0.0 { fx_max / peak } else { 0.0 };
        s.impulse_z = rows
            .windows(2)
            .map(|w| 0.5 * (w[0].fz + w[1].fz) * (w[1].t - w[0].t))
            .sum();
        s.final_speed = rows.last().map_or(0.0, |r| -r.vz);
        s.max_fluid_inside = rows.iter().map(|r| r.fluid_inside).max().unwrap_or(0);
        let theory = (spec.shape == BodyShape::Wedge)
            .then(|| {
                s.impact_speed
                    .map(|v| WedgeEntry::new(spec.deadrise_deg, v, case.fluid.rho0))
            })
            .flatten();
        if let Some(w) = &theory {
            s.cp_max_gen_wagner = Some(w.cp_max_gen_wagner());
        }
        if let (Some(w), Some(t0), BodyMotion::Prescribed) = (&theory, s.impact_time, spec.motion) {
            let t_k = w.knuckle_time(w.c_over_vt_wagner(), 0.5 * spec.breadth);
            if let Some((cp_x, z_x)) = similarity_peak(spec.deadrise_deg) {
                // The self-similar stage: after contact, before the knuckles wet.
                let stage = |tc: f64| tc > t0 && tc - t0 <= t_k;
                s.cp_similarity = s
                    .cp_max
                    .iter()
                    .filter(|c| stage(c.0))
                    .map(|&(tc, cp, z)| [tc, cp, z, cp / cp_x - 1.0, z - z_x])
                    .collect();
                let inside: Vec<_> = self.profiles.iter().filter(|p| stage(p.0)).collect();
                let points: Vec<[f64; 2]> =
                    inside.iter().flat_map(|p| p.1.iter().copied()).collect();
                s.cp_similarity_pooled = pooled_peak(&points, spec.similarity_bin)
                    .map(|(cp, z, _)| [cp, z, cp / cp_x - 1.0, z - z_x, inside.len() as f64]);
            }
            let span = (t0, t0 + t_k);
            let win = spec.noise_window;
            if let (Some(a), Some(b)) = (
                noise_rms_until(&t, &fz, win, span, peak),
                noise_rms_until(&t, &fzi, win, span, peak_i),
            ) {
                s.noise_before_knuckles = Some([a, b]);
            }
            let (mut num, mut den) = (0.0, 0.0);
            for r in rows {
                let tau = r.t - t0;
                if tau > 0.0 && tau <= t_k {
                    num += r.fz * tau;
                    den += tau * tau;
                }
            }
            if den > 0.0 {
                s.force_coefficient = Some(num / den / (w.rho * w.v.powi(3)));
                s.force_coefficient_theory = Some([
                    w.force_coefficient_von_karman(),
                    w.force_coefficient_gen_wagner(),
                    w.force_coefficient_wagner(),
                ]);
            }
        }
        let refs = References::load(spec, sim.gravity_magnitude())?;
        if let Some(t0) = s.impact_time {
            (s.peak_time_error, s.peak_force_error) =
                refs.peak_errors(t0, peak_ft, peak_f * section).unzip();
            let vs: Vec<f64> = rows.iter().map(|r| -r.vz).collect();
            s.velocity_max_error_20ms = refs.speed_error_20ms(&t, &vs, t0);
            if let Some((tf, vf)) = implied_speed(&refs, spec, &s, sim.gravity_magnitude()) {
                s.velocity_from_measured_force_max_error_20ms =
                    refs.speed_error_20ms(&tf, &vf, 0.0);
            }
        }
        self.plots(sim, &s, theory.as_ref(), &refs, dir)?;
        Ok(s)
    }

    fn plots(
        &self,
        sim: &Simulation,
        s: &BodySummary,
        theory: Option<&WedgeEntry>,
        refs: &References,
        dir: &Path,
    ) -> Result<()> {
        let case = &sim.case;
        let spec = case.body.as_ref().expect("a body case");
        let section = spec.section_length;
        let rows = &self.rows;
        let name = &case.name;
        let dx = case.numerics.dx;
        let t0 = s.impact_time.unwrap_or(0.0);
        let pts = |f: &dyn Fn(&BodyRow) -> f64| rows.iter().map(|r| (r.t, f(r))).collect();
        let mut fz = Plot {
            title: format!("{name}: vertical force on the {section} m section (dx = {dx} m)"),
            x_label: "t, from the start of the simulation (s)".into(),
            y_label: format!("F_z × {section} m (N)"),
            series: vec![
                Series::new(
                    "rheosph, sampled wall pressure (method.md §6)",
                    pts(&|r| r.fz_pressure * section),
                    Style::Line,
                ),
                Series::new(
                    "rheosph, interaction (reaction to the fluid–body forces)",
                    pts(&|r| r.fz_interaction * section),
                    Style::Line,
                ),
                Series::new(
                    format!(
                        "rheosph, {} force, {} ms moving average",
                        match spec.force_method {
                            crate::case::ForceMethod::Pressure => "pressure",
                            crate::case::ForceMethod::Interaction => "interaction",
                        },
                        1e3 * spec.filter_window
                    ),
                    pts(&|r| r.fz_filtered * section),
                    Style::Line,
                ),
            ],
        };
        if let Some((t, f)) = &refs.force {
            fz.series.push(Series::new(
                "experiment, Zhao et al. 1996 (eye-digitised ±250 N)",
                t.iter().map(|t| t + t0).zip(f.iter().copied()).collect(),
                Style::Markers,
            ));
        }
        if let Some((t, f)) = &refs.force_numerical {
            fz.series.push(Series::new(
                "Zhao et al. 1996 nonlinear 2-D (eye-digitised)",
                t.iter().map(|t| t + t0).zip(f.iter().copied()).collect(),
                Style::Crosses,
            ));
        }
        if let (Some(w), Some(_)) = (theory, s.impact_time) {
            let hb = 0.5 * spec.breadth;
            for (label, coef, c) in [
                (
                    "von Kármán",
                    w.force_coefficient_von_karman(),
                    w.c_over_vt_von_karman(),
                ),
                (
                    "generalised Wagner",
                    w.force_coefficient_gen_wagner(),
                    w.c_over_vt_wagner(),
                ),
                ("Wagner", w.force_coefficient_wagner(), w.c_over_vt_wagner()),
            ] {
                let tk = w.knuckle_time(c, hb);
                fz.series.push(Series::new(
                    format!("{label}, V = {:.2} m/s, until the knuckles wet", w.v),
                    vec![(t0, 0.0), (t0 + tk, w.force(coef, tk) * section)],
                    Style::Line,
                ));
            }
        }
        fz.write_png(&dir.join("force_vertical.png"))?;
        Plot {
            title: format!("{name}: horizontal force on the {section} m section (dx = {dx} m)"),
            x_label: "t, from the start of the simulation (s)".into(),
            y_label: format!("F_x × {section} m (N)"),
            series: vec![
                Series::new(
                    "rheosph, sampled wall pressure (method.md §6)",
                    pts(&|r| r.fx_pressure * section),
                    Style::Line,
                ),
                Series::new(
                    "rheosph, interaction",
                    pts(&|r| r.fx_interaction * section),
                    Style::Line,
                ),
            ],
        }
        .write_png(&dir.join("force_horizontal.png"))?;
        let mut vz = Plot {
            title: format!("{name}: downward velocity (dx = {dx} m)"),
            x_label: "t, from the start of the simulation (s)".into(),
            y_label: "−v_z (m/s)".into(),
            series: vec![Series::new("rheosph", pts(&|r| -r.vz), Style::Line)],
        };
        vz.series.extend(refs.velocity_series(t0));
        if let Some((t, v)) = implied_speed(refs, spec, s, sim.gravity_magnitude()) {
            vz.series.push(Series::new(
                format!("rigid {} kg/m body under the measured force", spec.mass),
                t.iter().map(|t| t + t0).zip(v).collect(),
                Style::Crosses,
            ));
        }
        vz.write_png(&dir.join("velocity_vertical.png"))?;
        Plot {
            title: format!("{name}: horizontal velocity (dx = {dx} m)"),
            x_label: "t, from the start of the simulation (s)".into(),
            y_label: "v_x (m/s)".into(),
            series: vec![Series::new("rheosph", pts(&|r| r.vx), Style::Line)],
        }
        .write_png(&dir.join("velocity_horizontal.png"))
    }
}

/// The largest Cp of a Cp file's profile (time, [(z/(V t), Cp)]) as (time, Cp, z/(V t)),
/// the last of equal ones; NaN where no wall particle was wet.
fn largest_cp((t, profile): &(f64, Vec<[f64; 2]>)) -> (f64, f64, f64) {
    let best = profile.iter().max_by(|a, b| a[1].total_cmp(&b[1]));
    best.map_or((*t, f64::NAN, f64::NAN), |&[z, cp]| (*t, cp, z))
}

/// The speed the measured section force alone gives a rigid body of `body.mass` entering at
/// the simulated contact speed (t from contact), when the force reference is given.
fn implied_speed(
    refs: &References,
    spec: &crate::case::BodySpec,
    s: &BodySummary,
    g: f64,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let ((t, f), v0) = (refs.force.as_ref()?, s.impact_speed?);
    let v = speed_under_force(t, f, spec.section_length, spec.mass, v0, g);
    Some((t.clone(), v))
}

/// Contact of the keel with the undisturbed surface: the first sample with z_D ≥ 0,
/// interpolated linearly from the one before, as (time (s), downward speed (m/s)).
pub(super) fn contact(t: &[f64], zd: &[f64], vz: &[f64]) -> Option<(f64, f64)> {
    let k = zd.iter().position(|&z| z >= 0.0)?;
    Some(if k == 0 {
        (t[0], -vz[0])
    } else {
        let w = -zd[k - 1] / (zd[k] - zd[k - 1]);
        (
            t[k - 1] + w * (t[k] - t[k - 1]),
            -(vz[k - 1] + w * (vz[k] - vz[k - 1])),
        )
    })
}

/// The largest positive value of `f` and its time, the first of equal ones ((0, 0) if none
/// is positive).
pub(super) fn peak_of(t: &[f64], f: &[f64]) -> (f64, f64) {
    t.iter().zip(f).fold(
        (0.0f64, 0.0),
        |a, (&t, &f)| if f > a.0 { (f, t) } else { a },
    )
}

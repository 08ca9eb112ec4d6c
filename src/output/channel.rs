//! The channel-flow probe (plane Poiseuille flow, method.md §10): velocity profiles at the
//! requested times against the exact solution, `profile.csv`, `profile.png` and the
//! summary's `channel` figures.

use super::plot::{Plot, Series, Style};
use super::probe::{Need, Probe, is_due};
use super::{ChannelSummary, ProfileRow, Summary, csv_text, write_atomic};
use crate::analysis::channel::{
    ChannelSolution, ModelProfile, ProfileBin, l2_error, plug_half_width, profile,
    unyielded_half_width,
};
use crate::case::Case;
use crate::rheology::magnitude;
use crate::sim::Simulation;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Channel-flow probe: the exact solution and the profiles taken so far.
#[derive(Serialize, Deserialize)]
pub struct ChannelProbe {
    exact: ChannelSolution,
    times: Vec<f64>,
    next: usize,
    profiles: Vec<(f64, Vec<ProfileBin>)>,
}

impl ChannelProbe {
    /// The probe of a case with `[channel]`.
    pub fn new(case: &Case) -> Result<Option<Self>> {
        let Some(ch) = &case.channel else {
            return Ok(None);
        };
        let exact = ChannelSolution::for_case(case).map_err(|e| anyhow::anyhow!(e))?;
        let mut times: Vec<f64> = ch
            .times
            .iter()
            .copied()
            .filter(|&t| t < case.time.t_end)
            .collect();
        times.push(case.time.t_end);
        times.sort_by(f64::total_cmp);
        times.dedup();
        Ok(Some(Self {
            exact,
            times,
            next: 0,
            profiles: Vec::new(),
        }))
    }
}

impl Probe for ChannelProbe {
    /// The next requested profile time, which the time loop lands on exactly.
    fn next_time(&self) -> Option<f64> {
        self.times.get(self.next).copied()
    }

    /// Takes a profile if the simulation has reached the next requested time.
    fn need(&self, t: f64, slack: f64) -> Need {
        if self.next < self.times.len() && is_due(self.times[self.next], t, slack) {
            Need::Fluid
        } else {
            Need::Nothing
        }
    }
    fn sample(&mut self, sim: &Simulation, _dir: &Path, slack: f64) -> Result<()> {
        if self.next < self.times.len() && sim.t >= self.times[self.next] - slack {
            self.profiles.push((sim.t, channel_profile(sim)));
            while self.next < self.times.len() && self.times[self.next] <= sim.t + slack {
                self.next += 1;
            }
        }
        Ok(())
    }

    /// `profile.csv`, `profile.png` and the summary's `channel`.
    fn finish(&mut self, sim: &Simulation, dir: &Path, summary: &mut Summary) -> Result<()> {
        if !self.profiles.is_empty() {
            summary.channel = Some(channel_outputs(&sim.case, self, dir)?);
        }
        Ok(())
    }
}

/// The velocity and stress profile across the channel now.
fn channel_profile(sim: &Simulation) -> Vec<ProfileBin> {
    let f = &sim.fluid;
    let y: Vec<f64> = f.pos.iter().map(|p| p.y).collect();
    let u: Vec<f64> = f.vel.iter().map(|v| v.x).collect();
    let tau: Vec<f64> = (0..f.len()).map(|i| magnitude(&f.tau_of(i))).collect();
    let tau_y = sim.case.rheology.tau_y.unwrap_or(0.0);
    profile(
        &y,
        &u,
        &tau,
        tau_y,
        sim.case.tank.height,
        sim.case.numerics.dx,
    )
}

/// The profiles against the exact solution: the files and the summary figures.
fn channel_outputs(case: &Case, probe: &ChannelProbe, dir: &Path) -> Result<ChannelSummary> {
    let ex = &probe.exact;
    let u_ref = ex.reference_speed();
    let model = ModelProfile::for_case(case);
    let mut rows = Vec::new();
    let mut plot = Plot {
        title: format!(
            "{}: velocity profiles (dx = {} m)",
            case.name, case.numerics.dx
        ),
        x_label: "u (m/s)".into(),
        y_label: "y, height above the lower plate (m)".into(),
        series: Vec::new(),
    };
    let mut l2 = Vec::new();
    let l = case.tank.height;
    for (k, (t, bins)) in probe.profiles.iter().enumerate() {
        for b in bins {
            rows.push(ProfileRow {
                t: *t,
                y: b.y,
                u_sph: b.u,
                u_exact: ex.velocity(b.y, *t),
                u_model: model.as_ref().map(|m| m.velocity(b.y)),
            });
        }
        l2.push(l2_error(bins, ex, *t, u_ref));
        let fine: Vec<(f64, f64)> = (0..=200)
            .map(|j| {
                let y = l * j as f64 / 200.0;
                (ex.velocity(y, *t), y)
            })
            .collect();
        plot.series
            .push(Series::new(format!("exact, t = {t:.4} s"), fine, Style::Line).color(k));
        if let (Some(m), true) = (&model, k + 1 == probe.profiles.len()) {
            let pts = (0..=200)
                .map(|j| {
                    let y = l * j as f64 / 200.0;
                    (m.velocity(y), y)
                })
                .collect();
            plot.series.push(
                Series::new(
                    "exact for the law as run (bilinear α, cap)",
                    pts,
                    Style::Line,
                )
                .color(7),
            );
        }
        plot.series.push(
            Series::new(
                format!("rheosph, t = {t:.4} s"),
                bins.iter().map(|b| (b.u, b.y)).collect(),
                Style::Markers,
            )
            .color(k),
        );
    }
    write_atomic(&dir.join("profile.csv"), &csv_text(&rows)?)?;
    plot.write_png(&dir.join("profile.png"))?;
    let last = probe.profiles.last().map(|p| p.1.as_slice()).unwrap_or(&[]);
    let plug_exact = ex.plug_half_width();
    let tol = case.channel.as_ref().map_or(0.01, |c| c.plug_tolerance);
    let l2_model = model.as_ref().map(|m| {
        probe
            .profiles
            .iter()
            .map(|(_, bins)| m.l2_error(bins, u_ref))
            .collect()
    });
    // The last profile's layers with the speed of an exact profile in place of the SPH one.
    let on_last_layers = |speed: &dyn Fn(f64) -> f64| -> Vec<ProfileBin> {
        last.iter()
            .map(|b| ProfileBin {
                u: speed(b.y),
                ..*b
            })
            .collect()
    };
    let model_gap = model
        .as_ref()
        .map(|m| m.l2_error(&on_last_layers(&|y| ex.velocity(y, f64::INFINITY)), u_ref));
    let plug_model = model
        .as_ref()
        .filter(|_| plug_exact.is_some())
        .map(|m| plug_half_width(&on_last_layers(&|y| m.velocity(y)), tol));
    Ok(ChannelSummary {
        times: probe.profiles.iter().map(|p| p.0).collect(),
        l2_error: l2,
        l2_error_model: l2_model,
        model_vs_exact_l2: model_gap,
        u_ref,
        plug_half_width_sph: plug_exact.map(|_| plug_half_width(last, tol)),
        unyielded_half_width_sph: plug_exact.map(|_| unyielded_half_width(last, case.numerics.dx)),
        plug_half_width_exact: plug_exact,
        plug_half_width_model: plug_model,
    })
}

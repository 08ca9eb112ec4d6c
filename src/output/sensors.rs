//! The pressure-sensor probe (method.md (9.5)): the pressure at fixed points, sampled as the
//! run goes; at the end `pressure.csv`, one `pressure_<name>.png` per sensor against the
//! measured record and its scatter band (and `pressure_<name>_impact.png`, the impact and
//! plateau windows zoomed), and the summary's `sensors`.

use super::plot::{Plot, Series, Style};
use super::probe::{Need, Probe, points_if_due, sample_due};
use super::{Summary, write_atomic};
use crate::analysis::signal::{centred_moving_average, peak};
use crate::case::{Case, ReferenceUnits, Sensors};
use crate::reference::Table;
use crate::sim::{SimSpace, Simulation};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// One sensor's figures in `summary.json`, in the scales of `sensors.scale_height`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SensorSummary {
    /// The sensor's name.
    pub name: String,
    /// Largest sampled p/(ρ0 g H) (–).
    pub peak: f64,
    /// t √(g/H) of that sample (–).
    pub t_star_of_peak: f64,
    /// The measured record's largest p/(ρ0 g H) within the simulated time, and its time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_peak: Option<(f64, f64)>,
    /// The scatter band's largest 2.5 % and 97.5 % values within the simulated time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band_peak: Option<(f64, f64)>,
    /// With `sensors.peak_window`: the largest centred moving average of p/(ρ0 g H) over
    /// that window and its t √(g/H), computed and measured (the raw peak of an impact is a
    /// spike of a few samples that sharpens as dx falls; docs/dimensions.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_averaged: Option<(f64, f64)>,
    /// The measured record's `peak_averaged`, the same average taken.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_peak_averaged: Option<(f64, f64)>,
    /// With `sensors.plateau_window`: the mean p/(ρ0 g H) over it, computed and measured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plateau: Option<f64>,
    /// The measured record's mean over the same window.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_plateau: Option<f64>,
    /// With `sensors.arrival_level`: t √(g/H) of the first sample at or above it, computed
    /// and measured (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_star_of_arrival: Option<f64>,
    /// The measured record's `t_star_of_arrival`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_t_star_of_arrival: Option<f64>,
}

/// The case's `[sensors]` (a probe keeps only its samples: a checkpoint stores no case keys,
/// the resumed run's case gives them back).
fn spec(case: &Case) -> &Sensors {
    case.sensors.as_ref().expect("a case with [sensors]")
}

/// The sensors of a case and their samples so far.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SensorProbe {
    next: f64,
    /// (t, gauge pressure at each sensor (Pa)).
    samples: Vec<(f64, Vec<f64>)>,
}

impl SensorProbe {
    /// The probe of a case with `[sensors]`.
    pub fn new(case: &Case) -> Option<Self> {
        case.sensors.as_ref()?;
        Some(Self {
            next: 0.0,
            samples: Vec::new(),
        })
    }

    fn take<S: SimSpace>(&mut self, sim: &Simulation<S>) {
        let s = spec(&sim.case);
        let p = s
            .points
            .iter()
            .map(|x| {
                let x = S::vector_from_slice(x).expect("validated sensor point");
                sim.pressure_at(x, s.min_kernel_sum)
            })
            .collect();
        self.samples.push((sim.t, p));
    }
}

impl<S: SimSpace> Probe<S> for SensorProbe {
    /// A sample after the first step at or past each multiple of `sensors.sample_every`
    /// (the time loop does not land on them: the steps are not shortened).
    fn need(&self, t: f64, slack: f64) -> Need {
        points_if_due(self.next, t, slack)
    }
    fn points(&self, case: &Case) -> Vec<S::Vector> {
        spec(case)
            .points
            .iter()
            .map(|x| S::vector_from_slice(x).expect("validated sensor point"))
            .collect()
    }
    fn sample(&mut self, sim: &Simulation<S>, _dir: &Path, slack: f64) -> Result<()> {
        if sample_due(&mut self.next, sim.t, spec(&sim.case).sample_every, slack) {
            self.take(sim);
        }
        Ok(())
    }

    /// `pressure.csv`, the plots and the summary's `sensors`.
    fn finish(&mut self, sim: &Simulation<S>, dir: &Path, summary: &mut Summary) -> Result<()> {
        let s = spec(&sim.case);
        let t_scale = (sim.gravity_magnitude() / s.scale_height).sqrt();
        let p_scale = sim.eos.rho0 * sim.gravity_magnitude() * s.scale_height;
        write_atomic(
            &dir.join("pressure.csv"),
            self.csv(&s.names, t_scale, p_scale).as_bytes(),
        )?;
        let reference = s.reference.as_deref().map(Table::load).transpose()?;
        let band = s.band.as_deref().map(Table::load).transpose()?;
        let t_end = sim.t * t_scale;
        let mut out = Vec::new();
        for (k, name) in s.names.iter().enumerate() {
            let series: Vec<(f64, f64)> = self
                .samples
                .iter()
                .map(|(t, p)| (t * t_scale, p[k] / p_scale))
                .collect();
            let measured = reference.as_ref().and_then(|r| match s.reference_units {
                ReferenceUnits::Scaled => columns(r, &format!("p{name}_over_rho_g_H"), t_end),
                ReferenceUnits::Si => {
                    si_columns(r, &format!("P{name}_Pa"), [t_scale, 1.0 / p_scale], t_end)
                }
            });
            let low = band
                .as_ref()
                .and_then(|b| columns(b, &format!("p{name}_p02p5_over_rho_g_H"), t_end));
            let high = band
                .as_ref()
                .and_then(|b| columns(b, &format!("p{name}_p97p5_over_rho_g_H"), t_end));
            let max = |v: &Option<Vec<(f64, f64)>>| v.as_deref().and_then(peak);
            let (t_peak, p_peak) = peak(&series).unwrap_or((0.0, f64::NEG_INFINITY));
            let span = s
                .impact_window
                .unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
            let averaged = |v: &[(f64, f64)]| averaged_peak(v, s.peak_window, span);
            let plateau = |v: &[(f64, f64)]| s.plateau_window.and_then(|w| mean_over(v, w));
            let arrival = |v: &[(f64, f64)]| s.arrival_level.and_then(|l| first_reaching(v, l));
            let summary = SensorSummary {
                name: name.clone(),
                peak: p_peak,
                t_star_of_peak: t_peak,
                reference_peak: max(&measured).map(|(t, p)| (p, t)),
                band_peak: max(&low).zip(max(&high)).map(|(l, h)| (l.1, h.1)),
                peak_averaged: averaged(&series),
                reference_peak_averaged: measured.as_deref().and_then(averaged),
                plateau: plateau(&series),
                reference_plateau: measured.as_deref().and_then(plateau),
                t_star_of_arrival: arrival(&series),
                reference_t_star_of_arrival: measured.as_deref().and_then(arrival),
            };
            let mut figure = plot(name, s, &series, &measured, &low, &high);
            figure.write_png(&dir.join(format!("pressure_{name}.png")))?;
            if let Some((x, y)) = impact_view(s, &summary) {
                figure.title = format!("pressure at sensor {name}: impact and plateau windows");
                figure.write_png_within(&dir.join(format!("pressure_{name}_impact.png")), x, y)?;
            }
            out.push(summary);
        }
        summary.sensors = Some(out);
        Ok(())
    }
}

impl SensorProbe {
    /// The samples as CSV: t, t √(g/H), then each sensor's p (Pa) and p/(ρ0 g H).
    fn csv(&self, names: &[String], t_scale: f64, p_scale: f64) -> String {
        let mut text = String::from("t,t_sqrt_g_over_H");
        for n in names {
            let _ = write!(text, ",p{n},p{n}_over_rho_g_H");
        }
        text.push('\n');
        for (t, p) in &self.samples {
            let _ = write!(text, "{t:.6e},{:.6e}", t * t_scale);
            for v in p {
                let _ = write!(text, ",{v:.6e},{:.6e}", v / p_scale);
            }
            text.push('\n');
        }
        text
    }
}

/// The (t √(g/H), value) pairs of column `name` of `table` up to `t_end`, if it has it.
pub(super) fn columns(table: &Table, name: &str, t_end: f64) -> Option<Vec<(f64, f64)>> {
    scaled_columns(table, "t_sqrt_g_over_H", name, [1.0, 1.0], t_end)
}

/// The pairs (t √(g/H), value) of the SI columns `t_s` and `name`, times `scale` =
/// [√(g/H), 1/(value's scale)], up to `t_end` in t √(g/H), if the table has them.
pub(super) fn si_columns(
    table: &Table,
    name: &str,
    scale: [f64; 2],
    t_end: f64,
) -> Option<Vec<(f64, f64)>> {
    scaled_columns(table, "t_s", name, scale, t_end)
}

fn scaled_columns(
    table: &Table,
    time: &str,
    name: &str,
    [ts, vs]: [f64; 2],
    t_end: f64,
) -> Option<Vec<(f64, f64)>> {
    let t = table.column(time).ok()?;
    let v = table.column(name).ok()?;
    Some(
        t.into_iter()
            .zip(v)
            .map(|(t, v)| (t * ts, v * vs))
            .take_while(|(t, _)| *t <= t_end)
            .collect(),
    )
}

/// The largest centred moving average over `window` of the (t, y) `points` at a t in
/// `[a, b]`, as (y, t); `None` for a zero window or no points there.
fn averaged_peak(points: &[(f64, f64)], window: f64, [a, b]: [f64; 2]) -> Option<(f64, f64)> {
    if window <= 0.0 {
        return None;
    }
    let (t, y): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    let mean = centred_moving_average(&t, &y, window);
    let inside: Vec<(f64, f64)> = t
        .into_iter()
        .zip(mean)
        .filter(|p| (a..=b).contains(&p.0))
        .collect();
    peak(&inside).map(|(t, y)| (y, t))
}

/// The mean y of the (t, y) `points` with t in [a, b]; `None` when none lies there.
fn mean_over(points: &[(f64, f64)], [a, b]: [f64; 2]) -> Option<f64> {
    let inside: Vec<f64> = points
        .iter()
        .filter(|(t, _)| (a..=b).contains(t))
        .map(|p| p.1)
        .collect();
    (!inside.is_empty()).then(|| inside.iter().sum::<f64>() / inside.len() as f64)
}

/// The t of the first of the (t, y) `points` with y ≥ `level`.
fn first_reaching(points: &[(f64, f64)], level: f64) -> Option<f64> {
    points.iter().find(|p| p.1 >= level).map(|p| p.0)
}

/// The axis ranges of `pressure_<name>_impact.png`, with both `impact_window` and
/// `plateau_window` set: t √(g/H) from the start of the one to the end of the other, and
/// p/(ρ0 g H) up to 1.5 × the largest averaged peak (computed or measured) or the band's
/// 97.5 % peak, whichever is larger, and down to −0.2 × that. The raw water-hammer sample
/// (tens of ρ0 g H) then leaves the impact's shape and the plateau readable.
fn impact_view(s: &Sensors, summary: &SensorSummary) -> Option<((f64, f64), (f64, f64))> {
    let (impact, plateau) = (s.impact_window?, s.plateau_window?);
    let top = [
        summary.peak_averaged.map(|p| p.0),
        summary.reference_peak_averaged.map(|p| p.0),
        summary.band_peak.map(|b| b.1),
    ]
    .into_iter()
    .flatten()
    .fold(f64::NEG_INFINITY, f64::max);
    (top.is_finite() && top > 0.0).then(|| ((impact[0], plateau[1]), (-0.2 * top, 1.5 * top)))
}

/// The plot of `pressure_<name>.png`: the computed pressure against the record and the band.
fn plot(
    name: &str,
    s: &Sensors,
    computed: &[(f64, f64)],
    measured: &Option<Vec<(f64, f64)>>,
    low: &Option<Vec<(f64, f64)>>,
    high: &Option<Vec<(f64, f64)>>,
) -> Plot {
    let mut series = vec![Series::new("rheosph", computed.to_vec(), Style::Line).color(0)];
    if let Some(m) = measured {
        let label = s.reference.as_deref().unwrap_or("measured");
        series.push(Series::new(format!("measured ({label})"), m.clone(), Style::Line).color(1));
    }
    for (band, label) in [(low, "2.5 %"), (high, "97.5 %")] {
        if let Some(b) = band {
            series.push(
                Series::new(format!("experiments, {label}"), b.clone(), Style::Line).color(8),
            );
        }
    }
    Plot {
        title: format!("pressure at sensor {name}"),
        x_label: format!("t sqrt(g/H), H = {} m", s.scale_height),
        y_label: "p / (rho0 g H)".into(),
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_averaged_peak_is_the_largest_window_mean_within_the_span() {
        // A one-sample spike of 10 on a unit step: the window of 3 samples centred one
        // sample after it reads (10 + 1 + 1)/3, the largest mean.
        let p: Vec<(f64, f64)> = (0..10)
            .map(|k| {
                (
                    k as f64,
                    if k == 5 {
                        10.0
                    } else if k > 5 {
                        1.0
                    } else {
                        0.0
                    },
                )
            })
            .collect();
        let (y, t) = averaged_peak(&p, 2.0, [0.0, 9.0]).unwrap();
        assert!((y - 4.0).abs() < 1e-12 && t == 6.0, "{y} at {t}");
        assert_eq!(averaged_peak(&p, 2.0, [7.0, 9.0]), Some((1.0, 7.0)));
        assert_eq!(averaged_peak(&p, 0.0, [0.0, 9.0]), None);
        assert_eq!(mean_over(&p, [6.0, 9.0]), Some(1.0));
        assert_eq!(mean_over(&p, [20.0, 30.0]), None);
        assert_eq!(first_reaching(&p, 1.0), Some(5.0));
        assert_eq!(first_reaching(&p, 11.0), None);
    }

    #[test]
    fn the_impact_view_spans_both_windows_and_the_largest_averaged_peak() {
        let sensors = |windows: &str| -> Sensors {
            toml::from_str(&format!(
                "points = [[1.0, 0.0]]\nnames = [\"1\"]\nscale_height = 0.3\n{windows}"
            ))
            .unwrap()
        };
        let mut summary = SensorSummary {
            name: "1".into(),
            peak: 35.0,
            t_star_of_peak: 2.4,
            reference_peak: None,
            band_peak: Some((1.7, 2.0)),
            peak_averaged: Some((1.8, 2.4)),
            reference_peak_averaged: Some((1.9, 2.6)),
            plateau: None,
            reference_plateau: None,
            t_star_of_arrival: None,
            reference_t_star_of_arrival: None,
        };
        let s = sensors("impact_window = [2.0, 3.5]\nplateau_window = [3.5, 5.5]");
        // The band's 2.0 is the largest: p/(ρ0 g H) from −0.4 to 3, not up to the raw 35.
        let ((x0, x1), (y0, y1)) = impact_view(&s, &summary).unwrap();
        assert_eq!((x0, x1), (2.0, 5.5));
        assert!(
            (y0 + 0.4).abs() < 1e-12 && (y1 - 3.0).abs() < 1e-12,
            "{y0} {y1}"
        );
        summary.peak_averaged = Some((6.0, 2.4));
        assert!((impact_view(&s, &summary).unwrap().1.1 - 9.0).abs() < 1e-12);
        // Without both windows there is no zoomed view.
        assert_eq!(
            impact_view(&sensors("impact_window = [2.0, 3.5]"), &summary),
            None
        );
    }
}

//! The water-level gauge probe (method.md (9.6)): the wetted length of vertical lines,
//! sampled as the run goes; at the end `levels.csv`, one `level_<name>.png` per gauge
//! against the measured record, and the summary's `gauges` with the RMS error.

use super::plot::{Plot, Series, Style};
use super::probe::{Need, Probe, points_if_due, sample_due};
use super::sensors::{columns, si_columns};
use super::{Summary, write_atomic};
use crate::analysis::signal::peak;
use crate::case::{Case, Gauges, ReferenceUnits};
use crate::reference::{Table, interpolate};
use crate::sim::{SimSpace, Simulation};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// One gauge's figures in `summary.json`, in the scales of `gauges.scale_height`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct GaugeSummary {
    /// The gauge's name.
    pub name: String,
    /// Largest sampled h/H (–) and its t √(g/H).
    pub peak: (f64, f64),
    /// The measured record's largest h/H within the simulated time, and its t √(g/H).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_peak: Option<(f64, f64)>,
    /// RMS of (h − h_measured)/H over the samples within the measured record's time span,
    /// the record interpolated linearly to each sample's time (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_error: Option<f64>,
}

/// The case's `[gauges]` (a probe keeps only its samples: a checkpoint stores no case keys,
/// the resumed run's case gives them back).
fn spec(case: &Case) -> &Gauges {
    case.gauges.as_ref().expect("a case with [gauges]")
}

/// The gauges of a case and their samples so far.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GaugeProbe {
    next: f64,
    /// (t, level at each gauge (m)).
    samples: Vec<(f64, Vec<f64>)>,
}

/// The wetted length of a line sampled every `dz` (m): the kernel sums `phi` at its points
/// against `wet`, each interval counted where φ, linear between its ends, is at or above
/// `wet` (method.md (9.6)).
pub fn wetted_length(phi: &[f64], wet: f64, dz: f64) -> f64 {
    phi.windows(2)
        .map(|w| {
            let (a, b) = (w[0] - wet, w[1] - wet);
            if a >= 0.0 && b >= 0.0 {
                dz
            } else if a < 0.0 && b < 0.0 {
                0.0
            } else {
                dz * a.max(b) / (a - b).abs()
            }
        })
        .sum()
}

impl GaugeProbe {
    /// The probe of a case with `[gauges]`.
    pub fn new(case: &Case) -> Option<Self> {
        case.gauges.as_ref()?;
        Some(Self {
            next: 0.0,
            samples: Vec::new(),
        })
    }

    /// The points of each gauge's line from the floor to the tank's top, and their
    /// spacing (m).
    fn lines<S: SimSpace>(&self, case: &Case) -> (Vec<Vec<S::Vector>>, f64) {
        let g = spec(case);
        let top = case.tank.height;
        let n = (top / (g.step_over_dx * case.numerics.dx)).ceil().max(1.0) as usize;
        let dz = top / n as f64;
        let lines = g
            .points
            .iter()
            .map(|p| {
                (0..=n)
                    .map(|k| {
                        let mut x = p.clone();
                        x.push(k as f64 * dz);
                        S::vector_from_slice(&x).expect("validated gauge")
                    })
                    .collect()
            })
            .collect();
        (lines, dz)
    }

    /// The level of each gauge now (m): the wetted length of its line.
    fn take<S: SimSpace>(&mut self, sim: &Simulation<S>) {
        let (lines, dz) = self.lines::<S>(&sim.case);
        let wet = spec(&sim.case).wet_kernel_sum;
        let levels = lines
            .iter()
            .map(|line| {
                let phi: Vec<f64> = line.iter().map(|&x| sim.kernel_sum_at(x)).collect();
                wetted_length(&phi, wet, dz)
            })
            .collect();
        self.samples.push((sim.t, levels));
    }

    /// The samples as CSV: t, t √(g/H), then each gauge's h (m) and h/H.
    fn csv(&self, g: &Gauges, t_scale: f64) -> String {
        let h = g.scale_height;
        let mut text = String::from("t,t_sqrt_g_over_H");
        for n in &g.names {
            let _ = write!(text, ",h{n},h{n}_over_H");
        }
        text.push('\n');
        for (t, levels) in &self.samples {
            let _ = write!(text, "{t:.6e},{:.6e}", t * t_scale);
            for v in levels {
                let _ = write!(text, ",{v:.6e},{:.6e}", v / h);
            }
            text.push('\n');
        }
        text
    }
}

impl<S: SimSpace> Probe<S> for GaugeProbe {
    /// A sample after the first step at or past each multiple of `gauges.sample_every`.
    fn need(&self, t: f64, slack: f64) -> Need {
        points_if_due(self.next, t, slack)
    }
    fn points(&self, case: &Case) -> Vec<S::Vector> {
        self.lines::<S>(case).0.concat()
    }
    fn sample(&mut self, sim: &Simulation<S>, _dir: &Path, slack: f64) -> Result<()> {
        if sample_due(&mut self.next, sim.t, spec(&sim.case).sample_every, slack) {
            self.take(sim);
        }
        Ok(())
    }

    /// `levels.csv`, the plots and the summary's `gauges`.
    fn finish(&mut self, sim: &Simulation<S>, dir: &Path, summary: &mut Summary) -> Result<()> {
        let g = spec(&sim.case);
        let t_scale = (sim.gravity_magnitude() / g.scale_height).sqrt();
        write_atomic(&dir.join("levels.csv"), self.csv(g, t_scale).as_bytes())?;
        let reference = g.reference.as_deref().map(Table::load).transpose()?;
        let t_end = sim.t * t_scale;
        let mut out = Vec::new();
        for (k, name) in g.names.iter().enumerate() {
            let series: Vec<(f64, f64)> = self
                .samples
                .iter()
                .map(|(t, h)| (t * t_scale, h[k] / g.scale_height))
                .collect();
            let measured = reference.as_ref().and_then(|r| match g.reference_units {
                ReferenceUnits::Scaled => columns(r, &format!("h{name}_over_H"), t_end),
                ReferenceUnits::Si => si_columns(
                    r,
                    &format!("H{name}_m"),
                    [t_scale, 1.0 / g.scale_height],
                    t_end,
                ),
            });
            let rms_error = measured.as_deref().and_then(|m| rms_difference(&series, m));
            out.push(GaugeSummary {
                name: name.clone(),
                peak: peak(&series).map_or((0.0, 0.0), |(t, h)| (h, t)),
                reference_peak: measured.as_deref().and_then(peak).map(|(t, h)| (h, t)),
                rms_error,
            });
            plot(name, g, &series, &measured).write_png(&dir.join(format!("level_{name}.png")))?;
        }
        summary.gauges = Some(out);
        Ok(())
    }
}

/// RMS of `computed` − `measured` over the computed points within the measured span, the
/// measured curve interpolated linearly; `None` when no point lies there.
fn rms_difference(computed: &[(f64, f64)], measured: &[(f64, f64)]) -> Option<f64> {
    let (mt, mv): (Vec<f64>, Vec<f64>) = measured.iter().copied().unzip();
    let d: Vec<f64> = computed
        .iter()
        .filter_map(|&(t, v)| interpolate(&mt, &mv, t).map(|m| (v - m).powi(2)))
        .collect();
    (!d.is_empty()).then(|| (d.iter().sum::<f64>() / d.len() as f64).sqrt())
}

/// The plot of `level_<name>.png`.
fn plot(
    name: &str,
    g: &Gauges,
    computed: &[(f64, f64)],
    measured: &Option<Vec<(f64, f64)>>,
) -> Plot {
    let mut series = vec![Series::new("rheosph", computed.to_vec(), Style::Line).color(0)];
    if let Some(m) = measured {
        let label = g.reference.as_deref().unwrap_or("measured");
        series.push(Series::new(format!("measured ({label})"), m.clone(), Style::Line).color(1));
    }
    Plot {
        title: format!("water level at gauge {name}"),
        x_label: format!("t sqrt(g/H), H = {} m", g.scale_height),
        y_label: "h / H".into(),
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wetted_length_interpolates_the_crossing() {
        // φ = 1 up to z = 2 dz, falling linearly to 0 at 4 dz: wet up to 3 dz at ½.
        let phi = [1.0, 1.0, 1.0, 0.5, 0.0, 0.0];
        assert!((wetted_length(&phi, 0.5, 0.1) - 0.3).abs() < 1e-12);
        // A dry gap between two wet stretches counts only the wet ones.
        let phi = [1.0, 1.0, 0.0, 0.0, 1.0, 1.0];
        assert!((wetted_length(&phi, 0.5, 1.0) - 3.0).abs() < 1e-12);
        assert_eq!(wetted_length(&[0.0; 4], 0.5, 1.0), 0.0);
    }

    #[test]
    fn the_rms_difference_uses_the_measured_span_only() {
        let m = [(0.0, 0.0), (2.0, 2.0)];
        let c = [(1.0, 1.5), (3.0, 100.0)];
        assert!((rms_difference(&c, &m).unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(rms_difference(&[(5.0, 1.0)], &m), None);
    }
}

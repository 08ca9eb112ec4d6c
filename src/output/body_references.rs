//! The measured curves a `[body]` table names (`force_reference`, `velocity_reference`,
//! [`crate::reference`]) in the form the body outputs compare with: a force series (the
//! drop test's section force, or the net water force m g a of accelerometer drops), its
//! measured peak, and a speed series.

use super::plot::{Series, Style};
use crate::reference::{Table, interpolate};
use anyhow::Result;

/// Reference curves named by the `[body]` table.
#[derive(Default)]
pub(crate) struct References {
    /// Measured force: times from contact (s) and force (N); the drops one after the other
    /// where the table holds several.
    pub force: Option<(Vec<f64>, Vec<f64>)>,
    /// The measured peak (time from contact (s), force (N)): the force's maximum, or the
    /// mean over the drops of each drop's time and value of its maximum.
    pub force_peak: Option<(f64, f64)>,
    /// The legend of a force given as accelerations (none for the drop test's force).
    pub force_label: Option<String>,
    /// A published computation of the same force (time (s), force (N)), when the table has
    /// one.
    pub force_numerical: Option<(Vec<f64>, Vec<f64>)>,
    /// Measured downward speed: times from contact (s), speed (m/s).
    pub velocity: Option<(Vec<f64>, Vec<f64>)>,
}

impl References {
    /// The measured peak against the computed (filtered) `peak` (N) at `peak_t` (s),
    /// contact at `t0` (s): (time error (s), force error (N)).
    pub fn peak_errors(&self, t0: f64, peak_t: f64, peak: f64) -> Option<(f64, f64)> {
        let (tm, fm) = self.force_peak?;
        Some((peak_t - (tm + t0), peak - fm))
    }

    /// max |V − V_measured| (m/s) over the measured speeds until 20 ms after contact, V the
    /// downward speed `v` at times `t` (s) with contact at `t0` (s).
    pub fn speed_error_20ms(&self, t: &[f64], v: &[f64], t0: f64) -> Option<f64> {
        let (tv, vv) = self.velocity.as_ref()?;
        tv.iter()
            .zip(vv)
            .filter(|(t, _)| **t <= 0.020 + 1e-12)
            .filter_map(|(tm, vm)| interpolate(t, v, tm + t0).map(|vs| (vs - vm).abs()))
            .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))))
    }

    /// The measured speed as a plot series, its times shifted by the computed contact `t0`
    /// (s).
    pub fn velocity_series(&self, t0: f64) -> Option<Series> {
        let (t, v) = self.velocity.as_ref()?;
        Some(Series::new(
            "experiment, Zhao et al. 1996 (eye-digitised ±0.05 m/s)",
            t.iter().map(|t| t + t0).zip(v.iter().copied()).collect(),
            Style::Markers,
        ))
    }

    /// The references of `spec`. A force table has either the drop test's columns
    /// (`t_s`, `F3_measured_N`, optionally `F3_ZFA_nonlinear_2D_N`) or accelerometer drops
    /// (`run`, `t_s`, `a_axial_g`: the net water force over m g, so F = a · body.mass · g
    /// with `g` (m/s²)).
    pub fn load(spec: &crate::case::BodySpec, g: f64) -> Result<Self> {
        let mut r = Self::default();
        if let Some(f) = &spec.force_reference {
            let t = Table::load(f)?;
            let time = t.column("t_s")?;
            if let Ok(a) = t.column("a_axial_g") {
                let run = t.column("run")?;
                let force: Vec<f64> = a.iter().map(|a| a * spec.mass * g).collect();
                r.force_peak = mean_peak(&run, &time, &force);
                r.force_label = Some(format!(
                    "experiment, m g a of each drop ({} drops)",
                    runs(&run).len()
                ));
                r.force = Some((time, force));
            } else {
                let force = t.column("F3_measured_N")?;
                r.force_peak = first_max(&time, &force);
                r.force = Some((time.clone(), force));
                r.force_numerical = t.column("F3_ZFA_nonlinear_2D_N").ok().map(|c| (time, c));
            }
        }
        if let Some(f) = &spec.velocity_reference {
            let t = Table::load(f)?;
            r.velocity = Some((t.column("t_s")?, t.column("V_measured_m_per_s")?));
        }
        Ok(r)
    }
}

/// The first maximum of `f` over `t`: (time, value).
fn first_max(t: &[f64], f: &[f64]) -> Option<(f64, f64)> {
    let (k, fmax) =
        f.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |a, (k, &f)| if f > a.1 { (k, f) } else { a },
        );
    fmax.is_finite().then(|| (t[k], fmax))
}

/// The distinct run numbers in the order they come.
fn runs(run: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for &r in run {
        if !out.contains(&r) {
            out.push(r);
        }
    }
    out
}

/// The mean over the runs of each run's [`first_max`].
fn mean_peak(run: &[f64], t: &[f64], f: &[f64]) -> Option<(f64, f64)> {
    let peaks: Vec<(f64, f64)> = runs(run)
        .into_iter()
        .filter_map(|r| {
            let (tr, fr): (Vec<f64>, Vec<f64>) = (0..run.len())
                .filter(|&k| run[k] == r)
                .map(|k| (t[k], f[k]))
                .unzip();
            first_max(&tr, &fr)
        })
        .collect();
    let n = peaks.len() as f64;
    (n > 0.0).then(|| {
        let (st, sf) = peaks.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        (st / n, sf / n)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_peak_of_several_drops_is_the_mean_of_their_peaks() {
        let run = [1.0, 1.0, 1.0, 2.0, 2.0, 2.0];
        let t = [0.0, 1.0, 2.0, 0.0, 1.0, 2.0];
        let f = [0.0, 4.0, 1.0, 0.0, 2.0, 6.0];
        assert_eq!(mean_peak(&run, &t, &f), Some((1.5, 5.0)));
        assert_eq!(first_max(&t, &f), Some((2.0, 6.0)));
    }
}

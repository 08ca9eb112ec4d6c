//! What the time loop asks of a probe: the times it must land on, a sample after every
//! step, a row at every output time, and at the end its files and its part of the summary.
//! The dam-break front ([`super::front`]), the channel profiles ([`super::channel`]) and the
//! body's force and pressure ([`super::body`]) are probes.

use super::Summary;
use crate::case::Case;
use crate::sim::{FluidFigures, SimSpace, Simulation};
use crate::space::D2;
use anyhow::Result;
use std::path::Path;

/// A probe of a running simulation in the space `S`.
pub trait Probe<S: SimSpace = D2> {
    /// The next time the loop must land on exactly, if any.
    fn next_time(&self) -> Option<f64> {
        None
    }
    /// Whether the loop must also land on every output time (`time.output_every`).
    fn lands_on_output_times(&self) -> bool {
        false
    }
    /// What [`Probe::sample`] reads if called at time `t` (`slack`: the loop's time
    /// tolerance, s): [`Need::Nothing`] where no sample is due. A distributed run shares the
    /// fixed points' sums, or gathers the whole fluid on rank 0, only where a probe needs
    /// it; a single process calls [`Probe::sample`] after every step.
    fn need(&self, _t: f64, _slack: f64) -> Need {
        Need::Nothing
    }
    /// Whether [`Probe::row`] reads the whole fluid beyond the [`FluidFigures`] (a
    /// distributed run then gathers it on rank 0 at every output time).
    fn row_needs_fluid(&self) -> bool {
        false
    }
    /// The fixed points whose field values [`Probe::sample`] reads (a distributed run's
    /// ranks compute them for rank 0: [`Simulation::sample_field_points`]).
    fn points(&self, _case: &Case) -> Vec<S::Vector> {
        Vec::new()
    }
    /// After every step: takes what is due at the current time (`slack`: the loop's time
    /// tolerance, s), writing into `dir` what is written as it comes.
    fn sample(&mut self, _sim: &Simulation<S>, _dir: &Path, _slack: f64) -> Result<()> {
        Ok(())
    }
    /// At every output time, with the whole fluid's figures.
    fn row(&mut self, _sim: &Simulation<S>, _figures: &FluidFigures) {}
    /// At the end of a run that finished or went unstable: the probe's files in `dir` and
    /// its fields of `summary`.
    fn finish(&mut self, sim: &Simulation<S>, dir: &Path, summary: &mut Summary) -> Result<()>;
}

/// What a probe's sample reads, in increasing order: a distributed run serves the
/// largest need of its probes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Need {
    /// No sample due.
    Nothing,
    /// The body, which every rank holds whole, and the sensors' and gauges' points
    /// ([`Simulation::sample_field_points`]).
    Points,
    /// The whole fluid.
    Fluid,
}

impl Need {
    /// The need as a number, for rank 0 to send (`from_number` reads it back).
    pub fn number(self) -> f64 {
        f64::from(self as u8)
    }

    /// The need [`Need::number`] gave.
    pub fn from_number(v: f64) -> Self {
        match v as u8 {
            0 => Need::Nothing,
            1 => Need::Points,
            _ => Need::Fluid,
        }
    }
}

/// Whether the sample at `next` is due at time `t` (`slack`: the loop's time tolerance, s).
pub fn is_due(next: f64, t: f64, slack: f64) -> bool {
    t >= next - slack
}

/// [`Need::Points`] where the sample at `next` is due at time `t`, else nothing: the need of
/// a probe that reads fixed points (sensors, gauges).
pub fn points_if_due(next: f64, t: f64, slack: f64) -> Need {
    if is_due(next, t, slack) {
        Need::Points
    } else {
        Need::Nothing
    }
}

/// Whether a sample of a probe sampled every `every` (s) is due at time `t`: after the first
/// step at or past each multiple (the loop does not land on them; `slack`: its time
/// tolerance, s). When it is, `next` moves to the following multiple.
pub fn sample_due(next: &mut f64, t: f64, every: f64, slack: f64) -> bool {
    let due = is_due(*next, t, slack);
    if due {
        *next = ((t + slack) / every).floor() * every + every;
    }
    due
}

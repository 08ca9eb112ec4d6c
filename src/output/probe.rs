//! What the time loop asks of a probe: the times it must land on, a sample after every
//! step, a row at every output time, and at the end its files and its part of the summary.
//! The dam-break front ([`super::front`]), the channel profiles ([`super::channel`]) and the
//! body's force and pressure ([`super::body`]) are probes.

use super::Summary;
use crate::case::Case;
use crate::sim::{SimSpace, Simulation};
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
    /// Whether [`Probe::sample`] takes anything (a distributed run gathers the fluid for it
    /// after every step, where a single process just calls it).
    fn samples(&self) -> bool {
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
    /// At every output time.
    fn row(&mut self, _sim: &Simulation<S>) {}
    /// At the end of a run that finished or went unstable: the probe's files in `dir` and
    /// its fields of `summary`.
    fn finish(&mut self, sim: &Simulation<S>, dir: &Path, summary: &mut Summary) -> Result<()>;
}

/// Whether a sample of a probe sampled every `every` (s) is due at time `t`: after the first
/// step at or past each multiple (the loop does not land on them; `slack`: its time
/// tolerance, s). When it is, `next` moves to the following multiple.
pub fn sample_due(next: &mut f64, t: f64, every: f64, slack: f64) -> bool {
    let due = t >= *next - slack;
    if due {
        *next = ((t + slack) / every).floor() * every + every;
    }
    due
}

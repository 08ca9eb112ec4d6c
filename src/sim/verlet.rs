//! The method.md (8.4)–(8.6) Verlet step: one force evaluation a step
//! (`numerics.integrator = "verlet"`).

use super::body_crossing::reflect_from_body;
use super::guard::Guard;
use super::{Instability, SimSpace, Simulation, StepInfo};
use crate::integrate::verlet;

impl<S: SimSpace> Simulation<S> {
    /// One Verlet step, not past `t_stop`: the derivatives at n on the neighbour set of the
    /// state n, then (8.4)–(8.5), or the Euler step (8.6) at the first step, every
    /// `numerics.verlet_euler_every` steps and where the density was re-initialised (ρ^{n−1}
    /// is then not the density the leap should start from). The body moves first, as in the
    /// predictor–corrector, so that a particle carried into it is put back at the same step.
    pub(super) fn step_verlet(&mut self, t_stop: f64) -> Result<StepInfo, Instability> {
        let (reinit, shepard, dt) = self.evaluate_at_n(t_stop)?;
        let euler = reinit
            || self
                .step
                .is_multiple_of(self.case.numerics.verlet_euler_every);
        let (reflections, bad) = self.timed(
            |t| &mut t.integrate,
            |s| {
                if let Some(b) = &mut s.body {
                    b.advance_verlet(dt, euler);
                }
                let guard = Guard::of(s);
                let walls = s.mirror.as_ref();
                let body = s.body.as_ref().filter(|b| b.reflect_crossings);
                verlet(&mut s.fluid, dt, euler, |x, u, r| {
                    let n = walls.map_or(0, |m| m.enforce(x, u));
                    let n = n + body.map_or(0, |b| reflect_from_body(b, walls, x, u));
                    (n, guard.fault(*x, *u, r).is_some())
                })
            },
        );
        self.finish_step(dt, shepard, reflections, bad)
    }
}

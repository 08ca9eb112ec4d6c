//! The runtime guards of a step: the fluid's state, the tank, the body (method.md §8), and
//! the diagnosis of a run that goes unstable.

use super::{Instability, SimSpace, Simulation};
use crate::case::{WallModel, geometry};
use crate::space::Coords;
use rayon::prelude::*;

impl<S: SimSpace> Simulation<S> {
    /// Indices of the particles with the largest acceleration (diagnosis).
    pub(super) fn fastest(&self) -> Vec<usize> {
        let mut idx: Vec<usize> = (0..self.fluid.len()).collect();
        idx.sort_by(|&a, &b| {
            self.fluid.acc[b]
                .length()
                .total_cmp(&self.fluid.acc[a].length())
        });
        idx.truncate(5);
        idx
    }

    /// Runtime guards: finite state, density band, particles inside the domain.
    pub fn check(&self) -> Result<(), Instability> {
        let guard = Guard::of(self);
        let f = &self.fluid;
        let bad = |i: usize| guard.fault(f.pos[i], f.vel[i], f.rho[i]);
        let offenders: Vec<usize> = (0..self.fluid.len())
            .into_par_iter()
            .filter(|&i| bad(i).is_some())
            .collect();
        if offenders.is_empty() {
            return self.check_body();
        }
        let reason = bad(offenders[0]).unwrap_or("unknown");
        Err(Instability {
            reason: format!(
                "{reason} (particle {}, {} particles in all) at step {}, t = {:.6e} s",
                offenders[0],
                offenders.len(),
                self.step,
                self.t
            ),
            particles: offenders.into_iter().take(10).collect(),
        })
    }

    /// The body must stay inside the tank.
    pub(super) fn check_body(&self) -> Result<(), Instability> {
        let Some(b) = &self.body else {
            return Ok(());
        };
        match S::body_outside_tank(b, &self.case) {
            None => Ok(()),
            Some(v) => Err(Instability {
                reason: format!(
                    "the body left the tank (vertex at {} m; body at {} m moving at {} m/s) at step {}, t = {:.6e} s",
                    format_point::<S>(v, |x| format!("{x:.4}")),
                    format_point::<S>(b.pos, |x| format!("{x:.4}")),
                    format_point::<S>(b.vel, |x| format!("{x:.3}")),
                    self.step,
                    self.t
                ),
                particles: Vec::new(),
            }),
        }
    }
}

/// The fluid's runtime guards (`[guards]` and the tank), per particle.
#[derive(Clone, Copy)]
pub(super) struct Guard<S: SimSpace> {
    lo_r: f64,
    hi_r: f64,
    /// The tank's inner upper corner (m; the lower one is the origin).
    hi: S::Vector,
    wall: f64,
    /// Per horizontal axis: periodic (no walls) or not.
    periodic: [bool; 2],
}

impl<S: SimSpace> Guard<S> {
    pub(super) fn of(sim: &Simulation<S>) -> Self {
        let g = &sim.case.guards;
        // Repulsive tank walls stand dx/2 outside the inner faces (case::geometry).
        let wall = match sim.case.tank.walls {
            WallModel::Mirror => 0.0,
            WallModel::Repulsive => 0.5 * sim.case.numerics.dx,
        };
        Self {
            lo_r: g.rho_ratio_min * sim.eos.rho0,
            hi_r: g.rho_ratio_max * sim.eos.rho0,
            hi: geometry::tank_corner::<S>(&sim.case),
            wall,
            periodic: [sim.case.tank.periodic_x, sim.case.tank.periodic_y],
        }
    }

    /// What is wrong with a particle at `x` moving at `u` with density `r`, if anything.
    #[inline(always)]
    pub(super) fn fault(&self, x: S::Vector, u: S::Vector, r: f64) -> Option<&'static str> {
        let (wall, up) = (self.wall, S::DIM - 1);
        let crossed = |a: usize| !self.periodic[a] && (x[a] < -wall || x[a] > self.hi[a] + wall);
        if !(x.is_finite() && u.is_finite() && r.is_finite()) {
            Some("non-finite position, velocity or density")
        } else if r < self.lo_r || r > self.hi_r {
            Some("density left the band [guards.rho_ratio_min, guards.rho_ratio_max] × rho0")
        } else if (0..up).any(crossed) || x[up] < -wall {
            Some("a particle crossed a tank wall")
        } else if x[up] > self.hi[up] {
            Some("a particle left the domain through the top of the tank")
        } else {
            None
        }
    }
}

/// A point or vector as "(a, b)" in 2D and "(a, b, c)" in 3D, each component written by
/// `fmt`.
pub fn format_point<S: SimSpace>(v: S::Vector, fmt: impl Fn(f64) -> String) -> String {
    let parts: Vec<String> = (0..S::DIM).map(|a| fmt(v[a])).collect();
    format!("({})", parts.join(", "))
}

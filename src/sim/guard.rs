//! The runtime guards of a step: the fluid's state, the tank, the body (method.md §8), and
//! the diagnosis of a run that goes unstable.

use super::{Instability, Simulation};
use crate::case::WallModel;
use crate::dim::Vector;
use rayon::prelude::*;

impl Simulation {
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
        let (len, hgt) = (self.case.tank.length, self.case.tank.height);
        let out = b
            .world_outline()
            .into_iter()
            .find(|v| !v.is_finite() || v.x < 0.0 || v.x > len || v.y < 0.0 || v.y > hgt);
        match out {
            None => Ok(()),
            Some(v) => Err(Instability {
                reason: format!(
                    "the body left the tank (vertex at ({:.4}, {:.4}) m; body at ({:.4}, {:.4}) m moving at ({:.3}, {:.3}) m/s) at step {}, t = {:.6e} s",
                    v.x, v.y, b.pos.x, b.pos.y, b.vel.x, b.vel.y, self.step, self.t
                ),
                particles: Vec::new(),
            }),
        }
    }
}

/// The fluid's runtime guards (`[guards]` and the tank), per particle.
#[derive(Clone, Copy)]
pub(super) struct Guard {
    lo_r: f64,
    hi_r: f64,
    len: f64,
    hgt: f64,
    wall: f64,
    periodic: bool,
}

impl Guard {
    pub(super) fn of(sim: &Simulation) -> Self {
        let g = &sim.case.guards;
        // Repulsive tank walls stand dx/2 outside the inner faces (case::geometry).
        let wall = match sim.case.tank.walls {
            WallModel::Mirror => 0.0,
            WallModel::Repulsive => 0.5 * sim.case.numerics.dx,
        };
        Self {
            lo_r: g.rho_ratio_min * sim.eos.rho0,
            hi_r: g.rho_ratio_max * sim.eos.rho0,
            len: sim.case.tank.length,
            hgt: sim.case.tank.height,
            wall,
            periodic: sim.case.tank.periodic_x,
        }
    }

    /// What is wrong with a particle at `x` moving at `u` with density `r`, if anything.
    #[inline(always)]
    pub(super) fn fault(&self, x: Vector, u: Vector, r: f64) -> Option<&'static str> {
        let wall = self.wall;
        if !(x.is_finite() && u.is_finite() && r.is_finite()) {
            Some("non-finite position, velocity or density")
        } else if r < self.lo_r || r > self.hi_r {
            Some("density left the band [guards.rho_ratio_min, guards.rho_ratio_max] × rho0")
        } else if (!self.periodic && (x.x < -wall || x.x > self.len + wall)) || x.y < -wall {
            Some("a particle crossed a tank wall")
        } else if x.y > self.hgt {
            Some("a particle left the domain through the top of the tank")
        } else {
            None
        }
    }
}

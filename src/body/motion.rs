//! The motion of a body (method.md §6 (6.5)) and its time steps (method.md §8): the force
//! that drives it, its acceleration, the stages of the predictor–corrector and the Verlet
//! step.

use super::Body;
use crate::case::{BodyMotion, ForceMethod};
use crate::space::{Coords, Space};

impl<S: Space> Body<S> {
    /// The force that drives the body (N/m in 2D, N in 3D), by `body.force_method`. On a
    /// symmetry plane without its y component: the two halves' cancel, and the body stays
    /// on the plane.
    pub fn force(&self) -> S::Vector {
        let mut f = match self.method {
            ForceMethod::Pressure => self.force_pressure,
            ForceMethod::Interaction => self.force_interaction,
        };
        if self.symmetric {
            f[1] = 0.0;
        }
        f
    }

    /// method.md §6: dV/dt = F/M + g for a free body; zero for a prescribed one (m/s²).
    pub fn acceleration(&self) -> S::Vector {
        match self.motion {
            BodyMotion::Free => self.force() / self.mass + self.gravity,
            BodyMotion::Prescribed => S::Vector::ZERO,
        }
    }

    /// Puts the body at `pos` moving at `vel` (a restart), its wall particles with it.
    pub fn set_state(&mut self, pos: S::Vector, vel: S::Vector) {
        self.pos = pos;
        self.vel = vel;
        self.save_step_start();
        self.place_wall();
    }

    /// method.md (8.4)–(8.6) Verlet step of the body, as the fluid's:
    /// X^{n+1} = X^n + Δt V^n + ½ Δt² A^n, V^{n+1} = V^{n−1} + 2 Δt A^n, or with `euler`
    /// V^n + Δt A^n, with A^n of the last evaluation. Between steps the start-of-step velocity holds V^{n−1}.
    pub fn advance_verlet(&mut self, dt: f64, euler: bool) {
        let a = self.acceleration();
        let v = self.vel;
        self.pos += v * dt + a * (0.5 * dt * dt);
        self.vel = if euler {
            v + a * dt
        } else {
            self.vel_n + a * (2.0 * dt)
        };
        self.vel_n = v;
        self.place_wall();
    }

    /// The Verlet scheme's V^{n−1} (m/s; a checkpoint stores it, [`Body::advance_verlet`]).
    pub fn previous_velocity(&self) -> S::Vector {
        self.vel_n
    }

    /// Sets V^{n−1} (a restart of a Verlet run).
    pub fn set_previous_velocity(&mut self, v: S::Vector) {
        self.vel_n = v;
    }

    /// Saves the state at the start of a step.
    pub fn save_step_start(&mut self) {
        self.pos_n = self.pos;
        self.vel_n = self.vel;
    }

    /// method.md §8 stage of the body, as the fluid's: X = Xⁿ + τ V(stage), V = Vⁿ + τ A(stage),
    /// with V and A of the last evaluation (τ = Δt/2 predicts, τ = Δt advances).
    pub fn advance(&mut self, tau: f64) {
        let a = self.acceleration();
        let v_stage = self.vel;
        self.pos = self.pos_n + v_stage * tau;
        self.vel = self.vel_n + a * tau;
        self.place_wall();
    }
}

//! The method.md (2.11)–(2.12) particle shifting pass (δ⁺-SPH, [`crate::physics::shifting`]): the
//! shift of every fluid particle from the step's second neighbour set (the state n + ½),
//! added to the positions at n + 1.

use super::{SimSpace, Simulation};
use crate::kernel::Kernel;
use crate::physics::shifting::{Shifting, shift};
use crate::space::Coords;
use crate::with_kernel;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// What the first sweep finds at a particle.
#[derive(Clone, Copy, Default)]
struct Probe<V> {
    /// Σ_j [1 + R (W_ij/W(Δx))ⁿ] ∇_i W_ij V_j (1/m).
    g: V,
    /// −∇C_i / |∇C_i|, the outward normal (zero where ∇C vanishes).
    n: V,
    /// ∇·r_i / DIM (–).
    div: f64,
}

impl<S: SimSpace> Simulation<S> {
    /// Shifts every fluid particle by (2.11)–(2.12) for the step `dt` just taken, from the
    /// neighbour set of its second evaluation. A shift that would carry a particle into the
    /// body is not made; the mirror walls keep a shifted particle in the tank.
    pub(super) fn shift_particles(&mut self, dt: f64) {
        let sh: Shifting = self.case.shifting;
        let (dx, h) = (self.case.numerics.dx, self.h());
        let d = sh.coefficient * h * self.case.u_max() * dt;
        let max = sh.max_over_dx * dx;
        let sources = &self.sources;
        let n = self.fluid.len();
        let probes: Vec<Probe<S::Vector>> = with_kernel!(S, self.case.numerics.kernel, h, k => {
            let (radius, inv_w_dx) = (k.radius(), 1.0 / k.w(dx));
            (0..n)
                .into_par_iter()
                .with_min_len(1024)
                .map(|i| {
                    let x = sources.fluid_state(i).0;
                    let (mut g, mut grad_c, mut div) = (S::Vector::ZERO, S::Vector::ZERO, 0.0);
                    sources.for_each_hot_neighbor(x, radius, |hj, rij, r2| {
                        let (w, f) = k.w_and_f(r2);
                        let gw = rij * (f * hj.vol());
                        g += gw * sh.pair_weight(w * inv_w_dx);
                        grad_c += gw;
                        div -= rij.dot(gw);
                    });
                    let len = grad_c.length();
                    let n = if len > 0.0 { -grad_c / len } else { S::Vector::ZERO };
                    Probe { g, n, div: div / S::DIM as f64 }
                })
                .collect()
        });
        // (2.12) applies at the free surface and within its particles' support: mark the
        // neighbours of the (few) surface particles.
        let radius = self.case.numerics.kernel.support() * h;
        let near: Vec<AtomicBool> = (0..n).map(|_| AtomicBool::new(false)).collect();
        probes
            .par_iter()
            .enumerate()
            .filter(|(_, p)| p.div < sh.surface_divergence)
            .for_each(|(i, _)| {
                near[i].store(true, Ordering::Relaxed);
                let x = sources.fluid_state(i).0;
                sources.for_each_fluid_neighbor(x, radius, |_, j, _| {
                    near[j].store(true, Ordering::Relaxed);
                });
            });
        let shifts: Vec<S::Vector> = probes
            .par_iter()
            .zip(&near)
            .with_min_len(1024)
            .map(|(p, near)| {
                if p.div < sh.splash_divergence {
                    return S::Vector::ZERO;
                }
                let near = near.load(Ordering::Relaxed);
                shift(d, p.g, near.then_some(p.n), max)
            })
            .collect();
        let walls = self.mirror.as_ref();
        let body = self.body.as_ref();
        for (x, &dr) in self.fluid.pos.iter_mut().zip(&shifts) {
            let mut y = *x + dr;
            if body.is_some_and(|b| S::inside_body(b, y)) {
                continue;
            }
            if let Some(m) = walls {
                let mut u = S::Vector::ZERO;
                m.enforce(&mut y, &mut u);
            }
            *x = y;
        }
    }
}

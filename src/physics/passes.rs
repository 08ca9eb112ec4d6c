//! The fused neighbour loops of one force evaluation (SPEC §2).
//!
//! Pass 1 ([`rates`]) reads positions and velocities: continuity, XSPH and the velocity
//! gradient, from which the Balsara switch follows. Pass 2 ([`momentum`]) needs the
//! neighbours' switch, so it runs after pass 1 has finished for every particle. Each fluid
//! particle gathers its own sums in the fixed cell order of the [`SourceSet`], so the
//! result does not depend on the number of threads.

use super::artificial_viscosity::{
    ArtificialViscosity, AvPair, artificial_viscosity_pi, balsara_switch,
};
use super::continuity::continuity_term;
use super::momentum::pressure_term;
use super::sources::SourceSet;
use super::velocity_gradient::velocity_gradient_term;
use super::xsph::xsph_term;
use crate::boundary::RepulsiveWall;
use crate::dim::{Tensor, Vector};
use crate::eos::Tait;
use crate::kernel::Kernel;
use crate::particles::Fluid;
use rayon::prelude::*;

/// Minimum number of particles a thread takes at once in the pair loops.
const PAR_CHUNK: usize = 256;

/// Parameters of pass 1.
#[derive(Debug, Clone, Copy)]
pub struct RatesParams {
    /// XSPH ε (–).
    pub xsph_eps: f64,
    /// Artificial viscosity and switch parameters.
    pub av: ArtificialViscosity,
}

/// Parameters of pass 2.
#[derive(Debug, Clone, Copy)]
pub struct MomentumParams {
    /// Artificial viscosity (switch through `av.balsara`).
    pub av: ArtificialViscosity,
    /// Use the artificial viscosity at all.
    pub use_av: bool,
    /// Gravity g (m/s²).
    pub gravity: Vector,
}

/// Pass 1: Dρ/Dt (continuity), dr/dt (XSPH), ∇u and the switch k for every fluid particle.
pub fn rates<K: Kernel>(
    kernel: &K,
    src: &SourceSet,
    eos: &Tait,
    prm: &RatesParams,
    fluid: &mut Fluid,
) {
    let radius = kernel.radius();
    let h = kernel.h();
    let (pos, vel, rho) = (&fluid.pos, &fluid.vel, &fluid.rho);
    fluid
        .drho
        .par_iter_mut()
        .zip(fluid.drdt.par_iter_mut())
        .zip(fluid.vel_grad.par_iter_mut())
        .zip(fluid.switch.par_iter_mut())
        .enumerate()
        .with_min_len(PAR_CHUNK)
        .for_each(|(i, (((drho, drdt), grad_u), switch))| {
            let (xi, ui, rhoi) = (pos[i], vel[i], rho[i]);
            let mut d = 0.0;
            let mut xs = Vector::ZERO;
            let mut g = Tensor::ZERO;
            src.for_each_neighbor(xi, radius, |s, rij, r2| {
                let (w, f) = kernel.w_and_f(r2);
                let grad = rij * f;
                let uij = ui - s.vel;
                d += continuity_term(s.m, uij, grad);
                xs += xsph_term(s.m, uij, 0.5 * (rhoi + s.rho), w);
                g += velocity_gradient_term(s.vol, -uij, grad);
            });
            *drho = d;
            *drdt = ui - xs * prm.xsph_eps;
            *grad_u = g;
            *switch = if prm.av.balsara {
                balsara_switch(&g, eos.sound_speed(rhoi), h, prm.av.balsara_eps)
            } else {
                1.0
            };
        });
}

/// Pass 2: Du/Dt = −Σ m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇_i W_ij + g + repulsive walls.
pub fn momentum<K: Kernel>(
    kernel: &K,
    src: &SourceSet,
    eos: &Tait,
    prm: &MomentumParams,
    walls: Option<&RepulsiveWall>,
    fluid: &mut Fluid,
) {
    let radius = kernel.radius();
    let h = kernel.h();
    let (pos, vel, rho, p, switch) = (&fluid.pos, &fluid.vel, &fluid.rho, &fluid.p, &fluid.switch);
    fluid
        .acc
        .par_iter_mut()
        .enumerate()
        .with_min_len(PAR_CHUNK)
        .for_each(|(i, acc)| {
            let (xi, ui, rhoi) = (pos[i], vel[i], rho[i]);
            let pr_i = p[i] / (rhoi * rhoi);
            let ci = eos.sound_speed(rhoi);
            let ki = switch[i];
            let mut a = Vector::ZERO;
            src.for_each_neighbor(xi, radius, |s, rij, r2| {
                if r2 == 0.0 {
                    return;
                }
                let grad = rij * kernel.w_and_f(r2).1;
                let pi_ij = if prm.use_av {
                    let pair = AvPair {
                        u_ij: ui - s.vel,
                        r_ij: rij,
                        r2,
                        k_mean: 0.5 * (ki + s.k),
                        c_mean: 0.5 * (ci + s.c),
                        rho_mean: 0.5 * (rhoi + s.rho),
                    };
                    artificial_viscosity_pi(&prm.av, h, &pair)
                } else {
                    0.0
                };
                a += pressure_term(s.m, pr_i, s.p_rho2, pi_ij, grad);
            });
            if let Some(w) = walls {
                a += w.acceleration(xi);
            }
            *acc = a + prm.gravity;
        });
}

/// Number of (fluid particle, source) pairs within the support, self excluded: the
/// "pair interactions" of one evaluation, as benchmarks count them.
pub fn count_pairs(src: &SourceSet, fluid: &Fluid, radius: f64) -> u64 {
    fluid
        .pos
        .par_iter()
        .map(|&x| {
            let mut n = 0u64;
            src.for_each_neighbor(x, radius, |_, _, r2| n += u64::from(r2 > 0.0));
            n
        })
        .sum()
}

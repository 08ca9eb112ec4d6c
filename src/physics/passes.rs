//! The fused neighbour loops of one force evaluation (method.md §2).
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
use super::density_diffusion::density_diffusion_term;
use super::momentum::pressure_term;
use super::sources::{Dummies, Source, SourceSet};
use super::velocity_gradient::velocity_gradient_term;
use super::viscous::{ViscousI, viscous_term};
use super::xsph::xsph_term;
use crate::boundary::RepulsiveWall;
use crate::dim::{Tensor, Vector};
use crate::eos::Tait;
use crate::kernel::Kernel;
use crate::particles::Fluid;
use crate::rheology::{PairMean, StressForm};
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
    /// δ of the density diffusion (0: off).
    pub delta: f64,
    /// Reference sound speed c0 (m/s) and density ρ0 (kg/m³) of the diffusion term.
    pub c0: f64,
    /// Reference density (kg/m³).
    pub rho0: f64,
    /// Gravity (m/s²), for the diffusion term's hydrostatic correction.
    pub gravity: Vector,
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
    /// method.md §7 physical viscous stress: its form and pair mean (`None`: no physical
    /// viscosity).
    pub viscous: Option<(StressForm, PairMean)>,
    /// η² of the Morris forms (m²): `rheology.eta_over_h` × h, squared.
    pub eta2: f64,
}

/// Per-particle constants of pass 1.
#[derive(Clone, Copy)]
struct RatesCtx {
    diffuse: bool,
    delta_hc: f64,
    hydro_scale: f64,
    eta2: f64,
    gravity: Vector,
}

impl RatesCtx {
    fn new(prm: &RatesParams, h: f64) -> Self {
        Self {
            diffuse: prm.delta > 0.0,
            delta_hc: prm.delta * h * prm.c0,
            hydro_scale: prm.rho0 / (prm.c0 * prm.c0),
            eta2: (prm.av.eta_over_h * h).powi(2),
            gravity: prm.gravity,
        }
    }
}

/// Pass-1 sums of one particle.
#[derive(Clone, Copy)]
struct RatesSum {
    drho: f64,
    xsph: Vector,
    grad_u: Tensor,
    diffusion: f64,
}

// Not derived: glam's `Default` for a matrix is the identity, and a sum starts at zero.
impl Default for RatesSum {
    fn default() -> Self {
        Self {
            drho: 0.0,
            xsph: Vector::ZERO,
            grad_u: Tensor::ZERO,
            diffusion: 0.0,
        }
    }
}

impl RatesSum {
    /// Adds neighbour `s` (continuity, XSPH, velocity gradient, density diffusion) for a
    /// particle with velocity `ui` and density `rhoi`.
    #[inline(always)]
    fn add(&mut self, ctx: &RatesCtx, s: &Source, ui: Vector, rhoi: f64, pair: &Pair) {
        let uij = ui - s.vel;
        self.drho += continuity_term(s.m, uij, pair.grad);
        self.xsph += xsph_term(s.m, uij, 0.5 * (rhoi + s.rho), pair.w);
        self.grad_u += velocity_gradient_term(s.vol, -uij, pair.grad);
        if ctx.diffuse {
            let hydro = ctx.hydro_scale * ctx.gravity.dot(pair.rij);
            self.diffusion += density_diffusion_term(
                s.vol,
                rhoi - s.rho,
                hydro,
                pair.rij,
                pair.r2 + ctx.eta2,
                pair.grad,
            );
        }
    }
}

impl RatesSum {
    /// Dρ/Dt (continuity plus δ h c0 × diffusion) and dr/dt (XSPH) from the sums.
    #[inline(always)]
    fn finish(&self, ctx: &RatesCtx, ui: Vector, xsph_eps: f64) -> (f64, Vector) {
        (
            self.drho + ctx.delta_hc * self.diffusion,
            ui - self.xsph * xsph_eps,
        )
    }
}

/// Geometry and kernel values of one pair.
#[derive(Clone, Copy)]
struct Pair {
    rij: Vector,
    r2: f64,
    w: f64,
    grad: Vector,
}

/// Per-particle state of pass 2.
#[derive(Clone, Copy)]
struct MomentumI {
    u: Vector,
    rho: f64,
    p_rho2: f64,
    c: f64,
    k: f64,
    visc: ViscousI,
}

/// Contribution of neighbour `s` to Du_i/Dt: pressure and artificial viscosity.
#[inline(always)]
fn momentum_pair(
    prm: &MomentumParams,
    h: f64,
    i: &MomentumI,
    s: &Source,
    rij: Vector,
    r2: f64,
    grad: Vector,
) -> Vector {
    let pi_ij = if prm.use_av {
        let pair = AvPair {
            u_ij: i.u - s.vel,
            r_ij: rij,
            r2,
            k_mean: 0.5 * (i.k + s.k),
            c_mean: 0.5 * (i.c + s.c),
            rho_mean: 0.5 * (i.rho + s.rho),
        };
        artificial_viscosity_pi(&prm.av, h, &pair)
    } else {
        0.0
    };
    let p_sum = (i.p_rho2 + s.p_rho2).max(s.p_sum_floor);
    let a = pressure_term(s.m, p_sum, pi_ij, grad);
    match prm.viscous {
        None => a,
        Some(form) => {
            a + viscous_term(
                form,
                &i.visc,
                s.m,
                s.rho,
                s.mu,
                &s.tau_rho2,
                i.u - s.vel,
                rij,
                r2 + prm.eta2,
                grad,
            )
        }
    }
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
    let ctx = RatesCtx::new(prm, h);
    // Each particle's own state from the set (the fluid's arrays may hold the
    // derivatives: [`Fluid::lend_state`]).
    fluid
        .drho
        .par_iter_mut()
        .zip(fluid.drdt.par_iter_mut())
        .zip(fluid.vel_grad.par_iter_mut())
        .zip(fluid.switch.par_iter_mut())
        .enumerate()
        .with_min_len(PAR_CHUNK)
        .for_each(|(i, (((drho, drdt), grad_u), switch))| {
            let (xi, me) = src.fluid_state(i);
            let (ui, rhoi) = (me.vel, me.rho);
            let mut sum = RatesSum::default();
            src.for_each_neighbor(xi, radius, |s, rij, r2| {
                let (w, f) = kernel.w_and_f(r2);
                sum.add(
                    &ctx,
                    s,
                    ui,
                    rhoi,
                    &Pair {
                        rij,
                        r2,
                        w,
                        grad: rij * f,
                    },
                );
            });
            (*drho, *drdt) = sum.finish(&ctx, ui, prm.xsph_eps);
            *grad_u = sum.grad_u;
            *switch = if prm.av.balsara {
                balsara_switch(&sum.grad_u, eos.sound_speed(rhoi), h, prm.av.balsara_eps)
            } else {
                1.0
            };
        });
}

/// Pass 2: Du/Dt = −Σ m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇_i W_ij + (1/ρ ∇·τ)_i + g +
/// repulsive walls. Needs the neighbours' switch and, with physical viscosity, their μ and
/// τ (method.md §7), so pass 1 and the viscous state must be complete for every particle.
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
    // acc is taken out so that the optional arrays can be read through their accessors.
    let mut out = std::mem::take(&mut fluid.acc);
    let f = &*fluid;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(PAR_CHUNK)
        .for_each(|(i, acc)| {
            // The particle's own state from the set, as in `rates`.
            let (xi, me) = src.fluid_state(i);
            let rho = me.rho;
            let rho2 = rho * rho;
            let mi = MomentumI {
                u: me.vel,
                rho,
                p_rho2: eos.pressure(rho) / rho2,
                c: eos.sound_speed(rho),
                k: f.switch_of(i),
                visc: ViscousI {
                    tau_rho2: f.tau_of(i) * (1.0 / rho2),
                    mu: f.mu_of(i),
                    rho,
                },
            };
            let mut a = Vector::ZERO;
            src.for_each_neighbor(xi, radius, |s, rij, r2| {
                if r2 > 0.0 {
                    a += momentum_pair(prm, h, &mi, s, rij, r2, rij * kernel.w_and_f(r2).1);
                }
            });
            if let Some(w) = walls {
                a += w.acceleration(xi);
            }
            *acc = a + prm.gravity;
        });
    fluid.acc = out;
}

/// Passes 1 and 2 in one sweep, for when the momentum pass does not need the neighbours'
/// switch (switch off, k = 1, or no artificial viscosity): every neighbour is read and its
/// kernel evaluated once per evaluation instead of twice. Same sums, same order.
pub fn fused<K: Kernel>(
    kernel: &K,
    src: &SourceSet,
    eos: &Tait,
    rp: &RatesParams,
    mp: &MomentumParams,
    walls: Option<&RepulsiveWall>,
    fluid: &mut Fluid,
) {
    assert!(
        !(rp.av.balsara && mp.use_av) && mp.viscous.is_none(),
        "the fused pass needs k_j = 1 and no physical viscosity"
    );
    let radius = kernel.radius();
    let h = kernel.h();
    let ctx = RatesCtx::new(rp, h);
    // Each particle's own state from the set, as in `rates`.
    fluid
        .drho
        .par_iter_mut()
        .zip(fluid.drdt.par_iter_mut())
        .zip(fluid.vel_grad.par_iter_mut())
        .zip(fluid.switch.par_iter_mut())
        .zip(fluid.acc.par_iter_mut())
        .enumerate()
        .with_min_len(PAR_CHUNK)
        .for_each(|(i, ((((drho, drdt), grad_u), switch), acc))| {
            let (xi, me) = src.fluid_state(i);
            let (ui, rhoi) = (me.vel, me.rho);
            let mi = MomentumI {
                u: ui,
                rho: rhoi,
                p_rho2: eos.pressure(rhoi) / (rhoi * rhoi),
                c: eos.sound_speed(rhoi),
                k: 1.0,
                visc: ViscousI {
                    tau_rho2: Tensor::ZERO,
                    mu: 0.0,
                    rho: rhoi,
                },
            };
            let mut sum = RatesSum::default();
            let mut a = Vector::ZERO;
            src.for_each_neighbor(xi, radius, |s, rij, r2| {
                let (w, f) = kernel.w_and_f(r2);
                let grad = rij * f;
                sum.add(&ctx, s, ui, rhoi, &Pair { rij, r2, w, grad });
                if r2 > 0.0 {
                    a += momentum_pair(mp, h, &mi, s, rij, r2, grad);
                }
            });
            (*drho, *drdt) = sum.finish(&ctx, ui, rp.xsph_eps);
            *grad_u = sum.grad_u;
            *switch = 1.0;
            if let Some(w) = walls {
                a += w.acceleration(xi);
            }
            *acc = a + mp.gravity;
        });
}

/// Force of a body's dummy particles on the fluid, summed as the reaction on the body (N per
/// metre): −Σ_w Σ_i m_i a_{i←w}, with a_{i←w} the pair term of pass 2 (pressure, artificial
/// viscosity and, with physical viscosity, the viscous stress) that fluid particle i got
/// from dummy w. Each dummy sums its fluid neighbours in cell order and the dummies are
/// summed in their own order, so the result does not depend on the number of threads.
pub fn dummy_reaction<K: Kernel>(
    kernel: &K,
    src: &SourceSet,
    eos: &Tait,
    prm: &MomentumParams,
    fluid: &Fluid,
    dummies: &Dummies,
    floor: f64,
) -> Vector {
    let (radius, h) = (kernel.radius(), kernel.h());
    let per_dummy: Vec<Vector> = (0..dummies.len())
        .into_par_iter()
        .map(|k| {
            let s = dummies.source(k, eos, floor);
            let mut f = Vector::ZERO;
            src.for_each_fluid_neighbor(s.pos, radius, |xi, i, hi| {
                let rij = xi - s.pos;
                let r2 = rij.length_squared();
                if r2 == 0.0 {
                    return;
                }
                // The particle's state from the set (the fluid's arrays may hold the
                // derivatives: [`Fluid::lend_state`]).
                let (rho, p) = (hi.rho, eos.pressure(hi.rho));
                let rho2 = rho * rho;
                let mi = MomentumI {
                    u: hi.vel,
                    rho,
                    p_rho2: p / rho2,
                    c: eos.sound_speed(rho),
                    k: fluid.switch_of(i),
                    visc: ViscousI {
                        tau_rho2: fluid.tau_of(i) * (1.0 / rho2),
                        mu: fluid.mu_of(i),
                        rho,
                    },
                };
                let grad = rij * kernel.w_and_f(r2).1;
                f -= momentum_pair(prm, h, &mi, &s, rij, r2, grad) * fluid.mass[i];
            });
            f
        })
        .collect();
    per_dummy.iter().sum()
}

/// Number of (fluid particle, source) pairs within the support, self excluded: the
/// "pair interactions" of one evaluation, as benchmarks count them.
pub fn count_pairs(src: &SourceSet, fluid: &Fluid, radius: f64) -> u64 {
    fluid
        .pos
        .par_iter()
        .map(|&x| src.count_within(x, radius, false))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::Images;
    use crate::kernel::Gaussian;

    /// A jittered, moving block of fluid: enough to exercise every term.
    fn block() -> Fluid {
        let mut f = Fluid::default();
        let dx = 0.01;
        for i in 0..20 {
            for j in 0..15 {
                let x = Vector::new(i as f64 * dx + 1e-3 * ((i * j) % 7) as f64, j as f64 * dx);
                let rho = 1000.0 + 0.5 * ((i + 3 * j) % 5) as f64;
                f.push(x, rho, rho * dx * dx);
                let n = f.len() - 1;
                f.vel[n] =
                    Vector::new(0.1 * (j as f64 * 0.3).sin(), -0.05 * (i as f64 * 0.2).cos());
                f.switch[n] = 1.0;
            }
        }
        f
    }

    #[test]
    fn fused_pass_equals_the_two_passes() {
        let eos = Tait {
            rho0: 1000.0,
            c0: 20.0,
            gamma: 7.0,
            p0: 0.0,
            d1: 0.0,
            p_min: f64::NEG_INFINITY,
        };
        let k = Gaussian::new(0.013);
        let av = ArtificialViscosity {
            balsara: false,
            ..Default::default()
        };
        let rp = RatesParams {
            xsph_eps: 0.5,
            av,
            delta: 0.1,
            c0: 20.0,
            rho0: 1000.0,
            gravity: Vector::new(0.0, -9.81),
        };
        let mp = MomentumParams {
            av,
            use_av: true,
            gravity: Vector::new(0.0, -9.81),
            viscous: None,
            eta2: 0.0,
        };
        let base = block();
        let mut src = SourceSet::default();
        src.build(
            &base,
            &Images::default(),
            &Dummies::default(),
            &eos,
            k.radius(),
            2,
            Default::default(),
            true,
        );
        let mut a = base.clone();
        rates(&k, &src, &eos, &rp, &mut a);
        momentum(&k, &src, &eos, &mp, None, &mut a);
        let mut b = base.clone();
        fused(&k, &src, &eos, &rp, &mp, None, &mut b);
        assert!(a.acc == b.acc, "accelerations differ");
        assert!(a.drho == b.drho, "density rates differ");
        assert!(a.drdt == b.drdt, "XSPH velocities differ");
        assert!(
            a.acc.iter().any(|v| v.length() > 1e-3),
            "the test exercises no force"
        );
    }
}

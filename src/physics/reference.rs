//! The scalar reference passes of one force evaluation (method.md §2): each fluid particle
//! gathers its pairs one at a time, in `f64`, from the same term functions as the lane-wise
//! passes ([`super::symmetric`], [`super::gather`]), which are tested against these.
//!
//! Pass 1 ([`rates`]) reads positions and velocities: continuity, XSPH and the velocity
//! gradient, from which the Balsara switch follows. Pass 2 ([`momentum`]) needs the
//! neighbours' switch, so it runs after pass 1 has finished for every particle. Each fluid
//! particle gathers its own sums in the fixed cell order of the [`SourceSet`], so the
//! result does not depend on the number of threads.

use super::artificial_viscosity::{PiCoefficients, balsara_switch};
use super::continuity::Continuity;
use super::density_diffusion::DensityDiffusion;
use super::momentum::Momentum;
use super::pair::PairTerm;
use super::params::{MomentumParams, PairConstants};
use super::riemann::{self, RiemannDensity};
use super::velocity_gradient::VelocityGradient;
use super::viscous::{Viscous, ViscousSide};
use super::xsph::Xsph;
use crate::boundary::RepulsiveWall;
use crate::eos::Tait;
use crate::kernel::Kernel;
use crate::neighbors::{Dummies, Source, SourceSet};
use crate::particles::{Derivatives, Fluid};
use crate::real::{RealSym, RealTensor, RealVector};
use crate::space::{Coords, Space};
use rayon::prelude::*;

/// Minimum number of particles a thread takes at once in the pair loops.
const PAR_CHUNK: usize = 256;

/// The pair terms' vector, tensor and symmetric tensor over `f64` in the space `S`.
type V<S> = <S as Space>::Vec<f64>;
type M<S> = <V<S> as RealVector>::Tensor;
type Sym<S> = <V<S> as RealVector>::Sym;

/// Pass-1 sums of one particle.
#[derive(Clone, Copy)]
struct RatesSum<S: Space> {
    drho: f64,
    xsph: V<S>,
    grad_u: M<S>,
}

impl<S: Space> Default for RatesSum<S> {
    fn default() -> Self {
        Self {
            drho: 0.0,
            xsph: V::<S>::zero(),
            grad_u: M::<S>::zero(),
        }
    }
}

impl<S: Space> RatesSum<S> {
    /// Adds neighbour `s` (continuity and density diffusion, XSPH, velocity gradient) for a
    /// particle with velocity `ui`, density `rhoi`, p/ρ² `p_rho2_i` and sound speed `ci`,
    /// the pair at offset `rij` (r² = `r2`) with kernel values `w`, ∇W = `grad`.
    #[inline(always)]
    fn add(
        &mut self,
        c: &PairConstants<S>,
        s: &Source<S>,
        (ui, rhoi, p_rho2_i, ci): (S::Vector, f64, f64, f64),
        pair: &Pair<S>,
    ) {
        let u_ij = S::real(ui - s.vel);
        let (r, g) = (S::real(pair.rij), S::real(pair.grad));
        let mut drho = Continuity::pair(u_ij, g).share(s.m);
        if c.diffuse {
            let inv_r2e = 1.0 / (pair.r2 + c.eta2);
            let hydro = S::real(c.hydro);
            drho +=
                DensityDiffusion::pair(c.delta_hc, rhoi - s.rho, hydro, r, g, inv_r2e).share(s.vol);
        }
        if c.riemann {
            let (p_i, p_j) = (p_rho2_i * rhoi * rhoi, s.p_rho2 * s.rho * s.rho);
            let c_mean = 0.5 * (ci + s.c);
            drho += RiemannDensity::pair(p_i, p_j, S::real(c.rho0_g), r, g, c_mean).share(s.vol);
        }
        self.drho += drho;
        let inv_rho_mean = 1.0 / (0.5 * (rhoi + s.rho));
        self.xsph += Xsph::pair(u_ij, pair.w, inv_rho_mean).share(s.m);
        self.grad_u += VelocityGradient::pair(u_ij, g).share(s.vol);
    }

    /// Dρ/Dt and dr/dt (XSPH, method.md (2.9)) from the sums.
    #[inline(always)]
    fn finish(&self, c: &PairConstants<S>, ui: S::Vector) -> (f64, S::Vector) {
        (self.drho, ui - S::coords(self.xsph) * c.xsph_eps)
    }
}

/// Geometry and kernel values of one pair.
#[derive(Clone, Copy)]
struct Pair<S: Space> {
    rij: S::Vector,
    r2: f64,
    w: f64,
    grad: S::Vector,
}

/// Per-particle state of pass 2.
#[derive(Clone, Copy)]
struct MomentumI<S: Space> {
    u: S::Vector,
    rho: f64,
    p_rho2: f64,
    c: f64,
    k: f64,
    visc: ViscousSide<V<S>>,
}

/// Contribution of neighbour `s` to Du_i/Dt: pressure, artificial viscosity and, with
/// physical viscosity, the viscous stress (method.md (2.5), (2.6), (7.5)–(7.7)).
#[inline(always)]
fn momentum_pair<S: Space>(
    c: &PairConstants<S>,
    prm: &MomentumParams<S>,
    i: &MomentumI<S>,
    s: &Source<S>,
    rij: S::Vector,
    r2: f64,
    grad: S::Vector,
) -> S::Vector {
    let u_ij = S::real(i.u - s.vel);
    let (r, g) = (S::real(rij), S::real(grad));
    let pi_ij = if c.riemann {
        let c_mean = 0.5 * (i.c + s.c);
        riemann::dissipation(
            c.riemann_eta,
            u_ij.dot(r),
            r2 + c.eta2,
            c_mean,
            i.rho,
            s.rho,
        )
    } else if c.use_av {
        let h_k = c.h * (0.5 * (i.k + s.k));
        let inv_r2e = 1.0 / (r2 + c.eta2);
        let inv_rho_mean = 1.0 / (0.5 * (i.rho + s.rho));
        PiCoefficients::of(&c.av).pi(h_k, u_ij.dot(r), inv_r2e, 0.5 * (i.c + s.c), inv_rho_mean)
    } else {
        0.0
    };
    let mut a = Momentum::pair(i.p_rho2, s.p_rho2, s.p_sum_floor, pi_ij, g).share(s.m);
    if let Some(form) = prm.viscous {
        let j = ViscousSide {
            tau_rho2: S::sym(&s.tau_rho2),
            mu: s.mu,
            rho: s.rho,
        };
        a += Viscous::pair(form, &i.visc, &j, u_ij, r, r2 + prm.eta2, g).share(s.m);
    }
    S::coords(a)
}

/// The viscous side of fluid particle `i` of density `rho`.
#[inline(always)]
fn viscous_side<S: Space>(f: &Derivatives<S>, i: usize, rho: f64) -> ViscousSide<V<S>> {
    ViscousSide {
        tau_rho2: S::sym(&(f.tau_of(i) * (1.0 / (rho * rho)))),
        mu: f.mu_of(i),
        rho,
    }
}

/// The particle's pass-2 state: its own from the set (the fluid's arrays may hold the
/// derivatives: [`Fluid::lend_state`]), its switch and viscous state from the fluid.
#[inline(always)]
fn momentum_side<S: Space>(
    f: &Derivatives<S>,
    i: usize,
    vel: S::Vector,
    rho: f64,
    eos: &Tait,
) -> MomentumI<S> {
    MomentumI {
        u: vel,
        rho,
        p_rho2: eos.pressure(rho) / (rho * rho),
        c: eos.sound_speed(rho),
        k: f.switch_of(i),
        visc: viscous_side(f, i, rho),
    }
}

/// Pass 1: Dρ/Dt (continuity, δ-SPH), dr/dt (XSPH), ∇u and the switch k for every fluid
/// particle.
pub fn rates<K: Kernel, S: Space>(
    kernel: &K,
    src: &SourceSet<S>,
    eos: &Tait,
    c: &PairConstants<S>,
    balsara: bool,
    fluid: &mut Derivatives<S>,
) {
    let radius = kernel.radius();
    let h = kernel.h();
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
            let own = (ui, rhoi, me.p_rho2, me.c());
            let mut sum = RatesSum::<S>::default();
            src.for_each_neighbor(xi, radius, |s, rij, r2| {
                let (w, f) = kernel.w_and_f(r2);
                let grad = rij * f;
                sum.add(c, s, own, &Pair { rij, r2, w, grad });
            });
            (*drho, *drdt) = sum.finish(c, ui);
            *grad_u = S::tensor(sum.grad_u);
            *switch = if balsara {
                balsara_switch(grad_u, eos.sound_speed(rhoi), h, c.av.balsara_eps)
            } else {
                1.0
            };
        });
}

/// Pass 2: Du/Dt = −Σ m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇_i W_ij + (1/ρ ∇·τ)_i + g +
/// repulsive walls. Needs the neighbours' switch and, with physical viscosity, their μ and
/// τ (method.md §7), so pass 1 and the viscous state must be complete for every particle.
#[allow(clippy::too_many_arguments)]
pub fn momentum<K: Kernel, S: Space>(
    kernel: &K,
    src: &SourceSet<S>,
    eos: &Tait,
    c: &PairConstants<S>,
    prm: &MomentumParams<S>,
    walls: Option<&RepulsiveWall<S>>,
    fluid: &mut Derivatives<S>,
) {
    let radius = kernel.radius();
    // acc is taken out so that the optional arrays can be read through their accessors.
    let mut out = std::mem::take(fluid.acc);
    let f = &*fluid;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(PAR_CHUNK)
        .for_each(|(i, acc)| {
            let (xi, me) = src.fluid_state(i);
            let mi = momentum_side(f, i, me.vel, me.rho, eos);
            let mut a = S::Vector::ZERO;
            src.for_each_neighbor(xi, radius, |s, rij, r2| {
                if r2 > 0.0 {
                    let grad = rij * kernel.w_and_f(r2).1;
                    a += momentum_pair(c, prm, &mi, s, rij, r2, grad);
                }
            });
            if let Some(w) = walls {
                a += w.acceleration(xi);
            }
            *acc = a + c.gravity;
        });
    *fluid.acc = out;
}

/// Passes 1 and 2 in one sweep, for when the momentum pass does not need the neighbours'
/// switch (switch off, k = 1, or no artificial viscosity) nor their viscous stress: every
/// neighbour is read and its kernel evaluated once per evaluation instead of twice. Same
/// sums, same order.
#[allow(clippy::too_many_arguments)]
pub fn fused<K: Kernel, S: Space>(
    kernel: &K,
    src: &SourceSet<S>,
    eos: &Tait,
    c: &PairConstants<S>,
    mp: &MomentumParams<S>,
    walls: Option<&RepulsiveWall<S>>,
    fluid: &mut Derivatives<S>,
) {
    assert!(
        !(c.av.balsara && c.use_av) && mp.viscous.is_none(),
        "the fused pass needs k_j = 1 and no physical viscosity"
    );
    let radius = kernel.radius();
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
                visc: ViscousSide {
                    tau_rho2: Sym::<S>::zero(),
                    mu: 0.0,
                    rho: rhoi,
                },
            };
            let mut sum = RatesSum::<S>::default();
            let mut a = S::Vector::ZERO;
            src.for_each_neighbor(xi, radius, |s, rij, r2| {
                let (w, f) = kernel.w_and_f(r2);
                let grad = rij * f;
                sum.add(
                    c,
                    s,
                    (ui, rhoi, me.p_rho2, me.c()),
                    &Pair { rij, r2, w, grad },
                );
                if r2 > 0.0 {
                    a += momentum_pair(c, mp, &mi, s, rij, r2, grad);
                }
            });
            (*drho, *drdt) = sum.finish(c, ui);
            *grad_u = S::tensor(sum.grad_u);
            *switch = 1.0;
            if let Some(w) = walls {
                a += w.acceleration(xi);
            }
            *acc = a + c.gravity;
        });
}

/// Force of a body's dummy particles on the fluid, as the reaction on the body (N per metre
/// in 2D, N in 3D): per dummy w, −Σ_i m_i a_{i←w} into `per_dummy`, with a_{i←w} the pair
/// term of pass 2 (pressure, artificial viscosity and, with physical viscosity, the viscous
/// stress) that fluid particle i got from dummy w (method.md (6.4)); returned summed over
/// the dummies. Each dummy sums its fluid neighbours in cell order and the dummies are
/// summed in their own order, so the result does not depend on the number of threads. The
/// per-dummy reactions give the force on part of the body (a measuring section) and the
/// moment (method.md (6.7)).
#[allow(clippy::too_many_arguments)]
pub fn dummy_reaction<K: Kernel, S: Space>(
    kernel: &K,
    src: &SourceSet<S>,
    eos: &Tait,
    c: &PairConstants<S>,
    prm: &MomentumParams<S>,
    fluid: &Derivatives<S>,
    dummies: &Dummies<S>,
    floor: f64,
    per_dummy: &mut Vec<S::Vector>,
) {
    let radius = kernel.radius();
    (0..dummies.len())
        .into_par_iter()
        .map(|k| {
            let s = dummies.source(k, eos, floor);
            let mut f = S::Vector::ZERO;
            src.for_each_fluid_neighbor(s.pos, radius, |xi, i, hi| {
                let rij = xi - s.pos;
                let r2 = rij.length_squared();
                if r2 == 0.0 {
                    return;
                }
                let mi = momentum_side(fluid, i, hi.vel, hi.rho, eos);
                let grad = rij * kernel.w_and_f(r2).1;
                f -= momentum_pair(c, prm, &mi, &s, rij, r2, grad) * fluid.mass[i];
            });
            f
        })
        .collect_into_vec(per_dummy);
}

/// Number of (fluid particle, source) pairs within the support, self excluded: the
/// "pair interactions" of one evaluation, as benchmarks count them.
pub fn count_pairs<S: Space>(src: &SourceSet<S>, fluid: &Fluid<S>, radius: f64) -> u64 {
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
    use crate::dim::Vector;
    use crate::kernel::Gaussian;
    use crate::physics::artificial_viscosity::ArtificialViscosity;
    use crate::physics::params::RatesParams;

    /// A jittered, moving block of fluid: enough to exercise every term.
    fn block() -> Fluid {
        let mut f = Fluid::<crate::space::D2>::default();
        let dx = 0.01;
        for i in 0..20 {
            for j in 0..15 {
                let x = Vector::new(i as f64 * dx + 1e-3 * ((i * j) % 7) as f64, j as f64 * dx);
                let rho = 1000.0 + 0.5 * ((i + 3 * j) % 5) as f64;
                f.push(x, rho, rho * dx * dx);
                let n = f.len() - 1;
                f.vel[n] =
                    Vector::new(0.1 * (j as f64 * 0.3).sin(), -0.05 * (i as f64 * 0.2).cos());
            }
        }
        // The arrays the scalar passes write, as the evaluation plan holds them; k = 1.
        f.hold_optional(true, true, false);
        f.switch.fill(1.0);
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
        let k = Gaussian::new::<crate::space::D2>(0.013);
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
            riemann: None,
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
        let c = PairConstants::new(k.h(), &rp, &mp, src.wall_floor());
        let mut a = base.clone();
        rates(&k, &src, &eos, &c, false, &mut a.derivatives());
        momentum(&k, &src, &eos, &c, &mp, None, &mut a.derivatives());
        let mut b = base.clone();
        fused(&k, &src, &eos, &c, &mp, None, &mut b.derivatives());
        assert!(a.acc == b.acc, "accelerations differ");
        assert!(a.drho == b.drho, "density rates differ");
        assert!(a.drdt == b.drdt, "XSPH velocities differ");
        assert!(
            a.acc.iter().any(|v| v.length() > 1e-3),
            "the test exercises no force"
        );
    }
}

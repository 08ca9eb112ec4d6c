//! method.md §8 time integration (the predictor–corrector of Monaghan, the Verlet scheme)
//! and the method.md §2 time step.

use crate::eos::Tait;
use crate::particles::{Fluid, Lent};
use crate::space::{Coords, Space};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The time integration of method.md §8 (`numerics.integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// The predictor–corrector (8.1)–(8.3): two force evaluations a step (the paper's).
    #[default]
    PredictorCorrector,
    /// The Verlet scheme (8.4)–(8.6): one force evaluation a step, an Euler step every
    /// `numerics.verlet_euler_every` steps.
    Verlet,
}

/// method.md §2: Δt = CFL · min( h/(c_max + u_max), sqrt(h/|f|_max), h²/ν_max ). A criterion
/// whose denominator is zero (no acceleration, no physical viscosity) drops out.
pub fn time_step(cfl: f64, h: f64, c_max: f64, u_max: f64, f_max: f64, nu_max: f64) -> f64 {
    let mut dt = h / (c_max + u_max);
    if f_max > 0.0 {
        dt = dt.min((h / f_max).sqrt());
    }
    if nu_max > 0.0 {
        dt = dt.min(h * h / nu_max);
    }
    cfl * dt
}

/// Largest sound speed, speed and acceleration magnitude over the fluid (exact maxima, so
/// independent of the thread count).
///
/// The maxima are taken over |u|² and |a|² and the square roots applied once (a correctly
/// rounded square root is non-decreasing), and, where the sound speed is non-decreasing in
/// ρ in floating point ([`Tait::sound_speed_is_monotone`]: γ = 7 and every odd γ), over ρ
/// with c applied once. The result is the same as the maximum over the particles of
/// c(ρ_i), |u_i| and |a_i|, without two square roots and a power per particle.
pub fn extremes<S: Space>(fluid: &Fluid<S>, eos: &Tait) -> (f64, f64, f64) {
    let via_rho = eos.sound_speed_is_monotone();
    let (x_max, u2_max, a2_max) = fluid
        .rho
        .par_iter()
        .zip(fluid.vel.par_iter())
        .zip(fluid.acc.par_iter())
        .with_min_len(4096)
        .map(|((r, u), a)| {
            let x = if via_rho { *r } else { eos.sound_speed(*r) };
            (x, u.length_squared(), a.length_squared())
        })
        .reduce(
            || (f64::NEG_INFINITY, 0.0, 0.0),
            |a, b| (a.0.max(b.0), a.1.max(b.1), a.2.max(b.2)),
        );
    // An empty fluid leaves x_max = −∞, and c(−∞) = −∞: both give 0.
    let c_max = if via_rho {
        eos.sound_speed(x_max)
    } else {
        x_max
    }
    .max(0.0);
    (c_max, u2_max.sqrt(), a2_max.sqrt())
}

/// method.md §8 predictor: the state at n + ½ = (current state, n) + `tau` × (derivatives at
/// n), with τ = Δt/2. It is written over the derivatives (the last reader of which is this
/// pass) and their arrays become the state's, while the state at n moves to the
/// start-of-step arrays, as [`advance`] needs it: no copy of the state is taken, and the
/// derivatives are not held again until [`Fluid::lend_state`] (the second evaluation).
///
/// `post` then sees each particle's new position, velocity and density, in the same pass:
/// it may move the particle back into the domain, and returns the number of wall
/// reflections and whether the particle fails a runtime guard. The sums of both over the
/// fluid are returned (independent of the thread count).
pub fn predict<S: Space, F>(fluid: &mut Fluid<S>, tau: f64, post: F) -> (usize, usize)
where
    F: Fn(&mut S::Vector, &mut S::Vector, f64) -> (usize, bool) + Sync,
{
    let Fluid {
        pos,
        vel,
        rho,
        pos_n,
        vel_n,
        rho_n,
        acc,
        drho,
        drdt,
        ..
    } = fluid;
    let n = pos.len();
    assert!(
        vel.len() == n && rho.len() == n && acc.len() == n && drho.len() == n && drdt.len() == n,
        "predict: the state and the derivatives must be held"
    );
    // The derivatives' arrays take the state at n + ½.
    let sums = update_each((drdt, acc, drho), post, |i, x, u, r| {
        *x = pos[i] + *x * tau;
        *u = vel[i] + *u * tau;
        *r = rho[i] + *r * tau;
    });
    *pos_n = std::mem::replace(pos, std::mem::take(drdt));
    *vel_n = std::mem::replace(vel, std::mem::take(acc));
    *rho_n = std::mem::replace(rho, std::mem::take(drho));
    sums
}

/// method.md §8 corrector and final advance, r^{n+1} = 2 r^{½} − r^n = r^n + Δt V^{½} (`tau` =
/// Δt), after [`predict`] and the second evaluation ([`Fluid::lend_state`]): the state at
/// n + 1 = (start-of-step state) + τ × (derivatives), written over the start-of-step
/// arrays, which become the state's; the velocity at n + ½ becomes the spare array, the
/// start-of-step arrays are then empty and the derivatives stay held. The pressure is the
/// equation of state's at the new density, computed where it is read. `post` is as for
/// [`predict`].
pub fn advance<S: Space, F>(lent: Lent<'_, S>, tau: f64, post: F) -> (usize, usize)
where
    F: Fn(&mut S::Vector, &mut S::Vector, f64) -> (usize, bool) + Sync,
{
    let fluid = lent.give_back();
    let Fluid {
        pos,
        vel,
        rho,
        pos_n,
        vel_n,
        rho_n,
        acc,
        drho,
        drdt,
        ..
    } = fluid;
    let n = pos_n.len();
    assert!(
        vel_n.len() == n
            && rho_n.len() == n
            && acc.len() == n
            && drho.len() == n
            && drdt.len() == n,
        "advance: the start-of-step state and the derivatives must be held"
    );
    // The start-of-step arrays take the state at n + 1.
    let sums = update_each((pos_n, vel_n, rho_n), post, |i, x, u, r| {
        *x += drdt[i] * tau;
        *u += acc[i] * tau;
        *r += drho[i] * tau;
    });
    *pos = std::mem::take(pos_n);
    fluid.spare = std::mem::replace(vel, std::mem::take(vel_n));
    *rho = std::mem::take(rho_n);
    sums
}

/// method.md (8.4)–(8.6) Verlet step over `dt` from the state n and the derivatives at n
/// (one evaluation): r^{n+1} = r^n + Δt ṙ^n + ½ Δt² F^n, and u^{n+1} = u^{n−1} + 2 Δt F^n,
/// ρ^{n+1} = ρ^{n−1} + 2 Δt D^n, or with `euler` (8.6) u^{n+1} = u^n + Δt F^n,
/// ρ^{n+1} = ρ^n + Δt D^n. Between steps the start-of-step arrays `vel_n`, `rho_n` hold
/// u^{n−1}, ρ^{n−1}; where they are not held (the first step) the step is an Euler step and
/// sizes them. A particle that `post` reflects starts its next step from its reflected
/// velocity (u^n := u^{n+1}), so that the leap does not carry it back through the wall.
/// `post` is as for [`predict`].
pub fn verlet<S: Space, F>(fluid: &mut Fluid<S>, dt: f64, euler: bool, post: F) -> (usize, usize)
where
    F: Fn(&mut S::Vector, &mut S::Vector, f64) -> (usize, bool) + Sync,
{
    let Fluid {
        pos,
        vel,
        rho,
        vel_n,
        rho_n,
        acc,
        drho,
        drdt,
        ..
    } = fluid;
    let n = pos.len();
    assert!(
        vel.len() == n && rho.len() == n && acc.len() == n && drho.len() == n && drdt.len() == n,
        "verlet: the state and the derivatives must be held"
    );
    let euler = euler || vel_n.len() != n || rho_n.len() != n;
    if vel_n.len() != n || rho_n.len() != n {
        *vel_n = vec![S::Vector::ZERO; n];
        *rho_n = vec![0.0; n];
    }
    let (half_dt2, two_dt) = (0.5 * dt * dt, 2.0 * dt);
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(rho.par_iter_mut())
        .zip(vel_n.par_iter_mut())
        .zip(rho_n.par_iter_mut())
        .enumerate()
        .with_min_len(4096)
        .map(|(i, ((((x, u), r), u_prev), r_prev))| {
            let (u0, r0) = (*u, *r);
            *x += drdt[i] * dt + acc[i] * half_dt2;
            if euler {
                *u = u0 + acc[i] * dt;
                *r = r0 + drho[i] * dt;
            } else {
                *u = *u_prev + acc[i] * two_dt;
                *r = *r_prev + drho[i] * two_dt;
            }
            (*u_prev, *r_prev) = (u0, r0);
            let (reflections, bad) = post(x, u, *r);
            if reflections > 0 {
                *u_prev = *u;
            }
            (reflections, usize::from(bad))
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

/// The loop of [`predict`] and [`advance`]: `set` writes particle i's new position,
/// velocity and density into `out`, then `post` sees them; the sums of `post`'s reflections
/// and faults over the fluid (independent of the thread count).
fn update_each<V: Coords, F, G>(
    out: (&mut [V], &mut [V], &mut [f64]),
    post: F,
    set: G,
) -> (usize, usize)
where
    F: Fn(&mut V, &mut V, f64) -> (usize, bool) + Sync,
    G: Fn(usize, &mut V, &mut V, &mut f64) + Sync,
{
    let (xs, us, rs) = out;
    xs.par_iter_mut()
        .zip(us.par_iter_mut())
        .zip(rs.par_iter_mut())
        .enumerate()
        .with_min_len(4096)
        .map(|(i, ((x, u), r))| {
            set(i, x, u, r);
            let (n, bad) = post(x, u, *r);
            (n, usize::from(bad))
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::Vector;
    use crate::space::D2;

    /// The predictor leaves the state at n in the start-of-step arrays and the state at
    /// n + τ in the state's, each entry the method.md §8 sum x + τ ẋ in one rounding; with the
    /// state lent to the derivatives, the final advance then starts from the state at n and
    /// gives the state back, the derivatives still held.
    #[test]
    fn predict_keeps_the_state_at_n_for_the_final_advance() {
        let mut f = Fluid::<D2>::default();
        for i in 0..3000u32 {
            let s = (i.wrapping_mul(2_654_435_761) >> 8) as f64 / (1u32 << 24) as f64;
            f.push(Vector::new(s, 1.0 - s), 1000.0 + s, 1.0);
            let n = f.len() - 1;
            f.vel[n] = Vector::new(0.3 * s, -0.2);
            f.acc[n] = Vector::new(-9.81 * s, 4.0);
            f.drdt[n] = f.vel[n] + Vector::new(1e-3, 0.0);
            f.drho[n] = 50.0 * (s - 0.5);
        }
        let start = f.clone();
        let (tau, dt) = (1.25e-4, 2.5e-4);
        let (n, bad) = predict(&mut f, tau, |_, _, r| (1, r > 1000.5));
        assert_eq!(n, 3000);
        assert_eq!(bad, f.rho.iter().filter(|&&r| r > 1000.5).count());
        assert!(bad > 0 && bad < 3000);
        assert!(f.acc.is_empty() && f.drho.is_empty() && f.drdt.is_empty());
        for i in 0..f.len() {
            assert_eq!(f.pos_n[i], start.pos[i]);
            assert_eq!(f.vel_n[i], start.vel[i]);
            assert_eq!(f.rho_n[i].to_bits(), start.rho[i].to_bits());
            assert_eq!(f.pos[i], start.pos[i] + start.drdt[i] * tau);
            assert_eq!(f.vel[i], start.vel[i] + start.acc[i] * tau);
            assert_eq!(f.rho[i], start.rho[i] + start.drho[i] * tau);
        }
        // The second evaluation writes over the lent state: here the same derivatives.
        let half_vel = f.vel.clone();
        let mut lent = f.lend_state();
        let d = lent.derivatives();
        assert!(d.vel == half_vel && d.len() == 3000);
        d.acc.copy_from_slice(&start.acc);
        d.drho.copy_from_slice(&start.drho);
        d.drdt.copy_from_slice(&start.drdt);
        advance(lent, dt, |_, _, _| (0, false));
        assert!(f.pos_n.is_empty() && f.vel_n.is_empty() && f.rho_n.is_empty());
        for i in 0..f.len() {
            assert_eq!(f.pos[i], start.pos[i] + start.drdt[i] * dt);
            assert_eq!(f.vel[i], start.vel[i] + start.acc[i] * dt);
            assert_eq!(f.rho[i], start.rho[i] + start.drho[i] * dt);
            assert_eq!(f.acc[i], start.acc[i]);
        }
        assert_eq!(f.spare, half_vel);
    }

    /// The Verlet step (8.4)–(8.6): the first step (no u^{n−1} held) is an Euler step that
    /// keeps u^n, ρ^n for the next one; the next leaps over 2 Δt from them; a particle that
    /// `post` reflects starts its next leap from its reflected velocity; `euler` forces
    /// (8.6).
    #[test]
    fn verlet_leaps_from_the_previous_state() {
        let mut f = Fluid::<D2>::default();
        for i in 0..3000u32 {
            let s = (i.wrapping_mul(2_654_435_761) >> 8) as f64 / (1u32 << 24) as f64;
            f.push(Vector::new(s, 1.0 - s), 1000.0 + s, 1.0);
            let n = f.len() - 1;
            f.vel[n] = Vector::new(0.3 * s, -0.2);
            f.acc[n] = Vector::new(-9.81 * s, 4.0);
            f.drdt[n] = f.vel[n] + Vector::new(1e-3, 0.0);
            f.drho[n] = 50.0 * (s - 0.5);
        }
        let dt = 2.5e-4;
        let s0 = f.clone();
        let (n, bad) = verlet(&mut f, dt, false, |_, _, _| (0, false));
        assert_eq!((n, bad), (0, 0));
        for i in 0..f.len() {
            assert_eq!(
                f.pos[i],
                s0.pos[i] + (s0.drdt[i] * dt + s0.acc[i] * (0.5 * dt * dt))
            );
            assert_eq!(
                f.vel[i],
                s0.vel[i] + s0.acc[i] * dt,
                "the first step is Euler"
            );
            assert_eq!(f.rho[i], s0.rho[i] + s0.drho[i] * dt);
            assert_eq!((f.vel_n[i], f.rho_n[i]), (s0.vel[i], s0.rho[i]));
        }
        // The second step leaps from u^0, ρ^0; particle 7 is "reflected".
        let s1 = f.clone();
        let (n, _) = verlet(&mut f, dt, false, |x, u, _| {
            if *x == s1.pos[7] + (s1.drdt[7] * dt + s1.acc[7] * (0.5 * dt * dt)) {
                u.x = -u.x;
                (1, false)
            } else {
                (0, false)
            }
        });
        assert_eq!(n, 1);
        for i in 0..f.len() {
            let mut u = s0.vel[i] + s1.acc[i] * (2.0 * dt);
            if i == 7 {
                u.x = -u.x;
                assert_eq!(
                    f.vel_n[i], u,
                    "a reflected particle leaps from its new velocity"
                );
            } else {
                assert_eq!(f.vel_n[i], s1.vel[i]);
            }
            assert_eq!(f.vel[i], u);
            assert_eq!(f.rho[i], s0.rho[i] + s1.drho[i] * (2.0 * dt));
            assert_eq!(f.rho_n[i], s1.rho[i]);
        }
        // (8.6) when asked.
        let s2 = f.clone();
        verlet(&mut f, dt, true, |_, _, _| (0, false));
        for i in 0..f.len() {
            assert_eq!(f.vel[i], s2.vel[i] + s2.acc[i] * dt);
            assert_eq!(f.rho[i], s2.rho[i] + s2.drho[i] * dt);
        }
    }

    /// The maxima taken once over ρ, |u|² and |a|² equal the per-particle maxima of c(ρ),
    /// |u| and |a| bit for bit, for a whole exponent (γ = 7, via ρ) and a fractional one
    /// (γ = 2, per particle).
    #[test]
    fn extremes_equal_the_per_particle_maxima() {
        let mut f = Fluid::<D2>::default();
        for i in 0..5000u32 {
            // A deterministic scramble of densities, speeds and accelerations.
            let s = (i.wrapping_mul(2_654_435_761) >> 8) as f64 / (1u32 << 24) as f64;
            let t = (i.wrapping_mul(40_503) % 9973) as f64 / 9973.0;
            f.push(Vector::new(s, t), 990.0 + 25.0 * s, 1.0);
            let n = f.len() - 1;
            f.vel[n] = Vector::new(3.0 * t - 1.5, 2.0 * s - 0.7);
            f.acc[n] = Vector::new(100.0 * s * t, -9.81 + 40.0 * (t - s));
        }
        for gamma in [7.0, 2.0] {
            let eos = Tait {
                rho0: 1000.0,
                c0: 35.0,
                gamma,
                p0: 0.0,
                d1: 0.0,
                p_min: f64::NEG_INFINITY,
            };
            let c = f
                .rho
                .iter()
                .map(|&r| eos.sound_speed(r))
                .fold(0.0, f64::max);
            let u = f.vel.iter().map(|v| v.length()).fold(0.0, f64::max);
            let a = f.acc.iter().map(|v| v.length()).fold(0.0, f64::max);
            assert_eq!(extremes(&f, &eos), (c, u, a), "gamma = {gamma}");
            assert_eq!(extremes(&Fluid::<D2>::default(), &eos), (0.0, 0.0, 0.0));
        }
    }
}

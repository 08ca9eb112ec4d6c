//! SPEC §8 predictor–corrector (Monaghan) and the SPEC §2 time step.

use crate::dim::Vector;
use crate::eos::Tait;
use crate::particles::Fluid;
use rayon::prelude::*;

/// SPEC §2: Δt = CFL · min( h/(c_max + u_max), sqrt(h/|f|_max), h²/ν_max ). A criterion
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
pub fn extremes(fluid: &Fluid, eos: &Tait) -> (f64, f64, f64) {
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

/// SPEC §8 predictor: the state at n + ½ = (current state, n) + `tau` × (derivatives at
/// n), with τ = Δt/2, written into the start-of-step arrays, which then swap with the
/// state's: afterwards the state is the one at n + ½ and the start-of-step arrays hold the
/// state at n, as [`advance`] needs them. No copy of the state is taken at the start of
/// the step (40 bytes read and written per particle); the start-of-step arrays hold
/// nothing between steps.
///
/// `post` is [`advance`]'s: it sees each new position, velocity and density in the same
/// pass and returns the wall reflections and a runtime guard's verdict, summed over the
/// fluid (independent of the thread count).
pub fn predict<F>(fluid: &mut Fluid, tau: f64, post: F) -> (usize, usize)
where
    F: Fn(&mut Vector, &mut Vector, f64) -> (usize, bool) + Sync,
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
    assert!(pos_n.len() == n && vel_n.len() == n && rho_n.len() == n);
    let sums = pos_n
        .par_iter_mut()
        .zip(vel_n.par_iter_mut())
        .zip(rho_n.par_iter_mut())
        .enumerate()
        .with_min_len(4096)
        .map(|(i, ((x, u), r))| {
            *x = pos[i] + drdt[i] * tau;
            *u = vel[i] + acc[i] * tau;
            *r = rho[i] + drho[i] * tau;
            let (n, bad) = post(x, u, *r);
            (n, usize::from(bad))
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    std::mem::swap(pos, pos_n);
    std::mem::swap(vel, vel_n);
    std::mem::swap(rho, rho_n);
    sums
}

/// Sets the state to (start-of-step state) + `tau` × (last derivatives) (the pressure is the
/// equation of state's at the new density, computed where it is read). With τ = Δt after
/// [`predict`] (which left the state at n in the start-of-step arrays) this is the SPEC §8
/// corrector and final advance, r^{n+1} = 2 r^{½} − r^n = r^n + Δt V^{½}.
///
/// `post` then sees each particle's new position, velocity and density, in the same pass:
/// it may move the particle back into the domain, and returns the number of wall
/// reflections and whether the particle fails a runtime guard. The sums of both over the
/// fluid are returned (independent of the thread count).
pub fn advance<F>(fluid: &mut Fluid, tau: f64, post: F) -> (usize, usize)
where
    F: Fn(&mut Vector, &mut Vector, f64) -> (usize, bool) + Sync,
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
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(rho.par_iter_mut())
        .enumerate()
        .with_min_len(4096)
        .map(|(i, ((x, u), r))| {
            *x = pos_n[i] + drdt[i] * tau;
            *u = vel_n[i] + acc[i] * tau;
            *r = rho_n[i] + drho[i] * tau;
            let (n, bad) = post(x, u, *r);
            (n, usize::from(bad))
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::Vector;

    /// The predictor leaves the state at n in the start-of-step arrays and the state at
    /// n + τ in the state's, each entry the SPEC §8 sum x + τ ẋ in one rounding; the final
    /// advance then starts from the state at n, whatever the start-of-step arrays held
    /// before the step.
    #[test]
    fn predict_keeps_the_state_at_n_for_the_final_advance() {
        let mut f = Fluid::default();
        for i in 0..3000u32 {
            let s = (i.wrapping_mul(2_654_435_761) >> 8) as f64 / (1u32 << 24) as f64;
            f.push(Vector::new(s, 1.0 - s), 1000.0 + s, 1.0);
            let n = f.len() - 1;
            f.vel[n] = Vector::new(0.3 * s, -0.2);
            f.acc[n] = Vector::new(-9.81 * s, 4.0);
            f.drdt[n] = f.vel[n] + Vector::new(1e-3, 0.0);
            f.drho[n] = 50.0 * (s - 0.5);
            // Whatever an earlier step or a reorder left there.
            f.pos_n[n] = Vector::splat(f64::NAN);
            f.vel_n[n] = Vector::splat(f64::NAN);
            f.rho_n[n] = f64::NAN;
        }
        let start = f.clone();
        let (tau, dt) = (1.25e-4, 2.5e-4);
        let (n, bad) = predict(&mut f, tau, |_, _, r| (1, r > 1000.5));
        assert_eq!(n, 3000);
        assert_eq!(bad, f.rho.iter().filter(|&&r| r > 1000.5).count());
        assert!(bad > 0 && bad < 3000);
        for i in 0..f.len() {
            assert_eq!(f.pos_n[i], start.pos[i]);
            assert_eq!(f.vel_n[i], start.vel[i]);
            assert_eq!(f.rho_n[i].to_bits(), start.rho[i].to_bits());
            assert_eq!(f.pos[i], start.pos[i] + start.drdt[i] * tau);
            assert_eq!(f.vel[i], start.vel[i] + start.acc[i] * tau);
            assert_eq!(f.rho[i], start.rho[i] + start.drho[i] * tau);
        }
        advance(&mut f, dt, |_, _, _| (0, false));
        for i in 0..f.len() {
            assert_eq!(f.pos[i], start.pos[i] + start.drdt[i] * dt);
            assert_eq!(f.vel[i], start.vel[i] + start.acc[i] * dt);
            assert_eq!(f.rho[i], start.rho[i] + start.drho[i] * dt);
        }
    }

    /// The maxima taken once over ρ, |u|² and |a|² equal the per-particle maxima of c(ρ),
    /// |u| and |a| bit for bit, for a whole exponent (γ = 7, via ρ) and a fractional one
    /// (γ = 2, per particle).
    #[test]
    fn extremes_equal_the_per_particle_maxima() {
        let mut f = Fluid::default();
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
            assert_eq!(extremes(&Fluid::default(), &eos), (0.0, 0.0, 0.0));
        }
    }
}

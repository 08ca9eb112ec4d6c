//! SPEC §8 predictor–corrector (Monaghan) and the SPEC §2 time step.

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
pub fn extremes(fluid: &Fluid, eos: &Tait) -> (f64, f64, f64) {
    (0..fluid.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| {
            (
                eos.sound_speed(fluid.rho[i]),
                fluid.vel[i].length(),
                fluid.acc[i].length(),
            )
        })
        .reduce(
            || (0.0, 0.0, 0.0),
            |a, b| (a.0.max(b.0), a.1.max(b.1), a.2.max(b.2)),
        )
}

/// Sets the state to (start-of-step state) + `tau` × (last derivatives), and the pressure
/// from the new density. With τ = Δt/2 this is the SPEC §8 predictor (and corrector); with
/// τ = Δt it is the final advance, r^{n+1} = 2 r^{½} − r^n = r^n + Δt V^{½}.
pub fn advance(fluid: &mut Fluid, eos: &Tait, tau: f64) {
    let Fluid {
        pos,
        vel,
        rho,
        p,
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
        .zip(p.par_iter_mut())
        .enumerate()
        .with_min_len(4096)
        .for_each(|(i, (((x, u), r), pr))| {
            *x = pos_n[i] + drdt[i] * tau;
            *u = vel_n[i] + acc[i] * tau;
            *r = rho_n[i] + drho[i] * tau;
            *pr = eos.pressure(*r);
        });
}

//! Range and consistency checks of a typed case. All problems are collected and reported
//! together; each names the key, the value and what is allowed.

mod body;
mod dimension;
mod mesh;
mod probes;
mod rheology;

use super::schema::{Case, WallModel};
use crate::physics::params::Dissipation;
use body::check_body;
use dimension::check_dimension;
use probes::{check_gauges, check_sensors};
use rheology::check_rheology;
use std::fmt;

/// One problem with a case.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted key path.
    pub key: String,
    /// The offending value, as written.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` = {}: {}", self.key, self.value, self.allowed)
    }
}

/// Errors stop the run; warnings are printed.
#[derive(Debug, Clone, Default)]
pub struct Validation {
    /// Values that make the case unusable.
    pub errors: Vec<Problem>,
    /// Physically doubtful choices.
    pub warnings: Vec<Problem>,
}

/// A value as shown in a message: numbers whose plain decimal form is long (1e-300 prints
/// 300 digits) in scientific notation.
fn shown(value: impl fmt::Display) -> String {
    let v = value.to_string();
    match v.parse::<f64>() {
        Ok(x) if v.len() > 12 => format!("{x:e}"),
        _ => v,
    }
}

struct Checker<'a> {
    v: &'a mut Validation,
}

impl Checker<'_> {
    fn err(
        &mut self,
        key: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) {
        self.v.errors.push(Problem {
            key: key.into(),
            value: shown(value),
            allowed: allowed.into(),
        });
    }
    fn warn(
        &mut self,
        key: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) {
        self.v.warnings.push(Problem {
            key: key.into(),
            value: shown(value),
            allowed: allowed.into(),
        });
    }
    fn positive(&mut self, key: &str, x: f64, unit: &str) -> bool {
        if !(x.is_finite() && x > 0.0) {
            self.err(
                key,
                x,
                format!("must be a positive, finite number ({unit})"),
            );
            return false;
        }
        true
    }
    fn non_negative(&mut self, key: &str, x: f64, unit: &str) {
        if !(x.is_finite() && x >= 0.0) {
            self.err(
                key,
                x,
                format!("must be zero or a positive, finite number ({unit})"),
            );
        }
    }
    /// `x` must be a finite number in [lo, hi]; `allowed` says so to the user.
    fn within(&mut self, key: &str, x: f64, (lo, hi): (f64, f64), allowed: &str) {
        if !(x.is_finite() && (lo..=hi).contains(&x)) {
            self.err(key, x, allowed);
        }
    }
    /// A reference table named by the case must exist ([`crate::reference`]).
    fn reference(&mut self, key: &str, name: &str) {
        if let Some(allowed) = crate::reference::problem(name) {
            self.err(key, format!("\"{name}\""), allowed);
        }
    }
    fn finite(&mut self, key: &str, x: f64, unit: &str) {
        if !x.is_finite() {
            self.err(key, x, format!("must be a finite number ({unit})"));
        }
    }
}

/// Checks every value of `case` (after [`Case::resolve`]).
pub fn validate(case: &Case) -> Validation {
    let mut v = Validation::default();
    let mut c = Checker { v: &mut v };

    if case.name.trim().is_empty() {
        c.err("name", "\"\"", "must be a non-empty name");
    }
    let tank_ok = c.positive("tank.length", case.tank.length, "m")
        & c.positive("tank.height", case.tank.height, "m");

    let f = &case.fluid;
    c.positive("fluid.rho0", f.rho0, "kg/m³");
    c.positive("fluid.c0", f.c0, "m/s");
    if !(f.gamma.is_finite() && f.gamma >= 1.0) {
        c.err(
            "fluid.gamma",
            f.gamma,
            "must be a number ≥ 1 (the paper uses 7)",
        );
    }
    c.finite("fluid.p0", f.p0, "Pa");
    if !(f.d1.is_finite() && f.d1 < 1.0) {
        c.err("fluid.d1", f.d1, "must be a finite number below 1");
    }
    if let Some(p_min) = f.p_min
        && !(p_min.is_finite() && p_min <= f.p0)
    {
        c.err(
            "fluid.p_min",
            p_min,
            format!(
                "must be a finite pressure (Pa) at or below the background pressure fluid.p0 = {} (leave it out for no floor)",
                f.p0
            ),
        );
    }
    check_dimension(&mut c, case);

    let n = &case.numerics;
    let dx_ok = c.positive("numerics.dx", n.dx, "m");
    let (lo, hi) = n.kernel.sensible_h_over_dx();
    if c.positive("numerics.h_over_dx", n.h_over_dx, "–") && !(lo..=hi).contains(&n.h_over_dx) {
        c.warn(
            "numerics.h_over_dx",
            n.h_over_dx,
            format!(
                "outside the sensible range {lo}–{hi} for the {:?} kernel",
                n.kernel
            ),
        );
    }
    if !(n.cfl >= 0.1 && n.cfl < 0.25) {
        c.err(
            "numerics.cfl",
            n.cfl,
            "must lie in [0.1, 0.25) (method.md §2)",
        );
    }
    c.within(
        "numerics.xsph_eps",
        n.xsph_eps,
        (0.0, 1.0),
        "must lie in [0, 1]",
    );
    c.within(
        "numerics.delta_sph",
        n.delta_sph,
        (0.0, 1.0),
        "must lie in [0, 1] (0 = off, 0.1 usual)",
    );
    if n.dissipation == Dissipation::Riemann {
        if n.delta_sph != 0.0 {
            c.err(
                "numerics.delta_sph",
                n.delta_sph,
                "must be 0 with numerics.dissipation = \"riemann\" (its density term (2.13) replaces δ-SPH)",
            );
        }
        if n.artificial_viscosity == Some(true) {
            c.err(
                "numerics.artificial_viscosity",
                true,
                "must be false with numerics.dissipation = \"riemann\" (its term (2.14) replaces Π_ij)",
            );
        }
        if !(n.riemann_limiter > 0.0 && n.riemann_limiter.is_finite()) {
            c.err(
                "numerics.riemann_limiter",
                n.riemann_limiter,
                "must be a positive number (–; Zhang et al. 2017: 3)",
            );
        }
    }
    if n.verlet_euler_every == 0 {
        c.err(
            "numerics.verlet_euler_every",
            0,
            "must be a whole number of steps ≥ 1 (1: every step an Euler step)",
        );
    }
    if n.reinit_every == 0 {
        c.err(
            "numerics.reinit_every",
            0,
            "must be a whole number of steps ≥ 1",
        );
    }
    if !(1..=8).contains(&n.cells_per_support) {
        c.err(
            "numerics.cells_per_support",
            n.cells_per_support,
            "must be a whole number from 1 to 8",
        );
    }
    if n.reorder_every == 0 {
        c.err(
            "numerics.reorder_every",
            0,
            "must be a whole number of steps ≥ 1",
        );
    }
    if !(n.mls_max_condition.is_finite() && n.mls_max_condition > 1.0) {
        c.err(
            "numerics.mls_max_condition",
            n.mls_max_condition,
            "must be a finite number > 1",
        );
    }

    let av = &case.viscosity;
    c.non_negative("viscosity.alpha", av.alpha, "–");
    c.non_negative("viscosity.beta", av.beta, "–");
    c.positive("viscosity.eta_over_h", av.eta_over_h, "–");
    c.non_negative("viscosity.balsara_eps", av.balsara_eps, "–");

    c.within(
        "fluid.jitter_over_dx",
        case.fluid.jitter_over_dx,
        (0.0, 0.1),
        "must lie in [0, 0.1] (a fraction of dx; 1e-6 for an ensemble)",
    );
    let sh = &case.shifting;
    c.non_negative("shifting.coefficient", sh.coefficient, "–");
    c.non_negative("shifting.r", sh.r, "–");
    if sh.n < 1 {
        c.err(
            "shifting.n",
            sh.n,
            "must be a whole number ≥ 1 (Sun et al. 2017: 4)",
        );
    }
    c.within(
        "shifting.surface_divergence",
        sh.surface_divergence,
        (0.0, 1.0),
        "must lie in [0, 1] (a fraction of the bulk ∇·r = DIM; 0.75 is the usual)",
    );
    c.within(
        "shifting.splash_divergence",
        sh.splash_divergence,
        (0.0, sh.surface_divergence),
        "must lie in [0, shifting.surface_divergence]",
    );
    c.positive("shifting.max_over_dx", sh.max_over_dx, "–");

    let b = &case.boundary;
    // Without fluid the resolved default 5 g H is zero; the missing blocks are the error.
    if let Some(d0) = b.d0.filter(|_| !case.fluid.blocks.is_empty()) {
        c.positive("boundary.d0", d0, "m²/s²");
    }
    c.positive("boundary.r0_over_dx", b.r0_over_dx, "–");
    c.positive("boundary.spacing_over_dx", b.spacing_over_dx, "–");
    if b.p1 <= b.p2 || b.p2 < 1 {
        c.err(
            "boundary.p1",
            format!("{} (p2 = {})", b.p1, b.p2),
            "needs p1 > p2 ≥ 1 so the force repels (method.md §4: 12 and 6)",
        );
    }
    for (i, pl) in b.polylines.iter().enumerate() {
        if pl.points.len() < 2 {
            c.err(
                format!("boundary.polylines[{i}].points"),
                pl.points.len(),
                "needs at least two points",
            );
        }
    }

    let t = &case.time;
    c.positive("time.t_end", t.t_end, "s");
    c.positive("time.output_every", t.output_every, "s");
    c.non_negative("time.vtk_every", t.vtk_every, "s");

    let g = &case.guards;
    if !(g.rho_ratio_min > 0.0 && g.rho_ratio_min < 1.0) {
        c.err(
            "guards.rho_ratio_min",
            g.rho_ratio_min,
            "must lie in (0, 1)",
        );
    }
    if !(g.rho_ratio_max > 1.0 && g.rho_ratio_max.is_finite()) {
        c.err(
            "guards.rho_ratio_max",
            g.rho_ratio_max,
            "must be a finite number > 1",
        );
    }
    c.positive("guards.dt_min", g.dt_min, "s");

    if let Some(dt) = n.fixed_dt
        && c.positive("numerics.fixed_dt", dt, "s")
        && dx_ok
        && f.c0.is_finite()
        && f.c0 > 0.0
    {
        // The acoustic part of method.md §2 at rest: the largest step the criterion would take.
        let acoustic = n.cfl * n.h_over_dx * n.dx / f.c0;
        if dt > acoustic {
            c.warn(
                "numerics.fixed_dt",
                dt,
                format!(
                    "exceeds the method.md §2 acoustic limit cfl·h/c0 = {acoustic:.3e} s: the run may go unstable"
                ),
            );
        }
    }
    if f.blocks.is_empty() {
        c.err("fluid.blocks", "[]", "needs at least one block of fluid");
    }
    for (i, blk) in f.blocks.iter().enumerate() {
        let key = format!("fluid.blocks[{i}]");
        let shown = format!("x = {:?}, z = {:?}", blk.x, blk.z);
        if !blk.x.iter().chain(&blk.z).all(|v| v.is_finite())
            || blk.x[1] <= blk.x[0]
            || blk.z[1] <= blk.z[0]
        {
            c.err(
                &key,
                &shown,
                "needs finite ranges with x[0] < x[1] and z[0] < z[1] (m)",
            );
            continue;
        }
        if tank_ok {
            let inside = blk.x[0] >= 0.0
                && blk.x[1] <= case.tank.length
                && blk.z[0] >= 0.0
                && blk.z[1] <= case.tank.height;
            if !inside {
                c.err(
                    &key,
                    &shown,
                    format!(
                        "lies outside the tank: blocks must fit in x ∈ [0, {}] and z ∈ [0, {}] (m)",
                        case.tank.length, case.tank.height
                    ),
                );
            }
        }
        if dx_ok && (blk.x[1] - blk.x[0] < n.dx || blk.z[1] - blk.z[0] < n.dx) {
            c.err(
                &key,
                &shown,
                format!("is thinner than one particle spacing dx = {} m", n.dx),
            );
        }
    }
    if dx_ok && tank_ok {
        let cells = (case.tank.length / n.dx) * (case.fluid_height().max(n.dx) / n.dx);
        if cells > 5.0e8 {
            c.err(
                "numerics.dx",
                n.dx,
                "gives more than 5e8 particles; use a larger spacing",
            );
        }
    }
    if case.tank.walls == WallModel::Repulsive && case.tank.closed_top {
        c.err(
            "tank.closed_top",
            true,
            "is only available with tank.walls = \"mirror\"",
        );
    }
    // method.md §2: c0 ≈ 10 U_max. The largest speed of a collapsing column is about 2 sqrt(g H).
    let (u_est, what) = match f.u_max {
        Some(u) => {
            c.positive("fluid.u_max", u, "m/s");
            (u, "fluid.u_max")
        }
        None => (
            2.0 * (case.gravity_magnitude() * case.fluid_height()).sqrt(),
            "2 sqrt(g H)",
        ),
    };
    if f.c0.is_finite() && u_est.is_finite() && f.c0 < 10.0 * u_est {
        c.warn(
            "fluid.c0",
            f.c0,
            format!(
                "is below 10 × the largest expected speed ({what} = {u_est:.3} m/s): density errors above 1 % are likely"
            ),
        );
    }
    check_rheology(&mut c, case);
    check_body(&mut c, case);
    if case.tank.periodic_x {
        if case.tank.walls != WallModel::Mirror {
            c.err(
                "tank.periodic_x",
                true,
                "is only available with tank.walls = \"mirror\"",
            );
        }
        let support = case.numerics.kernel.support() * case.h();
        if dx_ok && tank_ok {
            let cells = case.tank.length / n.dx;
            if (cells - cells.round()).abs() > 1e-6 * cells.max(1.0) {
                c.err(
                    "tank.length",
                    case.tank.length,
                    format!(
                        "must be a whole number of particle spacings when tank.periodic_x = true (dx = {} m gives {cells:.4})",
                        n.dx
                    ),
                );
            }
            if case.tank.length < 2.0 * support {
                c.err(
                    "tank.length",
                    case.tank.length,
                    format!(
                        "must be at least two kernel supports ({:.4e} m) when periodic",
                        2.0 * support
                    ),
                );
            }
        }
    }
    if let Some(ch) = &case.channel {
        if !case.tank.periodic_x || !case.tank.closed_top {
            c.err(
                "channel",
                "present",
                "needs tank.periodic_x = true and tank.closed_top = true (plates at z = 0 and z = tank.height)",
            );
        }
        if !(ch.plug_tolerance > 0.0 && ch.plug_tolerance < 0.5) {
            c.err(
                "channel.plug_tolerance",
                ch.plug_tolerance,
                "must lie in (0, 0.5)",
            );
        }
        for (i, &t) in ch.times.iter().enumerate() {
            c.positive(&format!("channel.times[{i}]"), t, "s");
        }
        use super::schema::ChannelExact;
        use crate::rheology::Model;
        let m = case.rheology.model;
        match ch.exact {
            ChannelExact::Transient if m != Model::Newtonian => c.err(
                "channel.exact",
                "\"transient\"",
                format!(
                    "the start-up series is Newtonian only; rheology.model is \"{}\"",
                    m.name()
                ),
            ),
            ChannelExact::Steady
                if !matches!(
                    m,
                    Model::Newtonian
                        | Model::PowerLaw
                        | Model::Bingham
                        | Model::HerschelBulkley
                        | Model::Papanastasiou
                ) =>
            {
                c.err(
                    "channel.exact",
                    "\"steady\"",
                    format!(
                        "has no exact solution for rheology.model = \"{}\" (newtonian, power-law, bingham, herschel-bulkley, papanastasiou)",
                        m.name()
                    ),
                )
            }
            _ => {}
        }
    }
    if let Some(db) = &case.dambreak {
        c.positive("dambreak.l0", db.l0, "m");
        c.positive("dambreak.h0", db.h0, "m");
        c.positive("dambreak.front_gap_over_dx", db.front_gap_over_dx, "–");
        c.positive("dambreak.speed_window", db.speed_window, "– (T* units)");
        for (k, name) in db.reference.iter().enumerate() {
            c.reference(&format!("dambreak.reference[{k}]"), name);
        }
    }
    if let Some(s) = &case.sensors {
        check_sensors(&mut c, case, s);
    }
    if let Some(g) = &case.gauges {
        check_gauges(&mut c, case, g);
    }
    v
}

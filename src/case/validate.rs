//! Range and consistency checks of a typed case. All problems are collected and reported
//! together; each names the key, the value and what is allowed.

use super::schema::{BodyMotion, BodyShape, Case, WallModel};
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
    /// A reference table named by the case must exist (`analysis::reference`).
    fn reference(&mut self, key: &str, name: &str) {
        if let Some(allowed) = crate::analysis::reference::problem(name) {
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
    c.finite("fluid.gravity[0]", f.gravity[0], "m/s²");
    c.finite("fluid.gravity[1]", f.gravity[1], "m/s²");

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
    v
}

/// The `[rheology]` table: each model's required parameters present and in range, no
/// parameter a model does not use, and a finite cap where μ diverges at rest.
fn check_rheology(c: &mut Checker, case: &Case) {
    use crate::rheology::Model;
    let r = &case.rheology;
    let m = r.model;
    let model = m.name();
    // (key, value, used by this model, required, unit)
    let uses = |k: &str| -> (bool, bool) {
        match (m, k) {
            (Model::None, _) => (false, false),
            (_, "mu") => (true, true),
            (Model::Newtonian, _) => (false, false),
            (Model::PowerLaw, "n") => (true, true),
            (Model::Bingham, "tau_y") => (true, true),
            (Model::Bingham, "alpha") => (true, false),
            (Model::Bingham, "n") => (true, false),
            (Model::HerschelBulkley, "tau_y" | "n") => (true, true),
            (Model::HerschelBulkley, "alpha") => (true, false),
            (Model::Papanastasiou, "tau_y" | "papanastasiou_m") => (true, true),
            (Model::Papanastasiou, "n") => (true, false),
            (Model::Cross | Model::Carreau, "n" | "lambda") => (true, true),
            (Model::Cross | Model::Carreau, "mu_inf") => (true, false),
            _ => (false, false),
        }
    };
    let params: [(&str, Option<f64>, &str); 7] = [
        ("mu", r.mu, "Pa·s or Pa·sⁿ"),
        ("n", r.n, "–"),
        ("tau_y", r.tau_y, "Pa"),
        ("alpha", r.alpha, "–"),
        ("papanastasiou_m", r.papanastasiou_m, "s"),
        ("mu_inf", r.mu_inf, "Pa·s"),
        ("lambda", r.lambda, "s"),
    ];
    for (k, v, unit) in params {
        let key = format!("rheology.{k}");
        let (used, required) = uses(k);
        match v {
            None if required => c.err(
                &key,
                "(missing)",
                format!("is required by rheology.model = \"{model}\" ({unit})"),
            ),
            Some(x) if !used => c.err(
                &key,
                x,
                format!("is not a parameter of rheology.model = \"{model}\"; remove it"),
            ),
            Some(x) => match k {
                "tau_y" | "mu_inf" => c.non_negative(&key, x, unit),
                "alpha" => {
                    if !(x.is_finite() && x >= 1.0) {
                        c.err(&key, x, "must be a finite number ≥ 1 (method.md §7: 100)");
                    }
                }
                _ => {
                    c.positive(&key, x, unit);
                }
            },
            None => {}
        }
    }
    if m == Model::Bingham && r.n.is_some_and(|n| n != 1.0) {
        c.err(
            "rheology.n",
            r.n.unwrap_or(1.0),
            "must be 1 for model bingham (use herschel-bulkley for n ≠ 1)",
        );
    }
    if r.mu_max.is_nan() || r.mu_max <= 0.0 {
        c.err(
            "rheology.mu_max",
            r.mu_max,
            "must be a positive number (Pa·s) or left out (no cap)",
        );
    } else if r.diverges_at_rest() && r.mu_max.is_infinite() {
        c.err(
            "rheology.mu_max",
            "(no cap)",
            format!(
                "must be set: with rheology.model = \"{model}\" and n < 1 the viscosity is infinite at rest (|D| = 0)"
            ),
        );
    }
    if !(r.eta_over_h >= 0.0 && r.eta_over_h < 1.0) {
        c.err(
            "rheology.eta_over_h",
            r.eta_over_h,
            "must lie in [0, 1) (–; method.md §7: 0.1)",
        );
    }
    if m != Model::None && case.uses_artificial_viscosity() {
        c.warn(
            "numerics.artificial_viscosity",
            true,
            "is on together with a physical viscosity (the paper runs non-Newtonian fluids without it, method.md §7)",
        );
    }
}

/// The `[body]` table: shape, mass, sensor, times, and that it starts inside the tank.
fn check_body(c: &mut Checker, case: &Case) {
    let Some(b) = &case.body else {
        return;
    };
    let mut shape_ok = true;
    match b.shape {
        BodyShape::Wedge => {
            if !(b.deadrise_deg.is_finite() && b.deadrise_deg > 0.0 && b.deadrise_deg < 90.0) {
                c.err(
                    "body.deadrise_deg",
                    b.deadrise_deg,
                    "must lie in (0, 90) degrees",
                );
                shape_ok = false;
            }
            shape_ok &= c.positive("body.breadth", b.breadth, "m");
            c.non_negative("body.side_height", b.side_height, "m");
            if !b.vertices.is_empty() {
                c.err(
                    "body.vertices",
                    format!("{} vertices", b.vertices.len()),
                    "are used only with body.shape = \"polygon\"",
                );
            }
        }
        BodyShape::Polygon => {
            if b.vertices.len() < 3 {
                c.err(
                    "body.vertices",
                    format!("{} vertices", b.vertices.len()),
                    "body.shape = \"polygon\" needs at least 3 vertices [x, z] (m)",
                );
                shape_ok = false;
            } else if b.vertices.iter().flatten().any(|v| !v.is_finite()) {
                c.err("body.vertices", "non-finite", "must be finite numbers (m)");
                shape_ok = false;
            } else {
                let v = super::geometry::body_outline(b);
                if crate::polygon::signed_area(&v).abs() < 1e-12 {
                    c.err("body.vertices", "zero area", "must enclose an area");
                    shape_ok = false;
                }
            }
        }
    }
    c.positive("body.mass", b.mass, "kg per metre of length");
    c.finite("body.velocity", b.velocity, "m/s");
    c.finite("body.velocity_x", b.velocity_x, "m/s");
    c.finite("body.keel_height", b.keel_height, "m");
    c.positive("body.section_length", b.section_length, "m");
    c.positive("body.clearance_over_dx", b.clearance_over_dx, "–");
    c.within(
        "body.wall_offset_over_dx",
        b.wall_offset_over_dx,
        (0.0, 1.0),
        "must lie in [0, 1]",
    );
    c.non_negative("body.filter_window", b.filter_window, "s");
    c.positive("body.noise_window", b.noise_window, "s");
    for (key, name) in [
        ("body.force_reference", &b.force_reference),
        ("body.velocity_reference", &b.velocity_reference),
    ] {
        if let Some(name) = name {
            c.reference(key, name);
        }
    }
    if let Some(d0) = b.d0 {
        c.positive("body.d0", d0, "m²/s²");
    }
    let sl = c.positive("body.sensor_length_over_dx", b.sensor_length_over_dx, "–");
    let sd = c.positive("body.sensor_depth_over_h", b.sensor_depth_over_h, "–");
    let (dx, h) = (case.numerics.dx, case.h());
    let support = case.numerics.kernel.support() * h;
    if sl && sd {
        let reach = (0.25 * (b.sensor_length_over_dx * dx).powi(2)
            + 0.25 * (b.sensor_depth_over_h * h).powi(2))
        .sqrt();
        if reach > support {
            c.err(
                "body.sensor_depth_over_h",
                b.sensor_depth_over_h,
                format!(
                    "the sampling rectangle (S = {} dx, d = {} h) must fit in a circle of the kernel support {support:.4e} m around its centre; shorten it",
                    b.sensor_length_over_dx, b.sensor_depth_over_h
                ),
            );
        }
    }
    for (k, t) in b.cp_times.iter().enumerate() {
        if !(t.is_finite() && *t > 0.0) {
            c.err(
                format!("body.cp_times[{k}]"),
                t,
                "must be a positive time (s)",
            );
        }
    }
    if let Some(t) = b.field_time
        && !(t.is_finite() && t > 0.0)
    {
        c.err("body.field_time", t, "must be a positive time (s)");
    }
    if let Some(z) = b.free_surface {
        c.finite("body.free_surface", z, "m");
    }
    if !shape_ok || !b.keel_height.is_finite() {
        return;
    }
    // The body must start inside the tank.
    let zs = b.free_surface.unwrap_or_else(|| case.fluid_height());
    let x0 = b.x.unwrap_or(0.5 * case.tank.length);
    let (len, hgt) = (case.tank.length, case.tank.height);
    let outline = super::geometry::body_outline(b);
    // The smallest feature must span a few particle spacings.
    let shortest = outline
        .iter()
        .zip(outline.iter().cycle().skip(1))
        .map(|(a, c)| (*c - *a).length())
        .fold(f64::INFINITY, f64::min);
    if shortest.is_finite() && shortest < 2.0 * dx {
        c.warn(
            "body",
            format!("shortest edge {shortest:.4e} m"),
            format!(
                "is under 2 particle spacings (dx = {dx} m): that part of the body is not resolved"
            ),
        );
    }
    // Fluid covering the body at the start is removed; a free body started in the fluid
    // therefore starts out of equilibrium.
    let lowest = outline.iter().map(|v| v.y).fold(f64::INFINITY, f64::min);
    if b.motion == BodyMotion::Free && lowest + zs + b.keel_height < zs - dx {
        c.warn(
            "body.keel_height",
            b.keel_height,
            "puts a free body into the fluid at the start: the fluid it covers is removed and the body starts out of equilibrium",
        );
    }
    for v in outline {
        let (x, z) = (v.x + x0, v.y + zs + b.keel_height);
        if !(x > 0.0 && x < len && z > 0.0 && z < hgt) {
            c.err(
                "body",
                format!("vertex at ({x:.4}, {z:.4}) m"),
                format!(
                    "must start inside the tank (0, {len}) × (0, {hgt}) m: move body.x / body.keel_height or enlarge the tank"
                ),
            );
            break;
        }
    }
    if b.breadth.is_finite() && b.shape == BodyShape::Wedge && b.breadth < 10.0 * dx {
        c.warn(
            "body.breadth",
            b.breadth,
            format!("is under 10 particle spacings (dx = {dx} m): the body is barely resolved"),
        );
    }
}

//! Checks of the `[body]` table (method.md §6).

use super::Checker;
use crate::case::body_spec::{BodyMotion, BodyShape};
use crate::case::schema::Case;

/// The `[body]` table: shape, mass, sensor, times, and that it starts inside the tank.
pub(super) fn check_body(c: &mut Checker, case: &Case) {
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
                let v = crate::case::geometry::body_outline(b);
                if crate::polygon::signed_area(&v).abs() < 1e-12 {
                    c.err("body.vertices", "zero area", "must enclose an area");
                    shape_ok = false;
                }
            }
        }
        // Read and placed by the 3D checks (`validate::dimension`).
        BodyShape::Mesh => {
            if b.mesh.is_none() {
                c.err(
                    "body.mesh",
                    "(absent)",
                    "is required with body.shape = \"mesh\": the STL file of the body's surface",
                );
            }
            c.positive(
                "body.mesh_scale",
                b.mesh_scale,
                "m per unit of the STL file",
            );
        }
    }
    if b.shape != BodyShape::Mesh && b.mesh.is_some() {
        c.err(
            "body.mesh",
            format!("{:?}", b.mesh.as_deref().unwrap_or_default()),
            "is used only with body.shape = \"mesh\"",
        );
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
    c.within(
        "body.pressure_min_kernel_sum",
        b.pressure_min_kernel_sum,
        (0.0, 1.0),
        "must lie in [0, 1] (the fluid's share of a full kernel; ½ at a flat wall)",
    );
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
    c.positive("body.similarity_bin", b.similarity_bin, "– (z/(V t))");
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
    let outline = crate::case::geometry::body_outline(b);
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
        if !((0.0..=len).contains(&x) && (0.0..=hgt).contains(&z)) {
            c.err(
                "body",
                format!("vertex at ({x:.4}, {z:.4}) m"),
                format!(
                    "must start inside the tank [0, {len}] × [0, {hgt}] m (on a wall at most): move body.x / body.keel_height or enlarge the tank"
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

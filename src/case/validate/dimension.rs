//! Checks of the keys that depend on the number of space dimensions (`dimension`,
//! `fluid.gravity`, `tank.width`, `tank.periodic_y`, `fluid.blocks[].y`), and of what the
//! 3D cases do not have yet (docs/dimensions.md).

use super::Checker;
use crate::boundary::Slip;
use crate::case::body_spec::{BodyBoundary, BodyShape, BodySpec, PressureReading};
use crate::case::schema::{Case, WallModel};

/// `dimension` and the keys whose form follows it.
pub(super) fn check_dimension(c: &mut Checker, case: &Case) {
    let d = case.dimension;
    let g = case.gravity_components();
    if !(d == 2 || d == 3) {
        c.err("dimension", d, "must be 2 or 3");
    } else if g.len() != d {
        let form = if d == 2 { "[x, z]" } else { "[x, y, z]" };
        c.err(
            "fluid.gravity",
            format!("{g:?}"),
            format!("must have {d} components {form} in a {d}D case (m/s²)"),
        );
    }
    for (a, v) in g.iter().enumerate() {
        c.finite(&format!("fluid.gravity[{a}]"), *v, "m/s²");
    }
    match d {
        2 => check_plane(c, case),
        3 => check_solid(c, case),
        _ => {}
    }
}

/// A 2D case has none of the 3D keys.
fn check_plane(c: &mut Checker, case: &Case) {
    let only_3d = "is a 3D key: remove it, or set dimension = 3";
    if let Some(w) = case.tank.width {
        c.err("tank.width", w, only_3d);
    }
    if case.tank.periodic_y {
        c.err("tank.periodic_y", true, only_3d);
    }
    if let Some(y) = case.time.plane_y {
        c.err("time.plane_y", y, only_3d);
    }
    for (i, blk) in case.fluid.blocks.iter().enumerate() {
        if let Some(y) = blk.y {
            c.err(format!("fluid.blocks[{i}].y"), format!("{y:?}"), only_3d);
        }
    }
    if let Some(b) = &case.body {
        for (key, v) in [("body.y", b.y), ("body.length", b.length)] {
            if let Some(v) = v {
                c.err(key, v, only_3d);
            }
        }
        if b.shape == BodyShape::Mesh {
            c.err("body.shape", "\"mesh\"", only_3d);
        }
    }
}

/// A 3D case: the tank's width, the blocks' y-ranges, the periodic width, the particle
/// count, and the features that are 2D only for now.
fn check_solid(c: &mut Checker, case: &Case) {
    let dx = case.numerics.dx;
    let dx_ok = dx.is_finite() && dx > 0.0;
    let Some(width) = case.tank.width else {
        c.err(
            "tank.width",
            "(absent)",
            "is required in a 3D case: the tank's inner width along y (m)",
        );
        return;
    };
    if !c.positive("tank.width", width, "m") {
        return;
    }
    if let Some(y) = case.time.plane_y
        && !(y.is_finite() && (0.0..=width).contains(&y))
    {
        c.err(
            "time.plane_y",
            y,
            format!("must lie in the tank: 0 ≤ y ≤ tank.width = {width} (m)"),
        );
    }
    for (i, blk) in case.fluid.blocks.iter().enumerate() {
        let Some(y) = blk.y else { continue };
        let key = format!("fluid.blocks[{i}].y");
        if !(y.iter().all(|v| v.is_finite()) && y[0] < y[1]) {
            c.err(
                &key,
                format!("{y:?}"),
                "needs a finite range with y[0] < y[1] (m)",
            );
        } else if y[0] < 0.0 || y[1] > width {
            c.err(
                &key,
                format!("{y:?}"),
                format!("lies outside the tank: blocks must fit in y ∈ [0, {width}] (m)"),
            );
        } else if dx_ok && y[1] - y[0] < dx {
            c.err(
                &key,
                format!("{y:?}"),
                format!("is thinner than one particle spacing dx = {dx} m"),
            );
        }
    }
    if case.tank.periodic_y && dx_ok {
        let cells = width / dx;
        if (cells - cells.round()).abs() > 1e-6 * cells.max(1.0) {
            c.err(
                "tank.width",
                width,
                format!(
                    "must be a whole number of particle spacings when tank.periodic_y = true (dx = {dx} m gives {cells:.4})"
                ),
            );
        }
        let support = case.numerics.kernel.support() * case.h();
        if width < 2.0 * support {
            c.err(
                "tank.width",
                width,
                format!(
                    "must be at least two kernel supports ({:.4} m) when tank.periodic_y = true",
                    2.0 * support
                ),
            );
        }
    }
    if dx_ok {
        let n = case.tank.length / dx * (width / dx) * (case.fluid_height().max(dx) / dx);
        if n > 5.0e8 {
            c.err(
                "numerics.dx",
                dx,
                "gives more than 5e8 particles in 3D; use a larger spacing",
            );
        }
    }
    let not_yet = "is not available in 3D yet (docs/dimensions.md lists what 3D has)";
    if case.tank.walls != WallModel::Mirror {
        c.err(
            "tank.walls",
            "\"repulsive\"",
            format!("{not_yet}: use \"mirror\""),
        );
    }
    if !case.boundary.polylines.is_empty() {
        let n = case.boundary.polylines.len();
        c.err("boundary.polylines", format!("{n} polylines"), not_yet);
    }
    if let Some(b) = &case.body {
        check_body_3d(c, case, b);
    }
    if case.dambreak.is_some() {
        c.err("dambreak", "[dambreak]", not_yet);
    }
    if case.channel.is_some() {
        c.err("channel", "[channel]", not_yet);
    }
}

/// A 3D body is a section extruded along y ([`Body::extruded`](crate::body::Body)): over
/// `body.length` with closed ends, inside the tank's width, or without it across the whole
/// periodic width; or a closed mesh ([`super::mesh`]); held by dummy particles with its
/// pressure read by the kernel.
fn check_body_3d(c: &mut Checker, case: &Case, b: &BodySpec) {
    let width = case.tank.width.unwrap_or(f64::NAN);
    match b.length {
        _ if b.shape == BodyShape::Mesh => super::mesh::check_mesh(c, case, b),
        None if !case.tank.periodic_y => c.err(
            "body.length",
            "(absent)",
            "is required in 3D unless tank.periodic_y = true: the body's length along y (m); without it the section spans the periodic width",
        ),
        None => {
            if let Some(y) = b.y {
                c.err(
                    "body.y",
                    y,
                    "needs body.length: a section across the periodic width has no y of its own",
                );
            }
        }
        Some(length) => {
            let dx = case.numerics.dx;
            if c.positive("body.length", length, "m") && length < dx {
                c.err(
                    "body.length",
                    length,
                    format!("is shorter than one particle spacing dx = {dx} m"),
                );
            }
            let y = b.y.unwrap_or(0.5 * width);
            if b.on_symmetry_plane() {
                check_symmetry_plane(c, case, ("body.length", length), 0.5 * length);
            } else if !(y - 0.5 * length >= 0.0 && y + 0.5 * length <= width) {
                c.err(
                    "body.y",
                    y,
                    format!(
                        "puts the body's length {length} m outside the tank: y ± length/2 must lie in [0, {width}] (m), or y = 0 on the symmetry plane"
                    ),
                );
            }
        }
    }
    if b.boundary != BodyBoundary::Dummy {
        c.err(
            "body.boundary",
            serde_json::to_string(&b.boundary).unwrap_or_default(),
            "must be \"dummy\" in 3D (the repulsive particles of a body are 2D only)",
        );
    }
    if b.pressure_reading != PressureReading::Kernel {
        c.err(
            "body.pressure_reading",
            "\"rectangle\"",
            "must be \"kernel\" in 3D (the sensor rectangles of method.md (6.1) are 2D only)",
        );
    }
}

/// A body on the symmetry plane y = 0 (`body.y = 0`): the plane must be a free-slip mirror
/// face, and the half of the body beyond it (`half` m along y, the key and value `what`
/// name it) must fit in the tank's width.
pub(super) fn check_symmetry_plane(c: &mut Checker, case: &Case, what: (&str, f64), half: f64) {
    let width = case.tank.width.unwrap_or(f64::NAN);
    if case.tank.periodic_y {
        c.err(
            "body.y",
            0.0,
            "= 0 centres the body on the symmetry plane y = 0, which needs a mirror wall there: not with tank.periodic_y = true",
        );
    } else if case.tank.slip != Slip::FreeSlip {
        c.err(
            "tank.slip",
            "\"no-slip\"",
            "must be \"free-slip\" with body.y = 0: the face y = 0 is then the body's symmetry plane, whose images keep the velocity along it",
        );
    } else if half > width {
        c.err(
            what.0,
            what.1,
            format!(
                "puts the half beyond the symmetry plane y = 0 outside the tank: its reach along y, {half} m (length/2 of an extruded body), must be at most tank.width = {width} m"
            ),
        );
    }
}

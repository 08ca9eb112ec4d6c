//! Checks of the fixed-point probes: the pressure sensors (`[sensors]`) and the water-level
//! gauges (`[gauges]`).

use super::Checker;
use crate::case::schema::Case;
use crate::case::{Gauges, Sensors};

/// The tank's extent along each axis of a point, with the axis' name: x, (y,) z, or the
/// horizontal ones only with `horizontal`.
fn axes(case: &Case, horizontal: bool) -> Vec<(&'static str, &'static str, f64)> {
    let mut v = vec![("x", "tank.length", case.tank.length)];
    if case.dimension == 3 {
        v.push(("y", "tank.width", case.tank.width.unwrap_or(f64::NAN)));
    }
    if !horizontal {
        v.push(("z", "tank.height", case.tank.height));
    }
    v
}

/// Names, one per point, and every point inside the tank with one coordinate per axis.
fn check_points(
    c: &mut Checker,
    case: &Case,
    table: &str,
    (points, names): (&[Vec<f64>], &[String]),
    horizontal: bool,
) {
    if points.is_empty() || points.len() != names.len() {
        c.err(
            format!("{table}.names"),
            format!("{} names for {} points", names.len(), points.len()),
            "one name per point, at least one point",
        );
    }
    let axes = axes(case, horizontal);
    let form = axes.iter().map(|a| a.0).collect::<Vec<_>>().join(", ");
    for (k, p) in points.iter().enumerate() {
        if p.len() != axes.len() {
            c.err(
                format!("{table}.points[{k}]"),
                format!("{p:?}"),
                format!(
                    "must have {} coordinates [{form}] in a {}D case (m)",
                    axes.len(),
                    case.dimension
                ),
            );
            continue;
        }
        for (i, (&v, (axis, key, len))) in p.iter().zip(&axes).enumerate() {
            c.within(
                &format!("{table}.points[{k}][{i}]"),
                v,
                (0.0, *len),
                &format!("must lie in the tank, 0 ≤ {axis} ≤ {key} = {len} m"),
            );
        }
    }
}

/// `[sensors]`.
pub(super) fn check_sensors(c: &mut Checker, case: &Case, s: &Sensors) {
    check_points(c, case, "sensors", (&s.points, &s.names), false);
    c.positive("sensors.sample_every", s.sample_every, "s");
    c.positive("sensors.scale_height", s.scale_height, "m");
    c.within(
        "sensors.min_kernel_sum",
        s.min_kernel_sum,
        (0.0, 1.0),
        "must lie in [0, 1] (–)",
    );
    c.non_negative(
        "sensors.peak_window",
        s.peak_window,
        "– (t √(g/H)); 0: none",
    );
    if let Some(l) = s.arrival_level {
        c.finite("sensors.arrival_level", l, "– (p/(ρ0 g H))");
    }
    for (key, w) in [
        ("sensors.plateau_window", s.plateau_window),
        ("sensors.impact_window", s.impact_window),
    ] {
        if let Some([a, b]) = w
            && !(a >= 0.0 && b > a && b.is_finite())
        {
            c.err(
                key,
                format!("[{a}, {b}]"),
                "[start, end] in t √(g/H) with 0 ≤ start < end (–)",
            );
        }
    }
    for (key, name) in [
        ("sensors.reference", &s.reference),
        ("sensors.band", &s.band),
    ] {
        if let Some(name) = name {
            c.reference(key, name);
        }
    }
}

/// `[gauges]`.
pub(super) fn check_gauges(c: &mut Checker, case: &Case, g: &Gauges) {
    check_points(c, case, "gauges", (&g.points, &g.names), true);
    c.positive("gauges.sample_every", g.sample_every, "s");
    c.positive("gauges.scale_height", g.scale_height, "m");
    if !(g.wet_kernel_sum > 0.0 && g.wet_kernel_sum < 1.0) {
        c.err(
            "gauges.wet_kernel_sum",
            g.wet_kernel_sum,
            "must lie strictly between 0 and 1 (–): 0 would count the air as wet, 1 the free surface as dry",
        );
    }
    if c.positive("gauges.step_over_dx", g.step_over_dx, "–") && g.step_over_dx > 1.0 {
        c.err(
            "gauges.step_over_dx",
            g.step_over_dx,
            "must be at most 1 (–): the line is sampled at least every dx",
        );
    }
    if let Some(name) = &g.reference {
        c.reference("gauges.reference", name);
    }
}

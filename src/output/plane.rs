//! Pictures of a plane y = const of a 3D run (in 2D, of the whole plane): the particles
//! within dx/2 of it coloured by pressure and by speed, the body's surface particles in
//! the plane drawn over them; the free surface is where the particles end. Written with
//! each VTU snapshot (`plane_<n>_p.png`, `plane_<n>_u.png`), at a 3D body's Cp times
//! (`plane_t<time>_p.png`, about the body) and for the final state (`pressure_final.png`).

use super::plot::particle_field_png;
use crate::sim::{SimSpace, Simulation};
use crate::space::Coords;
use anyhow::Result;
use std::path::Path;

/// The plane's y (m): `time.plane_y` if given, else the lattice row next to the tank's
/// mid-plane, or next to y = 0 when the body sits on the symmetry plane there (a plane
/// between two rows would catch either at random).
pub fn plane_y(case: &crate::case::Case) -> f64 {
    let dx = case.numerics.dx;
    if let Some(y) = case.time.plane_y {
        return y;
    }
    if case.body.as_ref().is_some_and(|b| b.on_symmetry_plane()) {
        return 0.5 * dx;
    }
    ((0.5 * case.tank.width.unwrap_or(0.0) / dx).floor() + 0.5) * dx
}

/// What of the plane a picture shows: the whole tank up to 1.2 times the water's height,
/// or the neighbourhood of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// The tank.
    Tank,
    /// The body and about two of its widths around it.
    Body,
}

/// Writes the pressure (`<stem>_p.png`, or `<stem>.png` with `speed` false) and, with
/// `speed`, the speed (`<stem>_u.png`) in the plane of [`plane_y`] into `dir`.
pub fn write_plane<S: SimSpace>(
    sim: &Simulation<S>,
    dir: &Path,
    stem: &str,
    view: View,
    speed: bool,
) -> Result<()> {
    let case = &sim.case;
    let dx = case.numerics.dx;
    let y = plane_y(case);
    let in_plane = |x: S::Vector| S::DIM == 2 || (x[1] - y).abs() < 0.5 * dx;
    let fluid: Vec<usize> = (0..sim.fluid.len())
        .filter(|&i| in_plane(sim.fluid.pos[i]))
        .collect();
    let pts: Vec<(f64, f64)> = fluid
        .iter()
        .map(|&i| (sim.fluid.pos[i][0], sim.fluid.pos[i].vertical()))
        .collect();
    let outline: Vec<(f64, f64)> = sim.body.as_ref().map_or(Vec::new(), |b| {
        (0..b.local.len())
            .map(|k| b.wall_pos(k))
            .filter(|x| in_plane(*x))
            .map(|x| (x[0], x.vertical()))
            .collect()
    });
    let extent = match (view, outline.is_empty()) {
        (View::Body, false) => {
            let (lo, hi) = outline.iter().fold(
                (
                    (f64::INFINITY, f64::INFINITY),
                    (f64::NEG_INFINITY, f64::NEG_INFINITY),
                ),
                |(lo, hi), p| {
                    (
                        (lo.0.min(p.0), lo.1.min(p.1)),
                        (hi.0.max(p.0), hi.1.max(p.1)),
                    )
                },
            );
            let w = (hi.0 - lo.0).max(hi.1 - lo.1);
            (lo.0 - w, hi.0 + w, lo.1 - w, hi.1 + 0.5 * w)
        }
        _ => (
            0.0,
            case.tank.length,
            0.0,
            case.tank.height.min(1.2 * case.fluid_height().max(1e-9)),
        ),
    };
    let plane = if S::DIM == 3 {
        format!(", plane y = {y:.4} m")
    } else {
        String::new()
    };
    let p = sim.fluid.pressures(&sim.eos);
    let pressure: Vec<f64> = fluid.iter().map(|&i| p[i]).collect();
    let name = if speed {
        format!("{stem}_p.png")
    } else {
        format!("{stem}.png")
    };
    particle_field_png(
        &dir.join(name),
        dx,
        &format!("{}: pressure at t = {:.4} s{plane}", case.name, sim.t),
        "p (Pa)",
        &pts,
        &pressure,
        &outline,
        extent,
    )?;
    if speed {
        let u: Vec<f64> = fluid.iter().map(|&i| sim.fluid.vel[i].length()).collect();
        particle_field_png(
            &dir.join(format!("{stem}_u.png")),
            dx,
            &format!("{}: speed at t = {:.4} s{plane}", case.name, sim.t),
            "|u| (m/s)",
            &pts,
            &u,
            &outline,
            extent,
        )?;
    }
    Ok(())
}

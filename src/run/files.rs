//! The files of a run besides the probes': the series rows, the summaries, the snapshots,
//! the field plot and the diagnosis of a run that went unstable.

use crate::output::{self, SeriesRow, Summary, write_atomic};
use crate::sim::format_point;
use crate::sim::{FluidFigures, Instability, SimSpace, Simulation};
use crate::space::Coords;
use anyhow::Result;
use std::path::Path;

/// The `series.csv` row of the current state.
pub(super) fn series_row<S: SimSpace>(
    sim: &Simulation<S>,
    f: &FluidFigures,
    wall_reflections: usize,
) -> SeriesRow {
    let rho0 = sim.eos.rho0;
    SeriesRow {
        t: sim.t,
        dt: sim.last.dt,
        step: sim.step,
        kinetic_energy: f.kinetic_energy,
        max_speed: f.max_speed,
        rho_min_ratio: f.rho_min / rho0,
        rho_max_ratio: f.rho_max / rho0,
        images: sim.last.images,
        shepard_fallbacks: sim.last.shepard_fallbacks,
        wall_reflections,
        max_viscosity: sim.viscous.mu_max,
    }
}

/// The small `summary.json` of a run that has not finished: `running` while it runs (a
/// killed run keeps it), `interrupted: …` when it stopped with a checkpoint.
pub(super) fn write_progress_summary<S: SimSpace>(
    sim: &Simulation<S>,
    dir: &Path,
    status: &str,
    wall_s: f64,
) -> Result<()> {
    let s = serde_json::json!({
        "case": sim.case.name,
        "status": status,
        "t": sim.t,
        "t_end_requested": sim.case.time.t_end,
        "steps": sim.step,
        "particles": sim.fluid.len(),
        "wall_s": wall_s,
        "version": env!("CARGO_PKG_VERSION"),
        "dx": sim.case.numerics.dx,
        "checkpoint": dir.join(crate::checkpoint::FILE).exists().then_some(crate::checkpoint::FILE),
    });
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&s)?.as_bytes(),
    )
}

/// The summary fields every run has, finished or not.
pub(super) fn base_summary<S: SimSpace>(
    sim: &Simulation<S>,
    wall_s: f64,
    threads: usize,
    status: String,
) -> Summary {
    Summary {
        case: sim.case.name.clone(),
        particles: sim.fluid.len(),
        steps: sim.step,
        t_end: sim.t,
        t_end_requested: sim.case.time.t_end,
        wall_s,
        particle_steps_per_s: sim.fluid.len() as f64 * sim.step as f64 / wall_s.max(1e-9),
        threads,
        status,
        version: env!("CARGO_PKG_VERSION").to_string(),
        dx: sim.case.numerics.dx,
        ..Summary::default()
    }
}

/// The particles' snapshot, listed in `pvd` (every rank of a distributed run calls it,
/// with its own fluid: one piece a rank and a `.pvtu`); a single process writes one `.vtu`.
pub(super) fn write_particles<S: SimSpace>(
    sim: &Simulation<S>,
    dir: &Path,
    pvd: &mut Vec<(f64, String)>,
) -> Result<()> {
    let stem = format!("particles_{:05}", pvd.len());
    let name = if sim.is_distributed() {
        output::vtk::write_rank_piece(sim, dir, &stem)?
    } else {
        let name = format!("{stem}.vtu");
        output::vtk::write_vtu(sim, &dir.join(&name))?;
        name
    };
    pvd.push((sim.t, name));
    Ok(())
}

/// In 3D, the mid-plane plots of the snapshot just listed last in `pvd` (from the whole
/// fluid: rank 0's gathered fluid in a distributed run).
pub(super) fn write_plane_snapshot<S: SimSpace>(
    sim: &Simulation<S>,
    dir: &Path,
    pvd: &[(f64, String)],
) -> Result<()> {
    if S::DIM == 3 {
        let stem = format!("plane_{:05}", pvd.len().saturating_sub(1));
        output::plane::write_plane(sim, dir, &stem, output::plane::View::Tank, true)?;
    }
    Ok(())
}

pub(super) fn write_diagnosis<S: SimSpace>(
    sim: &Simulation<S>,
    e: &Instability,
    path: &Path,
) -> Result<()> {
    use std::fmt::Write;
    let mut s = String::new();
    let f = &sim.fluid;
    writeln!(s, "rheosph stopped the run of `{}`.", sim.case.name)?;
    writeln!(s, "reason: {}", e.reason)?;
    writeln!(
        s,
        "step {}, t = {:.9e} s, last dt = {:.3e} s",
        sim.step, sim.t, sim.last.dt
    )?;
    writeln!(
        s,
        "first offending particles (index: id, position, velocity, density, pressure, neighbours):"
    )?;
    for &i in &e.particles {
        writeln!(
            s,
            "  {i}: id {}, x = {} m, u = {} m/s, rho = {:.6e} kg/m3, p = {:.4e} Pa, {} neighbours",
            f.id[i],
            format_point::<S>(f.pos[i], |x| format!("{x:.6e}")),
            format_point::<S>(f.vel[i], |x| format!("{x:.4e}")),
            f.rho[i],
            f.pressure(i, &sim.eos),
            sim.neighbours_of(f.pos[i])
        )?;
    }
    // The neighbourhood of the first offenders, from the current positions.
    let (radius, dx) = (sim.radius(), sim.case.numerics.dx);
    for &i in e.particles.iter().take(3) {
        let mut near: Vec<(usize, f64)> = (0..f.len())
            .filter(|&j| j != i)
            .map(|j| (j, (f.pos[j] - f.pos[i]).length()))
            .filter(|&(_, r)| r < radius)
            .collect();
        near.sort_by(|a, b| a.1.total_cmp(&b.1));
        writeln!(
            s,
            "\nneighbourhood of particle {i} (id {}): {} fluid particles within the support {radius:.4e} m; nearest:",
            f.id[i],
            near.len()
        )?;
        for &(j, r) in near.iter().take(8) {
            writeln!(
                s,
                "  {j}: id {}, r = {:.3} dx, u = {} m/s, rho = {:.6e} kg/m3, p = {:.4e} Pa",
                f.id[j],
                r / dx,
                format_point::<S>(f.vel[j], |x| format!("{x:.4e}")),
                f.rho[j],
                f.pressure(j, &sim.eos)
            )?;
        }
    }
    writeln!(
        s,
        "\nWhat to try: a smaller numerics.cfl, a larger fluid.c0, or a finer numerics.dx; the last snapshot shows the state."
    )?;
    write_atomic(path, s.as_bytes())
}

/// `pressure_final.png`: the pressure of the final state over x and z; in 3D in the plane
/// of [`output::plane::plane_y`].
pub(super) fn write_pressure_plot<S: SimSpace>(sim: &Simulation<S>, dir: &Path) -> Result<()> {
    output::plane::write_plane(sim, dir, "pressure_final", output::plane::View::Tank, false)
}

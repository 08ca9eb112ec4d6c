//! Throughput benchmark: fixed dam-break set-ups, particle-steps and pair interactions per
//! second, for each requested thread count. Timings are reported, never asserted.

use crate::case::{self, Case};
use crate::sim::Simulation;
use anyhow::{Context, Result};
use serde::Serialize;
use std::time::Instant;

/// One measured configuration.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// Case and size label.
    pub label: String,
    /// Kernel name.
    pub kernel: String,
    /// h/dx.
    pub h_over_dx: f64,
    /// Fluid particles.
    pub particles: usize,
    /// Worker threads.
    pub threads: usize,
    /// Steps timed.
    pub steps: u64,
    /// Force evaluations per step (predictor–corrector: 2).
    pub evaluations_per_step: u32,
    /// Mean neighbours within the support per particle (self excluded).
    pub mean_neighbours: f64,
    /// Wall time of the timed steps (s).
    pub wall_s: f64,
    /// Particles × steps / wall time.
    pub particle_steps_per_s: f64,
    /// particle_steps_per_s × mean_neighbours (the figure DualSPHysics reports per step).
    pub pair_interactions_per_s: f64,
    /// Wall time per particle-step (ns).
    pub ns_per_particle_step: f64,
}

/// The dam-break case at column resolution `a/cells_per_width`.
pub fn dambreak_case(cells_per_width: f64) -> Result<Case> {
    let (mut c, _) =
        case::load("dambreak", &[], None, None).context("loading the built-in dam break")?;
    let l0 = c
        .dambreak
        .as_ref()
        .context("the built-in dam break has a [dambreak] section")?
        .l0;
    c.numerics.dx = l0 / cells_per_width;
    Ok(c)
}

/// The Herschel–Bulkley mud dam break (`dambreak-hb`) at column resolution
/// `H0/cells_per_height`; with `viscous = false` the same case without the physical
/// viscous term (`rheology.model = "none"`, artificial viscosity still off), so the two
/// rows give the cost of SPEC §7.
pub fn mud_case(cells_per_height: f64, viscous: bool) -> Result<Case> {
    let (mut c, _) =
        case::load("dambreak-hb", &[], None, None).context("loading the built-in dambreak-hb")?;
    let h0 = c
        .dambreak
        .as_ref()
        .context("dambreak-hb has a [dambreak] section")?
        .h0;
    c.numerics.dx = h0 / cells_per_height;
    if !viscous {
        c.rheology = crate::rheology::Rheology::default();
    }
    Ok(c)
}

/// Times `steps` steps (after `warmup` untimed ones) of `case` on `threads` threads.
pub fn measure(
    label: &str,
    case: &Case,
    threads: usize,
    warmup: u64,
    steps: u64,
) -> Result<BenchRow> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| {
        let mut sim = Simulation::new(case);
        let t_stop = f64::INFINITY;
        for _ in 0..warmup {
            sim.step(t_stop).map_err(|e| anyhow::anyhow!(e.reason))?;
        }
        let start = Instant::now();
        for _ in 0..steps {
            sim.step(t_stop).map_err(|e| anyhow::anyhow!(e.reason))?;
        }
        let wall = start.elapsed().as_secs_f64();
        let nb = sim.mean_neighbours();
        let n = sim.fluid.len();
        let psps = n as f64 * steps as f64 / wall;
        Ok(BenchRow {
            label: label.to_string(),
            kernel: format!("{:?}", case.numerics.kernel),
            h_over_dx: case.numerics.h_over_dx,
            particles: n,
            threads: pool.current_num_threads(),
            steps,
            evaluations_per_step: 2,
            mean_neighbours: nb,
            wall_s: wall,
            particle_steps_per_s: psps,
            pair_interactions_per_s: psps * nb,
            ns_per_particle_step: 1e9 / psps,
        })
    })
}

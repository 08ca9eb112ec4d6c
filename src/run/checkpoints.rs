//! The run's checkpoint (`checkpoint.bin`, [`crate::checkpoint`]'s format): the simulation's
//! and the loop's state. A single process stores its fluid in it; the ranks of a
//! distributed run store theirs in one file each (docs/distributed.md, "Checkpoints"),
//! which any number of ranks, one process included, reads back.

use super::{LoopState, RunSpace};
use crate::case::Case;
use crate::particles::Fluid;
use crate::sim::{SimState, Simulation};
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The folder of the ranks' fluid files, inside the run's output folder.
const PIECES: &str = "checkpoint.d";

/// A checkpoint: program version, the hash of the resolved case it belongs to, the wall
/// time spent so far (s), the states, and the ranks' fluid files (relative to the output
/// folder; none where the simulation's state holds the fluid).
#[derive(Serialize, Deserialize)]
struct Checkpoint<S, L> {
    version: String,
    case_hash: u64,
    wall_s: f64,
    sim: S,
    run: L,
    pieces: Vec<String>,
}

/// Hash of the resolved case text (what `case.toml` holds).
fn case_hash(case: &Case) -> u64 {
    crate::checkpoint::fnv1a64(case.to_toml().as_bytes())
}

/// Writes the checkpoint of `sim` and `st` into `dir` (every rank of a distributed run
/// calls it). A rank writes its own particles with their global indices to
/// `checkpoint.d/step_<n>/rank_<r>.bin`; once every rank has, rank 0 writes
/// `checkpoint.bin` naming them and removes the older steps' files. Each file is written
/// through a temporary name, and `checkpoint.bin` last: a crash leaves the previous
/// checkpoint whole.
pub(super) fn write<S: RunSpace>(
    sim: &Simulation<S>,
    st: &LoopState,
    dir: &Path,
    wall_s: f64,
) -> Result<()> {
    let mut pieces = Vec::new();
    let step_dir = format!("{PIECES}/step_{:010}", sim.step);
    if let Some(g) = sim.global_indices() {
        let (rank, ranks) = sim.rank();
        let name = |r: usize| format!("{step_dir}/rank_{r:04}.bin");
        let mine = std::fs::create_dir_all(dir.join(&step_dir))
            .with_context(|| format!("creating {}", dir.join(&step_dir).display()))
            .and_then(|()| crate::checkpoint::write(&dir.join(name(rank)), &(g, &sim.fluid)))
            .err()
            .map(|e| format!("rank {rank}: {e:#}"));
        if let Some(e) = sim.first_message(mine) {
            bail!("writing the checkpoint: {e}");
        }
        if rank != 0 {
            return Ok(());
        }
        pieces = (0..ranks).map(name).collect();
    }
    let distributed = !pieces.is_empty();
    let mut state = sim.state();
    if distributed {
        state.fluid = Fluid::default();
    }
    let ck = Checkpoint {
        version: env!("CARGO_PKG_VERSION").to_string(),
        case_hash: case_hash(&sim.case),
        wall_s,
        sim: state,
        run: st,
        pieces,
    };
    crate::checkpoint::write(&dir.join(crate::checkpoint::FILE), &ck)?;
    if distributed && let Ok(entries) = std::fs::read_dir(dir.join(PIECES)) {
        let current = dir.join(&step_dir);
        for e in entries.flatten() {
            if e.path() != current {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    Ok(())
}

/// Reads the checkpoint in `dir` of a run of `case`: the simulation's state (with the
/// whole fluid, in one process's order, the ranks' files merged), the loop's and the
/// wall time spent (s).
pub(super) fn read<S: RunSpace>(case: &Case, dir: &Path) -> Result<(SimState<S>, LoopState, f64)> {
    let path = dir.join(crate::checkpoint::FILE);
    let mut ck: Checkpoint<SimState<S>, LoopState> = crate::checkpoint::read(&path)?;
    let version = env!("CARGO_PKG_VERSION");
    if ck.version != version {
        bail!(
            "{} was written by rheosph {}, this is {version}; rerun the case instead",
            path.display(),
            ck.version
        );
    }
    if ck.case_hash != case_hash(case) {
        bail!(
            "{} belongs to another case than {} (the case file changed since the checkpoint)",
            path.display(),
            dir.join("case.toml").display()
        );
    }
    if !ck.pieces.is_empty() {
        ck.sim.fluid = merge_pieces(dir, &ck.pieces)?;
    }
    Ok((ck.sim, ck.run, ck.wall_s))
}

/// The ranks' fluid files `pieces` (in `dir`) as one fluid in global-index order; an
/// error names a file that is missing or damaged, or indices that do not make a whole.
fn merge_pieces<S: RunSpace>(dir: &Path, pieces: &[String]) -> Result<Fluid<S>> {
    let (mut g, mut fluid) = (Vec::new(), Fluid::<S>::default());
    for p in pieces {
        let (gp, part): (Vec<u64>, Fluid<S>) = crate::checkpoint::read(&dir.join(p))?;
        if gp.len() != part.len() {
            bail!("{}: {} indices for {} particles", p, gp.len(), part.len());
        }
        g.extend_from_slice(&gp);
        fluid.append_rows(&part);
    }
    fluid.sort_by_global(&mut g);
    if g.iter().enumerate().any(|(k, &i)| i != k as u64) {
        bail!(
            "the checkpoint's rank files ({}) do not hold particles 0..{} once each",
            pieces.join(", "),
            g.len()
        );
    }
    Ok(fluid)
}

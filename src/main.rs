//! The `rheosph` command line: parse, call the library, report.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use rheosph::bench;
use rheosph::case::{self, builtin};
use rheosph::run::{Progress, RunOptions, interrupt_requested, run_case};
use rheosph::sim::FusedImpl;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// rheosph — weakly-compressible SPH for slamming and non-Newtonian free-surface flows.
///
/// Without a command, runs the default built-in case (`rheosph run`).
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a case (a built-in name or a TOML file) and write its results.
    Run(RunArgs),
    /// List the built-in cases.
    Cases,
    /// Print a built-in case's TOML, to copy and edit.
    Case {
        /// Built-in case name (see `rheosph cases`).
        name: String,
    },
    /// Continue an interrupted run from the checkpoint in its output folder.
    Resume(ResumeArgs),
    /// Run every case of method.md §10 (skipping finished ones, resuming interrupted ones) and
    /// write the paper-reproduction report.
    Reproduce(ReproduceArgs),
    /// Regenerate the reproduction report and its figures from finished results.
    Plot {
        /// Folder of a reproduction (default out/reproduce).
        #[arg(default_value = "out/reproduce")]
        dir: PathBuf,
    },
    /// Measure throughput (particle-steps and pair interactions per second).
    Bench(BenchArgs),
    /// Plot X* and V* against T* of finished dam-break runs together.
    Fronts {
        /// Output folders of finished dam-break runs (each with front.csv).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// PNG to write (the speed plot goes next to it, as <name>_speed.png).
        #[arg(short, long, default_value = "out/fronts.png")]
        output: PathBuf,
    },
}

#[derive(clap::Args, Debug, Default)]
struct RunArgs {
    /// Built-in case name or path to a case TOML file [default: the default case].
    case: Option<String>,
    /// Output folder [default: out/<case name>].
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Particle spacing dx (m); everything given per dx follows.
    #[arg(long, allow_negative_numbers = true)]
    dx: Option<f64>,
    /// End time (s).
    #[arg(long = "t-end", allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// Override any case key by its dotted path, e.g. --set fluid.rho0=1200 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    #[command(flatten)]
    control: RunControl,
    /// Overwrite a finished or resumable run in the output folder.
    #[arg(long)]
    force: bool,
}

/// The options `run` and `resume` share: threads, progress, checkpoints.
#[derive(clap::Args, Debug, Default)]
struct RunControl {
    /// Worker threads [default: all cores]; results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// No progress output.
    #[arg(short, long)]
    quiet: bool,
    /// Write a checkpoint every T seconds of simulated time (Ctrl-C always writes one).
    #[arg(
        long = "checkpoint-every",
        value_name = "T",
        allow_negative_numbers = true
    )]
    checkpoint_every: Option<f64>,
    /// Stop with a checkpoint at the first step that reaches simulated time T (resume later).
    #[arg(long = "stop-at", value_name = "T", allow_negative_numbers = true)]
    stop_at: Option<f64>,
}

impl RunControl {
    /// Checks the flags and makes the run options for `out_dir`, with the Ctrl-C handler.
    fn options(&self, out_dir: PathBuf) -> Result<RunOptions> {
        for (flag, t) in [
            ("--checkpoint-every", self.checkpoint_every),
            ("--stop-at", self.stop_at),
        ] {
            if let Some(t) = t
                && !(t.is_finite() && t > 0.0)
            {
                anyhow::bail!("{flag} = {t}: must be a positive simulated time (s)");
            }
        }
        Ok(RunOptions {
            threads: self.threads,
            progress: progress(self.quiet),
            checkpoint_every: self.checkpoint_every,
            stop_at: self.stop_at,
            interrupt: interrupt_flag(),
            ..RunOptions::new(out_dir)
        })
    }
}

/// A progress bar on a terminal unless `quiet`.
fn progress(quiet: bool) -> Progress {
    if quiet {
        Progress::Quiet
    } else {
        Progress::Auto
    }
}

#[derive(clap::Args, Debug)]
struct ReproduceArgs {
    /// Output folder: one sub-folder per case, report.md at the top.
    #[arg(short, long, default_value = "out/reproduce")]
    output: PathBuf,
    /// Wedge particle spacing (m); the dam breaks keep their ratio to it [default: each
    /// case's own: wedge 6 mm, dam breaks 2.5 mm].
    #[arg(long, allow_negative_numbers = true)]
    dx: Option<f64>,
    /// Cases run at the same time (the threads are shared out between them).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Worker threads in all [default: all cores].
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// No progress bar (one line per case still).
    #[arg(short, long)]
    quiet: bool,
}

#[derive(clap::Args, Debug)]
struct ResumeArgs {
    /// Output folder of the interrupted run (holds case.toml and checkpoint.bin).
    dir: PathBuf,
    #[command(flatten)]
    control: RunControl,
}

#[derive(clap::Args, Debug)]
struct BenchArgs {
    /// Small sizes and few steps (under a minute).
    #[arg(long)]
    quick: bool,
    /// Thread counts to measure.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1, 2])]
    threads: Vec<usize>,
    /// Timed steps per set-up [default: about 10 M particle-steps, quick 0.25 M; 3 to 50].
    #[arg(long)]
    steps: Option<u64>,
    /// Only the set-ups whose label contains this text (e.g. `wendland-1000k`).
    #[arg(long)]
    only: Option<String>,
    /// Timed blocks of `--steps` steps per set-up; the fastest is reported.
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Which passes the set-ups run: `symmetric` (each pair once, the default; the viscous
    /// term of the mud set-up too), `baseline` (the same without AVX2), `scalar` (the
    /// reference passes).
    #[arg(long, default_value = "symmetric", value_parser = ["symmetric", "baseline", "scalar"])]
    pass: String,
    /// List the set-ups and exit.
    #[arg(long)]
    list: bool,
    /// Where to write bench.json.
    #[arg(short, long, default_value = "out/bench")]
    output: PathBuf,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run(RunArgs::default()),
        #[cfg(feature = "mpi")]
        Some(Command::Run(a)) => return distributed::run(|r| run_on(a, Some(r))),
        #[cfg(feature = "mpi")]
        Some(Command::Resume(a)) => return distributed::run(|r| resume_on(a, Some(r))),
        #[cfg(not(feature = "mpi"))]
        Some(Command::Run(a)) => run(a),
        #[cfg(not(feature = "mpi"))]
        Some(Command::Resume(a)) => resume_on(a, None),
        Some(Command::Reproduce(a)) => reproduce_cmd(a),
        Some(Command::Plot { dir }) => rheosph::reproduce::report::write(&dir).map(|p| {
            eprintln!("report: {}", p.display());
            ExitCode::SUCCESS
        }),
        Some(Command::Cases) => {
            for (name, summary, _) in builtin::CASES {
                let mark = if *name == builtin::DEFAULT_CASE {
                    " (default)"
                } else {
                    ""
                };
                println!("{name:<24} {summary}{mark}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Case { name }) => match builtin::get(&name) {
            Some(text) => {
                print!("{text}");
                Ok(ExitCode::SUCCESS)
            }
            None => Err(anyhow::anyhow!(
                "no built-in case `{name}`; built-in cases are: {}",
                builtin::names().join(", ")
            )),
        },
        Some(Command::Bench(a)) => bench_cmd(a),
        Some(Command::Fronts { dirs, output }) => fronts_cmd(&dirs, &output),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn fronts_cmd(dirs: &[PathBuf], output: &std::path::Path) -> Result<ExitCode> {
    if let Some(parent) = output.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    rheosph::output::plot_fronts(dirs, output)?;
    eprintln!("wrote {}", output.display());
    Ok(ExitCode::SUCCESS)
}

/// Refuses to start a fresh run over a finished or resumable one unless `force`; with
/// `force`, drops the old checkpoint so it cannot be resumed by mistake. A stopped run's
/// diagnosis goes with the fresh start.
fn guard_output(dir: &std::path::Path, force: bool, remove: bool) -> Result<()> {
    let ck = dir.join(rheosph::checkpoint::FILE);
    let status = rheosph::output::read_status(dir);
    if !force {
        if status.as_deref() == Some("ok") {
            anyhow::bail!(
                "{} holds a finished run; pass --force to overwrite it, or choose another folder with -o",
                dir.display()
            );
        }
        if ck.exists() {
            anyhow::bail!(
                "{} holds an unfinished run with a checkpoint (status: {}); `rheosph resume {}` continues it, --force starts afresh",
                dir.display(),
                status.as_deref().unwrap_or("unknown"),
                dir.display()
            );
        }
    } else if ck.exists() && remove {
        std::fs::remove_file(&ck).with_context(|| format!("removing {}", ck.display()))?;
    }
    if !remove {
        return Ok(());
    }
    // The diagnosis of a run this one replaces would read as this one's.
    let diagnosis = dir.join("diagnosis.txt");
    if diagnosis.exists() {
        std::fs::remove_file(&diagnosis)
            .with_context(|| format!("removing {}", diagnosis.display()))?;
    }
    Ok(())
}

/// A flag the Ctrl-C handler sets; the run checks it after each step. A second Ctrl-C
/// exits at once.
fn interrupt_flag() -> Option<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let installed = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            eprintln!("\nsecond Ctrl-C: exiting without a checkpoint");
            std::process::exit(130);
        }
        eprintln!(
            "\nCtrl-C: stopping after this step with a checkpoint (Ctrl-C again to quit now)"
        );
    });
    match installed {
        Ok(()) => Some(flag),
        Err(e) => {
            eprintln!("warning: Ctrl-C will not write a checkpoint ({e})");
            None
        }
    }
}

fn run(a: RunArgs) -> Result<ExitCode> {
    run_on(a, None)
}

/// `rheosph run` in one process (`ranks` none) or as a rank of a distributed run, where
/// rank 0 alone prints and touches the output folder.
fn run_on(a: RunArgs, ranks: Option<(rheosph::run::RankSource, usize)>) -> Result<ExitCode> {
    let name = a.case.as_deref().unwrap_or(builtin::DEFAULT_CASE);
    // Everything is validated before the output folder is touched.
    let (case, validation) = case::load(name, &a.set, a.dx, a.t_end)?;
    let out_dir = a
        .output
        .unwrap_or_else(|| PathBuf::from("out").join(&case.name));
    let mut opts = a.control.options(out_dir)?;
    let root = on_ranks(&mut opts, ranks);
    if root {
        for w in &validation.warnings {
            eprintln!("warning: {w}");
        }
    }
    // Every rank checks; only rank 0 removes (the checks read the same folder, and with
    // --force nothing is refused).
    guard_output(&opts.out_dir, a.force, root)?;
    execute(&case, &opts, a.control.quiet || !root, "")
}

/// Gives the run `ranks` (this process's rank of a distributed run, or none); the ranks
/// but 0 show no progress and leave Ctrl-C to rank 0. Returns whether this is rank 0.
fn on_ranks(opts: &mut RunOptions, ranks: Option<(rheosph::run::RankSource, usize)>) -> bool {
    let root = ranks.as_ref().is_none_or(|r| r.1 == 0);
    opts.ranks = ranks.map(|r| r.0);
    if !root {
        opts.progress = Progress::Quiet;
        opts.interrupt = None;
    }
    root
}

#[cfg(feature = "mpi")]
mod distributed {
    //! `rheosph run` under `mpirun` (the `mpi` feature; docs/distributed.md).
    use super::ExitCode;
    use mpi::topology::SimpleCommunicator;
    use mpi::traits::Communicator;
    use rheosph::distributed::MpiDomain;
    use rheosph::run::{RankLocal, RankSource, Ranks};
    use rheosph::sim::Domain;
    use rheosph::space::{D2, D3};
    use std::sync::Arc;

    struct World;

    impl Ranks for World {
        fn plane(&self) -> Box<dyn Domain<D2>> {
            Box::new(MpiDomain::new(SimpleCommunicator::world()))
        }
        fn space(&self) -> Box<dyn Domain<D3>> {
            Box::new(MpiDomain::new(SimpleCommunicator::world()))
        }
    }

    /// Runs `command` (a run or a resume) as one rank of `MPI_COMM_WORLD`. An error every
    /// rank meets alike (the case, the output folder, a case the ranks cannot share) is
    /// printed by rank 0 and every rank exits with 2; any other error stops all ranks
    /// (`MPI_Abort`), never a hang.
    pub fn run(command: impl FnOnce((RankSource, usize)) -> anyhow::Result<ExitCode>) -> ExitCode {
        let Some((universe, _)) = mpi::initialize_with_threading(mpi::Threading::Serialized) else {
            eprintln!("error: MPI could not be initialised");
            return ExitCode::from(2);
        };
        let world = universe.world();
        let (rank, size) = (world.rank() as usize, world.size() as usize);
        match command((RankSource(Arc::new(World)), rank)) {
            Ok(code) => code,
            Err(e) => {
                let collective = e.downcast_ref::<RankLocal>().is_none();
                if rank == 0 || !collective {
                    let who = if size > 1 && rank > 0 {
                        format!(" (rank {rank})")
                    } else {
                        String::new()
                    };
                    eprintln!("error{who}: {e:#}");
                }
                if !collective && size > 1 {
                    world.abort(2);
                }
                ExitCode::from(2)
            }
        }
    }
}

fn reproduce_cmd(a: ReproduceArgs) -> Result<ExitCode> {
    use rheosph::reproduce::{CaseOutcome, ReproduceOptions, reproduce};
    if let Some(dx) = a.dx
        && !(dx.is_finite() && dx > 0.0)
    {
        anyhow::bail!("--dx = {dx}: must be a positive spacing (m)");
    }
    if a.jobs == 0 {
        anyhow::bail!("--jobs = 0: must be at least 1");
    }
    let opts = ReproduceOptions {
        dir: a.output,
        dx: a.dx,
        jobs: a.jobs,
        threads: a.threads,
        interrupt: interrupt_flag(),
        progress: progress(a.quiet),
    };
    let outcomes = reproduce(&opts)?;
    if outcomes.iter().any(|o| o.1 == CaseOutcome::Interrupted) {
        eprintln!(
            "interrupted: `rheosph reproduce -o {}` (same --dx) resumes",
            opts.dir.display()
        );
        return Ok(ExitCode::from(130));
    }
    if outcomes.iter().any(|o| o.1 == CaseOutcome::Unstable) {
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// `rheosph resume` in one process (`ranks` none) or as a rank of a distributed run (on
/// any number of ranks: the checkpoint holds the whole fluid).
fn resume_on(a: ResumeArgs, ranks: Option<(rheosph::run::RankSource, usize)>) -> Result<ExitCode> {
    let mut opts = RunOptions {
        resume: true,
        ..a.control.options(a.dir.clone())?
    };
    let root = on_ranks(&mut opts, ranks);
    let case_file = a.dir.join("case.toml");
    if !a.dir.join(rheosph::checkpoint::FILE).exists() {
        anyhow::bail!(
            "{} has no {}: nothing to resume (a finished run removes its checkpoint)",
            a.dir.display(),
            rheosph::checkpoint::FILE
        );
    }
    let path = case_file.to_string_lossy().into_owned();
    let (case, _) = case::load(&path, &[], None, None)?;
    execute(&case, &opts, a.control.quiet || !root, "resuming ")
}

/// Runs and reports; the exit code is 0 for a finished run (or a requested `--stop-at`),
/// 1 for a run stopped by a guard, 130 for Ctrl-C.
fn execute(
    case: &rheosph::case::Case,
    opts: &RunOptions,
    quiet: bool,
    verb: &str,
) -> Result<ExitCode> {
    let out_dir = &opts.out_dir;
    if !quiet {
        eprintln!(
            "rheosph {}: {verb}case `{}` (dx = {} m, t_end = {} s) -> {}",
            env!("CARGO_PKG_VERSION"),
            case.name,
            case.numerics.dx,
            case.time.t_end,
            out_dir.display()
        );
    }
    let r = run_case(case, opts).map_err(|e| {
        // In a distributed run, an error of the run itself may be this rank's alone.
        if opts.ranks.is_some() && e.downcast_ref::<rheosph::run::Unshareable>().is_none() {
            e.context(rheosph::run::RankLocal)
        } else {
            e
        }
    })?;
    let s = &r.summary;
    if r.interrupted() {
        eprintln!(
            "{}: checkpoint {} written; `rheosph resume {}` continues",
            s.status,
            out_dir.join(rheosph::checkpoint::FILE).display(),
            out_dir.display()
        );
        return Ok(if interrupt_requested(&opts.interrupt) {
            ExitCode::from(130)
        } else {
            ExitCode::SUCCESS
        });
    }
    if !quiet || !r.ok() {
        let threads = match s.threads {
            1 => "1 thread".to_string(),
            n => format!("{n} threads"),
        };
        let workers = match &s.distributed {
            Some(d) => format!("{} ranks × {threads}", d.ranks),
            None => threads,
        };
        eprintln!(
            "{}: {} particles, {} steps to t = {:.4e} s in {:.1} s ({:.2} M particle-steps/s, {workers})",
            s.status,
            s.particles,
            s.steps,
            s.t_end,
            s.wall_s,
            s.particle_steps_per_s / 1e6,
        );
        for (file, e) in &r.front_errors {
            match e {
                Some(e) => eprintln!(
                    "front vs {file}: max relative error {:.2} %, RMS {:.2} % over {} points",
                    100.0 * e.max_rel,
                    100.0 * e.rms_rel,
                    e.points
                ),
                None => eprintln!("front vs {file}: no reference point inside the simulated time"),
            }
        }
        eprintln!("results in {}", out_dir.display());
    }
    if r.ok() {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!("see {}", out_dir.join("diagnosis.txt").display());
        Ok(ExitCode::from(1))
    }
}

fn bench_cmd(a: BenchArgs) -> Result<ExitCode> {
    let pass = match a.pass.as_str() {
        "baseline" => FusedImpl::Baseline,
        "scalar" => FusedImpl::Scalar,
        _ => FusedImpl::Auto,
    };
    bench::run(&bench::BenchOptions {
        quick: a.quick,
        threads: a.threads,
        steps: a.steps,
        repeat: a.repeat,
        only: a.only,
        list: a.list,
        pass,
        output: a.output,
    })?;
    Ok(ExitCode::SUCCESS)
}

//! Running a case end to end: the time loop with its probes, progress and output files.

use crate::analysis::channel::{
    ChannelSolution, ModelProfile, ProfileBin, l2_error, plug_half_width, profile,
    unyielded_half_width,
};
use crate::analysis::front::{FrontError, front_error, to_martin_moyce};
use crate::analysis::reference::Table;
use crate::case::Case;
use crate::output::body::BodyProbe;
use crate::output::plot::{Plot, Series, Style};
use crate::output::{
    self, ChannelSummary, FrontRow, ProfileRow, RestRow, SeriesRow, Summary, csv_text, write_atomic,
};
use crate::rheology::magnitude;
use crate::sim::{Instability, Simulation};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Status prefix of a run stopped on request (Ctrl-C or `--stop-at`) with a checkpoint.
pub const INTERRUPTED: &str = "interrupted";

/// The time loop's own state: what it has collected and when it next writes. Stored in
/// checkpoints with the simulation state.
#[derive(Serialize, Deserialize)]
struct LoopState {
    series: Vec<SeriesRow>,
    reflections: usize,
    front: Vec<FrontRow>,
    channel: Option<ChannelProbe>,
    body: Option<BodyProbe>,
    pvd: Vec<(f64, String)>,
    next_out: f64,
    next_vtk: f64,
}

/// A checkpoint: program version, the hash of the resolved case it belongs to, the wall
/// time spent so far (s), and the states.
#[derive(Serialize, Deserialize)]
struct Checkpoint<S, L> {
    version: String,
    case_hash: u64,
    wall_s: f64,
    sim: S,
    run: L,
}

/// Hash of the resolved case text (what `case.toml` holds).
fn case_hash(case: &Case) -> u64 {
    crate::checkpoint::fnv1a64(case.to_toml().as_bytes())
}

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// Pick a bar on a terminal, plain lines otherwise.
    Auto,
    /// Nothing.
    Quiet,
}

/// Options of a run that are not part of the case.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder.
    pub out_dir: PathBuf,
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// Progress display.
    pub progress: Progress,
    /// Write `checkpoint.bin` every this much simulated time (s); `None`: only when the run
    /// is interrupted.
    pub checkpoint_every: Option<f64>,
    /// Stop, as if interrupted (checkpoint written, status `interrupted`), at the end of
    /// the first step that reaches this simulated time (s).
    pub stop_at: Option<f64>,
    /// When set (by the Ctrl-C handler), the run stops at the end of the current step
    /// with a checkpoint.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Continue from `out_dir/checkpoint.bin` instead of starting afresh.
    pub resume: bool,
}

/// True once the Ctrl-C handler has set `flag`.
pub fn interrupt_requested(flag: &Option<Arc<AtomicBool>>) -> bool {
    flag.as_ref().is_some_and(|f| f.load(Ordering::SeqCst))
}

impl RunOptions {
    /// A fresh run into `out_dir` on all cores, without progress output or checkpoints.
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        Self {
            out_dir: out_dir.into(),
            threads: 0,
            progress: Progress::Quiet,
            checkpoint_every: None,
            stop_at: None,
            interrupt: None,
            resume: false,
        }
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The summary written to `summary.json`.
    pub summary: Summary,
    /// `series.csv` rows.
    pub series: Vec<SeriesRow>,
    /// `front.csv` rows (dam breaks).
    pub front: Vec<FrontRow>,
    /// Front errors against each reference file (dam breaks).
    pub front_errors: Vec<(String, Option<FrontError>)>,
}

impl RunResult {
    /// True if the run reached its end time.
    pub fn ok(&self) -> bool {
        self.summary.status == "ok"
    }

    /// True if the run stopped on request with a checkpoint (`rheosph resume` continues).
    pub fn interrupted(&self) -> bool {
        self.summary.status.starts_with(INTERRUPTED)
    }
}

/// Runs a validated case, writing every output file into `opts.out_dir`.
pub fn run_case(case: &Case, opts: &RunOptions) -> Result<RunResult> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .context("starting the worker threads")?;
    let threads = pool.current_num_threads();
    pool.install(|| run_in_pool(case, opts, threads))
}

fn series_row(sim: &Simulation, wall_reflections: usize) -> SeriesRow {
    let f = &sim.fluid;
    let rho0 = sim.eos.rho0;
    let (mut rmin, mut rmax, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for i in 0..f.len() {
        rmin = rmin.min(f.rho[i]);
        rmax = rmax.max(f.rho[i]);
        vmax = vmax.max(f.vel[i].length());
    }
    SeriesRow {
        t: sim.t,
        dt: sim.last.dt,
        step: sim.step,
        kinetic_energy: f.kinetic_energy(),
        max_speed: vmax,
        rho_min_ratio: rmin / rho0,
        rho_max_ratio: rmax / rho0,
        images: sim.last.images,
        shepard_fallbacks: sim.last.shepard_fallbacks,
        wall_reflections,
        max_viscosity: sim.viscous.mu_max,
    }
}

/// Channel-flow probe: the exact solution and the profiles taken so far.
#[derive(Serialize, Deserialize)]
struct ChannelProbe {
    exact: ChannelSolution,
    times: Vec<f64>,
    next: usize,
    profiles: Vec<(f64, Vec<ProfileBin>)>,
}

impl ChannelProbe {
    fn new(case: &Case) -> Result<Option<Self>> {
        let Some(ch) = &case.channel else {
            return Ok(None);
        };
        let exact = ChannelSolution::for_case(case).map_err(|e| anyhow::anyhow!(e))?;
        let mut times: Vec<f64> = ch
            .times
            .iter()
            .copied()
            .filter(|&t| t < case.time.t_end)
            .collect();
        times.push(case.time.t_end);
        times.sort_by(f64::total_cmp);
        times.dedup();
        Ok(Some(Self {
            exact,
            times,
            next: 0,
            profiles: Vec::new(),
        }))
    }

    /// The next requested profile time, which the time loop lands on exactly.
    fn next_time(&self) -> Option<f64> {
        self.times.get(self.next).copied()
    }

    /// Takes a profile if the simulation has reached the next requested time.
    fn sample(&mut self, sim: &Simulation, slack: f64) {
        if self.next < self.times.len() && sim.t >= self.times[self.next] - slack {
            self.profiles.push((sim.t, channel_profile(sim)));
            while self.next < self.times.len() && self.times[self.next] <= sim.t + slack {
                self.next += 1;
            }
        }
    }
}

fn channel_profile(sim: &Simulation) -> Vec<ProfileBin> {
    let f = &sim.fluid;
    let y: Vec<f64> = f.pos.iter().map(|p| p.y).collect();
    let u: Vec<f64> = f.vel.iter().map(|v| v.x).collect();
    let tau: Vec<f64> = (0..f.len()).map(|i| magnitude(&f.tau_of(i))).collect();
    let tau_y = sim.case.rheology.tau_y.unwrap_or(0.0);
    profile(
        &y,
        &u,
        &tau,
        tau_y,
        sim.case.tank.height,
        sim.case.numerics.dx,
    )
}

fn channel_outputs(case: &Case, probe: &ChannelProbe, dir: &Path) -> Result<ChannelSummary> {
    let ex = &probe.exact;
    let u_ref = ex.reference_speed();
    let model = ModelProfile::for_case(case);
    let mut rows = Vec::new();
    let mut plot = Plot {
        title: format!(
            "{}: velocity profiles (dx = {} m)",
            case.name, case.numerics.dx
        ),
        x_label: "u (m/s)".into(),
        y_label: "y, height above the lower plate (m)".into(),
        series: Vec::new(),
    };
    let mut l2 = Vec::new();
    let l = case.tank.height;
    for (k, (t, bins)) in probe.profiles.iter().enumerate() {
        for b in bins {
            rows.push(ProfileRow {
                t: *t,
                y: b.y,
                u_sph: b.u,
                u_exact: ex.velocity(b.y, *t),
                u_model: model.as_ref().map(|m| m.velocity(b.y)),
            });
        }
        l2.push(l2_error(bins, ex, *t, u_ref));
        let fine: Vec<(f64, f64)> = (0..=200)
            .map(|j| {
                let y = l * j as f64 / 200.0;
                (ex.velocity(y, *t), y)
            })
            .collect();
        plot.series
            .push(Series::new(format!("exact, t = {t:.4} s"), fine, Style::Line).color(k));
        if let (Some(m), true) = (&model, k + 1 == probe.profiles.len()) {
            let pts = (0..=200)
                .map(|j| {
                    let y = l * j as f64 / 200.0;
                    (m.velocity(y), y)
                })
                .collect();
            plot.series.push(
                Series::new(
                    "exact for the law as run (bilinear α, cap)",
                    pts,
                    Style::Line,
                )
                .color(7),
            );
        }
        plot.series.push(
            Series::new(
                format!("rheosph, t = {t:.4} s"),
                bins.iter().map(|b| (b.u, b.y)).collect(),
                Style::Markers,
            )
            .color(k),
        );
    }
    write_atomic(&dir.join("profile.csv"), &csv_text(&rows)?)?;
    plot.write_png(&dir.join("profile.png"))?;
    let last = probe.profiles.last().map(|p| p.1.as_slice()).unwrap_or(&[]);
    let plug_exact = ex.plug_half_width();
    let tol = case.channel.as_ref().map_or(0.01, |c| c.plug_tolerance);
    let l2_model = model.as_ref().map(|m| {
        probe
            .profiles
            .iter()
            .map(|(_, bins)| m.l2_error(bins, u_ref))
            .collect()
    });
    // The last profile's layers with the speed of an exact profile in place of the SPH one.
    let on_last_layers = |speed: &dyn Fn(f64) -> f64| -> Vec<ProfileBin> {
        last.iter()
            .map(|b| ProfileBin {
                u: speed(b.y),
                ..*b
            })
            .collect()
    };
    let model_gap = model
        .as_ref()
        .map(|m| m.l2_error(&on_last_layers(&|y| ex.velocity(y, f64::INFINITY)), u_ref));
    let plug_model = model
        .as_ref()
        .filter(|_| plug_exact.is_some())
        .map(|m| plug_half_width(&on_last_layers(&|y| m.velocity(y)), tol));
    Ok(ChannelSummary {
        times: probe.profiles.iter().map(|p| p.0).collect(),
        l2_error: l2,
        l2_error_model: l2_model,
        model_vs_exact_l2: model_gap,
        u_ref,
        plug_half_width_sph: plug_exact.map(|_| plug_half_width(last, tol)),
        unyielded_half_width_sph: plug_exact.map(|_| unyielded_half_width(last, case.numerics.dx)),
        plug_half_width_exact: plug_exact,
        plug_half_width_model: plug_model,
    })
}

fn front_row(sim: &Simulation) -> Option<FrontRow> {
    let db = sim.case.dambreak.as_ref()?;
    let x = sim.front_x();
    let g = sim.case.gravity_magnitude();
    Some(FrontRow {
        t: sim.t,
        x_front: x,
        t_star: sim.t * (g / db.h0).sqrt(),
        x_star: (x - db.l0) / db.h0,
        v_star: 0.0,
    })
}

struct Reporter {
    bar: Option<ProgressBar>,
    last_line: Instant,
    every: Duration,
    quiet: bool,
}

impl Reporter {
    fn new(p: Progress) -> Self {
        let quiet = p == Progress::Quiet;
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(1000);
            b.set_style(
                ProgressStyle::with_template("{bar:30.cyan/blue} {percent:>3}% {msg} ETA {eta}")
                    .expect("valid template"),
            );
            b
        });
        Self {
            bar,
            last_line: Instant::now(),
            every: Duration::from_secs(5),
            quiet,
        }
    }
    fn update(&mut self, sim: &Simulation, t_end: f64, psps: f64) {
        if self.quiet {
            return;
        }
        let msg = format!(
            "t = {:.4e}/{:.3e} s  step {}  dt {:.2e} s  {:.2} M particle-steps/s",
            sim.t,
            t_end,
            sim.step,
            sim.last.dt,
            psps / 1e6
        );
        if let Some(b) = &self.bar {
            b.set_position(((sim.t / t_end) * 1000.0).min(1000.0) as u64);
            b.set_message(msg);
        } else if self.last_line.elapsed() >= self.every {
            eprintln!("{} {:5.1}% {msg}", sim.case.name, 100.0 * sim.t / t_end);
            self.last_line = Instant::now();
        }
    }
    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Starts the loop state and simulation of a fresh run, or loads them from the checkpoint.
fn start(case: &Case, opts: &RunOptions, dir: &Path) -> Result<(Simulation, LoopState, f64)> {
    let mut sim = Simulation::new(case);
    if opts.resume {
        let path = dir.join(crate::checkpoint::FILE);
        let ck: Checkpoint<crate::sim::SimState, LoopState> = crate::checkpoint::read(&path)?;
        let version = env!("CARGO_PKG_VERSION");
        if ck.version != version {
            anyhow::bail!(
                "{} was written by rheosph {}, this is {version}; rerun the case instead",
                path.display(),
                ck.version
            );
        }
        if ck.case_hash != case_hash(case) {
            anyhow::bail!(
                "{} belongs to another case than {} (the case file changed since the checkpoint)",
                path.display(),
                dir.join("case.toml").display()
            );
        }
        sim.restore(ck.sim)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        return Ok((sim, ck.run, ck.wall_s));
    }
    write_atomic(&dir.join("case.toml"), case.to_toml().as_bytes())?;
    let mut st = LoopState {
        series: vec![series_row(&sim, 0)],
        reflections: 0,
        front: front_row(&sim).into_iter().collect(),
        channel: ChannelProbe::new(case)?,
        body: BodyProbe::new(case),
        pvd: Vec::new(),
        next_out: case.time.output_every,
        next_vtk: 0.0,
    };
    if let Some(b) = &mut st.body {
        b.row(&sim);
    }
    if case.time.vtk_every > 0.0 {
        write_snapshot(&sim, dir, &mut st.pvd)?;
        st.next_vtk = case.time.vtk_every;
    }
    Ok((sim, st, 0.0))
}

/// The small `summary.json` of a run that has not finished: `running` while it runs (a
/// killed run keeps it), `interrupted: …` when it stopped with a checkpoint.
fn write_progress_summary(sim: &Simulation, dir: &Path, status: &str, wall_s: f64) -> Result<()> {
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

fn run_in_pool(case: &Case, opts: &RunOptions, threads: usize) -> Result<RunResult> {
    let dir = &opts.out_dir;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating the output folder {}", dir.display()))?;
    let (mut sim, mut st, wall_before) = start(case, opts, dir)?;
    write_progress_summary(&sim, dir, "running", wall_before)?;
    let t_end = case.time.t_end;
    let vtk_every = case.time.vtk_every;
    let mut next_checkpoint = match opts.checkpoint_every {
        Some(e) => ((sim.t / e).floor() + 1.0) * e,
        None => f64::INFINITY,
    };
    let mut reporter = Reporter::new(opts.progress);
    let clock = Instant::now();
    let steps_before = sim.step;
    let mut failure: Option<Instability> = None;
    let mut interrupted: Option<String> = None;
    // Times are compared with a small relative slack so that steps landing a rounding
    // error short of an output time do not shift the row by a whole step.
    let slack = 1e-12 * t_end;
    while sim.t < t_end - slack {
        // Steps land exactly on the requested profile, Cp and field times (and on t_end).
        // Body runs also land on every output time: `body.csv` rows exactly
        // `time.output_every` apart.
        let stop = [
            st.channel.as_ref().and_then(ChannelProbe::next_time),
            st.body.as_ref().and_then(BodyProbe::next_time),
            st.body.as_ref().map(|_| st.next_out),
        ]
        .into_iter()
        .flatten()
        .fold(t_end, f64::min);
        if let Err(e) = sim.step(stop) {
            failure = Some(e);
            break;
        }
        st.reflections += sim.last.wall_reflections;
        if let Some(c) = &mut st.channel {
            c.sample(&sim, slack);
        }
        if let Some(b) = &mut st.body {
            b.sample(&sim, dir, slack)?;
        }
        if sim.t >= st.next_out - slack || sim.t >= t_end - slack {
            st.series.push(series_row(&sim, st.reflections));
            if let Some(b) = &mut st.body {
                b.row(&sim);
            }
            st.reflections = 0;
            st.front.extend(front_row(&sim));
            while st.next_out <= sim.t + slack {
                st.next_out += case.time.output_every;
            }
        }
        if vtk_every > 0.0 && sim.t >= st.next_vtk - slack {
            write_snapshot(&sim, dir, &mut st.pvd)?;
            while st.next_vtk <= sim.t + slack {
                st.next_vtk += vtk_every;
            }
        }
        let wall = clock.elapsed().as_secs_f64();
        let ctrl_c = interrupt_requested(&opts.interrupt);
        let stop_at = opts.stop_at.is_some_and(|ts| sim.t >= ts - slack);
        let halt = (ctrl_c || stop_at) && sim.t < t_end - slack;
        if halt || sim.t >= next_checkpoint - slack {
            let ck = Checkpoint {
                version: env!("CARGO_PKG_VERSION").to_string(),
                case_hash: case_hash(case),
                wall_s: wall_before + wall,
                sim: sim.state(),
                run: &st,
            };
            crate::checkpoint::write(&dir.join(crate::checkpoint::FILE), &ck)?;
            if let Some(e) = opts.checkpoint_every {
                while next_checkpoint <= sim.t + slack {
                    next_checkpoint += e;
                }
            }
        }
        if halt {
            interrupted = Some(if ctrl_c {
                format!("{INTERRUPTED} by Ctrl-C at t = {:.6e} s", sim.t)
            } else {
                format!("{INTERRUPTED} at t = {:.6e} s (--stop-at)", sim.t)
            });
            break;
        }
        reporter.update(
            &sim,
            t_end,
            sim.fluid.len() as f64 * (sim.step - steps_before) as f64 / wall.max(1e-9),
        );
    }
    reporter.finish();
    let wall_s = wall_before + clock.elapsed().as_secs_f64();
    if let Some(status) = interrupted {
        write_atomic(&dir.join("series.csv"), &csv_text(&st.series)?)?;
        write_progress_summary(&sim, dir, &status, wall_s)?;
        return Ok(RunResult {
            summary: base_summary(&sim, wall_s, threads, status),
            series: st.series,
            front: st.front,
            front_errors: Vec::new(),
        });
    }
    let LoopState {
        mut series,
        reflections,
        mut front,
        channel,
        mut body,
        mut pvd,
        ..
    } = st;

    let status = match &failure {
        None => "ok".to_string(),
        Some(e) => format!("unstable: {}", e.reason),
    };
    if let Some(e) = &failure {
        series.push(series_row(&sim, reflections));
        write_snapshot(&sim, dir, &mut pvd)?;
        write_diagnosis(&sim, e, &dir.join("diagnosis.txt"))?;
    }
    let pts: Vec<(f64, f64)> = sim.fluid.pos.iter().map(|p| (p.x, p.y)).collect();
    output::plot::particle_field_png(
        &dir.join("pressure_final.png"),
        case.numerics.dx,
        &format!("{} at t = {:.4} s", case.name, sim.t),
        "p (Pa)",
        &pts,
        &sim.fluid.pressures(&sim.eos),
        &[],
        (
            0.0,
            case.tank.length,
            0.0,
            case.tank.height.min(1.2 * case.fluid_height().max(1e-9)),
        ),
    )?;
    if !pvd.is_empty() {
        output::vtk::write_pvd(&dir.join("particles.pvd"), &pvd)?;
    }
    write_atomic(&dir.join("series.csv"), &csv_text(&series)?)?;

    let mut front_errors = Vec::new();
    let mut rest = None;
    if let Some(db) = &case.dambreak {
        output::fill_front_speed(&mut front, db.speed_window);
        write_atomic(&dir.join("front.csv"), &csv_text(&front)?)?;
        front_errors = front_analysis(case, db, &front, dir)?;
        if case.rheology.model.has_yield_stress() && case.rheology.tau_y.unwrap_or(0.0) > 0.0 {
            rest = Some(rest_profile(&sim, db, dir)?);
        }
    }
    let channel_summary = match &channel {
        Some(c) if !c.profiles.is_empty() => Some(channel_outputs(case, c, dir)?),
        _ => None,
    };
    let body_summary = match &mut body {
        Some(b) => Some(b.finish(&sim, dir)?),
        None => None,
    };
    let first = front_errors.first().and_then(|e| e.1);
    let summary = Summary {
        boundary_particles: sim.repulsive.as_ref().map_or(0, |w| w.pos.len())
            + sim.body.as_ref().map_or(0, |b| b.local.len()),
        mass_change: (sim.fluid.total_mass() - sim.initial_mass()) / sim.initial_mass(),
        front_max_rel_error: first.map(|e| e.max_rel),
        front_rms_rel_error: first.map(|e| e.rms_rel),
        channel: channel_summary,
        body: body_summary,
        front_final_speed: front
            .last()
            .filter(|_| case.dambreak.is_some())
            .map(|r| r.v_star),
        front_final_x_star: front
            .last()
            .filter(|_| case.dambreak.is_some())
            .map(|r| r.x_star),
        rest_profile_rms: rest.map(|r| r.0),
        rest_profile_max: rest.map(|r| r.1),
        rest_profile_rms_front: rest.map(|r| r.2),
        ..base_summary(&sim, wall_s, threads, status)
    };
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    // A finished run (or one stopped by a guard) has nothing to resume.
    let ck = dir.join(crate::checkpoint::FILE);
    if ck.exists() {
        std::fs::remove_file(&ck).with_context(|| format!("removing {}", ck.display()))?;
    }
    Ok(RunResult {
        summary,
        series,
        front,
        front_errors,
    })
}

/// The summary fields every run has, finished or not.
fn base_summary(sim: &Simulation, wall_s: f64, threads: usize, status: String) -> Summary {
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

fn write_snapshot(sim: &Simulation, dir: &Path, pvd: &mut Vec<(f64, String)>) -> Result<()> {
    let name = format!("particles_{:05}.vtu", pvd.len());
    output::vtk::write_vtu(sim, &dir.join(&name))?;
    pvd.push((sim.t, name));
    Ok(())
}

fn write_diagnosis(sim: &Simulation, e: &Instability, path: &Path) -> Result<()> {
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
            "  {i}: id {}, x = ({:.6e}, {:.6e}) m, u = ({:.4e}, {:.4e}) m/s, rho = {:.6e} kg/m3, p = {:.4e} Pa, {} neighbours",
            f.id[i],
            f.pos[i].x,
            f.pos[i].y,
            f.vel[i].x,
            f.vel[i].y,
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
                "  {j}: id {}, r = {:.3} dx, u = ({:.4e}, {:.4e}) m/s, rho = {:.6e} kg/m3, p = {:.4e} Pa",
                f.id[j],
                r / dx,
                f.vel[j].x,
                f.vel[j].y,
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

/// The final free surface of a yield-stress slump against the static profile of a
/// Bingham layer on a horizontal bed, ρ g h dh/dx = −τ_y, i.e. h² = 2 τ_y (x_f − x)/(ρ g)
/// (Liu & Mei 1989, J. Fluid Mech. 207:505; Coussot 1997, *Mudflow rheology and
/// dynamics*, ch. 5), with x_f the SPH front. Writes `dambreak_rest.csv` and
/// `dambreak_rest.png`; returns the RMS and max of |h_sph − h_static|/H0 over the deposit
/// and the RMS within H0/2 of the front. The static profile is the steepest a yield stress
/// holds; an inertial collapse may stop flatter, so the near-front figure is the test.
fn rest_profile(
    sim: &Simulation,
    db: &crate::case::DamBreak,
    dir: &Path,
) -> Result<(f64, f64, f64)> {
    let case = &sim.case;
    let dx = case.numerics.dx;
    let x_f = sim.front_x();
    let tau_y = case.rheology.tau_y.unwrap_or(0.0);
    let rho_g = case.fluid.rho0 * case.gravity_magnitude();
    let nb = (x_f / dx).ceil().max(1.0) as usize;
    let mut top = vec![f64::NEG_INFINITY; nb];
    for p in &sim.fluid.pos {
        let b = (p.x / dx).floor();
        if b >= 0.0 && (b as usize) < nb {
            top[b as usize] = top[b as usize].max(p.y);
        }
    }
    let rows: Vec<RestRow> = top
        .iter()
        .enumerate()
        .filter(|(_, h)| h.is_finite())
        .map(|(b, &h)| {
            let x = (b as f64 + 0.5) * dx;
            RestRow {
                x,
                h_sph: h + 0.5 * dx,
                h_static: (2.0 * tau_y * (x_f - x).max(0.0) / rho_g).sqrt(),
            }
        })
        .collect();
    write_atomic(&dir.join("dambreak_rest.csv"), &csv_text(&rows)?)?;
    let n = rows.len().max(1) as f64;
    let d: Vec<f64> = rows
        .iter()
        .map(|r| (r.h_sph - r.h_static).abs() / db.h0)
        .collect();
    let rms = (d.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    let max = d.iter().copied().fold(0.0, f64::max);
    let near: Vec<f64> = rows
        .iter()
        .zip(&d)
        .filter(|(r, _)| x_f - r.x <= 0.5 * db.h0)
        .map(|(_, e)| e * e)
        .collect();
    let rms_front = (near.iter().sum::<f64>() / near.len().max(1) as f64).sqrt();
    Plot {
        title: format!("{}: final surface at t = {:.3} s", case.name, sim.t),
        x_label: "x, distance from the back wall (m)".into(),
        y_label: "surface height h (m)".into(),
        series: vec![
            Series::new(
                "rheosph",
                rows.iter().map(|r| (r.x, r.h_sph)).collect(),
                Style::Markers,
            ),
            Series::new(
                "static yield-stress profile h² = 2 τ_y (x_f − x)/(ρ g)",
                rows.iter().map(|r| (r.x, r.h_static)).collect(),
                Style::Line,
            ),
        ],
    }
    .write_png(&dir.join("dambreak_rest.png"))?;
    Ok((rms, max, rms_front))
}

fn front_analysis(
    case: &Case,
    db: &crate::case::DamBreak,
    front: &[FrontRow],
    dir: &Path,
) -> Result<Vec<(String, Option<FrontError>)>> {
    if db.reference.is_empty() {
        // No data to compare with: the method.md §9 variables.
        Plot {
            title: format!("{}: surge front (dx = {} m)", case.name, case.numerics.dx),
            x_label: "T* = t sqrt(g/H0)  (–)".into(),
            y_label: "X* = (x_front − L0)/H0  (–)".into(),
            series: vec![Series::new(
                "rheosph",
                front.iter().map(|r| (r.t_star, r.x_star)).collect(),
                Style::Line,
            )],
        }
        .write_png(&dir.join("front.png"))?;
        return Ok(Vec::new());
    }
    let g = case.gravity_magnitude();
    let samples: Vec<(f64, f64)> = front.iter().map(|r| (r.t, r.x_front)).collect();
    let mm = to_martin_moyce(&samples, db.l0, db.h0, g);
    let mut plot = Plot {
        title: format!("{}: surge front (dx = {} m)", case.name, case.numerics.dx),
        x_label: "T = t sqrt(g H0) / L0  (–)".into(),
        y_label: "Z = x_front / L0  (–)".into(),
        series: vec![Series::new("rheosph", mm.clone(), Style::Line)],
    };
    let mut errors = Vec::new();
    for (k, file) in db.reference.iter().enumerate() {
        let table = Table::load(file)?;
        let pts: Vec<(f64, f64)> = table
            .column("T")?
            .into_iter()
            .zip(table.column("Z")?)
            .collect();
        errors.push((file.clone(), front_error(&mm, &pts)));
        // Draw the reference only a little past the simulated time, so the plot stays readable.
        let t_max = mm.last().map_or(f64::INFINITY, |p| p.0);
        let pts: Vec<(f64, f64)> = pts.into_iter().filter(|p| p.0 <= 1.15 * t_max).collect();
        plot.series.push(Series::new(
            file.trim_end_matches(".csv"),
            pts,
            if k == 0 {
                Style::Markers
            } else {
                Style::Crosses
            },
        ));
    }
    plot.write_png(&dir.join("front.png"))?;
    Ok(errors)
}

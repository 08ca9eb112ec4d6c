//! Helpers shared by the integration tests.
#![allow(dead_code)]

use rheosph::case;
use rheosph::reference::Table;
use rheosph::run::{RunOptions, RunResult, run_case};
use rheosph::sim::{FusedImpl, SimSpace, Simulation};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `rheosph` binary with `args`.
pub fn rheosph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rheosph"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs the `rheosph` binary with `args` from the folder `cwd`, without
/// `$RHEOSPH_VALIDATION_DIR`: as a user of an installed binary would.
pub fn rheosph_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rheosph"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RHEOSPH_VALIDATION_DIR")
        .output()
        .expect("the binary runs")
}

/// The standard error of a finished command, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh, empty temporary folder for the test `name` of this test process.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rheosph-it-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `dir/summary.json`, parsed.
pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Runs a built-in case (with `--set`-style overrides, `--dx`, `--t-end`) on 2 threads into
/// a fresh temporary folder named by `tag`, asserts it reached its end time, and returns
/// the result and the folder.
pub fn run_builtin(
    name: &str,
    sets: &[&str],
    dx: Option<f64>,
    t_end: Option<f64>,
    tag: &str,
) -> (RunResult, PathBuf) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (c, _) = case::load(name, &sets, dx, t_end).unwrap();
    let dir =
        std::env::temp_dir().join(format!("rheosph-test-{name}-{tag}-{}", std::process::id()));
    let r = run_case(
        &c,
        &RunOptions {
            threads: 2,
            ..RunOptions::new(dir.clone())
        },
    )
    .unwrap();
    assert!(r.ok(), "{name} {sets:?}: {}", r.summary.status);
    (r, dir)
}

/// A reference table of `reference/` (embedded in the library).
pub fn table(file: &str) -> Table {
    Table::load(file).unwrap()
}

/// One force evaluation of `sim` at its current state with the passes `imp`: Du/Dt, Dρ/Dt,
/// dr/dt and ∇u, each flattened over the particles (vectors by component, x first and the
/// vertical last, tensors by column).
pub fn evaluated_fields<S: SimSpace>(sim: &mut Simulation<S>, imp: FusedImpl) -> [Vec<f64>; 4] {
    use rheosph::space::CoordsTensor;
    sim.set_passes(imp);
    sim.evaluate();
    let flat = |v: &[S::Vector]| {
        v.iter()
            .flat_map(|x| (0..S::DIM).map(move |d| x[d]))
            .collect::<Vec<_>>()
    };
    let f = &sim.fluid;
    [
        flat(&f.acc),
        f.drho.clone(),
        flat(&f.drdt),
        sim.velocity_gradients()
            .iter()
            .flat_map(|g| (0..S::DIM * S::DIM).map(move |k| g.get(k % S::DIM, k / S::DIM)))
            .collect(),
    ]
}

/// Asserts that the lane passes' fields (`FusedImpl::Baseline` and `FusedImpl::Auto`, as
/// `fields` evaluates them, e.g. by [`evaluated_fields`]) are the scalar pass's within the
/// tolerance of `case`'s kernel ([`rel_diff`] of each field's largest value), that no
/// reference field is all zero, and that the AVX2 and baseline copies agree bit for bit
/// (they do the same IEEE operations in the same order). Tolerance: the passes evaluate the
/// same term functions (`physics::pair`) and differ in the order of the additions, so each
/// sum agrees to a few ulps of its largest term, 1e-14 of the field's largest value; with
/// the Gaussian the lanes take exp from a polynomial (relative error below
/// `EXP_LANES_REL_ERROR`, 3e-10), so W and F, and each term, differ by up to that much.
pub fn assert_passes_agree(
    label: &str,
    case: &case::Case,
    fields: impl Fn(FusedImpl) -> [Vec<f64>; 4],
) {
    let tol = match case.numerics.kernel {
        rheosph::kernel::KernelKind::Gaussian => {
            1e-14 + rheosph::physics::lanes::EXP_LANES_REL_ERROR
        }
        _ => 1e-14,
    };
    let reference = fields(FusedImpl::Scalar);
    let baseline = fields(FusedImpl::Baseline);
    let auto = fields(FusedImpl::Auto);
    let names = ["acceleration", "drho/dt", "dr/dt", "grad u"];
    for k in 0..names.len() {
        let d = rel_diff(&reference[k], &baseline[k]);
        eprintln!("{label}, {}: relative difference {d:.2e}", names[k]);
        assert!(
            d < tol,
            "{label}, {}: relative difference {d:e} (tolerance {tol:e})",
            names[k]
        );
        assert!(
            reference[k].iter().any(|x| *x != 0.0),
            "{label}: {} is all zero",
            names[k]
        );
        assert!(
            baseline[k] == auto[k],
            "{label}, {}: AVX2 (in use: {}) and baseline copies differ",
            names[k],
            rheosph::physics::lanes::uses_avx2()
        );
    }
}

/// Largest |a − b| over the largest |a|, over all entries.
pub fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Steps a fluid that should stay at rest to `t_end`, stopping the test if it goes
/// unstable: the wall reflections and the largest kinetic energy on the way (J/m in 2D, J
/// in 3D).
pub fn step_at_rest<S: SimSpace>(sim: &mut Simulation<S>, t_end: f64) -> (usize, f64) {
    let (mut reflections, mut ke_max) = (0, 0.0f64);
    while sim.t < t_end {
        let info = sim.step(t_end).expect("the fluid at rest stays stable");
        reflections += info.wall_reflections;
        ke_max = ke_max.max(sim.fluid.kinetic_energy());
    }
    (reflections, ke_max)
}

/// A pool of `threads` worker threads for a test's run.
pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// Runs the binary with `args`; the test stops unless it exits 0.
pub fn run_ok(args: &[&str]) -> Output {
    let o = rheosph(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    o
}

/// Every listed file identical byte for byte in the folders `a` and `b`.
pub fn assert_same_files(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        let (x, y) = (
            x.unwrap_or_else(|e| panic!("{}: {e}", a.join(f).display())),
            y.unwrap_or_else(|e| panic!("{}: {e}", b.join(f).display())),
        );
        assert!(
            x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    assert_eq!(physics_summary(a), physics_summary(b));
}

/// Runs `case` uninterrupted (2 threads) and stopped at `stop_at` with checkpoints, then
/// resumed on 1 thread; every listed output must be identical byte for byte.
pub fn restart_is_bit_identical(
    tag: &str,
    case: &str,
    extra: &[&str],
    stop_at: &str,
    files: &[&str],
) {
    let dir = temp_dir(tag);
    let (a, b) = (dir.join("whole"), dir.join("resumed"));
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    let mut args = vec!["run", case, "--quiet", "--threads", "2"];
    args.extend_from_slice(extra);
    run_ok(&[&args[..], &["-o", a_s]].concat());
    run_ok(
        &[
            &args[..],
            &[
                "-o",
                b_s,
                "--stop-at",
                stop_at,
                "--checkpoint-every",
                "0.01",
            ],
        ]
        .concat(),
    );
    let s = summary(&b);
    assert!(
        s["status"].as_str().unwrap().starts_with("interrupted"),
        "{s}"
    );
    assert!(b.join("checkpoint.bin").is_file());
    let o = run_ok(&["resume", b_s, "--quiet", "--threads", "1"]);
    assert!(
        !b.join("checkpoint.bin").exists(),
        "a finished run keeps its checkpoint: {}",
        stderr(&o)
    );
    assert_same_files(&a, &b, files);
}

/// The summary without what may differ between identical runs (wall time, speed, threads).
pub fn physics_summary(dir: &Path) -> serde_json::Value {
    let mut s = summary(dir);
    let m = s.as_object_mut().unwrap();
    for k in ["wall_s", "particle_steps_per_s", "threads"] {
        m.remove(k);
    }
    s
}

/// The keys that shrink `wedge-3d` to what CI affords (`tests/three_d_bodies.rs`,
/// `tests/mesh_bodies.rs`): dx = 30 mm, a 0.9 m long tank 0.45 m deep, the wedge entering
/// at a prescribed 6.15 m/s from 0.08 m above the surface, to t = 22 ms, no Cp files. The
/// body's length is the caller's.
pub fn small_wedge_keys() -> Vec<String> {
    [
        "numerics.dx=0.03",
        "tank.length=0.9",
        "tank.height=0.8",
        "fluid.blocks.0.x=[0.0, 0.9]",
        "fluid.blocks.0.z=[0.0, 0.45]",
        "body.keel_height=0.08",
        "body.motion=\"prescribed\"",
        "body.velocity=-6.15",
        "body.cp_times=[]",
        "time.t_end=0.022",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// (whole-body fz, section fz) by the interaction force (N) every millisecond from contact
/// (t = 13 ms) to `t_end`.
pub fn entry_loads(case: &case::Case) -> Vec<[f64; 2]> {
    let mut sim = Simulation::<rheosph::space::D3>::new(case);
    (13..=22)
        .map(|ms| {
            let t = ms as f64 * 1e-3;
            while sim.t < t - 1e-12 {
                sim.step(t).expect("the wedge entry stays stable");
            }
            let b = sim.body.as_ref().unwrap();
            [
                b.whole_force(case::ForceMethod::Interaction).z,
                b.section_force(case::ForceMethod::Interaction, 0.2).z,
            ]
        })
        .collect()
}

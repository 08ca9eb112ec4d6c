//! Distributed runs (docs/distributed.md; built with `--features mpi`, run under `mpirun`):
//! `mpirun -n N rheosph run` gives the single process's files byte for byte, and a case the
//! ranks cannot share stops every rank with a message on rank 0.
#![cfg(feature = "mpi")]

use rheosph::case;
use rheosph::run::{RunOptions, run_case};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh scratch folder for `name`.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rheosph-mpi-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `mpirun -n ranks rheosph run case … -o dir` (oversubscribed: more ranks than cores is
/// allowed, each rank on one thread), with a time limit so that a hang fails the test.
fn mpirun(ranks: usize, args: &[&str], dir: &Path) -> Output {
    let mut c = Command::new("timeout");
    c.args([
        "300",
        "mpirun",
        "--oversubscribe",
        "--allow-run-as-root",
        "-n",
    ])
    .arg(ranks.to_string())
    .arg(env!("CARGO_BIN_EXE_rheosph"))
    .arg("run")
    .args(args)
    .args(["--threads", "1", "-q", "--force", "-o"])
    .arg(dir)
    .env("OMPI_MCA_rmaps_base_oversubscribe", "1");
    c.output().expect("mpirun runs (OpenMPI installed)")
}

/// The single process's run of `name` with `sets` to `t_end`, into `dir`.
fn single(name: &str, sets: &[String], t_end: f64, dir: &Path) {
    let (case, _) = case::load(name, sets, None, Some(t_end)).expect("case loads");
    let mut opts = RunOptions::new(dir);
    opts.threads = 1;
    let r = run_case(&case, &opts).expect("single process runs");
    assert!(r.ok(), "single process: {}", r.summary.status);
}

/// Runs `name` in one process and on each of `ranks`, and asserts that `files` are
/// identical byte for byte.
fn assert_same_files(name: &str, sets: &[&str], t_end: f64, ranks: &[usize], files: &[&str]) {
    let tag = format!(
        "{name}-{:x}",
        rheosph::checkpoint::fnv1a64(sets.join(" ").as_bytes())
    );
    let base = scratch(&format!("{tag}-single"));
    let sets_owned: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    single(name, &sets_owned, t_end, &base);
    for &n in ranks {
        let dir = scratch(&format!("{tag}-n{n}"));
        let t = t_end.to_string();
        let mut args = vec![name, "--t-end", &t];
        for s in sets {
            args.extend(["--set", s]);
        }
        let out = mpirun(n, &args, &dir);
        assert!(
            out.status.success(),
            "mpirun -n {n}: {}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        for f in files {
            let a = std::fs::read(base.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            let b = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("-n {n} {f}: {e}"));
            assert!(
                a == b,
                "{name} {sets:?}: {f} differs between one process and -n {n}"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// The Martin & Moyce dam break (plane, predictor–corrector, MLS re-initialisation every
/// 35 steps, reorderings, images on three walls) over 0.03 s, rows every millisecond.
#[test]
fn dambreak_on_1_2_4_ranks_equals_one_process() {
    assert_same_files(
        "dambreak",
        &["time.output_every=1e-3"],
        0.03,
        &[1, 2, 4],
        &["series.csv", "front.csv"],
    );
}

/// The same with the Verlet scheme (one evaluation a step, u^{n−1} moving with the
/// particles between ranks).
#[test]
fn dambreak_with_verlet_on_3_ranks_equals_one_process() {
    assert_same_files(
        "dambreak",
        &["time.output_every=1e-3", "numerics.integrator=\"verlet\""],
        0.03,
        &[3],
        &["series.csv", "front.csv"],
    );
}

/// The Herschel–Bulkley mud dam break (physical viscosity in lanes: the halo's μ and ∇u
/// from their owners) on 2 and 4 ranks.
#[test]
fn mud_dambreak_on_2_4_ranks_equals_one_process() {
    assert_same_files(
        "dambreak-hb",
        &["time.output_every=2e-3"],
        0.02,
        &[2, 4],
        &["series.csv", "front.csv"],
    );
}

/// The dam break with the method.md §2 switch (the scalar two-pass plan: the halo's switch
/// from their owners) and with repulsive walls, on 2 ranks.
#[test]
fn switch_and_repulsive_walls_on_2_ranks_equal_one_process() {
    assert_same_files(
        "dambreak",
        &["time.output_every=1e-3", "viscosity.balsara=true"],
        0.02,
        &[2],
        &["series.csv", "front.csv"],
    );
    assert_same_files(
        "dambreak",
        &["time.output_every=1e-3", "tank.walls=\"repulsive\""],
        0.02,
        &[2],
        &["series.csv", "front.csv"],
    );
}

/// Water at rest in the 3D box (faces, edges and corners of mirror walls) on two ranks.
#[test]
fn hydrostatic_3d_on_2_ranks_equals_one_process() {
    assert_same_files(
        "hydrostatic-3d",
        &["numerics.dx=0.01", "time.output_every=5e-3"],
        0.02,
        &[2],
        &["series.csv"],
    );
}

/// A distributed run stopped with a checkpoint (`--stop-at`, on 2 ranks: one fluid file a
/// rank) and resumed on 3, or by one process, gives the uninterrupted single process's
/// files.
#[test]
fn restart_on_another_number_of_ranks_equals_one_process() {
    let sets = ["time.output_every=1e-3".to_string()];
    let base = scratch("restart-single");
    single("dambreak", &sets, 0.02, &base);
    let dir = scratch("restart-ranks");
    let first = mpirun(
        2,
        &[
            "dambreak",
            "--t-end",
            "0.02",
            "--set",
            &sets[0],
            "--stop-at",
            "0.0105",
        ],
        &dir,
    );
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(
        dir.join(rheosph::checkpoint::FILE).exists(),
        "checkpoint written"
    );
    // One file a rank, of the last checkpoint only.
    let steps: Vec<PathBuf> = std::fs::read_dir(dir.join("checkpoint.d"))
        .expect("checkpoint.d")
        .map(|e| e.expect("entry").path())
        .collect();
    assert_eq!(steps.len(), 1, "{steps:?}");
    for r in 0..2 {
        let f = steps[0].join(format!("rank_{r:04}.bin"));
        assert!(f.exists(), "{}", f.display());
    }
    // The same checkpoint resumed by one process (no mpirun) too.
    let alone = scratch("restart-alone");
    copy_dir(&dir, &alone);
    let one = Command::new(env!("CARGO_BIN_EXE_rheosph"))
        .args(["resume", "--threads", "1", "-q"])
        .arg(&alone)
        .output()
        .expect("rheosph runs");
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    let resumed = Command::new("timeout")
        .args([
            "300",
            "mpirun",
            "--oversubscribe",
            "--allow-run-as-root",
            "-n",
            "3",
        ])
        .arg(env!("CARGO_BIN_EXE_rheosph"))
        .args(["resume", "--threads", "1", "-q"])
        .arg(&dir)
        .output()
        .expect("mpirun runs");
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    for f in ["series.csv", "front.csv"] {
        let a = std::fs::read(base.join(f)).expect(f);
        let b = std::fs::read(dir.join(f)).expect(f);
        assert!(
            a == b,
            "{f}: 2 ranks, then 3 from the checkpoint, differ from one process"
        );
        let c = std::fs::read(alone.join(f)).expect(f);
        assert!(
            a == c,
            "{f}: 2 ranks, then one process from the checkpoint, differ from one process"
        );
    }
}

/// Copies the files of `from` (and its folders) into `to`.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("a scratch folder");
    for e in std::fs::read_dir(from).expect("the folder") {
        let e = e.expect("an entry");
        let target = to.join(e.file_name());
        if e.file_type().expect("a type").is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).expect("a copy");
        }
    }
}

/// More ranks than cell columns of fluid: rank 0 says so, every rank exits with 2, nothing
/// hangs and no output is written.
#[test]
fn more_ranks_than_columns_is_refused_on_rank_0() {
    let dir = scratch("too-many");
    let out = mpirun(6, &["dambreak", "--dx", "0.01", "--t-end", "0.01"], &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("6 ranks, but the fluid fills only") && err.contains("cell columns along x"),
        "{err}"
    );
    assert_eq!(
        err.matches("error:").count(),
        1,
        "one message, from rank 0: {err}"
    );
    assert!(!dir.join("series.csv").exists());
}

/// A case with particle shifting does not run distributed yet: a clear refusal naming
/// the table, not a wrong result.
#[test]
fn a_shifting_case_is_refused_with_its_key() {
    let dir = scratch("shifting");
    let out = mpirun(2, &["wedge-similarity", "--t-end", "0.001"], &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("[shifting]") && err.contains("distributed"),
        "{err}"
    );
}

/// The free-drop wedge (method.md §10.2; the body on every rank, its dummies' state, their
/// reactions and the wall pressures read by their owners and shared, the free motion from
/// the shared force) at dx = 20 mm through the impact, on 1, 2 and 4 ranks: `body.csv`
/// and the Cp file of the first of the paper's times byte for byte.
#[test]
fn free_drop_wedge_on_1_2_4_ranks_equals_one_process() {
    assert_same_files(
        "wedge",
        &["numerics.dx=0.02"],
        0.012,
        &[1, 2, 4],
        &["series.csv", "body.csv", "cp_t0.01085.csv"],
    );
}

/// The wedge with the repulsion added to its dummies (the reaction summed over every
/// rank's pushes in one process's order), the kernel pressure reading and the mirrored
/// dummy velocity, on 3 ranks.
#[test]
fn wedge_with_repulsion_and_kernel_reading_on_3_ranks_equals_one_process() {
    assert_same_files(
        "wedge",
        &[
            "numerics.dx=0.02",
            "body.boundary=\"dummy-repulsive\"",
            "body.pressure_reading=\"kernel\"",
            "body.dummy_velocity=\"mirrored\"",
        ],
        0.012,
        &[3],
        &["series.csv", "body.csv", "cp_t0.01085.csv"],
    );
}

/// SPHERIC Test 2 (the 3D box as a fixed body; the pressure sensors and the wire gauges
/// read by the ranks that own their points) at dx = 55 mm through the first impact on
/// the box (0.4 s), on 2 and 4 ranks: the sensors, the gauges and the body's force byte
/// for byte.
#[test]
fn dambreak_3d_with_sensors_on_2_4_ranks_equals_one_process() {
    assert_same_files(
        "dambreak-3d",
        &["numerics.dx=0.055"],
        0.42,
        &[2, 4],
        &["series.csv", "body.csv", "pressure.csv", "levels.csv"],
    );
}

/// Every particle of a snapshot, as ParaView loads it (a `.pvtu`'s pieces loaded from
/// their files): (kind, id, then the position and every Float64 field), sorted by kind
/// and id.
fn snapshot_rows(path: &Path) -> Vec<(u8, u32, Vec<f64>)> {
    use vtkio::IOBuffer;
    use vtkio::model::{Attribute, DataSet, Vtk};
    let vtk = Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("{}: not an unstructured grid", path.display());
    };
    let mut rows = Vec::new();
    for piece in pieces {
        let p = piece
            .load_piece_data(Some(path))
            .unwrap_or_else(|e| panic!("{}: a piece: {e}", path.display()));
        let n = p.num_points();
        let IOBuffer::F64(xyz) = &p.points else {
            panic!("points not Float64")
        };
        let (mut kind, mut id, mut fields) = (Vec::new(), Vec::new(), Vec::<&[f64]>::new());
        for a in &p.data.point {
            if let Attribute::DataArray(d) = a {
                match &d.data {
                    IOBuffer::U8(v) if d.name == "kind" => kind = v.clone(),
                    IOBuffer::U32(v) if d.name == "id" => id = v.clone(),
                    IOBuffer::F64(v) => fields.push(v),
                    _ => {}
                }
            }
        }
        for k in 0..n {
            let mut v = xyz[3 * k..3 * k + 3].to_vec();
            for f in &fields {
                let w = f.len() / n;
                v.extend_from_slice(&f[w * k..w * (k + 1)]);
            }
            rows.push((kind[k], id[k], v));
        }
    }
    rows.sort_by_key(|r| (r.0, r.1));
    rows
}

/// A distributed run's snapshots: one VTU piece a rank and a `.pvtu` that ParaView opens
/// as one data set, listed in the `.pvd`; together the particles of the single
/// process's `.vtu`, every field equal (the 3D box with its body, on 3 ranks).
#[test]
fn snapshots_per_rank_with_a_pvtu_hold_the_single_process_particles() {
    let sets = ["numerics.dx=0.055".to_string()];
    let base = scratch("pvtu-single");
    single("dambreak-3d", &sets, 0.2, &base);
    let dir = scratch("pvtu-ranks");
    let out = mpirun(
        3,
        &["dambreak-3d", "--t-end", "0.2", "--set", &sets[0]],
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pvd = std::fs::read_to_string(dir.join("particles.pvd")).expect("particles.pvd");
    assert!(pvd.contains("file=\"particles_00002.pvtu\""), "{pvd}");
    for r in 0..3 {
        let piece = dir.join(format!("particles_00002/rank_{r:04}.vtu"));
        assert!(piece.exists(), "{}", piece.display());
    }
    let one = snapshot_rows(&base.join("particles_00002.vtu"));
    let all = snapshot_rows(&dir.join("particles_00002.pvtu"));
    assert!(one.len() > 1000, "{} particles", one.len());
    assert_eq!(one.len(), all.len(), "particles in the pieces");
    assert!(
        one == all,
        "the pieces' particles differ from one process's"
    );
}

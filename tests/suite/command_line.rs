//! The command line as a user meets it: listing cases, printing one, and bad input. Every
//! bad input must exit non-zero with a message naming the key or path, the value and what
//! is allowed, and leave an existing output folder untouched.

use crate::common;

use common::{rheosph, stderr, temp_dir};
use std::path::Path;

#[test]
fn cases_lists_every_builtin_case() {
    let o = rheosph(&["cases"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for name in rheosph::case::builtin::names() {
        assert!(out.contains(name), "`rheosph cases` misses {name}: {out}");
    }
}

#[test]
fn printed_case_is_a_loadable_case_file() {
    let dir = temp_dir("print");
    let o = rheosph(&["case", "dambreak"]);
    assert!(o.status.success());
    let path = dir.join("my.toml");
    std::fs::write(&path, &o.stdout).unwrap();
    let (c, _) = rheosph::case::load(path.to_str().unwrap(), &[], None, None).unwrap();
    assert_eq!(c.name, "dambreak");
}

/// Runs a bad command in a folder that already holds results and checks the message and
/// that the folder is untouched.
fn rejects(args: &[&str], expect_in_message: &[&str]) {
    let dir = temp_dir(&args.join("_").replace(['/', '=', '.', ' '], "-"));
    let out = dir.join("results");
    std::fs::create_dir_all(&out).unwrap();
    let marker = out.join("summary.json");
    std::fs::write(&marker, "earlier results").unwrap();
    let mut full: Vec<&str> = args.to_vec();
    let out_s = out.to_str().unwrap().to_string();
    full.extend(["-o", &out_s, "--quiet"]);
    let o = rheosph(&full);
    let msg = stderr(&o);
    assert!(!o.status.success(), "{args:?} should fail");
    assert_eq!(
        o.status.code(),
        Some(2),
        "{args:?}: exit code; message: {msg}"
    );
    for e in expect_in_message {
        assert!(msg.contains(e), "{args:?}: message lacks `{e}`:\n{msg}");
    }
    assert_eq!(std::fs::read_to_string(&marker).unwrap(), "earlier results");
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        1,
        "{args:?} wrote into the output folder"
    );
}

#[test]
fn unknown_key_is_named() {
    rejects(
        &["run", "dambreak", "--set", "fluid.rho=1200"],
        &["fluid", "unknown field `rho`", "rho0"],
    );
}

#[test]
fn wrong_type_is_named() {
    rejects(
        &["run", "dambreak", "--set", "numerics.cfl=fast"],
        &["numerics.cfl", "invalid type", "fast"],
    );
}

#[test]
fn negative_or_zero_spacing_is_rejected() {
    rejects(
        &["run", "dambreak", "--dx", "-0.001"],
        &["numerics.dx", "-0.001", "positive"],
    );
    rejects(
        &["run", "dambreak", "--dx", "0"],
        &["numerics.dx", "positive"],
    );
}

#[test]
fn fluid_outside_the_tank_is_rejected() {
    rejects(
        &["run", "dambreak", "--set", "fluid.blocks.0.x=[0.0, 0.5]"],
        &[
            "fluid.blocks[0]",
            "0.5",
            "outside the tank",
            "x ∈ [0, 0.35]",
        ],
    );
}

#[test]
fn cfl_out_of_range_is_rejected() {
    rejects(
        &["run", "hydrostatic", "--set", "numerics.cfl=0.3"],
        &["numerics.cfl", "0.3", "[0.1, 0.25)"],
    );
}

#[test]
fn all_problems_are_reported_together() {
    rejects(
        &[
            "run",
            "hydrostatic",
            "--set",
            "numerics.cfl=0.3",
            "--set",
            "fluid.rho0=-1",
            "--t-end",
            "0",
        ],
        &["numerics.cfl", "fluid.rho0", "time.t_end"],
    );
}

#[test]
fn unknown_case_name_lists_the_builtin_cases() {
    rejects(
        &["run", "dambrake"],
        &[
            "`dambrake`",
            "neither a built-in case nor a file",
            "dambreak",
            "hydrostatic",
        ],
    );
}

#[test]
fn unreadable_file_is_reported() {
    let dir = temp_dir("unreadable");
    // A directory exists but cannot be read as a file.
    let p = dir.join("case.toml");
    std::fs::create_dir_all(&p).unwrap();
    rejects(
        &["run", p.to_str().unwrap()],
        &["cannot read case file", "case.toml"],
    );
}

#[test]
fn toml_syntax_error_gives_the_line() {
    let dir = temp_dir("syntax");
    let p = dir.join("bad.toml");
    std::fs::write(&p, "name = \"x\"\n[tank\nlength = 1\n").unwrap();
    rejects(
        &["run", p.to_str().unwrap()],
        &["bad.toml", "not valid TOML", "line 2"],
    );
}

#[test]
fn a_short_run_writes_every_output() {
    let dir = temp_dir("outputs");
    let out = dir.join("db");
    let o = rheosph(&[
        "run",
        "dambreak",
        "--dx",
        "4e-3",
        "--t-end",
        "0.02",
        "--set",
        "time.vtk_every=0.01",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "case.toml",
        "summary.json",
        "series.csv",
        "front.csv",
        "front.png",
        "particles.pvd",
        "particles_00000.vtu",
    ] {
        assert!(Path::new(&out.join(f)).is_file(), "missing {f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "particles",
        "steps",
        "t_end",
        "wall_s",
        "particle_steps_per_s",
        "threads",
        "status",
        "version",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["status"], "ok");
    // The resolved case carries the override and the defaults.
    let resolved = std::fs::read_to_string(out.join("case.toml")).unwrap();
    assert!(resolved.contains("dx = 0.004"), "{resolved}");
    assert!(resolved.contains("d0 = "), "resolved D0 default missing");
    let header = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let header = header.lines().next().unwrap();
    for col in [
        "t",
        "dt",
        "step",
        "kinetic_energy",
        "max_speed",
        "rho_min_ratio",
        "rho_max_ratio",
    ] {
        assert!(
            header.split(',').any(|c| c == col),
            "series.csv lacks {col}"
        );
    }
    let front = std::fs::read_to_string(out.join("front.csv")).unwrap();
    assert!(front.starts_with("t,x_front,T_star,X_star"), "{front}");
}

#[test]
fn an_unstable_run_stops_with_a_diagnosis() {
    let dir = temp_dir("unstable");
    let out = dir.join("u");
    // A sound speed far below 10 × the flow speed: the weakly-compressible column is far too
    // soft, and its density leaves the guard band in the first step.
    let o = rheosph(&[
        "run",
        "dambreak",
        "--dx",
        "4e-3",
        "--set",
        "fluid.c0=0.3",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("fluid.c0"),
        "no warning about c0: {}",
        stderr(&o)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let status = summary["status"].as_str().unwrap();
    assert!(status.starts_with("unstable: "), "{status}");
    let diagnosis = std::fs::read_to_string(out.join("diagnosis.txt")).unwrap();
    assert!(
        diagnosis.contains("first offending particles"),
        "{diagnosis}"
    );
    assert!(out.join("particles.pvd").is_file(), "no final snapshot");
}

/// The VTU snapshots read back (with vtkio, as ParaView's reader would see them): one
/// vertex cell per particle and the named point fields.
#[test]
fn snapshots_read_back_with_all_fields() {
    use vtkio::model::{Attribute, DataSet, Vtk};
    let dir = temp_dir("vtu");
    let out = dir.join("h");
    let o = rheosph(&[
        "run",
        "hydrostatic",
        "--dx",
        "1e-2",
        "--t-end",
        "0.01",
        "--set",
        "time.vtk_every=0.005",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet ").count(), 3, "{pvd}");
    let vtk = Vtk::import(out.join("particles_00002.vtu")).expect("the VTU parses");
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("not an unstructured grid");
    };
    let piece = pieces[0].load_piece_data(None).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        piece.num_points() as u64,
        summary["particles"].as_u64().unwrap()
    );
    assert!(piece.num_points() > 100);
    let names: Vec<String> = piece
        .data
        .point
        .iter()
        .map(|a| match a {
            Attribute::DataArray(d) => d.name.clone(),
            Attribute::Field { name, .. } => name.clone(),
        })
        .collect();
    for f in [
        "velocity",
        "pressure",
        "density",
        "kind",
        "id",
        "viscosity",
        "shear_rate",
    ] {
        assert!(names.iter().any(|n| n == f), "no `{f}` in {names:?}");
    }
}

#[test]
fn rheology_parameters_are_checked_per_model() {
    // A required parameter missing.
    rejects(
        &[
            "run",
            "dambreak-bingham",
            "--set",
            "rheology.model=herschel-bulkley",
        ],
        &["rheology.n", "(missing)", "herschel-bulkley"],
    );
    // A parameter the model does not use.
    rejects(
        &[
            "run",
            "dambreak-bingham",
            "--set",
            "rheology.model=newtonian",
        ],
        &["rheology.tau_y", "not a parameter", "newtonian"],
    );
    // No cap where μ → ∞ at rest.
    rejects(
        &[
            "run",
            "dambreak-pseudoplastic",
            "--set",
            "rheology.mu_max=inf",
        ],
        &["rheology.mu_max", "infinite at rest"],
    );
    // Out of range, and Bingham with n ≠ 1.
    rejects(
        &["run", "dambreak-bingham", "--set", "rheology.tau_y=-1"],
        &["rheology.tau_y", "-1"],
    );
    rejects(
        &["run", "dambreak-bingham", "--set", "rheology.n=0.5"],
        &["rheology.n", "must be 1 for model bingham"],
    );
    rejects(
        &["run", "dambreak-bingham", "--set", "rheology.model=plastic"],
        &["rheology.model", "plastic", "herschel-bulkley"],
    );
}

#[test]
fn periodic_and_channel_inputs_are_checked() {
    rejects(
        &["run", "poiseuille-newtonian", "--dx", "2.6e-5"],
        &["tank.length", "whole number of particle spacings"],
    );
    rejects(
        &[
            "run",
            "poiseuille-powerlaw",
            "--set",
            "channel.exact=transient",
        ],
        &["channel.exact", "Newtonian only"],
    );
    rejects(
        &[
            "run",
            "poiseuille-newtonian",
            "--set",
            "tank.periodic_x=false",
        ],
        &["channel", "tank.periodic_x = true"],
    );
}

#[test]
fn body_inputs_are_checked() {
    rejects(
        &["run", "wedge", "--set", "body.deadrise_deg=95"],
        &["body.deadrise_deg", "95", "(0, 90)"],
    );
    rejects(
        &["run", "wedge", "--set", "body.mass=-1"],
        &["body.mass", "positive"],
    );
    rejects(
        &["run", "wedge", "--set", "body.keel_height=2.0"],
        &["body", "inside the tank"],
    );
    rejects(
        &["run", "wedge", "--set", "body.motion=\"spinning\""],
        &["body.motion", "spinning"],
    );
    rejects(
        &[
            "run",
            "buoyancy",
            "--set",
            "body.vertices=[[0.0, 0.0], [0.1, 0.0]]",
        ],
        &["body.vertices", "at least 3 vertices"],
    );
    rejects(
        &["run", "wedge", "--set", "body.sensor_depth_over_h=7.0"],
        &["body.sensor_depth_over_h", "kernel support"],
    );
    rejects(
        &["run", "wedge", "--set", "body.cp_times=[-0.01]"],
        &["body.cp_times[0]", "positive time"],
    );
    rejects(
        &["run", "wedge", "--set", "body.noise_window=0"],
        &["body.noise_window", "positive"],
    );
    rejects(
        &[
            "run",
            "wedge",
            "--set",
            "body.force_reference=\"nowhere.csv\"",
        ],
        &[
            "body.force_reference",
            "nowhere.csv",
            "zhao1996_wedge30_force",
        ],
    );
}

#[test]
fn a_short_body_run_writes_the_body_outputs() {
    let dir = temp_dir("body-outputs");
    let out = dir.join("w");
    let o = rheosph(&[
        "run",
        "wedge-constant",
        "--dx",
        "0.02",
        "--t-end",
        "0.005",
        "--set",
        "body.cp_times=[0.004]",
        "--set",
        "body.field_time=0.004",
        "--set",
        "time.vtk_every=0.0025",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "body.csv",
        "cp_t0.004.csv",
        "cp_t0.004_Zf.png",
        "cp_t0.004_Zc.png",
        "field_t0.004.png",
        "force_vertical.png",
        "force_horizontal.png",
        "velocity_vertical.png",
        "velocity_horizontal.png",
        "particles_00001.vtu",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let body = std::fs::read_to_string(out.join("body.csv")).unwrap();
    let head = body.lines().next().unwrap();
    for col in ["t", "x", "z", "vx", "vz", "fx", "fz", "fz_section"] {
        assert!(
            head.split(',').any(|c| c == col),
            "body.csv lacks `{col}`: {head}"
        );
    }
    // Rows at least every 0.1 ms.
    let ts: Vec<f64> = body
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        ts.windows(2).all(|w| w[1] - w[0] <= 1.0001e-4),
        "body.csv rows too sparse"
    );
    let noise = common::summary(&out)["body"]["fz_noise_rms_over_peak"].as_f64();
    assert!(
        noise.is_some_and(|n| n.is_finite() && n >= 0.0),
        "summary.json: fz_noise_rms_over_peak = {noise:?}"
    );
    let cp = std::fs::read_to_string(out.join("cp_t0.004.csv")).unwrap();
    assert_eq!(cp.lines().next().unwrap(), "x,z,Zf,Zc,p,Cp");
    assert!(
        cp.lines().count() > 3,
        "no wetted wall particles at t = 4 ms:\n{cp}"
    );
}

#[test]
fn fronts_plots_finished_dam_breaks_together() {
    let dir = temp_dir("fronts");
    let mut runs = Vec::new();
    for case in ["dambreak-bingham", "dambreak-hb"] {
        let out = dir.join(case);
        let o = rheosph(&[
            "run",
            case,
            "--dx",
            "1e-2",
            "--t-end",
            "0.05",
            "-o",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let front = std::fs::read_to_string(out.join("front.csv")).unwrap();
        assert!(
            front.starts_with("t,x_front,T_star,X_star,V_star"),
            "{front}"
        );
        runs.push(out);
    }
    let png = dir.join("fronts.png");
    let mut args = vec!["fronts", "-o", png.to_str().unwrap()];
    args.extend(runs.iter().map(|p| p.to_str().unwrap()));
    let o = rheosph(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(png.is_file() && dir.join("fronts_speed.png").is_file());
    // A folder without front.csv is named in the error.
    let o = rheosph(&["fronts", "-o", png.to_str().unwrap(), dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("front.csv"), "{}", stderr(&o));
}

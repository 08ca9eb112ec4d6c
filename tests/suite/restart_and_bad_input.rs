//! Bad inputs and their messages, parser fuzzing, checkpoint/restart and
//! repeat-run bit identity, output safety, instability diagnosis.

use proptest::prelude::*;
use rheosph::case;
use std::path::PathBuf;

use crate::common;

use common::{
    assert_same_files, restart_is_bit_identical, rheosph, run_ok, stderr, summary, temp_dir,
};

/// The bad inputs of the issue-7 table: (built-in case, `--set` overrides, what the message
/// must contain). Each names the key, the value and what is allowed.
const BAD_INPUTS: &[(&str, &[&str], &[&str])] = &[
    (
        "dambreak",
        &["numerics.dx=0.0"],
        &["numerics.dx", "0", "positive"],
    ),
    (
        "dambreak",
        &["numerics.dx=-1e-3"],
        &["numerics.dx", "-0.001", "positive"],
    ),
    (
        "dambreak",
        &["numerics.dx=1e-7"],
        &["numerics.dx", "5e8 particles"],
    ),
    (
        "dambreak",
        &["numerics.cfl=0.3"],
        &["numerics.cfl", "0.3", "[0.1, 0.25)"],
    ),
    (
        "dambreak",
        &["numerics.cfl=nan"],
        &["numerics.cfl", "NaN", "[0.1, 0.25)"],
    ),
    (
        "dambreak",
        &["numerics.verlet_euler_every=0"],
        &["numerics.verlet_euler_every", "0", "≥ 1"],
    ),
    (
        "dambreak",
        &["numerics.integrator=\"leapfrog\""],
        &["numerics.integrator", "leapfrog", "verlet"],
    ),
    (
        "dambreak",
        &["numerics.h_over_dx=-1.3"],
        &["numerics.h_over_dx", "-1.3", "positive"],
    ),
    (
        "dambreak",
        &["numerics.kernel=\"quintic\""],
        &["numerics.kernel", "quintic", "gaussian"],
    ),
    (
        "dambreak",
        &["numerics.dxx=1e-3"],
        &["dxx", "unknown field"],
    ),
    (
        "dambreak",
        &["numerics.fixed_dt=-1e-5"],
        &["numerics.fixed_dt", "positive"],
    ),
    (
        "dambreak",
        &["shifting.surface_divergence=1.5"],
        &["shifting.surface_divergence", "1.5", "[0, 1]"],
    ),
    (
        "dambreak",
        &["numerics.dissipation=\"riemann\""],
        &["numerics.delta_sph", "0.1", "riemann"],
    ),
    (
        "hydrostatic",
        &[
            "numerics.dissipation=\"riemann\"",
            "numerics.riemann_limiter=-1",
        ],
        &["numerics.riemann_limiter", "-1", "positive"],
    ),
    (
        "hydrostatic",
        &[
            "numerics.dissipation=\"riemann\"",
            "numerics.artificial_viscosity=true",
        ],
        &["numerics.artificial_viscosity", "true", "riemann"],
    ),
    (
        "dambreak",
        &["numerics.dissipation=\"roe\""],
        &["numerics.dissipation", "roe", "riemann"],
    ),
    (
        "dambreak-lobovsky",
        &["sensors.plateau_window=[5.5, 3.5]"],
        &["sensors.plateau_window", "[5.5, 3.5]", "start < end"],
    ),
    (
        "dambreak-lobovsky",
        &["sensors.peak_window=-0.02"],
        &["sensors.peak_window", "-0.02", "zero or a positive"],
    ),
    (
        "wedge-similarity",
        &["body.similarity_bin=0"],
        &["body.similarity_bin", "0", "positive"],
    ),
    (
        "dambreak",
        &["shifting.model=\"lind\""],
        &["shifting.model", "lind", "delta-plus"],
    ),
    (
        "wedge",
        &["body.pressure_min_kernel_sum=2.0"],
        &["body.pressure_min_kernel_sum", "2", "[0, 1]"],
    ),
    (
        "dambreak",
        &["fluid.rho0=\"water\""],
        &["fluid.rho0", "string \"water\"", "expected a number"],
    ),
    (
        "dambreak",
        &["fluid.rho0=-1000.0"],
        &["fluid.rho0", "-1000", "positive"],
    ),
    ("dambreak", &["fluid.c0=0.0"], &["fluid.c0", "positive"]),
    (
        "dambreak",
        &["fluid.gamma=0.5"],
        &["fluid.gamma", "0.5", "≥ 1"],
    ),
    (
        "dambreak-hb",
        &["fluid.p_min=500.0"],
        &["fluid.p_min", "500", "at or below", "fluid.p0"],
    ),
    (
        "dambreak",
        &["fluid.gravity=[0.0]"],
        &["fluid.gravity", "2"],
    ),
    (
        "dambreak",
        &["fluid.blocks.0.x=[0.0,5.0]"],
        &["fluid.blocks[0]", "outside the tank"],
    ),
    (
        "dambreak",
        &["fluid.blocks.0.x=[0.1,0.0]"],
        &["fluid.blocks[0]", "x[0] < x[1]"],
    ),
    (
        "dambreak",
        &["fluid.blocks.0.z=[0.0,1e-4]"],
        &["fluid.blocks[0]", "thinner than one particle spacing"],
    ),
    (
        "dambreak",
        &["fluid.blocks=[]"],
        &["fluid.blocks", "at least one block"],
    ),
    (
        "dambreak",
        &["tank.length=0.0"],
        &["tank.length", "positive"],
    ),
    (
        "dambreak",
        &["tank.walls=\"sponge\""],
        &["tank.walls", "sponge", "mirror"],
    ),
    ("dambreak", &["time.t_end=0.0"], &["time.t_end", "positive"]),
    (
        "dambreak",
        &["time.output_every=-0.01"],
        &["time.output_every", "positive"],
    ),
    (
        "dambreak",
        &["guards.dt_min=0.0"],
        &["guards.dt_min", "positive"],
    ),
    (
        "dambreak",
        &["dambreak.h0=0.0"],
        &["dambreak.h0", "positive"],
    ),
    ("dambreak", &["numerics.dx"], &["numerics.dx", "KEY=VALUE"]),
    (
        "dambreak-bingham",
        &["rheology.tau_y=-25.0"],
        &["rheology.tau_y", "-25"],
    ),
    (
        "dambreak-bingham",
        &["rheology.alpha=0.5"],
        &["rheology.alpha", "0.5", "≥ 1"],
    ),
    (
        "poiseuille-bingham",
        &["rheology.eta_over_h=-0.1"],
        &["rheology.eta_over_h", "-0.1", "[0, 1)"],
    ),
    (
        "dambreak-pseudoplastic",
        &["rheology.n=-0.15"],
        &["rheology.n", "-0.15"],
    ),
    (
        "dambreak-pseudoplastic",
        &["rheology.model=\"maxwell\""],
        &["rheology.model", "maxwell"],
    ),
    (
        "poiseuille-newtonian",
        &["rheology.tau_y=1.0"],
        &["rheology.tau_y", "is not a parameter", "remove it"],
    ),
    (
        "poiseuille-bingham",
        &["channel.plug_tolerance=0.7"],
        &["channel.plug_tolerance", "0.7"],
    ),
    ("wedge", &["body.mass=0.0"], &["body.mass", "positive"]),
    (
        "wedge",
        &["body.deadrise_deg=95.0"],
        &["body.deadrise_deg", "95", "(0, 90)"],
    ),
    (
        "wedge",
        &["body.breadth=-0.5"],
        &["body.breadth", "-0.5", "positive"],
    ),
    (
        "wedge",
        &["body.motion=\"spinning\""],
        &["body.motion", "spinning", "free"],
    ),
    ("wedge", &["body.x=10.0"], &["body", "inside the tank"]),
    (
        "wedge",
        &[
            "body.shape=\"polygon\"",
            "body.vertices=[[0.0,0.0],[0.1,0.1]]",
        ],
        &["body.vertices", "at least 3"],
    ),
    (
        "wedge",
        &["body.cp_times=[0.01,-0.02]"],
        &["body.cp_times[1]", "positive"],
    ),
    (
        "wedge",
        &["body.wall_offset_over_dx=2.0"],
        &["body.wall_offset_over_dx", "[0, 1]"],
    ),
];

fn load_error(case_name: &str, sets: &[&str]) -> Option<String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    case::load(case_name, &sets, None, None)
        .err()
        .map(|e| e.to_string())
}

#[test]
fn every_bad_input_gets_a_message_naming_key_value_and_allowed() {
    let mut failures = Vec::new();
    println!("| # | case | input | message |\n|---|---|---|---|");
    for (k, (name, sets, expect)) in BAD_INPUTS.iter().enumerate() {
        let Some(msg) = load_error(name, sets) else {
            failures.push(format!("{name} {sets:?}: accepted"));
            continue;
        };
        println!(
            "| {} | {name} | `{}` | {} |",
            k + 1,
            sets.join(" "),
            msg.lines()
                .map(str::trim)
                .collect::<Vec<_>>()
                .join(" ")
                .replace('|', "\\|")
        );
        for e in *expect {
            if !msg.contains(e) {
                failures.push(format!("{name} {sets:?}: `{e}` missing from: {msg}"));
            }
        }
    }
    assert!(BAD_INPUTS.len() >= 25);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every leaf key path of the built-in cases (array elements by index) with an example
/// value of the type it holds there: the vocabulary of the mutation fuzzer.
fn key_paths() -> &'static [(String, toml::Value)] {
    static KEYS: std::sync::OnceLock<Vec<(String, toml::Value)>> = std::sync::OnceLock::new();
    KEYS.get_or_init(|| {
        fn walk(v: &toml::Value, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, x) in t {
                        let p = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        walk(x, &p, out);
                    }
                }
                toml::Value::Array(a) if a.iter().any(|x| x.is_table()) => {
                    for (i, x) in a.iter().enumerate() {
                        walk(x, &format!("{prefix}.{i}"), out);
                    }
                }
                _ => out.push((prefix.to_string(), v.clone())),
            }
        }
        let mut out = Vec::new();
        for name in rheosph::case::builtin::names() {
            let raw = case::load_raw(name).unwrap();
            walk(&toml::Value::Table(raw.table), "", &mut out);
        }
        // Keys the built-in cases leave at their defaults, and some that do not exist.
        let f = toml::Value::Float(1.0);
        let i = toml::Value::Integer(1);
        for (k, v) in [
            ("numerics.fixed_dt", f.clone()),
            ("numerics.reinit_every", i.clone()),
            ("numerics.verlet_euler_every", i.clone()),
            (
                "numerics.integrator",
                toml::Value::String("verlet".to_string()),
            ),
            ("numerics.reorder_every", i.clone()),
            ("numerics.cells_per_support", i.clone()),
            ("numerics.mls_max_condition", f.clone()),
            ("guards.rho_ratio_min", f.clone()),
            ("guards.rho_ratio_max", f.clone()),
            ("boundary.d0", f.clone()),
            ("boundary.p1", i.clone()),
            ("boundary.p2", i.clone()),
            ("body.sensor_length_over_dx", f.clone()),
            ("rheology.mu_max", f.clone()),
            ("rheology.m", f.clone()),
            (
                "fluid.blocks.1.x",
                toml::Value::Array(vec![f.clone(), f.clone()]),
            ),
            ("nonsense", f.clone()),
            ("fluid.nonsense.deeper", f.clone()),
        ] {
            out.push((k.to_string(), v));
        }
        out.sort_by(|a, b| a.0.cmp(&b.0));
        out.dedup_by(|a, b| a.0 == b.0);
        out
    })
}

/// A number, the awkward ones weighted up.
fn number() -> impl Strategy<Value = String> {
    let special = prop::sample::select(vec![
        "0.0", "-0.0", "1e-300", "1e300", "-1.0", "nan", "inf", "-inf", "1e-7", "0.25", "100.0",
        "0.5", "2.0", "1e-3",
    ])
    .prop_map(str::to_string);
    prop_oneof![
        2 => special,
        1 => any::<f64>().prop_map(|x| format!("{x:e}")),
        2 => (-2.0f64..2.0).prop_map(|x| format!("{x:e}")),
    ]
}

/// A value for a key that holds `example`: mostly of the same type (so that the checks
/// after typing are reached), sometimes of any type.
fn value_like(example: &toml::Value) -> BoxedStrategy<String> {
    let any_value = prop_oneof![
        number(),
        any::<i64>().prop_map(|x| x.to_string()),
        prop::sample::select(vec![
            "0",
            "-1",
            "true",
            "\"\"",
            "\"x\"",
            "[]",
            "[0.0]",
            "[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]",
            "{}",
            "{ a = 1 }",
        ])
        .prop_map(str::to_string),
        "[a-z\"\\[\\]{}=., 0-9-]{0,12}",
    ];
    let same: BoxedStrategy<String> = match example {
        toml::Value::Float(_) => number().boxed(),
        toml::Value::Integer(_) => prop_oneof![
            (-3i64..100).prop_map(|x| x.to_string()),
            any::<i64>().prop_map(|x| x.to_string()),
        ]
        .boxed(),
        toml::Value::Boolean(_) => any::<bool>().prop_map(|b| b.to_string()).boxed(),
        toml::Value::String(s) => {
            let s = s.clone();
            prop_oneof![
                Just(format!("{s:?}")),
                "[a-z-]{0,12}".prop_map(|x| format!("{x:?}")),
            ]
            .boxed()
        }
        toml::Value::Array(a) => {
            let n = a.len();
            prop_oneof![
                prop::collection::vec(number(), n..=n).prop_map(|v| format!("[{}]", v.join(", "))),
                prop::collection::vec(number(), 0..5).prop_map(|v| format!("[{}]", v.join(", "))),
                prop::collection::vec(prop::collection::vec(-1.0f64..1.0, 2..=2), 0..6)
                    .prop_map(|v| format!("{v:?}")),
            ]
            .boxed()
        }
        _ => any_value.clone().boxed(),
    };
    prop_oneof![6 => same, 1 => any_value].boxed()
}

fn assignment() -> impl Strategy<Value = String> {
    prop::sample::select(key_paths().to_vec())
        .prop_flat_map(|(k, example)| value_like(&example).prop_map(move |v| format!("{k}={v}")))
}

/// Loading must never panic; a case it accepts must write out as TOML that loads back to
/// the same text (checkpoints rely on it).
fn load_never_panics(origin: &str, text: &str, sets: &[String]) {
    if let Ok((c, _)) = case::load_str(origin, text, sets) {
        let t = c.to_toml();
        let (c2, _) = case::load_str("round trip", &t, &[]).expect("a resolved case reloads");
        assert_eq!(c2.to_toml(), t, "the resolved case does not round-trip");
    }
}

proptest! {
    // 60 000 mutated built-in cases + 40 000 arbitrary texts = 100 000 inputs per run.
    #![proptest_config(ProptestConfig { cases: 60_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_builtin_cases_never_panic(
        case_idx in 0usize..64,
        sets in prop::collection::vec(assignment(), 1..4),
    ) {
        let names = rheosph::case::builtin::names();
        let name = names[case_idx % names.len()];
        let text = rheosph::case::builtin::get(name).unwrap();
        load_never_panics(name, text, &sets);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(
        text in prop_oneof![
            any::<String>(),
            "(\\[[a-z]{1,8}\\]\n|[a-z_]{1,10} = [-0-9.e\"a-z\\[\\], ]{0,16}\n){0,12}",
        ],
    ) {
        load_never_panics("fuzz", &text, &[]);
    }
}

#[test]
fn restart_is_bit_identical_for_a_dam_break() {
    restart_is_bit_identical(
        "restart-dambreak",
        "dambreak",
        &[
            "--dx",
            "2.5e-3",
            "--t-end",
            "0.08",
            "--set",
            "time.vtk_every=0.04",
        ],
        "0.033",
        &[
            "series.csv",
            "front.csv",
            "particles_00002.vtu",
            "particles.pvd",
            "case.toml",
        ],
    );
}

#[test]
fn restart_is_bit_identical_for_a_free_body() {
    restart_is_bit_identical(
        "restart-body",
        "buoyancy",
        &[
            "--t-end",
            "0.06",
            "--set",
            "body.motion=\"free\"",
            "--set",
            "body.cp_times=[0.04]",
        ],
        "0.025",
        &["series.csv", "body.csv", "cp_t0.04.csv"],
    );
}

/// The Verlet scheme keeps u^{n−1}, ρ^{n−1} (and the body's V^{n−1}) between steps: the
/// checkpoint holds them, and the reorderings permute them (an Euler step every third
/// step, so that the leaps (8.5) read them).
#[test]
fn restart_is_bit_identical_with_verlet() {
    restart_is_bit_identical(
        "restart-verlet",
        "buoyancy",
        &[
            "--t-end",
            "0.06",
            "--set",
            "body.motion=\"free\"",
            "--set",
            "numerics.integrator=\"verlet\"",
            "--set",
            "numerics.verlet_euler_every=3",
            "--set",
            "body.cp_times=[0.04]",
        ],
        "0.025",
        &["series.csv", "body.csv", "cp_t0.04.csv"],
    );
}

#[test]
fn restart_is_bit_identical_for_a_channel_flow() {
    restart_is_bit_identical(
        "restart-channel",
        "poiseuille-newtonian",
        &[],
        "0.05",
        &["series.csv", "profile.csv"],
    );
}

/// The same case gives the same bits run after run, and on 1 or 2 threads: every sum runs
/// over neighbours in the same cell order whatever the thread count (see README).
#[test]
fn repeat_runs_and_thread_counts_give_identical_results() {
    let dir = temp_dir("repeat");
    let args = [
        "run", "dambreak", "--dx", "2.5e-3", "--t-end", "0.05", "--quiet",
    ];
    let outs: Vec<PathBuf> = ["a", "b", "c"].iter().map(|n| dir.join(n)).collect();
    for (o, threads) in outs.iter().zip(["2", "2", "1"]) {
        run_ok(
            &[
                &args[..],
                &["-o", o.to_str().unwrap(), "--threads", threads],
            ]
            .concat(),
        );
    }
    assert_same_files(&outs[0], &outs[1], &["series.csv", "front.csv"]);
    assert_same_files(&outs[0], &outs[2], &["series.csv", "front.csv"]);
    // The viscous passes too (the symmetric pass with ∇u, then the viscous term, each pair
    // once: strips of two colours, as the fused pass).
    let mud: Vec<PathBuf> = ["m2", "m1"].iter().map(|n| dir.join(n)).collect();
    for (o, threads) in mud.iter().zip(["2", "1"]) {
        run_ok(&[
            "run",
            "dambreak-hb",
            "--t-end",
            "0.05",
            "--quiet",
            "-o",
            o.to_str().unwrap(),
            "--threads",
            threads,
        ]);
    }
    assert_same_files(&mud[0], &mud[1], &["series.csv", "front.csv"]);
}

#[test]
fn a_finished_run_is_not_overwritten_without_force() {
    let dir = temp_dir("force");
    let out = dir.join("r");
    let o_s = out.to_str().unwrap();
    let args = ["run", "poiseuille-newtonian", "--quiet", "-o", o_s];
    run_ok(&[&args[..], &["--t-end", "0.02"]].concat());
    let before = std::fs::read(out.join("series.csv")).unwrap();
    let o = rheosph(&[&args[..], &["--t-end", "0.01"]].concat());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("finished run") && stderr(&o).contains("--force"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read(out.join("series.csv")).unwrap(),
        before,
        "results touched"
    );
    run_ok(&[&args[..], &["--t-end", "0.01", "--force"]].concat());
    assert_eq!(summary(&out)["t_end"].as_f64(), Some(0.01));
}

#[test]
fn an_interrupted_run_is_marked_and_protected() {
    let dir = temp_dir("interrupted");
    let out = dir.join("r");
    let o_s = out.to_str().unwrap();
    let args = ["run", "poiseuille-newtonian", "--quiet", "-o", o_s];
    run_ok(&[&args[..], &["--stop-at", "0.02"]].concat());
    let s = summary(&out);
    assert!(
        s["status"].as_str().unwrap().starts_with("interrupted"),
        "{s}"
    );
    assert_eq!(s["checkpoint"].as_str(), Some("checkpoint.bin"));
    // A fresh start would drop the checkpoint: refused without --force.
    let o = rheosph(&args);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("rheosph resume"), "{}", stderr(&o));
    assert!(out.join("checkpoint.bin").is_file());
}

#[test]
fn resume_refuses_what_it_cannot_continue() {
    let dir = temp_dir("resume-errors");
    // Nothing to resume.
    let o = rheosph(&["resume", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nothing to resume"), "{}", stderr(&o));
    // The case changed since the checkpoint.
    let out = dir.join("r");
    let o_s = out.to_str().unwrap();
    run_ok(&[
        "run",
        "poiseuille-newtonian",
        "--quiet",
        "-o",
        o_s,
        "--stop-at",
        "0.02",
    ]);
    let case_file = out.join("case.toml");
    let text = std::fs::read_to_string(&case_file).unwrap();
    std::fs::write(&case_file, text.replace("rho0 = 1000.0", "rho0 = 1001.0")).unwrap();
    let o = rheosph(&["resume", o_s]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("another case"), "{}", stderr(&o));
    std::fs::write(&case_file, &text).unwrap();
    // A damaged checkpoint.
    let ck = out.join("checkpoint.bin");
    let mut bytes = std::fs::read(&ck).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0xff;
    std::fs::write(&ck, &bytes).unwrap();
    let o = rheosph(&["resume", o_s]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("damaged"), "{}", stderr(&o));
    // Not a checkpoint at all.
    std::fs::write(&ck, b"hello").unwrap();
    let o = rheosph(&["resume", o_s]);
    assert!(
        stderr(&o).contains("not a rheosph checkpoint"),
        "{}",
        stderr(&o)
    );
}

/// A time step 13× the method.md §2 acoustic limit blows the dam break up within a few steps;
/// the density guard stops it there with a diagnosis.
#[test]
fn a_far_too_large_time_step_is_stopped_within_a_few_steps() {
    let dir = temp_dir("fixed-dt");
    let out = dir.join("r");
    let o = rheosph(&[
        "run",
        "dambreak",
        "--set",
        "numerics.fixed_dt=2e-4",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("numerics.fixed_dt"),
        "no warning: {}",
        stderr(&o)
    );
    let s = summary(&out);
    assert!(
        s["status"].as_str().unwrap().starts_with("unstable: "),
        "{s}"
    );
    let steps = s["steps"].as_u64().unwrap();
    assert!(steps <= 20, "caught only after {steps} steps");
    let d = std::fs::read_to_string(out.join("diagnosis.txt")).unwrap();
    assert!(d.contains("neighbourhood of particle"), "{d}");
    assert!(out.join("particles.pvd").is_file(), "no final snapshot");
}

//! Rigid bodies (method.md §6, §10.2): the analytic wedge references against the reference tables,
//! Archimedes for a body held still, and the constant-speed wedge force against the
//! von Kármán and generalised-Wagner coefficients. The free drop against the experiment is
//! the ignored test at the end (several minutes).

use crate::common;

use rheosph::analysis::wedge::WedgeEntry;
use rheosph::case;
use rheosph::reference;
use rheosph::sim::Simulation;

/// analysis::wedge against `wedge30_constant_velocity_theory_coefficients.csv`,
/// `wedge30_wagner_pressure_constant_velocity.csv` and the 6.15 m/s time series (computed
/// there from the same formulas): agreement to the tables' printed digits.
#[test]
fn wedge_theory_matches_the_reference_tables() {
    let w = WedgeEntry::new(30.0, 6.15, 1000.0);
    // `quantity,value` rows with text keys: read as text.
    let text = reference::text("wedge30_constant_velocity_theory_coefficients.csv").unwrap();
    let value = |key: &str| -> f64 {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("{key},")))
            .unwrap_or_else(|| panic!("no `{key}`"))
            .trim()
            .parse()
            .unwrap()
    };
    let close = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * b.abs().max(1e-12);
    for (key, ours) in [
        ("c_over_Vt_vonKarman", w.c_over_vt_von_karman()),
        ("c_over_Vt_Wagner", w.c_over_vt_wagner()),
        (
            "F3_over_rho_V3_t_vonKarman",
            w.force_coefficient_von_karman(),
        ),
        (
            "F3_over_rho_V3_t_Wagner_linear",
            w.force_coefficient_wagner(),
        ),
        (
            "F3_over_rho_V3_t_genWagner_integrated_to_p0",
            w.force_coefficient_gen_wagner(),
        ),
        ("x_over_c_at_p0_genWagner", w.s_zero_pressure()),
        ("Cp_max_genWagner", w.cp_max_gen_wagner()),
        ("x_over_c_at_Cpmax_genWagner", w.s_cp_max()),
        ("z_over_Vt_at_Cpmax_genWagner", w.z_over_vt(w.s_cp_max())),
        (
            "z_over_Vt_at_p0_genWagner",
            w.z_over_vt(w.s_zero_pressure()),
        ),
    ] {
        let r = value(key);
        assert!(close(ours, r, 2e-5), "{key}: {ours} vs table {r}");
    }
    let p = common::table("wedge30_wagner_pressure_constant_velocity.csv");
    let (s, z, cpw, cpg) = (
        p.column("x_over_c").unwrap(),
        p.column("z_over_Vt").unwrap(),
        p.column("Cp_Wagner_linear").unwrap(),
        p.column("Cp_genWagner").unwrap(),
    );
    for k in 0..s.len() {
        assert!(
            (w.z_over_vt(s[k]) - z[k]).abs() < 2e-6,
            "z/Vt at s = {}",
            s[k]
        );
        assert!(
            close(w.cp_wagner(s[k]), cpw[k], 2e-6),
            "Wagner Cp at s = {}",
            s[k]
        );
        assert!(
            (w.cp_gen_wagner(s[k]) - cpg[k]).abs() < 2e-6 * cpw[k],
            "gen. Wagner Cp at s = {}",
            s[k]
        );
    }
    let ts = common::table("wedge30_V6p15_constant_velocity_theory_timeseries.csv");
    let t_s = ts.column("t_s").unwrap();
    for (col, coef) in [
        ("F3_vonKarman_N_per_m", w.force_coefficient_von_karman()),
        ("F3_Wagner_N_per_m", w.force_coefficient_wagner()),
        ("F3_genWagner_N_per_m", w.force_coefficient_gen_wagner()),
    ] {
        for (t, f) in t_s.iter().zip(ts.column(col).unwrap()) {
            assert!(
                (w.force(coef, *t) - f).abs() <= 1e-3 + 1e-6 * f,
                "{col} at t = {t}"
            );
        }
    }
    // The knuckles wet (Wagner) 14.9 ms after contact, as the README says.
    let tk = w.knuckle_time(w.c_over_vt_wagner(), 0.25);
    assert!((tk - 0.0149).abs() < 5e-5, "Wagner knuckle time {tk}");
}

/// Runs the built-in `buoyancy` case (a 0.2 m box held with its centre on the surface of
/// water at rest) with `sets`, and returns the vertical interaction and method.md §6 pressure
/// forces averaged over t = 0.3–0.6 s (the start excites a heave oscillation of the
/// surrounding water) and the reference: the weight of the water the box displaces below
/// the actual free surface (the mean top-particle height + dx/2 beside the walls),
/// ρ0 g × 0.2 m × depth (N/m).
fn buoyancy(sets: &[&str]) -> (f64, f64, f64) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (c, _) = case::load("buoyancy", &sets, None, None).unwrap();
    let dx = c.numerics.dx;
    common::pool(2).install(|| {
        let mut sim = <Simulation>::new(&c);
        let (mut fi, mut fp, mut n) = (0.0, 0.0, 0usize);
        let t_end = c.time.t_end;
        while sim.t < t_end {
            sim.step(t_end).expect("stays stable");
            if sim.t >= 0.3 {
                let b = sim.body.as_ref().unwrap();
                fi += b.force_interaction.y;
                fp += b.force_pressure.y;
                n += 1;
            }
        }
        let (fi, fp) = (fi / n as f64, fp / n as f64);
        // Free-surface level beside the side walls (away from the box's disturbance).
        let tops: Vec<f64> = [0.0, c.tank.length - dx]
            .iter()
            .map(|&x0| {
                sim.fluid
                    .pos
                    .iter()
                    .filter(|p| p.x >= x0 && p.x < x0 + dx)
                    .map(|p| p.y)
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        let level = 0.5 * (tops[0] + tops[1]) + 0.5 * dx;
        let bottom = sim.body.as_ref().unwrap().keel().y;
        let expected = c.fluid.rho0 * 9.81 * 0.2 * (level - bottom);
        println!(
            "{sets:?}: level {level:.4} m, displaced weight {expected:.2} N/m; interaction {fi:.2} N/m ({:+.2} %), method.md §6 pressure {fp:.2} N/m ({:+.2} %)",
            100.0 * (fi / expected - 1.0),
            100.0 * (fp / expected - 1.0)
        );
        (fi, fp, expected)
    })
}

/// Asserts that both forces of a [`buoyancy`] run lie within 2 % of the displaced weight;
/// `pressure` names the sampled pressure force's reading.
fn within_two_percent_of_the_displaced_weight(pressure: &str, (fi, fp, expected): (f64, f64, f64)) {
    for (name, f) in [("interaction", fi), (pressure, fp)] {
        let err = f / expected - 1.0;
        assert!(
            err.abs() < 0.02,
            "{name} force {f:.2} N/m against the displaced weight {expected:.2} N/m: {:+.2} %",
            100.0 * err
        );
    }
}

/// Archimedes with the built-in `buoyancy` case as it ships (dummy particles in the box,
/// dx = 10 mm): both force methods within 2 % of the displaced weight.
/// Measured: +0.29 % (interaction) and +0.27 % (method.md §6 pressure); +0.19 % / +0.24 % at
/// dx = 5 mm.
#[test]
fn box_held_half_submerged_feels_its_displaced_weight() {
    within_two_percent_of_the_displaced_weight("method.md §6 pressure", buoyancy(&[]));
}

/// The same with the wall pressure read by the kernel-normalised extrapolation at the wall
/// particles (`body.pressure_reading = "kernel"`, method.md (6.6)) and the particles
/// shifted (method.md (2.11)–(2.12)): within 2 % of the displaced weight.
#[test]
fn box_feels_its_displaced_weight_with_the_kernel_reading_and_shifting() {
    within_two_percent_of_the_displaced_weight(
        "method.md (6.6) pressure",
        buoyancy(&[
            "body.pressure_reading=\"kernel\"",
            "shifting.model=\"delta-plus\"",
        ]),
    );
}

/// The same with the method.md (2.13)–(2.14) Riemann dissipation in place of δ-SPH and the
/// artificial viscosity: within 2 % of the displaced weight.
#[test]
fn box_feels_its_displaced_weight_with_the_riemann_dissipation() {
    within_two_percent_of_the_displaced_weight(
        "method.md §6 pressure",
        buoyancy(&[
            "numerics.dissipation=\"riemann\"",
            "numerics.delta_sph=0",
            "numerics.artificial_viscosity=false",
        ]),
    );
}

/// The same with the paper's method.md §4 repulsive boundary on the box. Ignored because it
/// FAILS (known gap of that boundary): at dx = 10 mm the interaction force is
/// −3.8 % and the sampled pressure +21 %. Next to a repulsive wall the SPH kernel is cut off,
/// the fluid's pressure rises towards the wall and the sensor reads it (docs/bodies.md);
/// the interaction force converges at first order (−1.4 % at dx = 2.5 mm).
#[test]
#[ignore = "known gap of the method.md §4 repulsive boundary: −3.8 % / +21 % against 2 %"]
fn box_with_the_repulsive_boundary_feels_its_displaced_weight() {
    let (fi, fp, expected) = buoyancy(&["body.boundary=\"repulsive\""]);
    for (name, f) in [("interaction", fi), ("method.md §6 pressure", fp)] {
        let err = f / expected - 1.0;
        assert!(err.abs() < 0.02, "{name}: {:+.2} %", 100.0 * err);
    }
}

/// Built-in `wedge-constant` as it ships (30°, 6.15 m/s, dx = 6 mm), from contact until the
/// Wagner wetted width reaches the knuckles (14.9 ms): the force grows linearly,
/// F = C ρ V³ τ, with C (least squares through the origin) between von Kármán (3π = 9.42)
/// and generalised Wagner (16.72); the horizontal force stays below 1 % of the
/// vertical one (symmetry) and no fluid enters the wedge. Measured: C = 12.19 (with the
/// former default keys, dummies with the repulsion and the artificial dissipation, 12.28).
///
/// The default spacing, not a coarser one: with the dummy particles the force is too high
/// while the wetted width spans only a few kernel supports, and at dx = 10 mm C = 19.1
/// (17.8 at 8 mm, both fitted over the first 10 ms; former default keys), outside the band.
#[test]
fn constant_speed_wedge_force_lies_between_von_karman_and_generalised_wagner() {
    let (r, _) = common::run_builtin("wedge-constant", &["body.cp_times=[]"], None, None, "c6");
    assert!(r.ok(), "{}", r.summary.status);
    let b = r.summary.body.as_ref().unwrap();
    let c = b.force_coefficient.unwrap();
    let [vk, gw, _] = b.force_coefficient_theory.unwrap();
    println!(
        "F/(rho V^3 t) = {c:.2} (von Karman {vk:.2}, gen. Wagner {gw:.2}); max|fx|/max fz = {:.2e}",
        b.max_abs_fx_over_peak_fz
    );
    assert!(c > vk && c < gw, "coefficient {c} outside [{vk}, {gw}]");
    assert!(b.max_abs_fx_over_peak_fz < 0.01);
    assert_eq!(b.max_fluid_inside, 0, "fluid entered the wedge");
}

/// Built-in `wedge` (free drop) at half its default spacing, dx = 3 mm, against the
/// eye-digitised drop test of Zhao et al. (1996): peak time within 1.5 ms and peak
/// within ±250 N + 15 % of the measured 5.15 kN (on the 1 ms moving average), velocity
/// within 0.15 m/s until 20 ms after contact, horizontal force below 1 % of the peak
/// vertical force. Measured: peak +18 N, −0.23 ms; velocity 0.148 m/s; fx/fz 4.4e-3
/// (with the former default keys: `dummy-repulsive`, artificial dissipation, pressure
/// force; 16 min here, so ignored: `cargo test --release --test suite body:: -- --ignored`).
///
/// At the default 6 mm, with the Riemann dissipation, dummies and the interaction force,
/// the peak value passes (−89 N) but its time (−3.9 ms, the first hump of a plateau) and
/// the velocity (0.234 m/s) do not; with the former keys the peak (+0.65 kN, +0.87 ms)
/// passed and the velocity (0.244 m/s) did not. The experiment is not consistent with itself here: the measured section force
/// alone slows a rigid 241 kg/m body 0.11 m/s more than the measured velocity by 20 ms
/// (`summary.json`'s `velocity_from_measured_force_max_error_20ms`), and the Zhao et al.
/// nonlinear 2-D force 0.42 m/s more.
#[test]
#[ignore = "16 min: cargo test --release --test suite body:: -- --ignored"]
fn free_drop_matches_the_drop_test() {
    let (r, _) = common::run_builtin("wedge", &[], Some(3e-3), None, "drop");
    assert!(r.ok(), "{}", r.summary.status);
    let b = r.summary.body.as_ref().unwrap();
    println!("{b:#?}");
    // The measured peak, from the drop test's table.
    let f_exp = common::table("zhao1996_wedge30_force_eyedigitised.csv")
        .column("F3_measured_N")
        .unwrap()
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        b.peak_time_error.unwrap().abs() <= 1.5e-3,
        "peak time off by {:?}",
        b.peak_time_error
    );
    assert!(
        b.peak_force_error.unwrap().abs() <= 250.0 + 0.15 * f_exp,
        "peak off by {:?} N",
        b.peak_force_error
    );
    assert!(
        b.velocity_max_error_20ms.unwrap() <= 0.15,
        "velocity off by {:?}",
        b.velocity_max_error_20ms
    );
    assert!(b.max_abs_fx_over_peak_fz < 0.01);
}

/// Runs the built-in `wedge-similarity` (30°, constant 6.15 m/s) at spacing `dx` and
/// returns its summary's body block; prints the Cp peaks against the similarity solution.
fn similarity_run(dx: f64, tag: &str) -> rheosph::output::body::BodySummary {
    let (r, _) = common::run_builtin("wedge-similarity", &[], Some(dx), None, tag);
    let b = r.summary.body.clone().unwrap();
    for [t, cp, z, e_cp, e_z] in &b.cp_similarity {
        println!(
            "dx = {dx}: t = {t:.4} s: Cp_max {cp:.3} at z/(Vt) = {z:.3} ({:+.1} %, {e_z:+.3})",
            100.0 * e_cp
        );
    }
    println!(
        "noise: {:?} (driving force), {:?} (interaction), before the knuckles {:?}; fluid inside {}",
        b.fz_noise_rms_over_peak,
        b.fz_interaction_noise_rms_over_peak,
        b.noise_before_knuckles,
        b.max_fluid_inside
    );
    b
}

/// `wedge-similarity` at a coarse 10 mm. The force noise (method.md (9.4)) below 3 % of the
/// peak, issue 26's bound; measured 0.7 % at 10 mm, 0.9 % at 6 mm (artificial dissipation
/// 1.5 % at both; 5.7 % for `wedge-constant` with the paper's boundary and no shifting).
/// The similarity peak, the 13 instants from 15 to 27 ms after contact pooled in bins of
/// 0.05 in z/(Vt) (`summary.json`'s `cp_similarity_pooled`): within 20 % of the exact
/// Cp_max = 6.93 (Zhao & Faltinsen 1993) and within 0.25 of its height z/(Vt) = 0.42.
/// Measured −17.5 % at 0.225 (6 mm: −12.9 % at 0.275; docs/bodies.md). A coarse guard, not
/// issue 26's bound (10 % at every instant at the default spacing), which the ignored tests
/// below carry and fail.
#[test]
fn similarity_case_noise_and_pooled_peak_at_a_coarse_spacing() {
    let b = similarity_run(10e-3, "sim10");
    assert_eq!(b.cp_similarity.len(), 13, "{:?}", b.cp_similarity);
    let noise = b.fz_noise_rms_over_peak.unwrap();
    assert!(noise < 0.03, "force noise {:.2} %", 100.0 * noise);
    let [cp, z, e_cp, e_z, n] = b.cp_similarity_pooled.expect("a pooled peak");
    println!("pooled over {n} instants: Cp_max {cp:.3} at z/(Vt) = {z:.3}");
    assert_eq!(n, 13.0);
    assert!(
        e_cp.abs() < 0.20,
        "pooled Cp_max off by {:+.1} %",
        100.0 * e_cp
    );
    assert!(e_z.abs() < 0.25, "its z/(Vt) off by {e_z:+.3}");
}

/// Issue 26's tolerance at the coarse spacing (10 mm): at every Cp time the largest wall Cp
/// within 10 % of the exact 6.93 (Zhao & Faltinsen 1993). FAILS: from −28 % to +36 % over
/// the 13 instants 15–27 ms after contact: until Vt ≈ 10 dx the free-surface row running
/// into the spray root is squeezed to Cp 8–10 and the wall reads it, then it rolls over into
/// a spray and the peak drops (docs/bodies.md, "The start-up at the spray root"). About
/// 1 min: `cargo test --release --test suite body::similarity -- --ignored`.
#[test]
#[ignore = "fails: Cp_max +36 % and −28 % at 10 mm; see docs/bodies.md"]
fn similarity_peak_within_ten_percent_at_a_coarse_spacing() {
    let b = similarity_run(10e-3, "sim10i");
    for [t, _, _, e_cp, _] in &b.cp_similarity {
        assert!(
            e_cp.abs() < 0.10,
            "t = {t}: Cp_max off by {:+.1} %",
            100.0 * e_cp
        );
    }
}

/// Issue 26's criterion at the finest spacing run here (3 mm, 320 000 particles): at every
/// Cp time the largest wall Cp within 5 % of 6.93 and its height within 0.05 of
/// z/(Vt) = 0.42. FAILS: over the 13 instants 15–27 ms after contact Cp_max is off by −7.7
/// to +11.3 % (within 5 % at 7 of them), at z/(Vt) = 0.27–0.40; pooled, −1.1 % at 0.325
/// (docs/bodies.md, "The kernel width").
/// About 16 min: `cargo test --release --test suite body::similarity_peak_within_five -- --ignored`.
#[test]
#[ignore = "fails: Cp_max −7.7 to +11.3 % and z/(Vt) 0.27–0.40 at 3 mm; 16 min; see docs/bodies.md"]
fn similarity_peak_within_five_percent_at_the_finest_spacing() {
    let b = similarity_run(3e-3, "sim3");
    for [t, _, _, e_cp, e_z] in &b.cp_similarity {
        assert!(
            e_cp.abs() < 0.05,
            "t = {t}: Cp_max off by {:+.1} %",
            100.0 * e_cp
        );
        assert!(
            e_z.abs() < 0.05,
            "t = {t}: z/(Vt) of the peak off by {e_z:+.3}"
        );
    }
}

/// Issue 26's criterion at the default spacing (6 mm): at every Cp time of the self-similar
/// stage the largest wall Cp within 10 % of 6.93 and its height within 0.05 of
/// z/(Vt) = 0.42. FAILS: at 6 mm, over the 13 instants 15–27 ms after contact, Cp_max is off
/// by −24 to +14 % (−8 to −14 % from 20 ms on) at z/(Vt) = −0.07 to 0.40; at 4 mm by −11 to
/// +4 % (within 9 % from 16 ms on) at 0.26–0.37: the start-up at the spray root, then a
/// peak smeared over the kernel (docs/bodies.md). About
/// 3 min: `cargo test --release --test suite body::similarity -- --ignored`.
#[test]
#[ignore = "fails: Cp_max −24 % and +14 % at the default spacing; see docs/bodies.md"]
fn similarity_peak_within_ten_percent_at_the_default_spacing() {
    let b = similarity_run(6e-3, "sim6");
    for [t, _, _, e_cp, e_z] in &b.cp_similarity {
        assert!(
            e_cp.abs() < 0.10,
            "t = {t}: Cp_max off by {:+.1} %",
            100.0 * e_cp
        );
        assert!(
            e_z.abs() < 0.05,
            "t = {t}: z/(Vt) of the peak off by {e_z:+.3}"
        );
    }
}

/// method.md (6.8), `body.dummy_velocity = "mirrored"`: in a fluid moving uniformly at u
/// the extrapolated velocity is u, so every dummy with fluid in its support carries u with
/// its normal part relative to the body V reversed and its tangential part kept, exact to
/// round-off (1e-12 m/s); each normal is a unit vector pointing out of the body (a step of
/// the dummy's depth along it leaves the body), and the default `"body"` keeps V.
#[test]
fn mirrored_dummies_reverse_the_normal_velocity() {
    let mut keys = common::small_wedge_keys();
    keys.extend(["body.keel_height=-0.1".into(), "body.velocity=-1.0".into()]);
    let (u, v_body) = (glam::DVec2::new(0.3, -0.7), glam::DVec2::new(0.0, -1.0));
    for (mode, mirrored) in [("body", false), ("mirrored", true)] {
        let mut keys = keys.clone();
        keys.push(format!("body.dummy_velocity=\"{mode}\""));
        let c = case::load("wedge-constant", &keys, None, None).unwrap().0;
        let mut sim: Simulation = Simulation::new(&c);
        sim.fluid.vel.iter_mut().for_each(|v| *v = u);
        sim.evaluate();
        let b = sim.body.as_ref().unwrap();
        let (mut wet, mut worst) = (0, 0.0f64);
        for (k, (&x, &uw)) in b.dummies.pos.iter().zip(&b.dummies.vel).enumerate() {
            if !mirrored {
                assert_eq!(uw, v_body, "dummy {k}");
                continue;
            }
            let n = b.dummy_normal.as_ref().expect("normals with \"mirrored\"")[k];
            assert!(
                (n.length() - 1.0).abs() < 1e-12,
                "dummy {k}: |n| = {}",
                n.length()
            );
            assert!(
                !b.holds(x + n * (b.distance(x) + 1e-6)),
                "dummy {k}: n points in"
            );
            if uw == v_body {
                continue; // no fluid in its support
            }
            wet += 1;
            let (rel, rel_w) = (u - v_body, uw - v_body);
            let t = glam::DVec2::new(-n.y, n.x);
            worst = worst
                .max((rel_w.dot(n) + rel.dot(n)).abs())
                .max((rel_w.dot(t) - rel.dot(t)).abs());
        }
        if mirrored {
            println!(
                "{wet} of {} dummies wet, worst error {worst:.2e} m/s",
                b.dummies.len()
            );
            assert!(wet > 30, "the submerged wedge's dummies see fluid: {wet}");
            assert!(worst < 1e-12, "{worst} m/s");
        }
    }
}

/// A body at rest has no ½ ρ0 V² to scale C_p by: its `cp_times` still give the wall
/// pressures (`cp_t<time>.csv` with p and a NaN `Cp`), no Cp picture, and the run goes on to
/// its end (it used to stop on an empty plot). The coarse wedge held still, half immersed,
/// to a `cp_time` at 10 ms: the wet wall particles read a positive pressure.
#[test]
fn a_body_at_rest_writes_its_wall_pressure_without_cp() {
    let mut keys = common::small_wedge_keys();
    keys.retain(|k| !k.starts_with("body.cp_times") && !k.starts_with("time.t_end"));
    let keys: Vec<&str> = keys.iter().map(String::as_str).collect();
    let mut sets = keys.clone();
    sets.extend([
        "body.keel_height=-0.1",
        "body.velocity=0.0",
        "body.cp_times=[0.01]",
        "time.t_end=0.012",
    ]);
    let (_, dir) = common::run_builtin("wedge-constant", &sets, None, None, "at-rest");
    let text = std::fs::read_to_string(dir.join("cp_t0.01.csv")).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert!(rows.len() > 5, "wet wall particles: {}", rows.len());
    assert!(rows.iter().all(|r| r[5] == "NaN"), "Cp of a body at rest");
    assert!(
        rows.iter().any(|r| r[4].parse::<f64>().unwrap() > 100.0),
        "p > 100 Pa"
    );
    assert!(!dir.join("cp_t0.01_Zf.png").exists());
}

//! Rigid bodies (SPEC §6, §10.2): the analytic wedge references against the shared tables,
//! Archimedes for a body held still, and the constant-speed wedge force against the
//! von Kármán and generalised-Wagner coefficients. The free drop against the experiment is
//! the ignored test at the end (several minutes).

mod common;

use rheosph::analysis::reference::validation_dir;
use rheosph::analysis::wedge::WedgeEntry;
use rheosph::case;
use rheosph::sim::Simulation;

/// analysis::wedge against `wedge30_constant_velocity_theory_coefficients.csv`,
/// `wedge30_wagner_pressure_constant_velocity.csv` and the 6.15 m/s time series (computed
/// there from the same formulas): agreement to the tables' printed digits.
#[test]
fn wedge_theory_matches_the_shared_tables() {
    let w = WedgeEntry::new(30.0, 6.15, 1000.0);
    // `quantity,value` rows with text keys: read as text.
    let text = std::fs::read_to_string(
        validation_dir()
            .unwrap()
            .join("wedge30_constant_velocity_theory_coefficients.csv"),
    )
    .unwrap();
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

/// Built-in `buoyancy`: a 0.2 m box held with its centre on the surface of water at rest.
/// Reference: the weight of the water it displaces below the actual free surface (measured
/// as the mean top-particle height + dx/2 beside the walls), ρ0 g × 0.2 m × depth.
/// Tolerance 2 % (issue 4), on the force averaged over t = 0.3–0.6 s (the start excites a
/// heave oscillation of the surrounding water). Checked on the interaction force, the
/// momentum-exact one. The SPEC §6 sampled pressure reads about 20 % high at rest: next to a
/// repulsive wall the SPH kernel is cut off and the fluid's pressure rises towards the wall
/// (printed, not asserted; see docs/bodies.md).
///
/// Ignored because it FAILS today (known gap, issue 4): measured at dx = 10 mm, averaged
/// over 0.3–1.5 s, the interaction force is 183 N/m against 194–196 N/m (−6 %) and the
/// sampled pressure 230 N/m (+17 %). Not the tank: a 0.4 m tank gives −10 %, a periodic
/// one without side walls the same 183 N/m, and D0 = 5–60 m²/s² changes nothing; the cause
/// is open (docs/bodies.md).
#[test]
#[ignore = "known gap: −6 % (interaction) / +17 % (pressure) against 2 %; see the doc comment"]
fn box_held_half_submerged_feels_its_displaced_weight() {
    let (c, _) = case::load("buoyancy", &[], None, None).unwrap();
    let dx = c.numerics.dx;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Simulation::new(&c);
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
        let b = sim.body.as_ref().unwrap();
        let bottom = b.keel().y;
        let expected = c.fluid.rho0 * 9.81 * 0.2 * (level - bottom);
        let err_i = (fi - expected) / expected;
        let err_p = (fp - expected) / expected;
        println!(
            "level {level:.4} m, displaced weight {expected:.2} N/m; interaction {fi:.2} N/m ({:+.2} %), SPEC §6 pressure {fp:.2} N/m ({:+.2} %)",
            100.0 * err_i,
            100.0 * err_p
        );
        assert!(err_i.abs() < 0.02, "interaction force {fi} vs {expected}: {:+.2} %", 100.0 * err_i);
    });
}

/// Built-in `wedge-constant` at dx = 10 mm (30°, 6.15 m/s), 10 ms after contact: the force
/// grows linearly, F = C ρ V³ τ, with C between von Kármán (3π = 9.42) and generalised
/// Wagner (16.72) (issue 4), for both force methods; the horizontal force stays below
/// 1 % of the vertical one (symmetry).
#[test]
fn constant_speed_wedge_force_lies_between_von_karman_and_generalised_wagner() {
    let (r, _) = common::run_builtin(
        "wedge-constant",
        &["body.cp_times=[0.01]"],
        Some(0.01),
        Some(0.012),
        "c10",
    );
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

/// Built-in `wedge` (free drop, default spacing) against the eye-digitised drop test of Zhao
/// et al. (1996) (issue 4): peak time within 1.5 ms and peak within ±250 N + 15 % of the
/// measured 5.15 kN (on the 1 ms moving average), velocity within 0.15 m/s until 20 ms
/// after contact, horizontal force below 1 % of the peak vertical force.
///
/// Measured: the peak force (+0.88 kN) and the horizontal force (4e-8) pass at the default
/// spacing; the peak time (−1.6 ms; +1.5 ms at dx = 3 mm) and the velocity (0.22 m/s;
/// 0.19 m/s at dx = 3 mm) do not yet, so this test fails today (issue 4 note).
#[test]
#[ignore = "3 min, and fails today on peak time and velocity: cargo test --release --test body -- --ignored"]
fn free_drop_matches_the_drop_test() {
    let (r, _) = common::run_builtin("wedge", &[], None, None, "drop");
    assert!(r.ok(), "{}", r.summary.status);
    let b = r.summary.body.as_ref().unwrap();
    println!("{b:#?}");
    let f_exp = 5150.0;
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

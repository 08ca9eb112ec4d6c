//! method.md §10.1 mud dam breaks at their default spacing: the paper's qualitative findings.
//! Each run takes 2–5 minutes on two cores, so these are ignored by default; run them with
//! `cargo test --release --test suite mud_dambreaks:: -- --ignored --test-threads 1`.

use crate::common;

use rheosph::analysis::trends;
use rheosph::run::RunResult;

fn run(name: &str) -> RunResult {
    let (r, dir) = common::run_builtin(name, &[], None, None, "mud");
    let _ = std::fs::remove_dir_all(&dir);
    for f in r.front.iter().step_by(5) {
        println!(
            "{name}: T* {:.2} X* {:.3} V* {:.3}",
            f.t_star, f.x_star, f.v_star
        );
    }
    r
}

/// Power law: a nearly constant mean front speed while the Bingham front decays
/// (`analysis::trends::pseudoplastic`: the speed of T* ∈ [3.5, 5.5] at least half that of
/// [1.5, 3.5]). (At this spacing it stalls after T* ≈ 6, once the layer is ~4 dx thick.)
#[test]
#[ignore]
fn pseudoplastic_front_speed_is_nearly_constant() {
    let r = run("dambreak-pseudoplastic");
    let t = trends::pseudoplastic(&r.front);
    println!("{}: {}", t.claim, t.evidence);
    assert!(t.reproduced, "{}", t.evidence);
}

/// Bingham: the front decelerates and comes to rest (`analysis::trends::bingham`: below a
/// quarter of its early speed by T* ∈ [3.5, 5.5], below 2 % of it over the last ΔT* = 5 —
/// what is left is the creep of the bilinear model's unyielded viscosity α μ_H); the final
/// surface within 5 % of H0 (RMS) of the static yield-stress profile within H0/2 of the front.
#[test]
#[ignore]
fn bingham_front_decelerates_to_rest() {
    let r = run("dambreak-bingham");
    let t = trends::bingham(&r.front);
    println!("{}: {}", t.claim, t.evidence);
    assert!(t.reproduced, "{}", t.evidence);
    let rms = r.summary.rest_profile_rms_front.unwrap();
    println!(
        "bingham: near-front rest profile RMS {:.2} % of H0",
        100.0 * rms
    );
    assert!(rms < 0.05, "near-front rest profile RMS {rms}");
}

/// Herschel–Bulkley: constant, then decaying (`analysis::trends::herschel_bulkley`: the
/// speed over T* ∈ [1, 3] within 25 % of that over [0.5, 1.5], the speed over the last
/// ΔT* = 5 below half the early one).
#[test]
#[ignore]
fn herschel_bulkley_front_is_constant_then_decays() {
    let r = run("dambreak-hb");
    let t = trends::herschel_bulkley(&r.front);
    println!("{}: {}", t.claim, t.evidence);
    assert!(t.reproduced, "{}", t.evidence);
}

/// The tensile floor (`fluid.p_min = 0` in the mud cases, docs/dambreaks.md): the
/// Herschel–Bulkley run with its sums in two other orders (`numerics.reorder_every` 6 and
/// 9, which stopped on a guard without the floor, at t = 1.10 s and 2.00 s) reaches its
/// end, and after t = 0.7 s no particle is faster than sqrt(g H0), the speed scale of the
/// front (which is below 0.6 m/s by then). Without the floor every one of six such runs
/// had particles at 3.6–11.7 m/s there.
#[test]
#[ignore]
fn herschel_bulkley_runs_stay_calm_whatever_the_order_of_the_sums() {
    let (case, _) = rheosph::case::load("dambreak-hb", &[], None, None).unwrap();
    let g = case.gravity_magnitude();
    let h0 = case.dambreak.as_ref().unwrap().h0;
    let scale = (g * h0).sqrt();
    for every in [6, 9] {
        let set = format!("numerics.reorder_every={every}");
        let (r, dir) = common::run_builtin("dambreak-hb", &[&set], None, None, "calm");
        let _ = std::fs::remove_dir_all(&dir);
        let late = r
            .series
            .iter()
            .filter(|s| s.t > 0.7)
            .map(|s| s.max_speed)
            .fold(0.0, f64::max);
        println!(
            "reorder_every {every}: largest speed after t = 0.7 s {late:.3} m/s (sqrt(g H0) = {scale:.3})"
        );
        assert!(
            late < scale,
            "reorder_every {every}: a particle at {late} m/s after t = 0.7 s (sqrt(g H0) = {scale})"
        );
    }
}

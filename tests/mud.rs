//! SPEC §10.1 mud dam breaks at their default spacing: the paper's qualitative findings.
//! Each run takes 2–5 minutes on two cores, so these are ignored by default; run them with
//! `cargo test --release --test mud -- --ignored --test-threads 1`.

mod common;

use rheosph::output::FrontRow;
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

/// Mean front speed ΔX*/ΔT* between the rows nearest to T* = a and T* = b.
fn mean_speed(front: &[FrontRow], a: f64, b: f64) -> f64 {
    let near = |t: f64| {
        front
            .iter()
            .min_by(|p, q| (p.t_star - t).abs().total_cmp(&(q.t_star - t).abs()))
            .unwrap()
    };
    let (p, q) = (near(a), near(b));
    (q.x_star - p.x_star) / (q.t_star - p.t_star)
}

/// Power law: a nearly constant mean front speed while the Bingham front decays — the
/// power-law front keeps at least half its speed of T* ∈ [1.5, 3.5] through T* ∈ [3.5, 5.5].
/// (At this spacing it stalls after T* ≈ 6, once the layer is ~4 dx thick; see the note.)
#[test]
#[ignore]
fn pseudoplastic_front_speed_is_nearly_constant() {
    let r = run("dambreak-pseudoplastic");
    let (v1, v2) = (
        mean_speed(&r.front, 1.5, 3.5),
        mean_speed(&r.front, 3.5, 5.5),
    );
    println!("pseudoplastic: V* {v1:.3} on [1.5, 3.5], {v2:.3} on [3.5, 5.5]");
    assert!(v1 > 0.5, "early V* {v1}");
    assert!(v2 > 0.5 * v1, "V* {v1:.3} then {v2:.3}");
}

/// Bingham: the front decelerates and comes to rest — by T* ∈ [3.5, 5.5] below a quarter of
/// its early speed (T* ∈ [0.5, 2.5]), over the last ΔT* = 5 below 2 % of it (what is left is
/// the creep of the bilinear model's unyielded viscosity α μ_H); the final surface within
/// 5 % of H0 (RMS) of the static yield-stress profile within H0/2 of the front.
#[test]
#[ignore]
fn bingham_front_decelerates_to_rest() {
    let r = run("dambreak-bingham");
    let t_end = r.front.last().unwrap().t_star;
    let early = mean_speed(&r.front, 0.5, 2.5);
    let mid = mean_speed(&r.front, 3.5, 5.5);
    let late = mean_speed(&r.front, t_end - 5.0, t_end);
    println!(
        "bingham: V* {early:.3} early, {mid:.3} on [3.5, 5.5], {late:.5} over the last ΔT* = 5"
    );
    assert!(
        mid < 0.25 * early,
        "V* {mid} on [3.5, 5.5] vs early {early}"
    );
    assert!(late.abs() < 0.02 * early, "late V* {late} vs early {early}");
    let rms = r.summary.rest_profile_rms_front.unwrap();
    println!(
        "bingham: near-front rest profile RMS {:.2} % of H0",
        100.0 * rms
    );
    assert!(rms < 0.05, "near-front rest profile RMS {rms}");
}

/// Herschel–Bulkley: constant, then decaying — the speed over T* ∈ [1, 3] within 25 % of
/// that over [0.5, 1.5], and the speed over the last ΔT* = 5 below half the early one.
#[test]
#[ignore]
fn herschel_bulkley_front_is_constant_then_decays() {
    let r = run("dambreak-hb");
    let t_end = r.front.last().unwrap().t_star;
    let (a, b) = (
        mean_speed(&r.front, 0.5, 1.5),
        mean_speed(&r.front, 1.0, 3.0),
    );
    let late = mean_speed(&r.front, t_end - 5.0, t_end);
    println!("hb: V* {a:.3} on [0.5, 1.5], {b:.3} on [1, 3], {late:.3} on the last ΔT* = 5");
    assert!((b / a - 1.0).abs() < 0.25, "early V* {a} then {b}");
    assert!(late < 0.5 * a, "late V* {late} vs early {a}");
}

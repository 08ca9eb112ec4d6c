//! SPEC §10.1 mud dam breaks at their default spacing: the paper's qualitative findings.
//! Each run takes 2–5 minutes on two cores, so these are ignored by default; run them with
//! `cargo test --release --test mud -- --ignored --test-threads 1`.

mod common;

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

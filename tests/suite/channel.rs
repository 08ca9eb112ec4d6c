//! Channel flows with exact solutions (reference/README.md): the analysis module's
//! formulas against the reference tables, and the built-in `poiseuille-*` cases against them.
//!
//! Targets: transient Newtonian L2 error < 2 % of the steady centre-line speed at
//! the published times; steady power-law, Bingham and Herschel–Bulkley L2 error < 3 % of
//! the peak speed, plug half-width within two particle spacings.
//!
//! The yield-stress cases need their sheared layer H − y0 resolved: the error comes from
//! the kernel-smoothed |D| at the yield surface and the wall (docs/rheology.md). The
//! y0/H = 0.25 cases run at their built-in spacings (Bingham H/10: 7.5 particles across the
//! layer; Herschel–Bulkley n = 0.5 H/16: 12) in every `cargo test`; the y0/H = 0.5 cases
//! (Bingham at H/20, Herschel–Bulkley at H/40) take 6 and 35 minutes and are ignored:
//! `cargo test --release --test suite channel:: -- --ignored`.

use crate::common;

use rheosph::analysis::channel::{ChannelSolution, ModelProfile};
use rheosph::output::ChannelSummary;

fn run_channel(name: &str, sets: &[&str], tag: &str) -> ChannelSummary {
    run_channel_at(name, sets, None, tag)
}

fn run_channel_at(name: &str, sets: &[&str], dx: Option<f64>, tag: &str) -> ChannelSummary {
    let (r, dir) = common::run_builtin(name, sets, dx, None, tag);
    assert!(dir.join("profile.csv").is_file() && dir.join("profile.png").is_file());
    let s = r.summary.channel.clone().expect("channel summary");
    println!("{name} {sets:?}: {s:?}");
    let _ = std::fs::remove_dir_all(&dir);
    s
}

/// The model profile (the law as run, inverted and integrated numerically) against the
/// closed forms: equal to the Newtonian parabola, to the ideal Herschel–Bulkley profile
/// when the bilinear α is huge; and with the paper's α = 100 the plug creeps by
/// G y0²/(2 α μ_H) relative to the ideal plug.
#[test]
fn model_profile_matches_the_closed_forms() {
    let sets = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let check = |name: &str, extra: &[&str], tol: f64| {
        let (c, _) = rheosph::case::load(name, &sets(extra), None, None).unwrap();
        let ex = ChannelSolution::for_case(&c).unwrap();
        let m = ModelProfile::for_case(&c).unwrap();
        let u_ref = ex.reference_speed();
        let worst = (0..=100)
            .map(|j| {
                let y = c.tank.height * j as f64 / 100.0;
                (m.velocity(y) - ex.velocity(y, f64::INFINITY)).abs() / u_ref
            })
            .fold(0.0, f64::max);
        assert!(worst < tol, "{name} {extra:?}: worst {worst:e}");
        (c, ex, m)
    };
    check("poiseuille-newtonian", &["channel.exact=\"steady\""], 1e-6);
    check("poiseuille-hb", &["rheology.alpha=1e7"], 2e-4);
    check("poiseuille-bingham", &["rheology.alpha=1e7"], 2e-4);
    // α = 100: the plug speed exceeds the ideal one by the creep G y0²/(2 α μ_H).
    let (c, ex, m) = check("poiseuille-bingham", &["rheology.tau_y=0.5"], 0.05);
    let (g, mu, alpha, h) = (
        c.fluid.rho0 * c.gravity_components()[0],
        c.rheology.mu.unwrap(),
        c.rheology.alpha.unwrap_or(100.0),
        0.5 * c.tank.height,
    );
    let y0 = ex.plug_half_width().unwrap();
    let creep = g * y0 * y0 / (2.0 * alpha * mu);
    let extra = m.velocity(h) - ex.velocity(h, f64::INFINITY);
    assert!(
        (extra / creep - 1.0).abs() < 0.02,
        "plug excess {extra:e} vs creep {creep:e}"
    );
}

#[test]
fn exact_transient_series_matches_the_reference_table() {
    // u* = u ν/(F L²) against η = y/L; with L = 1e-3 m, ν = 1e-6 m²/s, τ = t.
    let (f, l, nu) = (1e-4, 1e-3, 1e-6);
    let ex = ChannelSolution::Transient { f, l, nu };
    let t = common::table("poiseuille_transient_newtonian_morris1997_nondim.csv");
    let eta = t.column("eta_y_over_L").unwrap();
    for (col, tau) in [
        ("u_star_tau0p0225", 0.0225),
        ("u_star_tau0p045", 0.045),
        ("u_star_tau0p1125", 0.1125),
        ("u_star_tau0p225", 0.225),
        ("u_star_steady", f64::INFINITY),
    ] {
        for (e, u) in eta.iter().zip(t.column(col).unwrap()) {
            let ours = ex.velocity(e * l, tau) * nu / (f * l * l);
            assert!((ours - u).abs() < 1e-7, "{col} at η = {e}: {ours} vs {u}");
        }
    }
}

#[test]
fn exact_steady_profiles_match_the_reference_table() {
    let t = common::table("poiseuille_steady_nonnewtonian_normalised.csv");
    let yh = t.column("y_over_H").unwrap();
    let (g, h, k) = (100.0, 0.01, 1.0);
    for (col, n, y0) in [
        ("PL_n0p15", 0.15, 0.0),
        ("PL_n0p5", 0.5, 0.0),
        ("PL_n1", 1.0, 0.0),
        ("PL_n1p5", 1.5, 0.0),
        ("Bingham_y0_0p25", 1.0, 0.25),
        ("HB_n0p5_y0_0p25", 0.5, 0.25),
        ("Bingham_y0_0p5", 1.0, 0.5),
        ("HB_n0p5_y0_0p5", 0.5, 0.5),
    ] {
        let ex = ChannelSolution::Steady {
            g,
            h,
            k,
            n,
            tau0: y0 * g * h,
        };
        let u_c = ex.reference_speed();
        for (s, u) in yh.iter().zip(t.column(col).unwrap()) {
            // Our y runs from the lower plate; the table's y/H from the centre line.
            let ours = ex.velocity(h + s * h, f64::INFINITY) / u_c;
            assert!((ours - u).abs() < 1e-7, "{col} at y/H = {s}: {ours} vs {u}");
        }
    }
}

#[test]
fn transient_newtonian_poiseuille_matches_morris() {
    let s = run_channel("poiseuille-newtonian", &[], "default");
    assert_eq!(s.l2_error.len(), 4);
    for ((t, e), want) in s
        .times
        .iter()
        .zip(&s.l2_error)
        .zip([0.0225, 0.045, 0.1125, 0.225])
    {
        assert!(
            (t - want).abs() < 1e-3 * want,
            "profile at {t} s, wanted {want} s"
        );
        assert!(
            *e < 0.02,
            "L2 error {:.2} % at t = {t} s (target 2 %)",
            100.0 * e
        );
    }
}

fn steady(name: &str, sets: &[&str], tag: &str, dx: f64) {
    let s = run_channel_at(name, sets, Some(dx), tag);
    let e = *s.l2_error.last().unwrap();
    assert!(
        e < 0.03,
        "{name} {sets:?}: L2 error {:.2} % (target 3 %)",
        100.0 * e
    );
    // The plug edge by the velocity measure, against the same measure on the exact profile
    // of the law as run (the bilinear plug creeps, so both lie inside τ_y/G; docs/rheology.md).
    if let (Some(sph), Some(model)) = (s.plug_half_width_sph, s.plug_half_width_model) {
        assert!(
            (sph - model).abs() <= 2.0 * dx,
            "{name} {sets:?}: plug half-width {sph} m vs {model} m for the law as run (exact \
             τ_y/G = {:?} m; target ± 2 dx)",
            s.plug_half_width_exact
        );
    }
}

#[test]
fn steady_power_law_n_0_5() {
    steady("poiseuille-powerlaw", &[], "n05", 1e-3);
}

#[test]
fn steady_power_law_n_1_5() {
    steady("poiseuille-powerlaw", &["rheology.n=1.5"], "n15", 1e-3);
}

#[test]
fn steady_bingham_y0_quarter() {
    steady("poiseuille-bingham", &[], "y025", 1e-3);
}

#[test]
fn steady_herschel_bulkley_y0_quarter() {
    steady("poiseuille-hb", &[], "y025", 6.25e-4);
}

/// y0/H = 0.5 at H/20 (10 particles across the sheared layer), a period of 10 dx.
#[test]
#[ignore = "6 minutes; cargo test --release --test suite channel:: -- --ignored"]
fn steady_bingham_y0_half() {
    steady(
        "poiseuille-bingham",
        &[
            "rheology.tau_y=0.5",
            "tank.length=0.005",
            "fluid.blocks.0.x=[0.0,0.005]",
        ],
        "y05",
        5e-4,
    );
}

/// y0/H = 0.5, n = 0.5 at H/40 (20 particles across the sheared layer), a period of 10 dx,
/// to t = 0.2 s: the L2 error is 2.40, 2.59, 2.61 % at t = 0.1, 0.15, 0.2 s.
#[test]
#[ignore = "35 minutes; cargo test --release --test suite channel:: -- --ignored"]
fn steady_herschel_bulkley_y0_half() {
    steady(
        "poiseuille-hb",
        &[
            "rheology.tau_y=0.5",
            "fluid.u_max=4.2e-4",
            "tank.length=0.0025",
            "fluid.blocks.0.x=[0.0,0.0025]",
            "time.t_end=0.2",
            "channel.times=[0.1,0.15]",
        ],
        "y05",
        2.5e-4,
    );
}

//! method.md §7 rheological laws: limits, monotonicity, the cap and the bilinear switch.

use rheosph::dim::{Tensor, Vector};
use rheosph::rheology::{Law, Model, Rheology, deformation, magnitude};

fn spec(model: Model, mu: f64, n: Option<f64>, tau_y: Option<f64>) -> Rheology {
    Rheology {
        model,
        mu: Some(mu),
        n,
        tau_y,
        ..Default::default()
    }
}

/// Shear rates from 1e-4 to 1e4 1/s, logarithmically spaced.
fn rates() -> Vec<f64> {
    (0..=80)
        .map(|k| 10f64.powf(-4.0 + 0.1 * k as f64))
        .collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn simple_shear_has_magnitude_equal_to_the_shear_rate() {
    // u = (γ̇ z, 0): ∂u_x/∂z = γ̇, so D_xz = D_zx = γ̇ and |D| = γ̇ (method.md §7).
    let g = 3.7;
    let grad = Tensor::from_cols(Vector::ZERO, Vector::new(g, 0.0));
    let d = deformation(&grad);
    assert_eq!(d.col(1).x, g);
    assert_eq!(d.col(0).y, g);
    assert!(close(magnitude(&d), g, 1e-15));
    // Pure rotation has no deformation.
    let rot = Tensor::from_cols(Vector::new(0.0, 1.0), Vector::new(-1.0, 0.0));
    assert_eq!(magnitude(&deformation(&rot)), 0.0);
}

#[test]
fn herschel_bulkley_limits() {
    // Above the switch, τ_y = 0 gives the power law, n = 1 gives Bingham, both give
    // Newtonian (method.md §7).
    let (mu, n, ty) = (0.25, 0.4, 3.5);
    let hb0 = spec(Model::HerschelBulkley, mu, Some(n), Some(0.0)).law();
    let pl = spec(Model::PowerLaw, mu, Some(n), None).law();
    let hb1 = spec(Model::HerschelBulkley, mu, Some(1.0), Some(ty)).law();
    let bingham = spec(Model::Bingham, mu, None, Some(ty)).law();
    let newt_hb = spec(Model::HerschelBulkley, mu, Some(1.0), Some(0.0)).law();
    let newt = spec(Model::Newtonian, mu, None, None).law();
    for d in rates() {
        assert!(
            close(hb0.viscosity(d), pl.viscosity(d), 1e-14),
            "τ_y=0 at {d}"
        );
        assert!(
            close(hb1.viscosity(d), bingham.viscosity(d), 1e-14),
            "n=1 at {d}"
        );
        assert!(
            close(newt_hb.viscosity(d), newt.viscosity(d), 1e-14),
            "Newtonian at {d}"
        );
        // Power-law against its formula.
        assert!(close(pl.viscosity(d), mu * d.powf(n - 1.0), 1e-14));
    }
}

#[test]
fn bilinear_switches_where_the_spec_says() {
    // μ = α μ_H for |D| ≤ τ_y/(α μ_H), τ_y/|D| + μ_H |D|^(n−1) beyond (method.md §7, α = 100).
    let (mu_h, ty, n) = (0.07, 25.0, 1.0);
    let law = spec(Model::Bingham, mu_h, None, Some(ty)).law();
    let Law::Bilinear { alpha, .. } = law else {
        panic!("Bingham resolves to the bilinear law")
    };
    assert_eq!(alpha, 100.0);
    let d_switch = ty / (alpha * mu_h);
    assert_eq!(law.viscosity(0.999 * d_switch), alpha * mu_h);
    assert_eq!(law.viscosity(0.5 * d_switch), alpha * mu_h);
    let above = 1.001 * d_switch;
    assert!(close(
        law.viscosity(above),
        ty / above + mu_h * above.powf(n - 1.0),
        1e-14
    ));
    // At the switch the stress is continuous to within μ_H |D| (the yielded branch adds
    // the plastic viscosity on top of τ_y).
    let below = law.viscosity(d_switch) * d_switch;
    assert!(close(below, ty, 1e-14));
    // A custom α moves the switch.
    let mut r = spec(Model::HerschelBulkley, 0.25, Some(0.4), Some(3.5));
    r.alpha = Some(10.0);
    let law = r.law();
    let ds = 3.5 / (10.0 * 0.25);
    assert_eq!(law.viscosity(0.99 * ds), 2.5);
    assert!(law.viscosity(1.01 * ds) < 3.5 / (1.01 * ds) + 0.25 * (1.01 * ds).powf(-0.6) + 1e-12);
}

#[test]
fn stress_grows_with_shear_rate_for_every_model() {
    let models = [
        spec(Model::Newtonian, 1e-3, None, None),
        spec(Model::PowerLaw, 1.74, Some(0.15), None),
        spec(Model::PowerLaw, 0.0002, Some(1.6), None),
        spec(Model::Bingham, 0.07, None, Some(25.0)),
        spec(Model::HerschelBulkley, 0.25, Some(0.4), Some(3.5)),
        spec(Model::HerschelBulkley, 0.0002, Some(1.6), Some(200.0)),
        Rheology {
            papanastasiou_m: Some(100.0),
            ..spec(Model::Papanastasiou, 0.07, Some(1.0), Some(25.0))
        },
        Rheology {
            lambda: Some(2.0),
            mu_inf: Some(0.01),
            ..spec(Model::Cross, 5.0, Some(0.7), None)
        },
        Rheology {
            lambda: Some(2.0),
            mu_inf: Some(0.01),
            ..spec(Model::Carreau, 5.0, Some(0.5), None)
        },
    ];
    for r in &models {
        let law = r.law();
        let mut last = 0.0;
        for d in rates() {
            let tau = law.viscosity(d) * d;
            assert!(
                tau.is_finite() && tau > 0.0,
                "{:?}: τ({d}) = {tau}",
                r.model
            );
            // Non-decreasing within rounding; strictly increasing overall.
            assert!(
                tau >= last * (1.0 - 1e-12),
                "{:?}: τ falls at |D| = {d}",
                r.model
            );
            last = tau;
        }
        assert!(
            last > law.viscosity(1e-4) * 1e-4,
            "{:?}: τ did not grow",
            r.model
        );
    }
}

#[test]
fn papanastasiou_approaches_the_bingham_law_for_large_m() {
    let base = spec(Model::Papanastasiou, 0.07, Some(1.0), Some(25.0));
    let bingham = spec(Model::Bingham, 0.07, None, Some(25.0)).law();
    // Above the bilinear switch (|D| > τ_y/(α μ_H) = 3.6 1/s) both are τ_y/|D| + μ_H.
    for d in [10.0, 100.0, 1000.0] {
        let law = Rheology {
            papanastasiou_m: Some(1e4),
            ..base.clone()
        }
        .law();
        assert!(close(law.viscosity(d), bingham.viscosity(d), 1e-12));
    }
    // Finite at rest: τ_y m + μ_H.
    let law = Rheology {
        papanastasiou_m: Some(100.0),
        ..base
    }
    .law();
    assert!(close(law.viscosity(0.0), 25.0 * 100.0 + 0.07, 1e-12));
}

#[test]
fn cross_and_carreau_run_between_their_plateaus() {
    for model in [Model::Cross, Model::Carreau] {
        let r = Rheology {
            lambda: Some(1.0),
            mu_inf: Some(0.01),
            ..spec(model, 2.0, Some(0.5), None)
        };
        let law = r.law();
        assert!(close(law.viscosity(0.0), 2.0, 1e-14));
        assert!(close(law.viscosity(1e12), 0.01, 1e-3));
        let mut last = f64::INFINITY;
        for d in rates() {
            let mu = law.viscosity(d);
            assert!(mu <= last && (0.01..=2.0).contains(&mu));
            last = mu;
        }
    }
}

#[test]
fn the_cap_bounds_a_diverging_law() {
    let mut r = spec(Model::PowerLaw, 1.74, Some(0.15), None);
    assert!(r.diverges_at_rest());
    let law = r.law();
    assert_eq!(law.viscosity(0.0), f64::INFINITY);
    r.mu_max = 50.0;
    assert_eq!(r.viscosity(&law, 0.0), 50.0);
    assert_eq!(r.viscosity(&law, 1e-6), 50.0);
    // Above the shear rate where the law meets the cap it is untouched.
    let d_cap = (50.0f64 / 1.74).powf(1.0 / (0.15 - 1.0));
    assert!(close(
        r.viscosity(&law, 2.0 * d_cap),
        law.viscosity(2.0 * d_cap),
        1e-15
    ));
    // Shear-thickening and yield-stress laws do not diverge (the bilinear plug is α μ_H).
    assert!(!spec(Model::PowerLaw, 1.0, Some(1.6), None).diverges_at_rest());
    assert!(!spec(Model::HerschelBulkley, 0.25, Some(0.4), Some(3.5)).diverges_at_rest());
    assert!(spec(Model::HerschelBulkley, 0.25, Some(0.4), Some(0.0)).diverges_at_rest());
}

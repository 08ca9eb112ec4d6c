//! Checks of the `[rheology]` table (method.md §7).

use super::Checker;
use crate::case::schema::Case;

/// The `[rheology]` table: each model's required parameters present and in range, no
/// parameter a model does not use, and a finite cap where μ diverges at rest.
pub(super) fn check_rheology(c: &mut Checker, case: &Case) {
    use crate::rheology::Model;
    let r = &case.rheology;
    let m = r.model;
    let model = m.name();
    // (key, value, used by this model, required, unit)
    let uses = |k: &str| -> (bool, bool) {
        match (m, k) {
            (Model::None, _) => (false, false),
            (_, "mu") => (true, true),
            (Model::Newtonian, _) => (false, false),
            (Model::PowerLaw, "n") => (true, true),
            (Model::Bingham, "tau_y") => (true, true),
            (Model::Bingham, "alpha") => (true, false),
            (Model::Bingham, "n") => (true, false),
            (Model::HerschelBulkley, "tau_y" | "n") => (true, true),
            (Model::HerschelBulkley, "alpha") => (true, false),
            (Model::Papanastasiou, "tau_y" | "papanastasiou_m") => (true, true),
            (Model::Papanastasiou, "n") => (true, false),
            (Model::Cross | Model::Carreau, "n" | "lambda") => (true, true),
            (Model::Cross | Model::Carreau, "mu_inf") => (true, false),
            _ => (false, false),
        }
    };
    let params: [(&str, Option<f64>, &str); 7] = [
        ("mu", r.mu, "Pa·s or Pa·sⁿ"),
        ("n", r.n, "–"),
        ("tau_y", r.tau_y, "Pa"),
        ("alpha", r.alpha, "–"),
        ("papanastasiou_m", r.papanastasiou_m, "s"),
        ("mu_inf", r.mu_inf, "Pa·s"),
        ("lambda", r.lambda, "s"),
    ];
    for (k, v, unit) in params {
        let key = format!("rheology.{k}");
        let (used, required) = uses(k);
        match v {
            None if required => c.err(
                &key,
                "(missing)",
                format!("is required by rheology.model = \"{model}\" ({unit})"),
            ),
            Some(x) if !used => c.err(
                &key,
                x,
                format!("is not a parameter of rheology.model = \"{model}\"; remove it"),
            ),
            Some(x) => match k {
                "tau_y" | "mu_inf" => c.non_negative(&key, x, unit),
                "alpha" => {
                    if !(x.is_finite() && x >= 1.0) {
                        c.err(&key, x, "must be a finite number ≥ 1 (method.md §7: 100)");
                    }
                }
                _ => {
                    c.positive(&key, x, unit);
                }
            },
            None => {}
        }
    }
    if m == Model::Bingham && r.n.is_some_and(|n| n != 1.0) {
        c.err(
            "rheology.n",
            r.n.unwrap_or(1.0),
            "must be 1 for model bingham (use herschel-bulkley for n ≠ 1)",
        );
    }
    if r.mu_max.is_nan() || r.mu_max <= 0.0 {
        c.err(
            "rheology.mu_max",
            r.mu_max,
            "must be a positive number (Pa·s) or left out (no cap)",
        );
    } else if r.diverges_at_rest() && r.mu_max.is_infinite() {
        c.err(
            "rheology.mu_max",
            "(no cap)",
            format!(
                "must be set: with rheology.model = \"{model}\" and n < 1 the viscosity is infinite at rest (|D| = 0)"
            ),
        );
    }
    if !(r.eta_over_h >= 0.0 && r.eta_over_h < 1.0) {
        c.err(
            "rheology.eta_over_h",
            r.eta_over_h,
            "must lie in [0, 1) (–; method.md §7: 0.1)",
        );
    }
    if m != Model::None && case.uses_artificial_viscosity() {
        c.warn(
            "numerics.artificial_viscosity",
            true,
            "is on together with a physical viscosity (the paper runs non-Newtonian fluids without it, method.md §7)",
        );
    }
}

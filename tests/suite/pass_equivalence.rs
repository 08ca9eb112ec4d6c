//! The lane-wise passes (`physics::symmetric`, `physics::gather`) against the scalar reference
//! pass (`physics::reference::fused`): one evaluation field by field, and whole runs.

use crate::common;

use common::{assert_passes_agree, evaluated_fields};
use rheosph::bench::{dambreak_case, mud_case, wedge_case};
use rheosph::case::Case;
use rheosph::dim::Vector;
use rheosph::kernel::KernelKind;
use rheosph::rheology::{PairMean, StressForm};
use rheosph::sim::{FusedImpl, Simulation};

/// The derivatives of one evaluation at the state reached after `steps` steps.
fn derivatives(case: &Case, steps: usize, imp: FusedImpl) -> [Vec<f64>; 4] {
    let mut sim = <Simulation>::new(case);
    for _ in 0..steps {
        sim.step(f64::INFINITY).unwrap();
    }
    evaluated_fields(&mut sim, imp)
}

fn cases() -> Vec<(String, Case)> {
    let mut v = Vec::new();
    for kernel in [
        KernelKind::Gaussian,
        KernelKind::WendlandC2,
        KernelKind::CubicSpline,
    ] {
        let mut c = dambreak_case(3_200.0, false).unwrap();
        c.numerics.kernel = kernel;
        c.numerics.h_over_dx = if kernel == KernelKind::WendlandC2 {
            1.41
        } else {
            1.3
        };
        v.push((format!("dambreak {kernel:?}"), c));
    }
    v.push(("wedge".into(), wedge_case(8_000.0).unwrap()));
    // The wedge with the artificial dissipation (Π_ij and δ-SPH) in place of its Riemann one.
    let mut c = wedge_case(8_000.0).unwrap();
    c.numerics.dissipation = rheosph::physics::params::Dissipation::Artificial;
    c.numerics.delta_sph = 0.1;
    c.numerics.artificial_viscosity = Some(true);
    v.push(("wedge artificial".into(), c));
    // The wedge into Herschel–Bulkley fluid 1: the viscous pass with the body's dummies.
    let (mut c, _) = rheosph::case::load("wedge-hb1", &[], None, None).unwrap();
    c.numerics.dx = wedge_case(8_000.0).unwrap().numerics.dx;
    v.push(("wedge-hb1".into(), c));
    // The Herschel–Bulkley mud dam break: the lane-wise viscous pass
    // (`physics::viscous_pass`) after the fused pass, in every stress form.
    for (form, mean) in [
        (StressForm::Morris, PairMean::Harmonic),
        (StressForm::Tau, PairMean::Harmonic),
        (StressForm::MorrisSpec, PairMean::Arithmetic),
    ] {
        let mut c = mud_case(3_200.0, true).unwrap();
        c.rheology.stress_form = form;
        c.rheology.pair_mean = mean;
        v.push((format!("mud {form:?} {mean:?}"), c));
    }
    v
}

/// The lane-wise passes against the scalar pass, to the tolerance of
/// [`assert_passes_agree`] (measured: 8e-16 with the Wendland and cubic kernels, 1.45e-11
/// of the largest density rate with the Gaussian's lane exp), after 20 steps: moving fluid,
/// images on both walls, a body in the wedge.
#[test]
fn fast_pass_matches_the_scalar_pass() {
    for (label, case) in cases() {
        assert_passes_agree(&label, &case, |imp| derivatives(&case, 20, imp));
    }
}

/// Whole runs: the differences (rounding, and the Gaussian's lane exp) grow as a chaotic
/// flow amplifies them, but stay far below the spacing. Measured over 800 steps of the
/// 3 200-particle dam break (t = 0.012 s): positions within 1.1e-10 dx (1e-13 dx with an
/// exp exact to rounding); the tolerance, 1e-6 dx, leaves room for the growth a longer
/// chaotic run would bring.
#[test]
fn fast_and_scalar_runs_agree() {
    let case = dambreak_case(3_200.0, false).unwrap();
    let dx = case.numerics.dx;
    let run = |imp: FusedImpl| {
        let mut sim = <Simulation>::new(&case);
        sim.set_passes(imp);
        for _ in 0..800 {
            sim.step(f64::INFINITY).unwrap();
        }
        let mut by_id = vec![Vector::ZERO; sim.fluid.len()];
        for (i, &id) in sim.fluid.id.iter().enumerate() {
            by_id[id as usize] = sim.fluid.pos[i];
        }
        (sim.t, by_id)
    };
    let (ta, a) = run(FusedImpl::Scalar);
    let (tb, b) = run(FusedImpl::Auto);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0, f64::max);
    eprintln!(
        "800 steps, t = {ta:.5} s: largest position difference {:.3e} dx",
        worst / dx
    );
    assert!((ta - tb).abs() <= 1e-9 * ta, "times {ta} and {tb}");
    assert!(
        worst < 1e-6 * dx,
        "positions differ by {:.3e} dx",
        worst / dx
    );
}

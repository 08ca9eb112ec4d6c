//! method.md §2 kernels: normalisation (in 2D and 3D), symmetry of the gradient, gradient
//! against finite differences.

use rheosph::dim::Vector;
use rheosph::kernel::{CubicSpline, Gaussian, Kernel, WendlandC2};
use rheosph::space::{D2, D3};

/// ∫ W dA on a fine lattice (midpoint rule, spacing h/200): must be 1.
fn integral<K: Kernel>(h: f64) -> f64 {
    let k = K::new::<D2>(h);
    let d = h / 200.0;
    let n = (K::SUPPORT * h / d).ceil() as i64 + 1;
    let mut s = 0.0;
    for i in -n..=n {
        for j in -n..=n {
            let r = Vector::new((i as f64 + 0.5) * d, (j as f64 + 0.5) * d).length();
            s += k.w(r) * d * d;
        }
    }
    s
}

fn check_integral<K: Kernel>() {
    for h in [1e-3, 0.37] {
        let s = integral::<K>(h);
        // Midpoint rule on h/200: quadrature error well below 1e-5 for these smooth kernels.
        assert!((s - 1.0).abs() < 1e-5, "{}: ∫W = {s} for h = {h}", K::NAME);
    }
}

#[test]
fn kernels_integrate_to_one() {
    check_integral::<Gaussian>();
    check_integral::<WendlandC2>();
    check_integral::<CubicSpline>();
}

/// ∫ W dV in 3D (issue 27) on a lattice of spacing h/40 (midpoint rule), and the first
/// moment −∫ x ∂W/∂x dV, which is 1 for any normalised radial kernel (integration by parts):
/// the gradient's scale as the pair terms use it.
fn integral_3d<K: Kernel>(h: f64) -> (f64, f64) {
    let k = K::new::<D3>(h);
    let d = h / 40.0;
    let n = (K::SUPPORT * h / d).ceil() as i64 + 1;
    let (mut w, mut moment) = (0.0, 0.0);
    for i in -n..=n {
        let x = (i as f64 + 0.5) * d;
        for j in -n..=n {
            let y = (j as f64 + 0.5) * d;
            for l in -n..=n {
                let z = (l as f64 + 0.5) * d;
                let r2 = x * x + y * y + z * z;
                let (wk, f) = k.w_and_f(r2);
                w += wk * d * d * d;
                moment -= x * (f * x) * d * d * d;
            }
        }
    }
    (w, moment)
}

#[test]
fn kernels_integrate_to_one_in_3d() {
    fn check<K: Kernel>() {
        for h in [1e-3, 0.37] {
            let (w, moment) = integral_3d::<K>(h);
            assert!(
                (w - 1.0).abs() < 1e-5,
                "{}: ∫W dV = {w} for h = {h}",
                K::NAME
            );
            assert!(
                (moment - 1.0).abs() < 1e-5,
                "{}: −∫x ∂W/∂x dV = {moment} for h = {h}",
                K::NAME
            );
        }
    }
    check::<Gaussian>();
    check::<WendlandC2>();
    check::<CubicSpline>();
}

fn check_gradient<K: Kernel>() {
    let h = 2e-3;
    let k = K::new::<D2>(h);
    let eps = 1e-9;
    for &(qx, qz) in &[
        (0.3, 0.1),
        (-0.7, 0.4),
        (1.1, -0.9),
        (0.05, 1.6),
        (-1.3, -0.2),
    ] {
        let r = Vector::new(qx * h, qz * h);
        let g = k.grad(r);
        // Odd: ∇W(−r) = −∇W(r).
        let gm = k.grad(-r);
        assert!(
            (g + gm).length() <= 1e-12 * g.length(),
            "{}: gradient not odd at {r}",
            K::NAME
        );
        // Central differences of W(|r|) in x and z.
        let fd = Vector::new(
            (k.w((r + Vector::X * eps).length()) - k.w((r - Vector::X * eps).length()))
                / (2.0 * eps),
            (k.w((r + Vector::Y * eps).length()) - k.w((r - Vector::Y * eps).length()))
                / (2.0 * eps),
        );
        let scale = g.length().max(1e-3 * k.w(0.0) / h);
        assert!(
            (g - fd).length() < 1e-5 * scale,
            "{}: gradient {g} vs finite difference {fd} at q = ({qx}, {qz})",
            K::NAME
        );
        // The one form of W and F: W(r) and F r are the same evaluation.
        let (w, f) = k.w_and_f(r.length_squared());
        assert_eq!(w, k.w_and_f_inside(r.length_squared()).0);
        assert!(
            (w - k.w(r.length())).abs() <= 1e-14 * w.abs(),
            "W of r² differs from W of r beyond round-off"
        );
        assert_eq!(g, r * f);
    }
    assert_eq!(k.w(K::SUPPORT * h * 1.0001), 0.0);
    assert_eq!(k.w_and_f((K::SUPPORT * h * 1.0001).powi(2)), (0.0, 0.0));
}

#[test]
fn kernel_gradients_are_odd_and_match_finite_differences() {
    check_gradient::<Gaussian>();
    check_gradient::<WendlandC2>();
    check_gradient::<CubicSpline>();
}

/// C_a is e⁻⁹ as the platform's exp gives it (the constant the Gaussian's normalisation
/// and W are built with, in every space).
#[test]
fn gaussian_truncation_constant_is_exp_minus_nine() {
    assert_eq!(
        rheosph::kernel::GAUSSIAN_CA.to_bits(),
        (-9.0f64).exp().to_bits()
    );
}

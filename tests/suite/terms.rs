//! The pair terms of method.md §2 and §7 one by one, on random pairs: the partner's share is
//! what the pair seen from the partner gives (symmetric or antisymmetric as the term must
//! be), Π_ij vanishes for receding pairs, the switch stays in [0, 1], pressure plus
//! artificial viscosity conserve linear momentum on a random cloud, and each term and
//! kernel on lanes is the `f64` one lane by lane.

use proptest::prelude::*;
use rheosph::dim::Tensor;
use rheosph::kernel::{CubicSpline, Gaussian, Kernel, WendlandC2};
use rheosph::physics::artificial_viscosity::{ArtificialViscosity, PiCoefficients, balsara_switch};
use rheosph::physics::continuity::Continuity;
use rheosph::physics::density_diffusion::DensityDiffusion;
use rheosph::physics::lanes::{EXP_LANES_REL_ERROR, F64s, LANES};
use rheosph::physics::momentum::Momentum;
use rheosph::physics::pair::PairTerm;
use rheosph::physics::velocity_gradient::VelocityGradient;
use rheosph::physics::viscous::{Viscous, ViscousSide};
use rheosph::physics::xsph::Xsph;
use rheosph::real::{Real, Sym2, Vec2};
use rheosph::rheology::{PairMean, StressForm};
use rheosph::space::D2;

/// One side of a random pair.
#[derive(Debug, Clone, Copy)]
struct Side {
    x: Vec2<f64>,
    u: Vec2<f64>,
    rho: f64,
    m: f64,
    p_rho2: f64,
    c: f64,
    mu: f64,
    tau: Sym2<f64>,
}

fn side() -> impl Strategy<Value = Side> {
    (
        (-0.02f64..0.02, -0.02f64..0.02),
        (-3.0f64..3.0, -3.0f64..3.0),
        950.0f64..1050.0,
        0.01f64..0.05,
        -0.5f64..2.0,
        (10.0f64..40.0, 0.0f64..5.0),
        (-1e-3f64..1e-3, -1e-3f64..1e-3, -1e-3f64..1e-3),
    )
        .prop_map(|(x, u, rho, m, p_rho2, (c, mu), (xx, xy, yy))| Side {
            x: Vec2::new(x.0, x.1),
            u: Vec2::new(u.0, u.1),
            rho,
            m,
            p_rho2,
            c,
            mu,
            tau: Sym2 { xx, xy, yy },
        })
}

/// The kernel of the tests: the paper's Gaussian, h = 13 mm (support 39 mm).
fn kernel() -> Gaussian {
    Gaussian::new::<D2>(0.013)
}

/// ∇_i W_ij for the pair (i, j).
fn grad(i: &Side, j: &Side) -> Vec2<f64> {
    let r = i.x - j.x;
    r * kernel().w_and_f(r.dot(r)).1
}

fn visc(s: &Side) -> ViscousSide<Vec2<f64>> {
    ViscousSide {
        tau_rho2: s.tau,
        mu: s.mu,
        rho: s.rho,
    }
}

/// Every term's value seen from i, and seen from j, as (i's share with j's weight, the
/// partner share with i's weight, j's own share with i's weight) — the last two must agree.
fn check_partner<P: PairTerm<f64>>(from_i: P, from_j: P, w_i: f64, w_j: f64, what: &str)
where
    P::Share: PartialEq + std::fmt::Debug,
{
    let _ = from_i.share(w_j);
    assert_eq!(
        from_i.partner_share(w_i),
        from_j.share(w_i),
        "{what}: the partner's share is not the pair seen from the partner"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn partner_shares_are_the_pair_seen_from_the_partner(i in side(), j in side()) {
        let (g_ij, g_ji) = (grad(&i, &j), grad(&j, &i));
        let (u_ij, u_ji) = (i.u - j.u, j.u - i.u);
        let (r_ij, r_ji) = (i.x - j.x, j.x - i.x);
        let r2 = r_ij.dot(r_ij);
        let w = kernel().w_and_f(r2).0;
        let inv_rho = 1.0 / (0.5 * (i.rho + j.rho));
        let inv_rho_ji = 1.0 / (0.5 * (j.rho + i.rho));
        let inv_r2e = 1.0 / (r2 + 1e-6);
        check_partner(Continuity::pair(u_ij, g_ij), Continuity::pair(u_ji, g_ji), i.m, j.m, "continuity");
        check_partner(Xsph::pair(u_ij, w, inv_rho), Xsph::pair(u_ji, w, inv_rho_ji), i.m, j.m, "XSPH");
        let hydro = Vec2::new(0.0, -9.81e-3);
        check_partner(
            DensityDiffusion::pair(0.05, i.rho - j.rho, hydro, r_ij, g_ij, inv_r2e),
            DensityDiffusion::pair(0.05, j.rho - i.rho, hydro, r_ji, g_ji, inv_r2e),
            i.m / i.rho, j.m / j.rho, "δ-SPH",
        );
        let vg = (VelocityGradient::pair(u_ij, g_ij), VelocityGradient::pair(u_ji, g_ji));
        check_partner(vg.0, vg.1, i.m / i.rho, j.m / j.rho, "∇u");
        let pi = PiCoefficients::of(&ArtificialViscosity { beta: 0.3, ..Default::default() });
        let c_mean = 0.5 * (i.c + j.c);
        let pi_ij = pi.pi(0.013, u_ij.dot(r_ij), inv_r2e, c_mean, inv_rho);
        let pi_ji = pi.pi(0.013, u_ji.dot(r_ji), inv_r2e, c_mean, inv_rho_ji);
        prop_assert_eq!(pi_ij, pi_ji, "Π_ij is symmetric");
        check_partner(
            Momentum::pair(i.p_rho2, j.p_rho2, f64::NEG_INFINITY, pi_ij, g_ij),
            Momentum::pair(j.p_rho2, i.p_rho2, f64::NEG_INFINITY, pi_ji, g_ji),
            i.m, j.m, "pressure",
        );
        for form in [StressForm::Tau, StressForm::Morris, StressForm::MorrisSpec] {
            for mean in [PairMean::Arithmetic, PairMean::Harmonic] {
                let a = Viscous::pair((form, mean), &visc(&i), &visc(&j), u_ij, r_ij, r2 + 1e-6, g_ij);
                let b = Viscous::pair((form, mean), &visc(&j), &visc(&i), u_ji, r_ji, r2 + 1e-6, g_ji);
                let (x, y) = (a.partner_share(i.m), b.share(i.m));
                // (τ_i + τ_j) against (τ_j + τ_i), μ_i μ_j against μ_j μ_i: equal in
                // floating point too.
                prop_assert!(
                    (x.x - y.x).abs() <= 1e-15 * x.x.abs().max(y.x.abs())
                        && (x.y - y.y).abs() <= 1e-15 * x.y.abs().max(y.y.abs()),
                    "viscous {:?} {:?}: {:?} against {:?}", form, mean, x, y
                );
            }
        }
    }

    #[test]
    fn artificial_viscosity_vanishes_for_receding_pairs(i in side(), j in side()) {
        let (u_ij, r_ij) = (i.u - j.u, i.x - j.x);
        let ur = u_ij.dot(r_ij);
        let pi = PiCoefficients::of(&ArtificialViscosity { beta: 1.0, ..Default::default() })
            .pi(0.013, ur, 1.0 / (r_ij.dot(r_ij) + 1e-6), 20.0, 1e-3);
        if ur >= 0.0 {
            prop_assert_eq!(pi, 0.0);
        } else {
            prop_assert!(pi > 0.0, "an approaching pair gets Π = {pi}");
        }
    }

    #[test]
    fn balsara_switch_stays_in_zero_one(
        g in prop::array::uniform4(-1e3f64..1e3),
        c in 0.0f64..100.0,
        h in 1e-4f64..0.1,
        eps in 0.0f64..1e-2,
    ) {
        let grad_u = Tensor::from_cols_array(&g);
        let k = balsara_switch(&grad_u, c, h, eps);
        prop_assert!((0.0..=1.0).contains(&k) || (eps * c == 0.0 && k.is_nan()), "k = {k}");
    }

    #[test]
    fn pressure_and_artificial_viscosity_conserve_momentum(cloud in prop::collection::vec(side(), 2..40)) {
        // Σ_i m_i Du_i/Dt over the pair terms of every pair: zero to round-off.
        let pi = PiCoefficients::of(&ArtificialViscosity { beta: 0.5, ..Default::default() });
        let k = kernel();
        let (mut total, mut scale) = (Vec2::<f64>::zero(), 0.0f64);
        for (a, i) in cloud.iter().enumerate() {
            for (b, j) in cloud.iter().enumerate() {
                if a == b {
                    continue;
                }
                let (u_ij, r_ij) = (i.u - j.u, i.x - j.x);
                let r2 = r_ij.dot(r_ij);
                let g = r_ij * k.w_and_f(r2).1;
                let inv_rho = 1.0 / (0.5 * (i.rho + j.rho));
                let p = pi.pi(0.013, u_ij.dot(r_ij), 1.0 / (r2 + 1e-6), 0.5 * (i.c + j.c), inv_rho);
                let f = Momentum::pair(i.p_rho2, j.p_rho2, f64::NEG_INFINITY, p, g).share(j.m) * i.m;
                total += f;
                scale = scale.max(f.x.abs()).max(f.y.abs());
            }
        }
        prop_assert!(
            total.x.abs() <= 1e-12 * scale.max(1e-300) * cloud.len() as f64
                && total.y.abs() <= 1e-12 * scale.max(1e-300) * cloud.len() as f64,
            "net force {:?} (largest pair force {scale:e})", total
        );
    }

    #[test]
    fn terms_on_lanes_are_the_f64_terms_lane_by_lane(pairs in prop::array::uniform4((side(), side()))) {
        let s = F64s::splat;
        let lane = |f: &dyn Fn(&Side, &Side) -> f64| F64s::from_fn(|l| f(&pairs[l].0, &pairs[l].1));
        let v2 = |f: &dyn Fn(&Side, &Side) -> Vec2<f64>| {
            Vec2::new(lane(&|i, j| f(i, j).x), lane(&|i, j| f(i, j).y))
        };
        let u_ij = v2(&|i, j| i.u - j.u);
        let r_ij = v2(&|i, j| i.x - j.x);
        let g = v2(&grad);
        let r2 = r_ij.dot(r_ij);
        let inv = s(1.0) / (s(0.5) * (lane(&|i, _| i.rho) + lane(&|_, j| j.rho)));
        let m_j = lane(&|_, j| j.m);
        let pi = PiCoefficients::<F64s>::of(&ArtificialViscosity::default());
        let pi_l = pi.pi(s(0.013), u_ij.dot(r_ij), s(1.0) / (r2 + s(1e-6)), s(20.0), inv);
        let mom = Momentum::pair(lane(&|i, _| i.p_rho2), lane(&|_, j| j.p_rho2), s(0.0), pi_l, g).share(m_j);
        let cont = Continuity::pair(u_ij, g).share(m_j);
        let xs = Xsph::pair(u_ij, s(0.7), inv).share(m_j);
        let vside = |pick: fn(&(Side, Side)) -> &Side| ViscousSide {
            tau_rho2: Sym2 {
                xx: F64s::from_fn(|l| pick(&pairs[l]).tau.xx),
                xy: F64s::from_fn(|l| pick(&pairs[l]).tau.xy),
                yy: F64s::from_fn(|l| pick(&pairs[l]).tau.yy),
            },
            mu: F64s::from_fn(|l| pick(&pairs[l]).mu),
            rho: F64s::from_fn(|l| pick(&pairs[l]).rho),
        };
        let form = (StressForm::Morris, PairMean::Harmonic);
        let vis = Viscous::pair(form, &vside(|p| &p.0), &vside(|p| &p.1), u_ij, r_ij, r2 + s(1e-6), g).share(m_j);
        for (l, (i, j)) in pairs.iter().enumerate() {
            let (u, r, gl) = (i.u - j.u, i.x - j.x, grad(i, j));
            let inv = 1.0 / (0.5 * (i.rho + j.rho));
            let p = PiCoefficients::of(&ArtificialViscosity::default())
                .pi(0.013, u.dot(r), 1.0 / (r.dot(r) + 1e-6), 20.0, inv);
            let m = Momentum::pair(i.p_rho2, j.p_rho2, 0.0, p, gl).share(j.m);
            prop_assert_eq!((mom.x.0[l], mom.y.0[l]), (m.x, m.y));
            prop_assert_eq!(cont.0[l], Continuity::pair(u, gl).share(j.m));
            let x = Xsph::pair(u, 0.7, inv).share(j.m);
            prop_assert_eq!((xs.x.0[l], xs.y.0[l]), (x.x, x.y));
            let v = Viscous::pair(form, &visc(i), &visc(j), u, r, r.dot(r) + 1e-6, gl).share(j.m);
            prop_assert_eq!((vis.x.0[l], vis.y.0[l]), (v.x, v.y));
        }
    }

    #[test]
    fn kernels_on_lanes_are_the_f64_kernels(q in prop::array::uniform4(0.0f64..0.999)) {
        fn check<K: Kernel>(q: &[f64; LANES], tol: f64) {
            let k = K::new::<D2>(0.01);
            let r2 = F64s::from_fn(|l| (q[l] * k.radius()).powi(2));
            let (w, f) = k.w_and_f_inside(r2);
            for l in 0..LANES {
                let (ws, fs) = k.w_and_f(r2.0[l]);
                let close = |a: f64, b: f64| (a - b).abs() <= tol * b.abs().max(1e-300);
                assert!(close(w.0[l], ws) && close(f.0[l], fs), "{}: lanes ({}, {}) against ({ws}, {fs})", K::NAME, w.0[l], f.0[l]);
            }
        }
        // The Gaussian's lane exp is a polynomial; the W of the truncated Gaussian
        // subtracts C_a, so its relative error grows near the support's end by
        // e^{-q²}/(e^{-q²} − e^{-9}).
        check::<Gaussian>(&q, EXP_LANES_REL_ERROR * 1e3);
        check::<WendlandC2>(&q, 0.0);
        check::<CubicSpline>(&q, 0.0);
    }
}

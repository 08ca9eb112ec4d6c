//! Every pass against the scalar reference pass on random clouds: the particles of a case
//! moved off their lattice, given random velocities and densities, then one force
//! evaluation by the reference (`FusedImpl::Scalar`), the lane pass on baseline
//! instructions and the lane pass in its AVX2 copy where the processor has it.
//!
//! Reference: `physics::reference` (each pair term summed per particle in neighbour
//! order). Tolerance as in `tests/pass_equivalence.rs`: the passes evaluate the same term
//! functions and differ in the order of the additions, 1e-14 of each field's largest
//! value; with the Gaussian kernel the lane exp adds its bound `EXP_LANES_REL_ERROR`. The
//! AVX2 and baseline copies must agree bit for bit.

use crate::common;

use common::{evaluated_fields, rel_diff};
use proptest::prelude::*;
use rheosph::bench::{dambreak_case, mud_case, wedge_case};
use rheosph::case::Case;
use rheosph::dim::Vector;
use rheosph::kernel::KernelKind;
use rheosph::physics::lanes::EXP_LANES_REL_ERROR;
use rheosph::physics::params::Dissipation;
use rheosph::sim::{FusedImpl, Simulation};

/// splitmix64: a deterministic stream of uniform numbers in [−1, 1) from a seed.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The case's particles with positions moved by up to `jitter` dx, velocities of up to
/// `speed` m/s and densities within `drho` of ρ0 (relative), from `seed`.
fn cloud(case: &Case, seed: u64, jitter: f64, speed: f64, drho: f64) -> Simulation {
    let mut sim = <Simulation>::new(case);
    let (dx, rho0) = (case.numerics.dx, case.fluid.rho0);
    let mut s = Stream(seed);
    let f = &mut sim.fluid;
    for i in 0..f.len() {
        f.pos[i] += Vector::new(s.next(), s.next()) * (jitter * dx);
        f.vel[i] = Vector::new(s.next(), s.next()) * speed;
        f.rho[i] = rho0 * (1.0 + drho * s.next());
    }
    sim
}

/// The cases the clouds are made from: the dam break in each kernel (mirror walls), the
/// wedge (the body's dummies) with the artificial dissipation, the Herschel–Bulkley mud dam
/// break (the viscous pass), then the wedge as it ships and the mud dam break with the
/// Riemann dissipation (method.md (2.13)–(2.14)).
fn case(which: usize) -> Case {
    let kernels = [
        KernelKind::Gaussian,
        KernelKind::WendlandC2,
        KernelKind::CubicSpline,
    ];
    match which {
        0..=2 => {
            let mut c = dambreak_case(1_600.0, false).unwrap();
            c.numerics.kernel = kernels[which];
            c.numerics.h_over_dx = if which == 1 { 1.41 } else { 1.3 };
            c
        }
        3 => {
            let mut c = wedge_case(4_000.0).unwrap();
            c.numerics.dissipation = Dissipation::Artificial;
            c.numerics.delta_sph = 0.1;
            c.numerics.artificial_viscosity = Some(true);
            c
        }
        4 => mud_case(1_600.0, true).unwrap(),
        5 => wedge_case(4_000.0).unwrap(),
        _ => {
            let mut c = mud_case(1_600.0, true).unwrap();
            c.numerics.dissipation = Dissipation::Riemann;
            c.numerics.delta_sph = 0.0;
            c.numerics.artificial_viscosity = Some(false);
            c
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn every_pass_matches_the_reference_on_random_clouds(
        which in 0usize..7,
        seed in any::<u64>(),
        jitter in 0.0f64..0.3,
        speed in 0.0f64..3.0,
        drho in 0.0f64..0.02,
    ) {
        let case = case(which);
        let tol = match case.numerics.kernel {
            KernelKind::Gaussian => 1e-14 + EXP_LANES_REL_ERROR,
            _ => 1e-14,
        };
        let reference = evaluated_fields(&mut cloud(&case, seed, jitter, speed, drho), FusedImpl::Scalar);
        let baseline = evaluated_fields(&mut cloud(&case, seed, jitter, speed, drho), FusedImpl::Baseline);
        let auto = evaluated_fields(&mut cloud(&case, seed, jitter, speed, drho), FusedImpl::Auto);
        for (k, name) in ["Du/Dt", "Drho/Dt", "dr/dt", "grad u"].iter().enumerate() {
            let d = rel_diff(&reference[k], &baseline[k]);
            prop_assert!(
                d < tol,
                "case {which}, {name}: relative difference {d:e} (tolerance {tol:e})"
            );
            prop_assert!(reference[k].iter().any(|x| *x != 0.0), "case {which}: {name} all zero");
            prop_assert!(baseline[k] == auto[k], "case {which}, {name}: AVX2 and baseline differ");
        }
    }
}

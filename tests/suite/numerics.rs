//! Unit-level checks: equation of state, MLS, neighbour search, mass conservation.

use proptest::prelude::*;
use rheosph::boundary::Images;
use rheosph::case;
use rheosph::density::{DensityReinit, reinit_density};
use rheosph::dim::Vector;
use rheosph::eos::Tait;
use rheosph::kernel::{Gaussian, Kernel};
use rheosph::neighbors::CellGrid;
use rheosph::neighbors::Dummies;
use rheosph::neighbors::SourceSet;
use rheosph::particles::Fluid;
use rheosph::sim::Simulation;
use rheosph::space::{D2, D3};

fn water() -> Tait {
    Tait {
        rho0: 1000.0,
        c0: 61.5,
        gamma: 7.0,
        p0: 0.0,
        d1: 0.0,
        p_min: f64::NEG_INFINITY,
    }
}

#[test]
fn eos_and_hydrostatic_density_invert_each_other() {
    let eos = water();
    for depth in [0.0, 0.01, 0.3, 1.2, 5.0] {
        let (p, rho) = eos.hydrostatic(depth, 9.81);
        // method.md §5 density put through the method.md §2 Tait EOS gives back ρ0 g depth.
        assert!(
            (eos.pressure(rho) - p).abs() <= 1e-9 * p.abs().max(1.0),
            "depth {depth}"
        );
        assert!((eos.density(p) - rho).abs() <= 1e-12 * rho);
    }
    for rho in [990.0, 1000.0, 1010.0, 1100.0] {
        assert!((eos.density(eos.pressure(rho)) - rho).abs() < 1e-9 * rho);
    }
    assert_eq!(eos.pressure(1000.0), 0.0);
}

/// A jittered lattice with a linear density field ρ = a + b·x, masses m = ρ V.
fn linear_field(n: usize, dx: f64) -> (Fluid, Vec<f64>) {
    let mut fluid = Fluid::<D2>::default();
    let mut exact = Vec::new();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    for i in 0..n {
        for j in 0..n {
            let x = Vector::new((i as f64 + 0.2 * rnd()) * dx, (j as f64 + 0.2 * rnd()) * dx);
            let rho = 1000.0 + 300.0 * x.x - 500.0 * x.y;
            fluid.push(x, rho, rho * dx * dx);
            exact.push(rho);
        }
    }
    (fluid, exact)
}

#[test]
fn mls_reproduces_linear_field() {
    let dx = 0.01;
    let (fluid, exact) = linear_field(24, dx);
    let k = Gaussian::new::<D2>(1.3 * dx);
    let mut src = SourceSet::default();
    src.build(
        &fluid,
        &Images::default(),
        &Dummies::default(),
        &water(),
        k.radius(),
        2,
        Default::default(),
        true,
    );
    let mut out = vec![0.0; fluid.len()];
    let stats = reinit_density(&k, DensityReinit::Mls, 1e12, &src, &mut out);
    assert_eq!(stats.shepard_fallbacks, 0);
    // First-order MLS is exact for linear fields, also at the edges of the cloud: round-off only.
    for (i, (&got, &want)) in out.iter().zip(&exact).enumerate() {
        assert!(
            (got - want).abs() < 1e-10 * want,
            "particle {i}: {got} vs {want}"
        );
    }
    // Shepard is not (it has a first-order error at the edges): the test can tell them apart.
    let mut shep = vec![0.0; fluid.len()];
    reinit_density(&k, DensityReinit::Shepard, 1e12, &src, &mut shep);
    let worst = shep
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs() / b)
        .fold(0.0, f64::max);
    assert!(worst > 1e-4, "Shepard unexpectedly exact ({worst})");
}

#[test]
fn mls_falls_back_to_shepard_for_isolated_particles() {
    let dx = 0.01;
    let mut fluid = Fluid::<D2>::default();
    // Three collinear particles: the MLS matrix is singular.
    for i in 0..3 {
        fluid.push(Vector::new(i as f64 * dx, 0.0), 1000.0, 1000.0 * dx * dx);
    }
    let k = Gaussian::new::<D2>(1.3 * dx);
    let mut src = SourceSet::default();
    src.build(
        &fluid,
        &Images::default(),
        &Dummies::default(),
        &water(),
        k.radius(),
        2,
        Default::default(),
        true,
    );
    let mut out = vec![0.0; 3];
    let stats = reinit_density(&k, DensityReinit::Mls, 1e3, &src, &mut out);
    assert_eq!(stats.shepard_fallbacks, 3);
    for r in out {
        assert!(
            (r - 1000.0).abs() < 1e-9,
            "Shepard of a uniform field is exact: {r}"
        );
    }
}

fn brute_force(points: &[Vector], x: Vector, radius: f64) -> Vec<u32> {
    let mut v: Vec<u32> = (0..points.len() as u32)
        .filter(|&j| (x - points[j as usize]).length_squared() < radius * radius)
        .collect();
    v.sort();
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn neighbour_search_matches_brute_force(
        pts in prop::collection::vec((-1.0f64..1.0, -0.5f64..2.0), 1..400),
        radius in 0.01f64..0.6,
        per_radius in 1usize..4,
    ) {
        let points: Vec<Vector> = pts.iter().map(|&(x, z)| Vector::new(x, z)).collect();
        let mut grid = CellGrid::<D2>::default();
        grid.build(&points, radius, per_radius);
        for (i, &x) in points.iter().enumerate().step_by(7) {
            let mut found = Vec::new();
            grid.for_each_candidate(x, |slot| {
                let j = grid.order()[slot];
                if (x - points[j as usize]).length_squared() < radius * radius {
                    found.push(j);
                }
            });
            found.sort();
            prop_assert_eq!(&found, &brute_force(&points, x, radius), "point {}", i);
        }
        // Query points that are not binned, including outside the cloud.
        for q in [Vector::new(0.0, 0.0), Vector::new(1.3, 2.4), Vector::new(-2.0, -1.0)] {
            let mut found = Vec::new();
            grid.for_each_candidate(q, |slot| {
                let j = grid.order()[slot];
                if (q - points[j as usize]).length_squared() < radius * radius {
                    found.push(j);
                }
            });
            found.sort();
            prop_assert_eq!(found, brute_force(&points, q, radius));
        }
    }

    /// Issue 27: the 3D neighbour search (the grid's query for any space over `D3`) finds
    /// exactly the points within the radius, for binned and outside query points.
    #[test]
    fn neighbour_search_matches_brute_force_in_3d(
        pts in prop::collection::vec((-1.0f64..1.0, -0.3f64..0.4, -0.5f64..2.0), 1..400),
        radius in 0.01f64..0.6,
        per_radius in 1usize..4,
    ) {
        use glam::DVec3;
        let points: Vec<DVec3> = pts.iter().map(|&(x, y, z)| DVec3::new(x, y, z)).collect();
        let brute = |x: DVec3| -> Vec<u32> {
            (0..points.len() as u32)
                .filter(|&j| (x - points[j as usize]).length_squared() < radius * radius)
                .collect()
        };
        let mut grid = CellGrid::<D3>::default();
        grid.build(&points, radius, per_radius);
        let queries = points
            .iter()
            .copied()
            .step_by(7)
            .chain([DVec3::ZERO, DVec3::new(1.3, 0.5, 2.4), DVec3::new(-2.0, -1.0, -1.0)]);
        for x in queries {
            let mut found = Vec::new();
            grid.for_each_candidate_run(x, |run| {
                for slot in run {
                    let j = grid.order()[slot];
                    if (x - points[j as usize]).length_squared() < radius * radius {
                        found.push(j);
                    }
                }
            });
            found.sort();
            prop_assert_eq!(found, brute(x), "query {}", x);
        }
    }
}

#[test]
fn total_mass_is_conserved_exactly() {
    let (c, _) = case::load("dambreak", &[], Some(2.0e-3), Some(0.01)).unwrap();
    let mut sim = <Simulation>::new(&c);
    let m0 = sim.fluid.total_mass();
    let n0 = sim.fluid.len();
    let mut ids = sim.fluid.id.clone();
    while sim.t < 0.01 {
        sim.step(0.01).unwrap();
    }
    // Masses are constant per particle and no particle is created or removed; reordering
    // only permutes them, so the mass multiset (hence its sorted sum) is unchanged.
    assert_eq!(sim.fluid.len(), n0);
    let mut ids1 = sim.fluid.id.clone();
    ids.sort();
    ids1.sort();
    assert_eq!(ids, ids1);
    let mut before: Vec<f64> = Vec::new();
    let sim0 = <Simulation>::new(&c);
    before.extend(&sim0.fluid.mass);
    let mut after = sim.fluid.mass.clone();
    before.sort_by(f64::total_cmp);
    after.sort_by(f64::total_cmp);
    assert_eq!(before, after);
    assert!((sim.fluid.total_mass() - m0).abs() <= 1e-12 * m0);
}

#[test]
fn surge_front_ignores_detached_droplets() {
    use rheosph::analysis::front::surge_front;
    // A body of particles every 1 mm up to 0.1 m, a droplet at 0.105–0.106 m.
    let mut xs: Vec<f64> = (0..=100).map(|i| i as f64 * 1e-3).collect();
    xs.extend([0.105, 0.106]);
    assert!((surge_front(&mut xs.clone(), 3e-3, 5e-4) - 0.1005).abs() < 1e-12);
    // With a wider allowed gap the droplet is part of the front.
    assert!((surge_front(&mut xs, 6e-3, 5e-4) - 0.1065).abs() < 1e-12);
}

#[test]
fn mirror_images_follow_the_slip_condition() {
    use rheosph::boundary::{MirrorWalls, Slip};
    let lo = Vector::ZERO;
    let hi = Vector::new(1.0, 1.0);
    // A particle near the left wall and the bottom (a corner), one in the open.
    let pos = [Vector::new(0.02, 0.03), Vector::new(0.5, 0.5)];
    let vel = [Vector::new(0.3, -0.4), Vector::new(1.0, 1.0)];
    for (slip, side, bottom, corner) in [
        (
            Slip::NoSlip,
            Vector::new(-0.3, 0.4),
            Vector::new(-0.3, 0.4),
            Vector::new(0.3, -0.4),
        ),
        (
            Slip::FreeSlip,
            Vector::new(-0.3, -0.4),
            Vector::new(0.3, 0.4),
            Vector::new(-0.3, 0.4),
        ),
    ] {
        let walls = MirrorWalls::<D2>::rectangular_tank(lo, hi, false, slip);
        let mut img = Images::default();
        walls.generate(&pos, &vel, 0.1, &mut img);
        assert_eq!(
            img.len(),
            3,
            "{slip:?}: left, bottom and corner images only"
        );
        assert!(img.source.iter().all(|&s| s == 0));
        assert_eq!(img.pos[0], Vector::new(-0.02, 0.03));
        assert_eq!(img.pos[1], Vector::new(0.02, -0.03));
        assert_eq!(img.pos[2], Vector::new(-0.02, -0.03));
        assert_eq!(
            (img.vel[0], img.vel[1], img.vel[2]),
            (side, bottom, corner),
            "{slip:?}"
        );
    }
    // A closed lid adds the top wall.
    let walls = MirrorWalls::<D2>::rectangular_tank(lo, hi, true, Slip::NoSlip);
    let mut img = Images::default();
    walls.generate(&[Vector::new(0.5, 0.97)], &[Vector::ZERO], 0.1, &mut img);
    assert_eq!(img.pos, vec![Vector::new(0.5, 1.03)]);
}

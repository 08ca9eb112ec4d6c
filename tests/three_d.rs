//! Issue 27: the 3D building blocks against independent references: the mirror images of a
//! box tank (faces, edges, corners) against the reflections enumerated axis by axis and
//! against the kernel sum of an unbounded lattice, the 3D half stencil and its slab colouring
//! against brute-force pairs, and the 4×4 MLS solve against a linear density field.

use glam::DVec3;
use proptest::prelude::*;
use rheosph::boundary::{Images, MirrorWalls, Slip};
use rheosph::density::{add_mls_moments, mls_first_row_4};
use rheosph::kernel::{Kernel, WendlandC2};
use rheosph::neighbors::CellGrid;
use rheosph::space::D3;

/// The reflections of `x` in the unit box that its images must be: for every non-empty set
/// of axes on which `x` is within `radius` of a wall (one wall per axis, the box being wider
/// than 2 `radius`), `x` mirrored on those axes; sorted.
fn expected_images(x: DVec3, lo: DVec3, hi: DVec3, lid: bool, radius: f64) -> Vec<[f64; 3]> {
    // Per axis: the mirrored coordinate if the particle is near a wall on it.
    let near: Vec<Option<f64>> = (0..3)
        .map(|d| {
            if x[d] - lo[d] < radius {
                Some(2.0 * lo[d] - x[d])
            } else if hi[d] - x[d] < radius && (d < 2 || lid) {
                Some(2.0 * hi[d] - x[d])
            } else {
                None
            }
        })
        .collect();
    let mut out = Vec::new();
    for mask in 1u32..8 {
        let mut y = x;
        let mut ok = true;
        for d in 0..3 {
            if mask & (1 << d) != 0 {
                match near[d] {
                    Some(m) => y[d] = m,
                    None => ok = false,
                }
            }
        }
        if ok {
            out.push(y.to_array());
        }
    }
    out.sort_by(|a, b| a.partial_cmp(b).unwrap());
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Every particle of a 3D box gets exactly the images the reflections enumerate: one per
    /// near face, one per near edge (two faces), one at a near corner (three faces).
    #[test]
    fn box_images_are_the_reflections_across_faces_edges_and_corners(
        pts in prop::collection::vec((0.0f64..1.0, 0.0f64..0.6, 0.0f64..0.8), 1..60),
        lid in any::<bool>(),
    ) {
        let (lo, hi) = (DVec3::ZERO, DVec3::new(1.0, 0.6, 0.8));
        let radius = 0.12;
        let walls = MirrorWalls::<D3>::rectangular_tank(lo, hi, lid, Slip::NoSlip);
        let pos: Vec<DVec3> = pts.iter().map(|&(x, y, z)| DVec3::new(x, y, z)).collect();
        let vel = vec![DVec3::new(0.1, -0.2, 0.3); pos.len()];
        let mut img = Images::<D3>::default();
        walls.generate(&pos, &vel, radius, &mut img);
        for (i, &x) in pos.iter().enumerate() {
            let mut got: Vec<[f64; 3]> = (0..img.len())
                .filter(|&k| img.source[k] as usize == i)
                .map(|k| img.pos[k].to_array())
                .collect();
            got.sort_by(|a, b| a.partial_cmp(b).unwrap());
            prop_assert_eq!(got, expected_images(x, lo, hi, lid, radius), "particle {}", x);
        }
        // No-slip: an image across an odd number of walls moves at −u, an even number at +u.
        for k in 0..img.len() {
            let flips = (0..3).filter(|&d| img.sign_pos[k][d] < 0.0).count();
            let u = vel[img.source[k] as usize];
            let want = if flips % 2 == 1 { -u } else { u };
            prop_assert_eq!(img.vel[k], want);
        }
    }

    /// The 3D half stencil, taken slab by slab, visits every pair within the radius exactly
    /// once, and a slab's pairs reach only that slab and the next (what lets the slabs of one
    /// colour run at once).
    #[test]
    fn half_stencil_3d_visits_each_pair_once_within_two_slabs(
        pts in prop::collection::vec((-1.0f64..1.0, -0.3f64..0.4, -0.5f64..1.0), 2..300),
        radius in 0.05f64..0.6,
        per_radius in 1usize..4,
    ) {
        let points: Vec<DVec3> = pts.iter().map(|&(x, y, z)| DVec3::new(x, y, z)).collect();
        let mut grid = CellGrid::<D3>::default();
        grid.build(&points, radius, per_radius);
        let [nx, ny, nz] = grid.dims();
        let reach = grid.reach();
        let slab_of_slot = |slot: usize| -> usize {
            // The slab of the cell holding `slot`: the last cell whose start is ≤ slot.
            let plane = nx * ny;
            (0..nz)
                .rev()
                .find(|&z| grid.slots_of_cells(z * plane, z * plane).start <= slot)
                .unwrap()
                / reach
        };
        let n_slabs = nz.div_ceil(reach);
        let mut found = Vec::new();
        for slab in 0..n_slabs {
            for (s, stencil) in grid.slab_slots(slab) {
                prop_assert_eq!(slab_of_slot(s), slab);
                for k in 0..stencil.runs() {
                    for t in stencil.run(&grid, s, k) {
                        let t_slab = slab_of_slot(t);
                        prop_assert!(t_slab == slab || t_slab == slab + 1);
                        let (i, j) = (grid.order()[s], grid.order()[t]);
                        if (points[i as usize] - points[j as usize]).length_squared()
                            < radius * radius
                        {
                            found.push((i.min(j), i.max(j)));
                        }
                    }
                }
            }
        }
        found.sort();
        let mut brute = Vec::new();
        for i in 0..points.len() as u32 {
            for j in i + 1..points.len() as u32 {
                if (points[i as usize] - points[j as usize]).length_squared() < radius * radius {
                    brute.push((i, j));
                }
            }
        }
        prop_assert_eq!(found, brute);
    }
}

/// With mirror walls on the floor and four sides, the kernel sum Σ_j V_j W_ij of a particle
/// in a corner of a cubic lattice (offset dx/2 from the walls) equals that of a particle in
/// the bulk: the images complete its support as the unbounded lattice would (their positions
/// are the lattice's own points beyond the walls).
#[test]
fn box_images_complete_the_kernel_support_at_a_corner() {
    let dx = 0.01;
    let n = 12;
    let k = WendlandC2::new::<D3>(1.3 * dx);
    let radius = k.radius();
    let mut pos = Vec::new();
    for iz in 0..n {
        for iy in 0..n {
            for ix in 0..n {
                let at = |i: usize| (i as f64 + 0.5) * dx;
                pos.push(DVec3::new(at(ix), at(iy), at(iz)));
            }
        }
    }
    let side = n as f64 * dx;
    let walls =
        MirrorWalls::<D3>::rectangular_tank(DVec3::ZERO, DVec3::splat(side), false, Slip::NoSlip);
    let mut img = Images::<D3>::default();
    walls.generate(&pos, &vec![DVec3::ZERO; pos.len()], radius, &mut img);
    let all: Vec<DVec3> = pos.iter().chain(img.pos.iter()).copied().collect();
    let sum = |x: DVec3| -> f64 {
        all.iter()
            .map(|&y| k.w((x - y).length()) * dx * dx * dx)
            .sum()
    };
    let bulk = sum(pos[(n / 2 * n + n / 2) * n + n / 2]);
    let corner = sum(pos[0]);
    // The bulk sum of a Wendland lattice at h = 1.3 dx is one to within the quadrature error.
    assert!((bulk - 1.0).abs() < 0.02, "bulk Σ V W = {bulk}");
    assert!(
        (corner - bulk).abs() < 1e-12,
        "corner Σ V W = {corner} against the bulk's {bulk}"
    );
}

/// 3D MLS (method.md (3.1)–(3.2) with the basis (1, x, y, z)) reproduces a linear density
/// field exactly on an irregular cloud, and falls back on a degenerate (planar) neighbourhood.
#[test]
fn mls_4x4_reproduces_a_linear_field_in_3d() {
    let h = 0.013;
    let k = WendlandC2::new::<D3>(h);
    let rho = |x: DVec3| 1000.0 + 40.0 * x.x - 25.0 * x.y + 60.0 * x.z;
    // A jittered lattice around the origin (a deterministic jitter, up to 0.2 dx).
    let dx = 0.01;
    let mut cloud = Vec::new();
    for iz in -3i32..=3 {
        for iy in -3i32..=3 {
            for ix in -3i32..=3 {
                let j =
                    |a: i32, b: i32| 0.2 * dx * ((a * 7 + b * 13 + ix * iy * iz) % 5) as f64 / 5.0;
                cloud.push(DVec3::new(
                    ix as f64 * dx + j(ix, iy),
                    iy as f64 * dx + j(iy, iz),
                    iz as f64 * dx + j(iz, ix),
                ));
            }
        }
    }
    let volume = dx * dx * dx;
    let solve = |pts: &[DVec3], xi: DVec3| -> Option<f64> {
        let mut a = [0.0; 10];
        let mut b = [0.0; 4];
        for &y in pts {
            let r = xi - y;
            let w = k.w(r.length());
            if w == 0.0 {
                continue;
            }
            // Mass m = ρ(y) V, volume V: b = Σ m W p, A = Σ V W p pᵀ.
            let p = [1.0, r.x / h, r.y / h, r.z / h];
            add_mls_moments(&mut a, &mut b, p, volume * w, rho(y) * volume * w);
        }
        mls_first_row_4(&a, 1e3).map(|beta| (0..4).map(|i| beta[i] * b[i]).sum())
    };
    for xi in [cloud[0], cloud[171], DVec3::new(0.003, -0.002, 0.001)] {
        let got = solve(&cloud, xi).expect("a full neighbourhood is well conditioned");
        assert!(
            (got - rho(xi)).abs() < 1e-9 * rho(xi),
            "MLS gives {got} at {xi}, the field {}",
            rho(xi)
        );
    }
    // All neighbours in one plane: A is singular in z, the solve declines.
    let flat: Vec<DVec3> = cloud.iter().map(|&p| DVec3::new(p.x, p.y, 0.0)).collect();
    assert_eq!(solve(&flat, DVec3::ZERO), None);
}

//! Issue 27: the 3D building blocks against independent references: the mirror images of a
//! box tank (faces, edges, corners) against the reflections enumerated axis by axis and
//! against the kernel sum of an unbounded lattice, the 3D half stencil and its slab colouring
//! against brute-force pairs, the 4×4 MLS solve and the re-initialisation against a linear
//! density field, and the scalar passes over `D3` against a hydrostatic column and a linear
//! velocity field.

use glam::DVec3;
use proptest::prelude::*;
use rheosph::boundary::{Images, MirrorWalls, Slip};
use rheosph::density::{DensityReinit, add_mls_moments, mls_first_row_4, reinit_density};
use rheosph::kernel::{Kernel, WendlandC2};
use rheosph::neighbors::{CellGrid, Dummies, ImageParams, SourceSet};
use rheosph::particles::Fluid;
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

/// The points of a cubic lattice of `n` = (nx, ny, nz) points of spacing `dx`, offset dx/2
/// from the planes x = 0, y = 0, z = 0, x fastest.
fn lattice_points(n: [usize; 3], dx: f64) -> Vec<DVec3> {
    let at = |i: usize| (i as f64 + 0.5) * dx;
    let mut pos = Vec::with_capacity(n[0] * n[1] * n[2]);
    for iz in 0..n[2] {
        for iy in 0..n[1] {
            for ix in 0..n[0] {
                pos.push(DVec3::new(at(ix), at(iy), at(iz)));
            }
        }
    }
    pos
}

/// Σ_j V_j W(x − x_j) over the lattice points `pos` (volume dx³ each) and the images the
/// walls give them: what a particle's support holds with the walls' images.
fn kernel_sum_with_images(
    walls: &MirrorWalls<D3>,
    pos: &[DVec3],
    k: &WendlandC2,
    dx: f64,
) -> impl Fn(DVec3) -> f64 {
    let mut img = Images::<D3>::default();
    walls.generate(pos, &vec![DVec3::ZERO; pos.len()], k.radius(), &mut img);
    let all: Vec<DVec3> = pos.iter().chain(img.pos.iter()).copied().collect();
    let k = *k;
    move |x: DVec3| -> f64 {
        all.iter()
            .map(|&y| k.w((x - y).length()) * dx * dx * dx)
            .sum()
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
    let pos = lattice_points([n; 3], dx);
    let side = n as f64 * dx;
    let walls =
        MirrorWalls::<D3>::rectangular_tank(DVec3::ZERO, DVec3::splat(side), false, Slip::NoSlip);
    let sum = kernel_sum_with_images(&walls, &pos, &k, dx);
    let bulk = sum(pos[(n / 2 * n + n / 2) * n + n / 2]);
    let corner = sum(pos[0]);
    // The bulk sum of a Wendland lattice at h = 1.3 dx is one to within the quadrature error.
    assert!((bulk - 1.0).abs() < 0.02, "bulk Σ V W = {bulk}");
    assert!(
        (corner - bulk).abs() < 1e-12,
        "corner Σ V W = {corner} against the bulk's {bulk}"
    );
}

/// Periodic along x and y over a mirror floor: the kernel sum of a particle at a corner of
/// the periodic cell (next to the floor) equals the bulk's, the periodic copies (across x, y
/// and both) and their floor images completing its support; a particle carried out across
/// a periodic end comes back in at the other.
#[test]
fn periodic_copies_along_x_and_y_complete_the_support() {
    let dx = 0.01;
    let (nx, ny, nz) = (10, 9, 10);
    let k = WendlandC2::new::<D3>(1.3 * dx);
    let pos = lattice_points([nx, ny, nz], dx);
    let (lx, ly) = (nx as f64 * dx, ny as f64 * dx);
    let walls = MirrorWalls::<D3>::rectangular_tank(
        DVec3::ZERO,
        DVec3::new(lx, ly, 1.0),
        false,
        Slip::NoSlip,
    )
    .periodic_x(lx)
    .periodic_y(ly);
    let sum = kernel_sum_with_images(&walls, &pos, &k, dx);
    // A particle in the middle layer, any column (the periodic cell has no bulk in x, y).
    let mid = sum(pos[(nz / 2 * ny) * nx]);
    let corner = sum(pos[0]);
    let column_bottom = sum(pos[nx / 2 + nx * (ny / 2)]);
    assert!(
        (corner - column_bottom).abs() < 1e-12 && (mid - 1.0).abs() < 0.02,
        "corner Σ V W = {corner}, mid-cell bottom {column_bottom}, middle layer {mid}"
    );
    let (mut x, mut u) = (
        DVec3::new(-1e-4, ly + 2e-4, 0.05),
        DVec3::new(-1.0, 1.0, 0.0),
    );
    walls.enforce(&mut x, &mut u);
    assert!(
        (x - DVec3::new(lx - 1e-4, 2e-4, 0.05)).length() < 1e-12,
        "{x}"
    );
    assert_eq!(u, DVec3::new(-1.0, 1.0, 0.0));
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

fn water() -> rheosph::eos::Tait {
    rheosph::eos::Tait {
        rho0: 1000.0,
        c0: 20.0,
        gamma: 7.0,
        p0: 0.0,
        d1: 0.0,
        p_min: f64::NEG_INFINITY,
    }
}

/// The fluid on [`lattice_points`], each particle with density `rho(x)` and mass ρ dx³.
fn lattice(n: [usize; 3], dx: f64, rho: impl Fn(DVec3) -> f64) -> Fluid<D3> {
    let mut f = Fluid::<D3>::default();
    for x in lattice_points(n, dx) {
        let r = rho(x);
        f.push(x, r, r * dx * dx * dx);
    }
    f
}

/// The scalar passes over `D3` (method.md §2, the same term functions as the plane's) on a
/// column of water at rest in a box with mirror walls on the floor and the four sides: the
/// pressure gradient (2.5) with the images' hydrostatic pressure (4.3) balances gravity below
/// the free surface, and the velocity gradient of a linear field is exact in the bulk to the
/// lattice's quadrature error.
#[test]
fn scalar_passes_balance_a_hydrostatic_column_in_3d() {
    use rheosph::physics::artificial_viscosity::ArtificialViscosity;
    use rheosph::physics::params::{MomentumParams, PairConstants, RatesParams};
    use rheosph::physics::reference::{momentum, rates};
    let (dx, g) = (0.01, 9.81);
    let n = [10, 10, 16];
    let depth = n[2] as f64 * dx;
    let eos = water();
    let mut fluid = lattice(n, dx, |x| eos.hydrostatic(depth - x.z, g).1);
    let k = rheosph::kernel::Gaussian::new::<D3>(1.3 * dx);
    let radius = k.radius();
    let hi = DVec3::new(n[0] as f64 * dx, n[1] as f64 * dx, 1.0);
    let walls = MirrorWalls::<D3>::rectangular_tank(DVec3::ZERO, hi, false, Slip::NoSlip);
    let gravity = DVec3::new(0.0, 0.0, -g);
    let av = ArtificialViscosity {
        balsara: false,
        ..Default::default()
    };
    let rp = RatesParams::<D3> {
        xsph_eps: 0.0,
        av,
        delta: 0.0,
        c0: eos.c0,
        rho0: eos.rho0,
        gravity,
        riemann: None,
    };
    let mp = MomentumParams::<D3> {
        av,
        use_av: true,
        gravity,
        viscous: None,
        eta2: 0.0,
    };
    let img = ImageParams::<D3> {
        gravity,
        ..Default::default()
    };
    let build = |fluid: &Fluid<D3>| {
        let mut images = Images::<D3>::default();
        walls.generate(&fluid.pos, &fluid.vel, radius, &mut images);
        let mut src = SourceSet::<D3>::default();
        let none = Dummies::<D3>::default();
        src.build(fluid, &images, &none, &eos, radius, 2, img, true);
        src
    };
    let src = build(&fluid);
    let c = PairConstants::new(k.h(), &rp, &mp, src.wall_floor());
    fluid.hold_optional(true, true, false);
    rates(&k, &src, &eos, &c, false, &mut fluid.derivatives());
    momentum(&k, &src, &eos, &c, &mp, None, &mut fluid.derivatives());
    // Below the free surface's kernel support: the pressure gradient balances gravity,
    // floor and side walls (with their edges and corners) included.
    let deep: Vec<usize> = (0..fluid.len())
        .filter(|&i| fluid.pos[i].z < depth - radius)
        .collect();
    let worst = deep
        .iter()
        .map(|&i| fluid.acc[i].length())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.01 * g,
        "largest |Du/Dt| below the surface layer {worst} m/s², against g = {g}"
    );
    // At rest, continuity gives no density change.
    assert!(
        fluid.drho.iter().all(|&d| d.abs() < 1e-9),
        "Dρ/Dt ≠ 0 at rest"
    );

    // A divergence-free linear velocity field: ∇u in the bulk (a support from every wall and
    // the surface) within 1 % of the exact diag(α, β, −α−β).
    let (alpha, beta) = (0.3, -0.1);
    for i in 0..fluid.len() {
        let x = fluid.pos[i];
        fluid.vel[i] = DVec3::new(alpha * x.x, beta * x.y, -(alpha + beta) * x.z);
    }
    let src = build(&fluid);
    rates(&k, &src, &eos, &c, false, &mut fluid.derivatives());
    let exact = glam::DMat3::from_diagonal(DVec3::new(alpha, beta, -(alpha + beta)));
    let bulk = (0..fluid.len()).filter(|&i| {
        let x = fluid.pos[i];
        (0..3).all(|d| x[d] > radius && x[d] < [hi.x, hi.y, depth][d] - radius)
    });
    let mut seen = 0;
    for i in bulk {
        seen += 1;
        let err = (fluid.vel_grad[i] - exact).to_cols_array();
        let worst = err.iter().map(|e| e.abs()).fold(0.0, f64::max);
        assert!(
            worst < 0.01 * alpha,
            "particle {i}: ∇u off by {worst} (exact {exact:?}, got {:?})",
            fluid.vel_grad[i]
        );
        assert!(
            fluid.drho[i].abs() < 1e-6 * fluid.rho[i] * alpha,
            "Dρ/Dt of a solenoidal field"
        );
    }
    assert!(seen > 0, "no bulk particle");
}

/// method.md §3 re-initialisation over `D3`: first-order MLS reproduces a linear density field
/// at every particle of a lattice block (edges and corners included), Shepard does not.
#[test]
fn mls_reinit_reproduces_a_linear_field_in_3d() {
    let dx = 0.01;
    let field = |x: DVec3| 1000.0 + 300.0 * x.x - 200.0 * x.y + 500.0 * x.z;
    let fluid = lattice([8, 7, 9], dx, field);
    let k = WendlandC2::new::<D3>(1.3 * dx);
    let mut src = SourceSet::<D3>::default();
    let eos = water();
    src.build(
        &fluid,
        &Images::<D3>::default(),
        &Dummies::<D3>::default(),
        &eos,
        k.radius(),
        2,
        ImageParams::<D3>::default(),
        true,
    );
    let mut out = vec![0.0; fluid.len()];
    let stats = reinit_density(&k, DensityReinit::Mls, 1e12, &src, &mut out);
    assert_eq!(stats.shepard_fallbacks, 0);
    for (i, &got) in out.iter().enumerate() {
        let want = field(fluid.pos[i]);
        assert!(
            (got - want).abs() < 1e-10 * want,
            "particle {i}: {got} vs {want}"
        );
    }
    let mut shep = vec![0.0; fluid.len()];
    reinit_density(&k, DensityReinit::Shepard, 1e12, &src, &mut shep);
    let worst = (0..fluid.len())
        .map(|i| (shep[i] - field(fluid.pos[i])).abs())
        .fold(0.0, f64::max);
    assert!(
        worst > 0.1,
        "Shepard reproduced the field too ({worst} kg/m³)"
    );
}

/// method.md §4: the velocity gradient of an image is V (∇u) R. Under a no-slip floor
/// (R = diag(1, 1, −1), V = −1) a shear ∂u/∂z keeps its sign, so the image carries the wall
/// shear stress; under a free-slip floor (V = R) it is reversed, so the wall carries none.
#[test]
fn image_velocity_gradient_keeps_no_slip_shear_in_3d() {
    use rheosph::space::Space;
    let gamma = 2.5;
    // Column b holds ∂u/∂x_b: ∂u_x/∂z = γ.
    let g = glam::DMat3::from_cols(DVec3::ZERO, DVec3::ZERO, DVec3::new(gamma, 0.0, 0.0));
    let r = DVec3::new(1.0, 1.0, -1.0);
    let no_slip = D3::reflect_gradient(&g, -DVec3::ONE, r);
    assert_eq!(no_slip.z_axis.x, gamma);
    let free_slip = D3::reflect_gradient(&g, r, r);
    assert_eq!(free_slip.z_axis.x, -gamma);
    // Everything else stays zero.
    let rest: f64 = no_slip.to_cols_array().iter().map(|v| v.abs()).sum::<f64>() - gamma;
    assert_eq!(rest, 0.0);
}

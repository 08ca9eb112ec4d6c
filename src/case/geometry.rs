//! Geometry builders: fluid blocks on a lattice, the tank's walls, a body's outline.

use super::body_spec::{BodyShape, BodySpec};
use super::schema::{Case, WallModel};
use crate::boundary::{MirrorWalls, RepulsiveParams, RepulsiveWall};
use crate::dim::Vector;
use crate::eos::Tait;
use crate::particles::Fluid;
use crate::polygon::signed_area;
use crate::space::{Coords, D2, Space};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The tank's inner upper corner (m): (length, height) in 2D, (length, width, height) in 3D
/// (the lower corner is the origin).
pub fn tank_corner<S: Space>(case: &Case) -> S::Vector {
    let mut hi = S::Vector::ZERO;
    hi[0] = case.tank.length;
    if S::DIM == 3 {
        hi[1] = case.tank.width.unwrap_or(0.0);
    }
    hi[S::DIM - 1] = case.tank.height;
    hi
}

/// Fills the fluid blocks on a square (cubic in 3D) lattice of spacing dx, the first row
/// and column dx/2 inside each block's faces. With `fluid.hydrostatic` the density follows
/// method.md §5 with the depth measured from the top of the particle's block (otherwise
/// ρ0), the pressure the equation of state (method.md §2) at that density; each particle's
/// mass is ρ dx^d (its lattice cell), so the SPH density sum starts at ρ. Particles are
/// numbered layer by layer upwards, x fastest within a layer.
pub fn fill_fluid<S: Space>(case: &Case, eos: &Tait) -> Fluid<S> {
    let dx = case.numerics.dx;
    let g = case.gravity_magnitude();
    let width = case.tank.width.unwrap_or(0.0);
    let mut fluid = Fluid::<S>::default();
    let count = |r: [f64; 2]| ((r[1] - r[0]) / dx).round().max(1.0) as usize;
    for blk in &case.fluid.blocks {
        // The horizontal ranges in axis order (x, then y in 3D).
        let mut ranges = vec![blk.x];
        if S::DIM == 3 {
            ranges.push(blk.y.unwrap_or([0.0, width]));
        }
        let counts: Vec<usize> = ranges.iter().map(|&r| count(r)).collect();
        let per_layer: usize = counts.iter().product();
        for iz in 0..count(blk.z) {
            let z = blk.z[0] + (iz as f64 + 0.5) * dx;
            let rho = if case.fluid.hydrostatic {
                eos.hydrostatic(blk.z[1] - z, g).1
            } else {
                eos.rho0
            };
            let mut mass = rho;
            for _ in 0..S::DIM {
                mass *= dx;
            }
            for k in 0..per_layer {
                let mut x = S::Vector::ZERO;
                let mut rest = k;
                for (a, (r, &n)) in ranges.iter().zip(&counts).enumerate() {
                    x[a] = r[0] + ((rest % n) as f64 + 0.5) * dx;
                    rest /= n;
                }
                x[S::DIM - 1] = z;
                fluid.push(x, rho, mass);
            }
        }
    }
    let a = case.fluid.jitter_over_dx * dx;
    if a > 0.0 {
        let mut rng = Pcg64::seed_from_u64(case.fluid.jitter_seed);
        for x in &mut fluid.pos {
            let mut d = S::Vector::ZERO;
            for c in 0..S::DIM {
                d[c] = rng.random_range(-a..=a);
            }
            *x += d;
        }
    }
    fluid
}

/// The fluid particles for which `keep(position)` holds, renumbered (a body's clearance).
pub fn carve<S: Space>(fluid: &Fluid<S>, keep: impl Fn(S::Vector) -> bool) -> Fluid<S> {
    let mut out = Fluid::<S>::default();
    for i in 0..fluid.len() {
        if keep(fluid.pos[i]) {
            out.push(fluid.pos[i], fluid.rho[i], fluid.mass[i]);
        }
    }
    out
}

/// Mirror walls of the tank, if it uses them: the faces of the box from the origin to
/// [`tank_corner`], periodic along x (and y in 3D) where the case says so.
pub fn mirror_walls<S: Space>(case: &Case) -> Option<MirrorWalls<S>> {
    (case.tank.walls == WallModel::Mirror).then(|| {
        let mut walls = MirrorWalls::rectangular_tank(
            S::Vector::ZERO,
            tank_corner::<S>(case),
            case.tank.closed_top,
            case.tank.slip,
        )
        .reflecting(case.tank.reflect_crossings);
        if case.tank.periodic_x {
            walls = walls.periodic_x(case.tank.length);
        }
        if S::DIM == 3 && case.tank.periodic_y {
            walls = walls.periodic_y(case.tank.width.unwrap_or(0.0));
        }
        walls
    })
}

/// Repulsive particles: the tank's walls (when `tank.walls = "repulsive"`, placed dx/2
/// outside its inner faces so the first fluid row sits r0 = dx away) and any polylines.
pub fn repulsive_walls(case: &Case) -> Option<RepulsiveWall> {
    let dx = case.numerics.dx;
    let mut lines: Vec<(Vec<Vector>, bool)> = Vec::new();
    if case.tank.walls == WallModel::Repulsive {
        let (l, h, o) = (case.tank.length, case.tank.height, 0.5 * dx);
        lines.push((
            vec![
                Vector::new(-o, h),
                Vector::new(-o, -o),
                Vector::new(l + o, -o),
                Vector::new(l + o, h),
            ],
            false,
        ));
    }
    for pl in &case.boundary.polylines {
        let pts = pl
            .points
            .iter()
            .map(|p| D2::vector_from_slice(p).expect("points are pairs"))
            .collect();
        lines.push((pts, pl.closed));
    }
    if lines.is_empty() {
        return None;
    }
    let b = &case.boundary;
    let params = RepulsiveParams {
        d0: b.d0.expect("resolved"),
        r0: b.r0_over_dx * dx,
        p1: b.p1,
        p2: b.p2,
    };
    Some(RepulsiveWall::from_polylines(
        &lines,
        b.spacing_over_dx * dx,
        params,
    ))
}

/// The closed outline of a body relative to its reference point, counter-clockwise (m).
/// A wedge's reference point is its keel.
pub fn body_outline(spec: &BodySpec) -> Vec<Vector> {
    let mut v: Vec<Vector> = match spec.shape {
        BodyShape::Wedge => {
            let b = 0.5 * spec.breadth;
            let zk = b * spec.deadrise_deg.to_radians().tan();
            let zt = zk + spec.side_height;
            vec![
                Vector::new(0.0, 0.0),
                Vector::new(b, zk),
                Vector::new(b, zt),
                Vector::new(-b, zt),
                Vector::new(-b, zk),
            ]
        }
        BodyShape::Polygon => spec
            .vertices
            .iter()
            .map(|p| D2::vector_from_slice(p).expect("vertices are pairs"))
            .collect(),
        // A mesh has no section in the plane.
        BodyShape::Mesh => Vec::new(),
    };
    if signed_area(&v) < 0.0 {
        v.reverse();
    }
    v
}

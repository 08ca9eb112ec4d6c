//! A 3D body: a 2D section (the plane's wedge or polygon, method.md §6) extruded along y
//! ([`crate::extrusion`]), either across the whole periodic width of the tank, so that every
//! slice of it is the 2D body (the 2D ↔ 3D check of the body force rests on this), or over
//! a finite length with both end faces closed (a box, a finite wedge). Meshes are the next
//! step (docs/dimensions.md).

use super::{Body, Geometry, dummy_layers};
use crate::case::geometry::body_outline;
use crate::case::{BodyShape, BodySpec, Case};
use crate::dim::Vector;
use crate::extrusion::{Span, closed_dummy_volume, dummy_volume, end_particles, surface_particles};
use crate::polygon::{closest_on_outline_where, contains, distance_to_outline};
use crate::space::D3;
use glam::DVec3;

impl Body<D3> {
    /// The body of a validated 3D case's `[body]` section: with `body.length`, the section
    /// extruded over that length centred on `body.y` with closed ends; without, across the
    /// tank's periodic width.
    pub fn extruded(case: &Case, spec: &BodySpec) -> Self {
        let width = case.tank.width.expect("a 3D case has a width");
        let section = body_outline(spec);
        let (y, geo) = match spec.length {
            _ if spec.shape == BodyShape::Mesh => (
                if spec.on_symmetry_plane() {
                    0.0
                } else {
                    spec.y.unwrap_or(0.5 * width)
                },
                super::meshed::geometry(case, spec),
            ),
            Some(length) if spec.on_symmetry_plane() => {
                (0.0, finite(case, spec, &section, length, true))
            }
            Some(length) => (
                spec.y.unwrap_or(0.5 * width),
                finite(case, spec, &section, length, false),
            ),
            None => (0.5 * width, spanning(case, spec, &section, width)),
        };
        let free_surface = spec.free_surface.unwrap_or_else(|| case.fluid_height());
        let pos = DVec3::new(
            spec.x.unwrap_or(0.5 * case.tank.length),
            y,
            free_surface + spec.keel_height,
        );
        let vel = DVec3::new(spec.velocity_x, 0.0, spec.velocity);
        let section = if geo.mesh.is_some() {
            Vec::new()
        } else {
            section
        };
        Self::assemble(case, spec, Geometry { section, ..geo }, pos, vel)
    }

    /// The point's place in the section's plane, relative to the reference point.
    fn in_section(&self, x: DVec3) -> Vector {
        Vector::new(x.x - self.pos.x, x.z - self.pos.z)
    }

    /// How far `x` lies beyond the end faces along y (m; negative between them).
    fn beyond_ends(&self, x: DVec3) -> f64 {
        (x.y - self.pos.y).abs() - self.half_length
    }

    /// True if `x` is inside the body.
    pub fn contains(&self, x: DVec3) -> bool {
        if let Some(m) = &self.mesh {
            return m.contains(x - self.pos);
        }
        self.beyond_ends(x) <= 0.0 && contains(&self.section, self.in_section(x))
    }

    /// Distance from `x` to the body's surface (m): to the mesh, or to the prism of the
    /// section between the end faces.
    pub fn distance(&self, x: DVec3) -> f64 {
        if let Some(m) = &self.mesh {
            return m.distance(x - self.pos);
        }
        let p = self.in_section(x);
        let across = distance_to_outline(&self.section, p);
        let along = self.beyond_ends(x);
        match (contains(&self.section, p), along <= 0.0) {
            (true, true) => across.min(-along),
            (true, false) => along,
            (false, true) => across,
            (false, false) => across.hypot(along),
        }
    }

    /// The surface point nearest to `x`, a point inside the body, among those `open` takes
    /// (m): on the mesh, or the nearer of the prism's side (the section's outline at x's y)
    /// and its nearer end face; none if `open` takes none.
    pub fn nearest_exit(&self, x: DVec3, open: impl Fn(DVec3) -> bool) -> Option<DVec3> {
        if let Some(m) = &self.mesh {
            return m
                .closest_where(x - self.pos, |q| open(q + self.pos))
                .map(|q| q + self.pos);
        }
        let world = |q: Vector| DVec3::new(q.x + self.pos.x, x.y, q.y + self.pos.z);
        let side = closest_on_outline_where(&self.section, self.in_section(x), |q| open(world(q)))
            .map(world);
        let dy = x.y - self.pos.y;
        let end = Some(DVec3::new(
            x.x,
            self.pos.y + self.half_length.copysign(dy),
            x.z,
        ))
        .filter(|q| q.y.is_finite() && open(*q));
        match (side, end) {
            (Some(s), Some(e)) => Some(if (s - x).length() <= (e - x).length() {
                s
            } else {
                e
            }),
            (s, e) => s.or(e),
        }
    }
}

/// The section's vertices at y = 0 (m).
fn lifted(section: &[Vector]) -> Vec<DVec3> {
    section.iter().map(|v| DVec3::new(v.x, 0.0, v.y)).collect()
}

/// A section across the periodic `width`: the surface and dummy particles in layers along
/// y, and the dummies within the kernel support of either end copied across the period, so
/// that fluid near y = 0 sees those near y = width as its own neighbours (each fluid–dummy
/// pair is met once, through the nearer copy).
fn spanning(case: &Case, spec: &BodySpec, section: &[Vector], width: f64) -> Geometry<D3> {
    let dx = case.numerics.dx;
    let span = Span {
        y0: -0.5 * width,
        length: width,
    };
    let dummies = if spec.boundary.has_dummies() {
        let (mut pos, mut volume) = dummy_volume(section, span, dx, dummy_layers(case));
        let support = case.numerics.kernel.support() * case.h();
        for k in 0..pos.len() {
            let y = pos[k].y;
            let shift = if y > 0.5 * width - support {
                -width
            } else if y < support - 0.5 * width {
                width
            } else {
                continue;
            };
            pos.push(pos[k] + DVec3::new(0.0, shift, 0.0));
            volume.push(volume[k]);
        }
        (pos, volume)
    } else {
        (Vec::new(), Vec::new())
    };
    Geometry {
        outline: lifted(section),
        section: Vec::new(),
        half_length: f64::INFINITY,
        mesh: None,
        wall: surface_particles(section, span, dx),
        dummies,
        repulsive: Vec::new(),
        symmetric: false,
    }
}

/// A section over `length` with its ends closed. Whole (`half` false): centred on y = 0,
/// the side surface and both end faces, and the dummies filling the section near either
/// end ([`closed_dummy_volume`]). On the symmetry plane (`half`): the half at y ≥ 0, the
/// side surface and the far end face, the dummies of [`closed_dummy_volume`] over the half
/// (the band at the plane, where the body goes on, the whole section at the far end) and,
/// for those within the kernel support of the plane, their mirror copies at −y, so that
/// fluid near the plane finds the dummies of the other half as a whole body would give
/// them (the mirror walls image the fluid, not the body). Each fluid–dummy pair across the
/// plane is met once, through the copy, as in [`spanning`].
fn finite(
    case: &Case,
    spec: &BodySpec,
    section: &[Vector],
    length: f64,
    half: bool,
) -> Geometry<D3> {
    let dx = case.numerics.dx;
    let span = if half {
        Span {
            y0: 0.0,
            length: 0.5 * length,
        }
    } else {
        Span {
            y0: -0.5 * length,
            length,
        }
    };
    let (mut pos, mut normal, mut ds) = surface_particles(section, span, dx);
    let (p, n, d) = end_particles(section, span, dx);
    for ((p, n), d) in p.into_iter().zip(n).zip(d) {
        // On the symmetry plane the near end face is the plane itself.
        if !half || n.y > 0.0 {
            pos.push(p);
            normal.push(n);
            ds.push(d);
        }
    }
    let dummies = if spec.boundary.has_dummies() {
        let layers = dummy_layers(case);
        let (mut pos, mut volume) = closed_dummy_volume(section, span, dx, layers, [!half, true]);
        if half {
            mirror_copies(case, &mut pos, &mut volume);
        }
        (pos, volume)
    } else {
        (Vec::new(), Vec::new())
    };
    Geometry {
        outline: lifted(section),
        section: Vec::new(),
        half_length: 0.5 * length,
        mesh: None,
        wall: (pos, normal, ds),
        dummies,
        repulsive: Vec::new(),
        symmetric: half,
    }
}

/// Appends to the dummies at y > 0 of a body on the symmetry plane the mirror copies at −y
/// of those within the kernel support of the plane.
pub(super) fn mirror_copies(case: &Case, pos: &mut Vec<DVec3>, volume: &mut Vec<f64>) {
    let support = case.numerics.kernel.support() * case.h();
    for k in 0..pos.len() {
        if pos[k].y < support {
            pos.push(DVec3::new(pos[k].x, -pos[k].y, pos[k].z));
            volume.push(volume[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The box of `dambreak-3d`: 0.161 × 0.403 × 0.161 m standing on the floor, centred at
    /// (0.744, 0.5).
    fn the_box() -> Body<D3> {
        let (case, _) = crate::case::load("dambreak-3d", &[], None, None).unwrap();
        Body::extruded(&case, case.body.as_ref().unwrap())
    }

    #[test]
    fn a_finite_extrusion_is_closed_at_both_ends() {
        let b = the_box();
        assert_eq!(b.pos, DVec3::new(0.744, 0.5, 0.0));
        assert!((b.half_length - 0.2015).abs() < 1e-15);
        // The sides times the length and the two end faces (5 × 5 cells of dx exactly).
        let area: f64 = b.ds.iter().sum();
        let exact = 4.0 * 0.161 * 0.403 + 2.0 * 0.161 * 0.161;
        assert!((area - exact).abs() < 1e-12, "{area} vs {exact}");
        let ends = b.normal.iter().filter(|n| n.y != 0.0).count();
        assert_eq!(ends, 2 * 25);
        // The dummies lie inside, and every fluid point within the support of an end face
        // finds them: the layers near the ends hold the whole section.
        assert!(b.dummies.pos.iter().all(|&x| b.contains(x)));
        let centre_of_end = DVec3::new(0.744, 0.5 + 0.2015 - 0.5 * 0.031, 0.08);
        assert!(
            b.dummies
                .pos
                .iter()
                .any(|x| (*x - centre_of_end).length() < 0.02)
        );
    }

    #[test]
    fn a_body_on_the_symmetry_plane_is_its_half() {
        let (case, _) =
            crate::case::load("wedge-3d", &["numerics.dx=0.02".into()], None, None).unwrap();
        let spec = case.body.as_ref().unwrap();
        let b = Body::extruded(&case, spec);
        assert!(b.symmetric && b.pos.y == 0.0 && b.half_length == 0.5);
        // The side over half the length and one end face: no face on the plane.
        assert!(b.local.iter().all(|x| x.y > 0.0 && x.y <= 0.5));
        let ends: Vec<_> = b.normal.iter().filter(|n| n.y != 0.0).collect();
        assert!(!ends.is_empty() && ends.iter().all(|n| n.y == 1.0));
        let side: f64 = (0..b.ds.len())
            .filter(|&k| b.normal[k].y == 0.0)
            .map(|k| b.ds[k])
            .sum();
        let perimeter = 2.0 * (0.25 / 30f64.to_radians().cos() + 0.1) + 0.5;
        assert!((side - 0.5 * perimeter).abs() < 1e-9 * perimeter, "{side}");
        // Mirror copies of the dummies near the plane, within the kernel support of it.
        let support = case.numerics.kernel.support() * case.h();
        let copies: Vec<_> = b.dummies.pos.iter().filter(|x| x.y < 0.0).collect();
        assert!(!copies.is_empty() && copies.iter().all(|x| x.y > -support));
        let near = b
            .dummies
            .pos
            .iter()
            .filter(|x| x.y > 0.0 && x.y < support)
            .count();
        assert_eq!(copies.len(), near);
        // The mass the half's force moves is half the model's.
        assert_eq!(b.mass, 0.5 * spec.mass);
    }

    #[test]
    fn a_point_inside_exits_through_the_nearer_face() {
        let b = the_box();
        let end = 0.5 + 0.2015;
        let cases = [
            // Just behind the front face (x = 0.8245), near the top, near an end face.
            (
                DVec3::new(0.8245 - 0.004, 0.5, 0.05),
                DVec3::new(0.8245, 0.5, 0.05),
            ),
            (
                DVec3::new(0.744, 0.6, 0.161 - 0.002),
                DVec3::new(0.744, 0.6, 0.161),
            ),
            (
                DVec3::new(0.75, end - 0.003, 0.08),
                DVec3::new(0.75, end, 0.08),
            ),
        ];
        for (x, q) in cases {
            assert!(b.contains(x));
            let e = b.nearest_exit(x, |_| true).unwrap();
            assert!((e - q).length() < 1e-12, "{x}: {e} vs {q}");
            assert!((b.distance(x) - (e - x).length()).abs() < 1e-12);
        }
    }

    #[test]
    fn the_distance_is_the_prism_s() {
        let b = the_box();
        let end = 0.5 + 0.2015;
        assert!(b.contains(DVec3::new(0.744, 0.5, 0.08)));
        assert!(!b.contains(DVec3::new(0.744, end + 0.01, 0.08)));
        let cases = [
            (DVec3::new(0.744, 0.5, 0.08), 0.08),
            (DVec3::new(0.744, end + 0.05, 0.08), 0.05),
            (DVec3::new(0.744 + 0.0805 + 0.03, end + 0.04, 0.08), 0.05),
            (DVec3::new(0.744 + 0.0805 + 0.03, 0.5, 0.08), 0.03),
            (DVec3::new(0.744, end - 0.01, 0.08), 0.01),
        ];
        for (x, d) in cases {
            assert!(
                (b.distance(x) - d).abs() < 1e-12,
                "{x}: {} vs {d}",
                b.distance(x)
            );
        }
    }
}

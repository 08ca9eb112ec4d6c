//! A 2D section extruded along y into a 3D body (issue 27): the drop-test wedge at its real
//! length and any hull section. The section is an outline in the (x, z) plane, as a 2D body
//! gives it; the body spans `y0 ≤ y ≤ y0 + length`. Its surface and dummy particles are the
//! section's ([`crate::polygon::wall_particles`], [`crate::polygon::dummy_particles`])
//! repeated in layers along y, so a slice of the 3D body is the 2D body: the check that the
//! 3D force per metre is the 2D one rests on this. A body that spans a periodic width has no
//! end faces; a finite body closes them with [`end_particles`] and [`closed_dummy_volume`].

use crate::dim::Vector;
use crate::neighbors::bounding_box;
use crate::polygon::{contains, dummy_particles, wall_particles};
use glam::DVec3;

/// The extent of an extrusion along y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// Start of the body along y (m).
    pub y0: f64,
    /// Its length along y (m).
    pub length: f64,
}

impl Span {
    /// The centres of the layers of a whole number of intervals close to `spacing` (m), and
    /// the interval (m).
    pub fn layers(&self, spacing: f64) -> (Vec<f64>, f64) {
        let n = ((self.length / spacing).round() as usize).max(1);
        let dy = self.length / n as f64;
        (
            (0..n).map(|j| self.y0 + (j as f64 + 0.5) * dy).collect(),
            dy,
        )
    }
}

/// The point (x, z) of the section at y.
#[inline]
fn lift(p: Vector, y: f64) -> DVec3 {
    DVec3::new(p.x, y, p.y)
}

/// Surface particles of the section `outline` (counter-clockwise in (x, z)) extruded over
/// `span`: positions, outward normals (no y component) and surface elements dS (m²), each
/// the section's element times the layer's width.
pub fn surface_particles(
    outline: &[Vector],
    span: Span,
    spacing: f64,
) -> (Vec<DVec3>, Vec<DVec3>, Vec<f64>) {
    let (pos2, nrm2, ds2) = wall_particles(outline, spacing);
    let (ys, dy) = span.layers(spacing);
    let (mut pos, mut normal, mut ds) = (Vec::new(), Vec::new(), Vec::new());
    for &y in &ys {
        for k in 0..pos2.len() {
            pos.push(lift(pos2[k], y));
            normal.push(lift(nrm2[k], 0.0));
            ds.push(ds2[k] * dy);
        }
    }
    (pos, normal, ds)
}

/// Dummy particles of the section extruded over `span`: the section's `layers` rows
/// repeated along y, each with its area times the layer's width as its volume (m³).
/// Positions relative to the section's reference point, as in 2D.
pub fn dummy_volume(
    outline: &[Vector],
    span: Span,
    dx: f64,
    layers: usize,
) -> (Vec<DVec3>, Vec<f64>) {
    let (pos2, area2) = dummy_particles(outline, dx, layers);
    let (ys, dy) = span.layers(dx);
    let mut pos = Vec::with_capacity(pos2.len() * ys.len());
    let mut volume = Vec::with_capacity(pos2.len() * ys.len());
    for &y in &ys {
        for (p, a) in pos2.iter().zip(&area2) {
            pos.push(lift(*p, y));
            volume.push(a * dy);
        }
    }
    (pos, volume)
}

/// The inside of the section `outline` on a square lattice of about `spacing`: the centres
/// of the lattice cells over its bounding box whose centre lies inside, each with the cell's
/// area (m²). The covered area converges to the section's as the spacing falls.
pub fn section_fill(outline: &[Vector], spacing: f64) -> (Vec<Vector>, Vec<f64>) {
    let (lo, hi) = bounding_box(outline);
    let (nx, nz) = (
        (((hi.x - lo.x) / spacing).ceil() as usize).max(1),
        (((hi.y - lo.y) / spacing).ceil() as usize).max(1),
    );
    let (dx, dz) = ((hi.x - lo.x) / nx as f64, (hi.y - lo.y) / nz as f64);
    let (mut pos, mut area) = (Vec::new(), Vec::new());
    for iz in 0..nz {
        for ix in 0..nx {
            let p = Vector::new(lo.x + (ix as f64 + 0.5) * dx, lo.y + (iz as f64 + 0.5) * dz);
            if contains(outline, p) {
                pos.push(p);
                area.push(dx * dz);
            }
        }
    }
    (pos, area)
}

/// Surface particles closing the two end faces of a finite extrusion: the section's
/// [`section_fill`] at y0 (normal −y) and y0 + length (normal +y), each with its cell's
/// area (m²).
pub fn end_particles(
    outline: &[Vector],
    span: Span,
    spacing: f64,
) -> (Vec<DVec3>, Vec<DVec3>, Vec<f64>) {
    let (fill, cell) = section_fill(outline, spacing);
    let (mut pos, mut normal, mut ds) = (Vec::new(), Vec::new(), Vec::new());
    for (y, ny) in [(span.y0, -1.0), (span.y0 + span.length, 1.0)] {
        for (p, a) in fill.iter().zip(&cell) {
            pos.push(lift(*p, y));
            normal.push(DVec3::new(0.0, ny, 0.0));
            ds.push(*a);
        }
    }
    (pos, normal, ds)
}

/// Dummy particles of a finite extrusion over `span`, closed at the ends `closed` says
/// (start y0, end y0 + length): the layers along y within `layers` · dx of a closed end
/// hold the whole section ([`section_fill`]), so that the fluid beyond an end face finds
/// the dummies its kernel needs; the other layers the band of [`dummy_volume`]. Volumes:
/// area times the layer's width (m³).
pub fn closed_dummy_volume(
    outline: &[Vector],
    span: Span,
    dx: f64,
    layers: usize,
    closed: [bool; 2],
) -> (Vec<DVec3>, Vec<f64>) {
    let band = dummy_particles(outline, dx, layers);
    let fill = section_fill(outline, dx);
    let (ys, dy) = span.layers(dx);
    let reach = layers as f64 * dx;
    let (mut pos, mut volume) = (Vec::new(), Vec::new());
    for &y in &ys {
        let near_end =
            closed[0] && y - span.y0 < reach || closed[1] && span.y0 + span.length - y < reach;
        let (p2, a2) = if near_end { &fill } else { &band };
        for (p, a) in p2.iter().zip(a2) {
            pos.push(lift(*p, y));
            volume.push(a * dy);
        }
    }
    (pos, volume)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polygon::signed_area;

    /// A 30° wedge section (apex down at the origin), counter-clockwise.
    fn wedge() -> Vec<Vector> {
        let half = 0.25;
        let top = half * 30f64.to_radians().tan();
        vec![
            Vector::new(0.0, 0.0),
            Vector::new(half, top),
            Vector::new(half, top + 0.1),
            Vector::new(-half, top + 0.1),
            Vector::new(-half, top),
        ]
    }

    fn perimeter(v: &[Vector]) -> f64 {
        (0..v.len())
            .map(|i| (v[(i + 1) % v.len()] - v[i]).length())
            .sum()
    }

    #[test]
    fn the_extruded_surface_is_the_section_times_the_length() {
        let (w, span) = (
            wedge(),
            Span {
                y0: -0.5,
                length: 1.0,
            },
        );
        let (pos, normal, ds) = surface_particles(&w, span, 0.01);
        let area: f64 = ds.iter().sum();
        assert!((area - perimeter(&w) * 1.0).abs() < 1e-12, "{area}");
        assert!(
            normal
                .iter()
                .all(|n| n.y == 0.0 && (n.length() - 1.0).abs() < 1e-12)
        );
        assert!(pos.iter().all(|p| p.y > -0.5 && p.y < 0.5));
        // Each layer is the 2D body's surface: the same particles in (x, z).
        let (p2, _, _) = wall_particles(&w, 0.01);
        assert_eq!(pos.len(), p2.len() * 100);
        assert_eq!((pos[3].x, pos[3].z), (p2[3].x, p2[3].y));
    }

    #[test]
    fn the_extruded_dummies_fill_the_band_times_the_length() {
        let (w, span) = (
            wedge(),
            Span {
                y0: 0.0,
                length: 0.3,
            },
        );
        let dx = 0.01;
        let (_, area2) = dummy_particles(&w, dx, 4);
        let (pos, vol) = dummy_volume(&w, span, dx, 4);
        let band: f64 = area2.iter().sum();
        assert!((vol.iter().sum::<f64>() - band * 0.3).abs() < 1e-12);
        assert!(pos.iter().all(|p| contains(&w, Vector::new(p.x, p.z))));
    }

    #[test]
    fn the_closed_dummies_fill_the_section_near_the_ends() {
        let (w, dx, layers) = (wedge(), 0.01, 3);
        let span = Span {
            y0: 0.0,
            length: 0.2,
        };
        let (pos, vol) = closed_dummy_volume(&w, span, dx, layers, [true, true]);
        let (fill, cell) = section_fill(&w, dx);
        let (_, band) = dummy_particles(&w, dx, layers);
        // 20 layers: 3 at either end hold the whole section, the 14 between the band.
        let full: f64 = cell.iter().sum::<f64>() * dx;
        let ring: f64 = band.iter().sum::<f64>() * dx;
        assert!((vol.iter().sum::<f64>() - (6.0 * full + 14.0 * ring)).abs() < 1e-12);
        assert_eq!(pos.len(), 6 * fill.len() + 14 * band.len());
        assert!(pos.iter().all(|p| p.y > 0.0 && p.y < 0.2));
    }

    #[test]
    fn the_end_faces_cover_the_section() {
        let (w, span) = (
            wedge(),
            Span {
                y0: 0.0,
                length: 1.0,
            },
        );
        let area = signed_area(&w);
        for spacing in [0.01, 0.0025] {
            let (pos, normal, ds) = end_particles(&w, span, spacing);
            let covered: f64 = ds.iter().sum::<f64>() / 2.0;
            // The cells cut by the slanted sides: an error of the order of perimeter × spacing.
            let tol = perimeter(&w) * spacing;
            assert!(
                (covered - area).abs() < tol,
                "{spacing}: {covered} vs {area}"
            );
            let left = normal.iter().filter(|n| n.y < 0.0).count();
            assert_eq!(2 * left, normal.len());
            assert!(pos.iter().all(|p| p.y == 0.0 || p.y == 1.0));
        }
    }
}

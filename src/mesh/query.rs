//! Point queries on a closed mesh: inside or not (the winding number along a vertical ray)
//! and the distance to the surface (the nearest triangle).

use super::TriMesh;
use glam::{DVec2, DVec3};

/// The crossings of the vertical line through `p` = (x, y) with the mesh: the height z of
/// each crossing and +1 where the surface's normal points up there (the line leaves the
/// body going up), −1 where it points down. A line through an edge or a vertex is counted
/// once: the projected edge functions are computed from the edge's two vertices in one
/// fixed order, and a point on an edge belongs to the triangle on one fixed side of it
/// (the rasteriser's tie rule), so neighbouring triangles never both or neither claim it.
pub fn column_crossings(mesh: &TriMesh, p: DVec2) -> Vec<(f64, i32)> {
    let mut out = Vec::new();
    for t in 0..mesh.triangles.len() {
        let idx = mesh.triangles[t];
        let [a, b, c] = mesh.corners(t);
        let orient = cross2(b.truncate() - a.truncate(), c.truncate() - a.truncate());
        if orient == 0.0 {
            continue; // a vertical triangle: the line runs along it
        }
        let s = orient.signum();
        // Inside on the left of each edge when the projection runs counter-clockwise.
        let covered = (0..3).all(|e| {
            let (i, j) = (idx[e], idx[(e + 1) % 3]);
            let f = s * edge_function(mesh, i, j, p);
            f > 0.0 || f == 0.0 && owns(mesh, i, j, s)
        });
        if covered {
            // z of the triangle's plane at p.
            let n = (b - a).cross(c - a);
            let z = a.z - (n.x * (p.x - a.x) + n.y * (p.y - a.y)) / n.z;
            out.push((z, if n.z > 0.0 { 1 } else { -1 }));
        }
    }
    out
}

/// The 2D cross product.
#[inline]
fn cross2(u: DVec2, v: DVec2) -> f64 {
    u.x * v.y - u.y * v.x
}

/// The edge function of the projected edge i → j at p, computed from the lower-indexed
/// vertex so that the edge j → i gives exactly its negative.
#[inline]
fn edge_function(mesh: &TriMesh, i: usize, j: usize, p: DVec2) -> f64 {
    let (u, v, sign) = if i < j { (i, j, 1.0) } else { (j, i, -1.0) };
    let (u, v) = (mesh.vertices[u].truncate(), mesh.vertices[v].truncate());
    sign * cross2(v - u, p - u)
}

/// Whether a point on the projected edge i → j belongs to this triangle (orientation
/// `s`): exactly one of the two directions of an edge owns it.
#[inline]
fn owns(mesh: &TriMesh, i: usize, j: usize, s: f64) -> bool {
    let d = (mesh.vertices[j] - mesh.vertices[i]).truncate() * s;
    d.y > 0.0 || d.y == 0.0 && d.x < 0.0
}

impl TriMesh {
    /// True if `x` is inside the body: the crossings above it sum to a non-zero winding.
    pub fn contains(&self, x: DVec3) -> bool {
        let (lo, hi) = self.bounds();
        if x.cmplt(lo).any() || x.cmpgt(hi).any() {
            return false;
        }
        winding_above(&column_crossings(self, x.truncate()), x.z) != 0
    }

    /// Distance from `x` to the surface (m).
    pub fn distance(&self, x: DVec3) -> f64 {
        (self
            .closest_where(x, |_| true)
            .expect("a mesh has triangles")
            - x)
            .length()
    }

    /// The point of the surface nearest to `x` among those `accept` takes: the nearest
    /// point of each triangle, skipping those whose bounding box is farther than the
    /// nearest so far; none if `accept` takes no triangle's.
    pub fn closest_where(&self, x: DVec3, accept: impl Fn(DVec3) -> bool) -> Option<DVec3> {
        let (mut best, mut point) = (f64::INFINITY, None);
        for t in 0..self.triangles.len() {
            let [a, b, c] = self.corners(t);
            let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
            let gap = (lo - x).max(x - hi).max(DVec3::ZERO);
            if gap.length_squared() >= best * best {
                continue;
            }
            let q = closest_on_triangle(x, a, b, c);
            let r = (q - x).length();
            if r < best && accept(q) {
                (best, point) = (r, Some(q));
            }
        }
        point
    }
}

/// The winding number of the body at height z from the sorted or unsorted crossings of
/// its column: the sum of the signs of those above z.
pub fn winding_above(crossings: &[(f64, i32)], z: f64) -> i32 {
    crossings
        .iter()
        .filter(|(zc, _)| *zc > z)
        .map(|(_, s)| s)
        .sum()
}

/// The point of triangle (a, b, c) nearest to p (Ericson, Real-Time Collision Detection,
/// §5.1.5: the Voronoi regions of the vertices, edges and face).
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

#[cfg(test)]
mod tests {
    use super::super::tests::box_stl;
    use super::*;

    fn unit_box() -> TriMesh {
        TriMesh::from_stl(&box_stl(DVec3::ZERO, DVec3::ONE, true), 1.0).unwrap()
    }

    #[test]
    fn a_column_through_an_edge_or_a_vertex_crosses_the_surface_twice() {
        let m = unit_box();
        // Through the middle, and twice along the top and bottom faces' diagonals (the edge
        // their two triangles share).
        for p in [
            DVec2::new(0.3, 0.6),
            DVec2::new(0.5, 0.5),
            DVec2::new(0.25, 0.25),
        ] {
            let c = column_crossings(&m, p);
            assert_eq!(c.len(), 2, "{p}: {c:?}");
            assert_eq!(c.iter().map(|x| x.1).sum::<i32>(), 0);
        }
        assert!(column_crossings(&m, DVec2::new(1.5, 0.5)).is_empty());
    }

    #[test]
    fn inside_and_distance_agree_with_the_box() {
        let m = unit_box();
        let cases = [
            (DVec3::new(0.5, 0.5, 0.5), true, 0.5),
            (DVec3::new(0.1, 0.5, 0.5), true, 0.1),
            (DVec3::new(0.5, 0.5, 1.2), false, 0.2),
            (DVec3::new(1.3, 1.4, 0.5), false, 0.5),
            (
                DVec3::new(1.3, 1.4, 1.0 + 1.2),
                false,
                (0.09f64 + 0.16 + 1.44).sqrt(),
            ),
        ];
        for (x, inside, d) in cases {
            assert_eq!(m.contains(x), inside, "{x}");
            assert!((m.distance(x) - d).abs() < 1e-12, "{x}: {}", m.distance(x));
        }
        // The nearest surface point of an inside point is on its nearest face.
        let q = m
            .closest_where(DVec3::new(0.1, 0.4, 0.5), |_| true)
            .unwrap();
        assert!((q - DVec3::new(0.0, 0.4, 0.5)).length() < 1e-12, "{q}");
    }

    #[test]
    fn the_cone_contains_what_lies_inside_its_surface() {
        let m = TriMesh::read("cone-45.stl", 1.0).unwrap();
        // On the axis above the tip, beside the cone below its surface, and in the cylinder.
        assert!(m.contains(DVec3::new(0.0, 0.0, 0.001)));
        assert!(!m.contains(DVec3::new(0.0, 0.0, -0.001)));
        assert!(m.contains(DVec3::new(0.01, 0.0, 0.012)));
        assert!(!m.contains(DVec3::new(0.01, 0.0, 0.008)));
        assert!(m.contains(DVec3::new(0.0, -0.02, 0.06)));
        // The distance from a point below the tip along the axis is the drop to the tip.
        assert!((m.distance(DVec3::new(0.0, 0.0, -0.01)) - 0.01).abs() < 1e-9);
        // Beside a 45° flank the distance is the height difference over √2.
        let d = m.distance(DVec3::new(0.0, 0.0, 0.01));
        assert!(d > 0.006 && d < 0.0071, "{d}");
    }
}

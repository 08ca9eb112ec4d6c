//! Polygon geometry of 2D bodies (method.md §6): the signed area, the inside test, the
//! distance to the outline, the inset outline, and the surface and dummy particles cut from
//! an outline.

use crate::dim::Vector;

/// Signed area of a closed polygon (m²; positive when counter-clockwise).
pub fn signed_area(v: &[Vector]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        * 0.5
}

/// True if `x` is inside the closed polygon `v` (even–odd rule).
pub fn contains(v: &[Vector], x: Vector) -> bool {
    let n = v.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (v[i], v[(i + 1) % n]);
        if (a.y > x.y) != (b.y > x.y) {
            let xc = a.x + (x.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if x.x < xc {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `x` to the outline of the closed polygon `v` (m).
pub fn distance_to_outline(v: &[Vector], x: Vector) -> f64 {
    (x - closest_on_outline(v, x)).length()
}

/// The point of the outline of the closed polygon `v` nearest to `x`.
pub fn closest_on_outline(v: &[Vector], x: Vector) -> Vector {
    closest_on_outline_where(v, x, |_| true).expect("a polygon has edges")
}

/// The point of the outline of the closed polygon `v` nearest to `x` among those `accept`
/// takes: the foot of `x` on each edge (clamped to the edge), the nearest accepted; none if
/// no foot is.
pub fn closest_on_outline_where(
    v: &[Vector],
    x: Vector,
    accept: impl Fn(Vector) -> bool,
) -> Option<Vector> {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            let d = b - a;
            let t = ((x - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
            a + d * t
        })
        .filter(|&q| accept(q))
        .map(|q| ((x - q).length(), q))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, q)| q)
}

/// The counter-clockwise outline `v` moved `d` inwards: each edge shifted along its inward
/// normal, neighbouring shifted edges intersected (their common point shifted along the
/// vertex normal where two edges are parallel).
pub fn inset_outline(v: &[Vector], d: f64) -> Vec<Vector> {
    let n = v.len();
    let inward = |i: usize| {
        let t = (v[(i + 1) % n] - v[i]).normalize_or_zero();
        Vector::new(-t.y, t.x)
    };
    (0..n)
        .map(|i| {
            let (ip, ic) = ((i + n - 1) % n, i);
            let (na, nb) = (inward(ip), inward(ic));
            // Point p with p·na = v_i·na + d and p·nb = v_i·nb + d.
            let det = na.x * nb.y - na.y * nb.x;
            if det.abs() < 1e-9 {
                v[i] + na * d
            } else {
                let (ra, rb) = (v[i].dot(na) + d, v[i].dot(nb) + d);
                Vector::new((ra * nb.y - rb * na.y) / det, (na.x * rb - nb.x * ra) / det)
            }
        })
        .collect()
}

/// Wall particles of a counter-clockwise outline: each edge cut into a whole number of
/// intervals close to `spacing`, one particle at the middle of each interval with the
/// edge's outward normal and the interval's length as its surface element dS (m per metre).
pub fn wall_particles(v: &[Vector], spacing: f64) -> (Vec<Vector>, Vec<Vector>, Vec<f64>) {
    let (mut pos, mut normal, mut ds) = (Vec::new(), Vec::new(), Vec::new());
    let n = v.len();
    for i in 0..n {
        let (a, b) = (v[i], v[(i + 1) % n]);
        let d = b - a;
        let len = d.length();
        if len == 0.0 {
            continue;
        }
        let k = ((len / spacing).round() as usize).max(1);
        let t = d / len;
        // Counter-clockwise outline: the outside is on the right of the direction of travel.
        let nrm = Vector::new(t.y, -t.x);
        for j in 0..k {
            pos.push(a + d * ((j as f64 + 0.5) / k as f64));
            normal.push(nrm);
            ds.push(len / k as f64);
        }
    }
    (pos, normal, ds)
}

/// Dummy particles of a counter-clockwise convex-cornered outline, relative to its
/// reference point: `layers` rows on the outlines moved (k + ½) dx inwards, k = 0 … layers
/// − 1, each cut as [`wall_particles`] cuts the surface, with area dS · dx. A row stops the
/// filling where the inset outline no longer keeps every edge's direction (the body is
/// thinner than the rows). Returns positions and areas.
pub fn dummy_particles(v: &[Vector], dx: f64, layers: usize) -> (Vec<Vector>, Vec<f64>) {
    let (mut pos, mut area) = (Vec::new(), Vec::new());
    let n = v.len();
    for k in 0..layers {
        let inset = inset_outline(v, (k as f64 + 0.5) * dx);
        let keeps_shape = (0..n).all(|i| {
            let (a, b) = (v[(i + 1) % n] - v[i], inset[(i + 1) % n] - inset[i]);
            a.dot(b) > 0.0
        }) && signed_area(&inset) > 0.0;
        if !keeps_shape {
            break;
        }
        let (p, _, ds) = wall_particles(&inset, dx);
        pos.extend(p);
        area.extend(ds.iter().map(|d| d * dx));
    }
    (pos, area)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inset_square_shrinks_by_the_offset() {
        let sq = [
            Vector::new(0.0, 0.0),
            Vector::new(1.0, 0.0),
            Vector::new(1.0, 1.0),
            Vector::new(0.0, 1.0),
        ];
        let v = inset_outline(&sq, 0.1);
        for (a, b) in v.iter().zip([
            Vector::new(0.1, 0.1),
            Vector::new(0.9, 0.1),
            Vector::new(0.9, 0.9),
            Vector::new(0.1, 0.9),
        ]) {
            assert!((*a - b).length() < 1e-12, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn the_nearest_outline_point_is_the_foot_on_the_nearest_edge() {
        let tri = [
            Vector::new(0.0, 0.0),
            Vector::new(2.0, 0.0),
            Vector::new(0.0, 2.0),
        ];
        for (x, q) in [
            (Vector::new(0.5, 0.1), Vector::new(0.5, 0.0)),
            (Vector::new(0.1, 0.7), Vector::new(0.0, 0.7)),
            (Vector::new(0.9, 0.9), Vector::new(1.0, 1.0)),
            (Vector::new(3.0, -1.0), Vector::new(2.0, 0.0)),
        ] {
            let c = closest_on_outline(&tri, x);
            assert!((c - q).length() < 1e-12, "{x:?}: {c:?} vs {q:?}");
            assert_eq!(distance_to_outline(&tri, x), (x - c).length());
        }
    }

    #[test]
    fn dummy_rows_fill_the_band_inside_the_surface() {
        let sq = [
            Vector::new(0.0, 0.0),
            Vector::new(1.0, 0.0),
            Vector::new(1.0, 1.0),
            Vector::new(0.0, 1.0),
        ];
        let (pos, area) = dummy_particles(&sq, 0.1, 3);
        // Rows at 0.05, 0.15, 0.25 inside: 4 × (9 + 7 + 5) particles; their areas add up
        // to the band 1 − 0.4².
        assert_eq!(pos.len(), 84);
        assert!((area.iter().sum::<f64>() - 0.84).abs() < 1e-12);
        for p in &pos {
            let d = distance_to_outline(&sq, *p);
            assert!(
                contains(&sq, *p) && d > 0.04 && d < 0.26,
                "{p:?} at depth {d}"
            );
        }
        // A body thinner than the rows stops filling where the inset collapses.
        let (pos, _) = dummy_particles(&sq, 0.1, 8);
        assert_eq!(pos.len(), 4 * (9 + 7 + 5 + 3 + 1));
    }

    #[test]
    fn distance_and_containment() {
        let sq = [
            Vector::new(0.0, 0.0),
            Vector::new(1.0, 0.0),
            Vector::new(1.0, 1.0),
            Vector::new(0.0, 1.0),
        ];
        assert!(contains(&sq, Vector::new(0.5, 0.5)));
        assert!(!contains(&sq, Vector::new(1.5, 0.5)));
        assert!((distance_to_outline(&sq, Vector::new(0.5, 0.2)) - 0.2).abs() < 1e-12);
        assert!((distance_to_outline(&sq, Vector::new(2.0, 0.5)) - 1.0).abs() < 1e-12);
    }
}

//! The particles of a mesh body: surface particles on its triangles, each with its share of
//! the area and the triangle's normal (the method.md §6 wall particles), and dummy particles
//! in rows under the surface to the kernel's depth (the method.md §4 dummies).

use super::TriMesh;
use glam::DVec3;
use rayon::prelude::*;

impl TriMesh {
    /// Surface particles at about `spacing` (m): on each triangle the centres of a lattice
    /// of cells of about `spacing` along its longest edge and across it that lie inside the
    /// triangle (its centroid if none does), sharing the triangle's area equally, with its
    /// outward normal. Returns positions (m), normals and surface elements (m²), which sum
    /// to the mesh's area exactly.
    pub fn surface_particles(&self, spacing: f64) -> (Vec<DVec3>, Vec<DVec3>, Vec<f64>) {
        let (mut pos, mut normal, mut ds) = (Vec::new(), Vec::new(), Vec::new());
        for t in 0..self.triangles.len() {
            let points = triangle_lattice(self.corners(t), spacing);
            let share = self.triangle_area(t) / points.len() as f64;
            let n = self.normal(t);
            for p in points {
                pos.push(p);
                normal.push(n);
                ds.push(share);
            }
        }
        (pos, normal, ds)
    }

    /// Dummy particles in `layers` rows under the surface, as the plane's
    /// [`crate::polygon::dummy_particles`]: the mesh moved (k + ½) dx inwards, k = 0 …
    /// layers − 1 (each vertex along its mitre, [`TriMesh::mitres`]), each moved triangle
    /// sampled as the surface is ([`TriMesh::surface_particles`]) with volume dS · dx. A
    /// moved triangle that turned over (the body is thinner than the rows there) and any
    /// point that left the body are dropped. Returns positions (m) and volumes (m³).
    pub fn dummy_layers(&self, dx: f64, layers: usize) -> (Vec<DVec3>, Vec<f64>) {
        let mitres = self.mitres();
        let mut out: Vec<(DVec3, f64)> = Vec::new();
        for k in 0..layers {
            let depth = (k as f64 + 0.5) * dx;
            let moved: Vec<DVec3> = self
                .vertices
                .iter()
                .zip(&mitres)
                .map(|(v, m)| *v - *m * depth)
                .collect();
            out.par_extend(
                (0..self.triangles.len())
                    .into_par_iter()
                    .flat_map_iter(|t| {
                        let [a, b, c] = self.triangles[t].map(|i| moved[i]);
                        let area = (b - a).cross(c - a);
                        let keeps = area.dot(self.area_vector(t)) > 0.0;
                        let points = if keeps {
                            triangle_lattice([a, b, c], dx)
                        } else {
                            Vec::new()
                        };
                        let volume = 0.5 * area.length() / points.len().max(1) as f64 * dx;
                        points
                            .into_iter()
                            .filter(|p| self.contains(*p))
                            .map(move |p| (p, volume))
                    }),
            );
        }
        out.into_iter().unzip()
    }

    /// The mitre of each vertex: the direction m with m · n = 1 for the unit normal n of
    /// every triangle at the vertex (where the planes meet in one point; the least-squares
    /// m where more than three planes do not, as at a cone's apex), so that the vertex
    /// moved by −d m lies d under each of its faces.
    pub fn mitres(&self) -> Vec<DVec3> {
        let mut m = vec![glam::DMat3::ZERO; self.vertices.len()];
        let mut b = vec![DVec3::ZERO; self.vertices.len()];
        for t in 0..self.triangles.len() {
            let n = self.normal(t);
            let nn = glam::DMat3::from_cols(n * n.x, n * n.y, n * n.z);
            for i in self.triangles[t] {
                m[i] += nn;
                b[i] += n;
            }
        }
        m.iter()
            .zip(&b)
            .map(|(m, b)| {
                // Regularised: where the faces span fewer than three directions, the
                // smallest m in their span.
                let trace = m.x_axis.x + m.y_axis.y + m.z_axis.z;
                let eps = 1e-9 * trace;
                (*m + glam::DMat3::from_diagonal(DVec3::splat(eps))).inverse() * *b
            })
            .collect()
    }
}

/// The lattice points of triangle `corners` at about `spacing`: cells along its longest
/// edge and across it whose centre lies inside; the centroid if none does.
fn triangle_lattice(corners: [DVec3; 3], spacing: f64) -> Vec<DVec3> {
    let longest = (0..3)
        .max_by(|&a, &b| {
            let len = |e: usize| (corners[(e + 1) % 3] - corners[e]).length_squared();
            len(a).total_cmp(&len(b))
        })
        .expect("three edges");
    let p0 = corners[longest];
    let p1 = corners[(longest + 1) % 3];
    let p2 = corners[(longest + 2) % 3];
    let length = (p1 - p0).length();
    let u = (p1 - p0) / length;
    let across = (p2 - p0) - u * (p2 - p0).dot(u);
    let height = across.length();
    let v = across / height;
    // The apex's foot lies on the longest edge, at s2 from p0.
    let s2 = (p2 - p0).dot(u);
    let (nu, nv) = (
        ((length / spacing).ceil() as usize).max(1),
        ((height / spacing).ceil() as usize).max(1),
    );
    let (du, dv) = (length / nu as f64, height / nv as f64);
    let mut out = Vec::new();
    for i in 0..nu {
        let s = (i as f64 + 0.5) * du;
        for j in 0..nv {
            let t = (j as f64 + 0.5) * dv;
            if t * s2 <= height * s && t * (length - s2) <= height * (length - s) {
                out.push(p0 + u * s + v * t);
            }
        }
    }
    if out.is_empty() {
        out.push((p0 + p1 + p2) / 3.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::box_stl;
    use super::*;

    #[test]
    fn the_surface_particles_cover_the_box_at_the_spacing() {
        let m =
            TriMesh::from_stl(&box_stl(DVec3::ZERO, DVec3::new(0.2, 0.1, 0.1), true), 1.0).unwrap();
        let dx = 0.01;
        let (pos, normal, ds) = m.surface_particles(dx);
        let area: f64 = ds.iter().sum();
        assert!((area - m.area()).abs() < 1e-14, "{area}");
        // Every particle on a face, with that face's normal; about one per dx² of area
        // (the two triangles of a face each hold a lattice of their own).
        for (p, n) in pos.iter().zip(&normal) {
            let on = |a: usize| {
                let hi = [0.2, 0.1, 0.1][a];
                // The STL holds f32 coordinates.
                (p[a].abs() < 1e-7 && n[a] == -1.0) || ((p[a] - hi).abs() < 1e-7 && n[a] == 1.0)
            };
            assert!((0..3).any(on), "{p} {n}");
        }
        let per_cell = pos.len() as f64 * dx * dx / m.area();
        assert!(per_cell > 0.8 && per_cell < 1.2, "{per_cell}");
    }

    #[test]
    fn the_dummy_rows_fill_the_box_to_the_depth() {
        let (lo, hi) = (DVec3::new(-0.1, -0.05, 0.0), DVec3::new(0.1, 0.05, 0.08));
        let m = TriMesh::from_stl(&box_stl(lo, hi, true), 1.0).unwrap();
        // A box's corner moves along (1, 1, 1): d under each of its three faces.
        let corner = m
            .vertices
            .iter()
            .position(|v| (*v - lo).length() < 1e-6)
            .unwrap();
        assert!((m.mitres()[corner] - DVec3::new(-1.0, -1.0, -1.0)).length() < 1e-6);
        let (dx, layers) = (0.01, 3);
        let (pos, vol) = m.dummy_layers(dx, layers);
        // Each row holds the area of the box shrunk by its depth, times dx.
        let rows: f64 = (0..layers)
            .map(|k| {
                let e = hi - lo - DVec3::splat(2.0 * (k as f64 + 0.5) * dx);
                2.0 * (e.x * e.y + e.y * e.z + e.x * e.z) * dx
            })
            .sum();
        let total: f64 = vol.iter().sum();
        assert!((total - rows).abs() < 1e-6 * rows, "{total} vs {rows}");
        // Every dummy inside, in a row (k + ½) dx under the nearest face.
        for x in &pos {
            let d = m.distance(*x) / dx - 0.5;
            assert!(
                m.contains(*x) && (d - d.round()).abs() < 1e-5 && d < 2.5,
                "{x}: {d}"
            );
        }
    }
}

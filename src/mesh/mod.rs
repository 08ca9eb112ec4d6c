//! A closed triangle mesh read from STL (issue 27): the surface of a 3D body that is not an
//! extruded section (a cone, a bow, a hull). Read with the `stl_io` crate (ASCII or
//! binary), checked to be closed and consistently oriented, turned outward, scaled to
//! metres. [`query`] answers inside/distance; [`sampling`] makes the body's surface and
//! dummy particles (docs/dimensions.md, "Mesh bodies").

use glam::DVec3;

pub mod query;
pub mod sampling;

/// The meshes that ship with the built-in cases (`cases/meshes/`), by file name.
const BUILT_IN: &[(&str, &[u8])] = &[(
    "cone-45.stl",
    include_bytes!("../../cases/meshes/cone-45.stl"),
)];

/// A closed, outward-oriented triangle mesh (m), relative to the body's reference point.
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    /// Vertex positions (m).
    pub vertices: Vec<DVec3>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[usize; 3]>,
    /// The smallest box holding the vertices (m), kept for the point queries.
    lo: DVec3,
    hi: DVec3,
}

impl TriMesh {
    /// Reads `name` (a file, else one of the built-in meshes) and scales it by `scale`
    /// (the file's unit in metres). The error says what is wrong with the file.
    pub fn read(name: &str, scale: f64) -> Result<Self, String> {
        let bytes = match std::fs::read(name) {
            Ok(b) => b,
            Err(e) => match BUILT_IN.iter().find(|(n, _)| *n == name) {
                Some((_, b)) => b.to_vec(),
                None => {
                    let names: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
                    return Err(format!(
                        "cannot read it ({e}); not a built-in mesh either ({})",
                        names.join(", ")
                    ));
                }
            },
        };
        Self::from_stl(&bytes, scale)
    }

    /// The mesh of STL `bytes` scaled by `scale`: closed (every edge shared by two
    /// triangles in opposite directions, no zero-area triangle, the check of `stl_io`),
    /// enclosing a volume, and turned so that its normals point outward.
    pub fn from_stl(bytes: &[u8], scale: f64) -> Result<Self, String> {
        let mut cursor = std::io::Cursor::new(bytes);
        let stl = stl_io::read_stl(&mut cursor).map_err(|e| format!("not an STL file: {e}"))?;
        stl.validate()
            .map_err(|e| format!("not a closed, consistently oriented surface: {e}"))?;
        let vertices: Vec<DVec3> = stl
            .vertices
            .iter()
            .map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64) * scale)
            .collect();
        let triangles = stl.faces.iter().map(|f| f.vertices).collect();
        let (lo, hi) = box_of(&vertices);
        let mut mesh = Self {
            vertices,
            triangles,
            lo,
            hi,
        };
        let volume = mesh.volume();
        if !(volume.is_finite() && volume.abs() > 0.0) {
            return Err(format!("encloses no volume ({volume:e} m³)"));
        }
        if volume < 0.0 {
            for t in &mut mesh.triangles {
                t.swap(1, 2);
            }
        }
        Ok(mesh)
    }

    /// The corners of triangle `t` (m).
    #[inline]
    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a], self.vertices[b], self.vertices[c]]
    }

    /// Twice the area times the outward unit normal of triangle `t` (m²).
    #[inline]
    fn area_vector(&self, t: usize) -> DVec3 {
        let [a, b, c] = self.corners(t);
        (b - a).cross(c - a)
    }

    /// Outward unit normal of triangle `t`.
    pub fn normal(&self, t: usize) -> DVec3 {
        self.area_vector(t).normalize()
    }

    /// Area of triangle `t` (m²).
    pub fn triangle_area(&self, t: usize) -> f64 {
        0.5 * self.area_vector(t).length()
    }

    /// Surface area (m²).
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| self.triangle_area(t))
            .sum()
    }

    /// Enclosed volume (m³) by the divergence theorem: Σ a · (b × c) / 6, positive for
    /// outward normals.
    pub fn volume(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                a.dot(b.cross(c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// The smallest box holding the vertices (m).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        (self.lo, self.hi)
    }

    /// The largest distance of a vertex from the plane y = 0 to one side against the
    /// other, relative to the mesh's size: 0 for a mesh symmetric about that plane's
    /// bounding box (a necessary condition for the symmetry plane of `body.y = 0`).
    pub fn y_asymmetry(&self) -> f64 {
        let (lo, hi) = self.bounds();
        (hi.y + lo.y).abs() / (hi - lo).max_element()
    }
}

/// The smallest box holding `points`.
fn box_of(points: &[DVec3]) -> (DVec3, DVec3) {
    points.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), v| (lo.min(*v), hi.max(*v)),
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// An ASCII STL of the axis-aligned box [lo, hi], twelve triangles, in the orientation
    /// `outward` says.
    pub fn box_stl(lo: DVec3, hi: DVec3, outward: bool) -> Vec<u8> {
        let c = |i: usize| {
            DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        };
        // Each face's corners counter-clockwise seen from outside.
        let faces = [
            [0, 2, 3, 1], // z = lo
            [4, 5, 7, 6], // z = hi
            [0, 1, 5, 4], // y = lo
            [2, 6, 7, 3], // y = hi
            [0, 4, 6, 2], // x = lo
            [1, 3, 7, 5], // x = hi
        ];
        let mut s = String::from("solid box\n");
        for f in faces {
            for tri in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
                let tri = if outward {
                    tri
                } else {
                    [tri[0], tri[2], tri[1]]
                };
                s += "facet normal 0 0 0\nouter loop\n";
                for i in tri {
                    let p = c(i);
                    s += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
                }
                s += "endloop\nendfacet\n";
            }
        }
        s += "endsolid box\n";
        s.into_bytes()
    }

    #[test]
    fn a_box_has_its_area_and_volume_either_way_round() {
        let (lo, hi) = (DVec3::new(-0.5, -1.0, 0.0), DVec3::new(0.5, 1.0, 0.25));
        for outward in [true, false] {
            let m = TriMesh::from_stl(&box_stl(lo, hi, outward), 1.0).unwrap();
            assert!((m.volume() - 0.5).abs() < 1e-12, "{}", m.volume());
            assert!((m.area() - 2.0 * (2.0 + 0.25 + 0.5)).abs() < 1e-12);
            assert!(m.normal(0).z < 0.0 && (m.normal(0).length() - 1.0).abs() < 1e-12);
            assert_eq!(m.y_asymmetry(), 0.0);
        }
        let mm = TriMesh::from_stl(&box_stl(lo * 1e3, hi * 1e3, true), 1e-3).unwrap();
        assert!((mm.volume() - 0.5).abs() < 1e-9);
    }

    #[test]
    fn an_open_surface_or_garbage_is_refused_with_the_reason() {
        let text = String::from_utf8(box_stl(DVec3::ZERO, DVec3::ONE, true)).unwrap();
        // Drop the last facet: one face half open.
        let cut = text.rfind("facet normal").unwrap();
        let open = format!("{}endsolid box\n", &text[..cut]);
        let e = TriMesh::from_stl(open.as_bytes(), 1.0).unwrap_err();
        assert!(e.contains("not a closed"), "{e}");
        let e = TriMesh::from_stl(b"hello", 1.0).unwrap_err();
        assert!(e.contains("not an STL"), "{e}");
        let e = TriMesh::read("/no/such/file.stl", 1.0).unwrap_err();
        assert!(e.contains("cone-45.stl"), "{e}");
    }

    #[test]
    fn the_built_in_cone_is_closed_and_has_its_volume() {
        let m = TriMesh::read("cone-45.stl", 1.0).unwrap();
        let (lo, hi) = m.bounds();
        assert!(m.y_asymmetry() < 1e-6, "{lo} {hi}");
        // A 45° cone of radius R = 0.026 m (height R) under a cylinder of the same radius:
        // the polygon of `segments` sides inscribed in the circle.
        let (r, tip) = (0.026, lo.z);
        assert!(tip.abs() < 1e-7);
        let height = hi.z - r;
        let n = (m.triangles.len() / 4) as f64;
        let poly = 0.5 * n * r * r * (std::f64::consts::TAU / n).sin();
        let exact = poly * (r / 3.0 + height);
        assert!((m.volume() - exact).abs() < 1e-6 * exact, "{}", m.volume());
    }
}

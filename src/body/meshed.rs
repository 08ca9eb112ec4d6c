//! A 3D body from a closed triangle mesh (`body.shape = "mesh"`, [`crate::mesh`]): its
//! surface particles on the triangles, its dummies in rows under the surface to the
//! kernel's depth; on the symmetry plane y = 0 the half at y ≥ 0, as an extruded body's
//! ([`super::extruded`]).

use super::{Geometry, dummy_layers};
use crate::case::{BodySpec, Case};
use crate::mesh::TriMesh;
use crate::space::D3;
use glam::DVec3;
use std::sync::Arc;

/// The geometry of a validated mesh body relative to its reference point (the mesh's
/// origin).
pub(super) fn geometry(case: &Case, spec: &BodySpec) -> Geometry<D3> {
    let name = spec
        .mesh
        .as_deref()
        .expect("validated: a mesh body names its mesh");
    let mesh = TriMesh::read(name, spec.mesh_scale).expect("validated: the mesh reads");
    let dx = case.numerics.dx;
    let (mut pos, mut normal, mut ds) = mesh.surface_particles(dx);
    let (mut dummies, mut volume) = mesh.dummy_layers(dx, dummy_layers(case));
    let symmetric = spec.on_symmetry_plane();
    if symmetric {
        // The half at y ≥ 0; a surface particle on the plane counts half (its other half
        // is the mirror body's).
        let mut k = 0;
        while k < pos.len() {
            if pos[k].y < 0.0 {
                pos.swap_remove(k);
                normal.swap_remove(k);
                ds.swap_remove(k);
            } else {
                if pos[k].y == 0.0 {
                    ds[k] *= 0.5;
                }
                k += 1;
            }
        }
        // The dummies at y > 0 and mirror copies of those within the kernel support of
        // the plane, as for an extruded body.
        let (half, vol): (Vec<DVec3>, Vec<f64>) = dummies
            .iter()
            .zip(&volume)
            .filter(|(x, _)| x.y > 0.0)
            .map(|(x, v)| (*x, *v))
            .unzip();
        (dummies, volume) = (half, vol);
        super::extruded::mirror_copies(case, &mut dummies, &mut volume);
    }
    let (lo, hi) = mesh.bounds();
    Geometry {
        outline: mesh.vertices.clone(),
        section: Vec::new(),
        half_length: lo.y.abs().max(hi.y.abs()),
        mesh: Some(Arc::new(mesh)),
        wall: (pos, normal, ds),
        dummies: (dummies, volume),
        repulsive: Vec::new(),
        symmetric,
    }
}

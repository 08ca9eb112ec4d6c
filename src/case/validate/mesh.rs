//! Checks of a mesh body (`body.shape = "mesh"`, 3D): the STL file reads as a closed
//! surface, the body starts inside the tank, and a body on the symmetry plane is symmetric.

use super::Checker;
use super::dimension::check_symmetry_plane;
use crate::case::body_spec::{BodyMotion, BodySpec};
use crate::case::schema::Case;
use crate::mesh::TriMesh;
use glam::DVec3;

/// The mesh of `body.mesh`, read and placed.
pub(super) fn check_mesh(c: &mut Checker, case: &Case, b: &BodySpec) {
    if let Some(length) = b.length {
        c.err(
            "body.length",
            length,
            "is not used with body.shape = \"mesh\": the mesh has its own length",
        );
    }
    let Some(name) = &b.mesh else {
        return; // reported with the shape
    };
    if !(b.mesh_scale.is_finite() && b.mesh_scale > 0.0) {
        return;
    }
    let mesh = match TriMesh::read(name, b.mesh_scale) {
        Ok(m) => m,
        Err(e) => {
            c.err("body.mesh", format!("{name:?}"), e);
            return;
        }
    };
    let (lo, hi) = mesh.bounds();
    let dx = case.numerics.dx;
    let smallest = (hi - lo).min_element();
    if smallest < 10.0 * dx {
        c.warn(
            "body.mesh",
            format!("smallest extent {smallest:.4e} m"),
            format!("is under 10 particle spacings (dx = {dx} m): the body is barely resolved"),
        );
    }
    let tank = DVec3::new(
        case.tank.length,
        case.tank.width.unwrap_or(f64::NAN),
        case.tank.height,
    );
    let zs = b.free_surface.unwrap_or_else(|| case.fluid_height());
    let pos = DVec3::new(
        b.x.unwrap_or(0.5 * tank.x),
        b.y.unwrap_or(0.5 * tank.y),
        zs + b.keel_height,
    );
    if b.motion == BodyMotion::Free && pos.z + lo.z < zs - dx {
        c.warn(
            "body.keel_height",
            b.keel_height,
            "puts a free body into the fluid at the start: the fluid it covers is removed and the body starts out of equilibrium",
        );
    }
    let (lo_w, hi_w) = (pos + lo, pos + hi);
    if b.on_symmetry_plane() {
        let asym = mesh.y_asymmetry();
        if asym > 1e-6 {
            c.err(
                "body.mesh",
                format!("{name:?}"),
                format!(
                    "must be symmetric about its plane y = 0 to sit on the symmetry plane (body.y = 0): its y-extent is off by {asym:.2e} of its size"
                ),
            );
        }
        check_symmetry_plane(c, case, ("body.mesh", hi.y), hi.y);
    }
    let low_y = if b.on_symmetry_plane() { 0.0 } else { lo_w.y };
    if lo_w.x < 0.0 || low_y < 0.0 || lo_w.z < 0.0 || hi_w.cmpgt(tank).any() {
        c.err(
            "body",
            format!("mesh spanning {lo_w:.4} to {hi_w:.4} m"),
            format!(
                "must start inside the tank [0, {}] × [0, {}] × [0, {}] m: move body.x / body.y / body.keel_height or enlarge the tank",
                tank.x, tank.y, tank.z
            ),
        );
    }
}

//! A 3D body: a 2D section (the plane's wedge or polygon, method.md §6) extruded along y
//! across the whole periodic width of the tank ([`crate::extrusion`]), so that every slice
//! of it is the 2D body: the 2D ↔ 3D check of the body force rests on this. Bodies with end
//! faces, boxes and meshes are the next step (docs/dimensions.md).

use super::{Body, Geometry, dummy_layers};
use crate::case::geometry::body_outline;
use crate::case::{BodySpec, Case};
use crate::dim::Vector;
use crate::extrusion::{Span, dummy_volume, surface_particles};
use crate::polygon::{contains, distance_to_outline};
use crate::space::D3;
use glam::DVec3;

impl Body<D3> {
    /// The body of a validated 3D case whose `[body]` section spans the tank's periodic
    /// width: the section's surface and dummy particles in layers along y, and the dummies
    /// within the kernel support of either end copied across the period, so that fluid
    /// near y = 0 sees those near y = width as its own neighbours (each fluid–dummy pair
    /// is met once, through the nearer copy).
    pub fn spanning(case: &Case, spec: &BodySpec) -> Self {
        let dx = case.numerics.dx;
        let width = case.tank.width.expect("a 3D case has a width");
        let section = body_outline(spec);
        let span = Span {
            y0: -0.5 * width,
            length: width,
        };
        let wall = surface_particles(&section, span, dx);
        let dummies = if spec.boundary.has_dummies() {
            let (mut pos, mut volume) = dummy_volume(&section, span, dx, dummy_layers(case));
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
        let free_surface = spec.free_surface.unwrap_or_else(|| case.fluid_height());
        let pos = DVec3::new(
            spec.x.unwrap_or(0.5 * case.tank.length),
            0.5 * width,
            free_surface + spec.keel_height,
        );
        let geo = Geometry {
            outline: section.iter().map(|v| DVec3::new(v.x, 0.0, v.y)).collect(),
            section,
            wall,
            dummies,
            repulsive: Vec::new(),
        };
        let vel = DVec3::new(spec.velocity_x, 0.0, spec.velocity);
        Self::assemble(case, spec, geo, pos, vel)
    }

    /// The point's place in the section's plane, relative to the reference point.
    fn in_section(&self, x: DVec3) -> Vector {
        Vector::new(x.x - self.pos.x, x.z - self.pos.z)
    }

    /// True if `x` is inside the body.
    pub fn contains(&self, x: DVec3) -> bool {
        contains(&self.section, self.in_section(x))
    }

    /// Distance from `x` to the body's surface (m).
    pub fn distance(&self, x: DVec3) -> f64 {
        distance_to_outline(&self.section, self.in_section(x))
    }
}

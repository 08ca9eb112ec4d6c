//! The loads of a 3D body (method.md (6.7)–(6.8)): the force on the whole body and on a
//! measuring section of its length, and the moment about its reference point, each by
//! `body.force_method`. On a symmetry plane ([`Body::symmetric`]) the particles are half
//! the body and the loads are given for the whole.

use super::Body;
use crate::case::ForceMethod;
use crate::space::D3;
use glam::DVec3;

/// A force and where it acts on the body: what (6.7)–(6.8) sum.
struct Element {
    /// World position of the wall particle or dummy (m).
    at: DVec3,
    /// Its force on the body (N).
    force: DVec3,
}

impl Body<D3> {
    /// The force elements of `body.force_method`: the wall particles' pressure forces
    /// −(p_M − P0) n_M dS_M (6.3), or the dummies' reactions (6.4).
    fn elements(&self, method: ForceMethod) -> Vec<Element> {
        match method {
            ForceMethod::Pressure => (0..self.local.len())
                .map(|k| Element {
                    at: self.wall_pos(k),
                    force: -self.normal[k] * ((self.wall_p[k] - self.p0) * self.ds[k]),
                })
                .collect(),
            ForceMethod::Interaction => self
                .dummies
                .pos
                .iter()
                .zip(&self.dummy_force)
                .map(|(&at, &force)| Element { at, force })
                .collect(),
        }
    }

    /// A simulated half's force as the whole body's: twice its x and z components, no y
    /// component (the two halves' cancel); unchanged without a symmetry plane.
    fn whole(&self, f: DVec3) -> DVec3 {
        if self.symmetric {
            DVec3::new(2.0 * f.x, 0.0, 2.0 * f.z)
        } else {
            f
        }
    }

    /// The force on the whole body by `method` (N): [`Body::force_pressure`] or
    /// [`Body::force_interaction`], doubled on a symmetry plane.
    pub fn whole_force(&self, method: ForceMethod) -> DVec3 {
        self.whole(match method {
            ForceMethod::Pressure => self.force_pressure,
            ForceMethod::Interaction => self.force_interaction,
        })
    }

    /// method.md (6.8): the force by `method` on the section of the body's length within
    /// `length`/2 of its mid-length y (N), the elements whose y lies there. On a symmetry
    /// plane the half's elements at y ≤ length/2 (the dummies' mirror copies included) are
    /// half the section's.
    pub fn section_force(&self, method: ForceMethod, length: f64) -> DVec3 {
        let half = 0.5 * length;
        let f = self
            .elements(method)
            .iter()
            .filter(|e| (e.at.y - self.pos.y).abs() <= half)
            .fold(DVec3::ZERO, |a, e| a + e.force);
        self.whole(f)
    }

    /// method.md (6.7): the moment about the reference point of the force by `method`,
    /// Σ (r_e − r_body) × F_e over the elements (N m). On a symmetry plane the whole body's
    /// moment has only its y component, twice the half's.
    pub fn moment(&self, method: ForceMethod) -> DVec3 {
        let m = self
            .elements(method)
            .iter()
            .fold(DVec3::ZERO, |a, e| a + (e.at - self.pos).cross(e.force));
        if self.symmetric {
            DVec3::new(0.0, 2.0 * m.y, 0.0)
        } else {
            m
        }
    }
}

impl Body<D3> {
    /// Depth of the body's lowest point (the keel: the section's or the mesh's) below the
    /// undisturbed free surface, z_D (m; negative before impact).
    pub fn penetration(&self) -> f64 {
        let low = match &self.mesh {
            Some(m) => m.bounds().0.z,
            None => self
                .section
                .iter()
                .map(|v| v.y)
                .fold(f64::INFINITY, f64::min),
        };
        self.free_surface - (self.pos.z + if low.is_finite() { low } else { 0.0 })
    }

    /// The wall particles of the side surface in the layer along y nearest the mid-length
    /// (on a symmetry plane, the layer next to it): the section line of the Cp files. On a
    /// mesh, the particles within half a spacing (the root of the mean surface element)
    /// of the plane y = const through the reference point.
    pub fn section_line(&self) -> Vec<usize> {
        if self.mesh.is_some() {
            let band = 0.5 * (self.ds.iter().sum::<f64>() / self.ds.len().max(1) as f64).sqrt();
            return (0..self.local.len())
                .filter(|&k| self.local[k].y.abs() < band)
                .collect();
        }
        let side = |k: &usize| self.normal[*k].y == 0.0;
        let off = |k: usize| (self.local[k].y).abs();
        let nearest = (0..self.local.len())
            .filter(side)
            .map(off)
            .fold(f64::INFINITY, f64::min);
        (0..self.local.len())
            .filter(side)
            .filter(|&k| off(k) <= nearest * (1.0 + 1e-9) + 1e-12)
            .collect()
    }
}

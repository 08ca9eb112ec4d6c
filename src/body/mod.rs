//! Rigid bodies (method.md §6): wall particles on the surface, the method.md §4 repulsion they exert
//! on the fluid or kernel-completing dummy particles inside it (Adami et al. 2012), the
//! wall pressure by the sampling rectangle, the fluid force by two methods, and the
//! translation of a free body in the predictor–corrector stages.

use crate::boundary::{RepulsiveParams, RepulsiveWall};
use crate::case::geometry::body_outline;
use crate::case::{BodyBoundary, BodyMotion, BodySpec, Case, ForceMethod, PressureReading};
use crate::dim::Vector;
use crate::eos::Tait;
use crate::kernel::Kernel;
use crate::mesh::TriMesh;
use crate::neighbors::Dummies;
use crate::neighbors::SourceSet;
use crate::neighbors::bounding_box;
use crate::particles::Derivatives;
use crate::polygon::{
    closest_on_outline_where, contains, distance_to_outline, dummy_particles, inset_outline,
    wall_particles,
};
use crate::space::{Coords, D2, Space};
use rayon::prelude::*;
use std::sync::Arc;

mod extruded;
mod loads;
mod meshed;
mod motion;
mod pressure;

/// A rigid body and its state, in the space `S`: its motion, the dummies' extrapolated
/// pressure and the repulsion are written for any space, its geometry and sensing for the
/// plane (polygon bodies).
#[derive(Debug, Clone)]
pub struct Body<S: Space = D2> {
    /// Outline relative to the reference point, counter-clockwise (m): in 3D the section's
    /// vertices at y = 0.
    pub outline: Vec<S::Vector>,
    /// The section in the (x, z) plane relative to the reference point (m): the outline in
    /// 2D, the extruded section in 3D.
    pub section: Vec<Vector>,
    /// 3D: half the body's length along y (m), infinite for a section across the periodic
    /// width; infinite in 2D.
    pub half_length: f64,
    /// 3D: the closed mesh of a `shape = "mesh"` body relative to the reference point (its
    /// inside and distance answer for the body's); none otherwise.
    pub mesh: Option<Arc<TriMesh>>,
    /// Wall-particle positions relative to the reference point (m).
    pub local: Vec<S::Vector>,
    /// Outward unit normals of the wall particles.
    pub normal: Vec<S::Vector>,
    /// Surface element of each wall particle (m per metre of span in 2D, m² in 3D).
    pub ds: Vec<f64>,
    /// Reference-point position (m).
    pub pos: S::Vector,
    /// Velocity (m/s).
    pub vel: S::Vector,
    /// Mass (kg per metre of span in 2D, kg in 3D).
    pub mass: f64,
    /// Motion model.
    pub motion: BodyMotion,
    /// Force that drives a free body.
    pub method: ForceMethod,
    /// Repulsion, dummy particles or both.
    pub boundary: BodyBoundary,
    /// A fluid particle carried into the body is put back (`body.reflect_crossings`).
    pub reflect_crossings: bool,
    /// Dummy particles in world coordinates with their extrapolated state (empty without).
    pub dummies: Dummies<S>,
    dummy_local: Vec<S::Vector>,
    /// `body.dummy_velocity = "mirrored"` (method.md (6.8)): the outward unit normal of the
    /// surface nearest to each dummy (the body does not rotate), set by the simulation;
    /// `None` with the body's velocity.
    pub dummy_normal: Option<Vec<S::Vector>>,
    /// method.md §6 pressure force −Σ (p_M − P0) n_M dS_M of the last evaluation (N/m in 2D, N in 3D).
    pub force_pressure: S::Vector,
    /// Reaction to what the body exerts on the fluid (the repulsion and the dummies' pair
    /// forces), −Σ m_i a_i, of the last evaluation (N/m in 2D, N in 3D).
    pub force_interaction: S::Vector,
    /// The dummies' part of `force_interaction`, per dummy (N/m in 2D, N in 3D; empty
    /// without dummies): what a measuring section and the moment sum.
    pub dummy_force: Vec<S::Vector>,
    /// 3D: the tank's mirror face y = 0 cuts the body at its mid-length (a symmetry plane):
    /// the particles are the half at y ≥ 0 and the dummies within the kernel support of
    /// the plane have mirror copies; the whole body's force is twice the half's.
    pub symmetric: bool,
    /// Wall pressure p_M of the last evaluation (Pa; P0 where no fluid was sampled).
    pub wall_p: Vec<f64>,
    /// How p_M is read.
    pub reading: PressureReading,
    /// Dry below this fluid kernel sum (`pressure_reading = "kernel"`).
    min_kernel_sum: f64,
    /// Fluid particles sampled by each wall particle (0: dry).
    pub samples: Vec<u32>,
    /// Height of the undisturbed free surface (m).
    pub free_surface: f64,
    pos_n: S::Vector,
    vel_n: S::Vector,
    gravity: S::Vector,
    p0: f64,
    sensor_half_length: f64,
    sensor_depth: f64,
    repulsive_local: Vec<S::Vector>,
    wall: RepulsiveWall<S>,
    /// The rows and m_i a_i of the fluid particles the last [`Body::repel`] pushed, in
    /// index order (reused between evaluations).
    repel_buf: Vec<(u32, S::Vector)>,
    /// Bounding box of the repulsive particles grown by r0, relative to the reference point:
    /// fluid outside it feels no repulsion.
    repel_box: (S::Vector, S::Vector),
    /// Bounding box of the outline, relative to the reference point.
    outline_box: (S::Vector, S::Vector),
}

/// A body's geometry relative to its reference point, from which [`Body::assemble`] builds
/// it: the outline, the wall particles, the dummies and the repulsive particles.
pub(crate) struct Geometry<S: Space> {
    /// Outline (m): the polygon in 2D, the section's vertices at y = 0 in 3D.
    pub outline: Vec<S::Vector>,
    /// The section in (x, z) (m): the outline itself in 2D.
    pub section: Vec<Vector>,
    /// 3D: half the length along y (m); infinite across a periodic width and in 2D.
    pub half_length: f64,
    /// 3D: the mesh of a mesh body.
    pub mesh: Option<Arc<TriMesh>>,
    /// Wall-particle positions, outward normals and surface elements (m; m²; m in 2D).
    pub wall: (Vec<S::Vector>, Vec<S::Vector>, Vec<f64>),
    /// Dummy positions and volumes (m; m³, m² in 2D).
    pub dummies: (Vec<S::Vector>, Vec<f64>),
    /// Repulsive particles (m).
    pub repulsive: Vec<S::Vector>,
    /// 3D: cut at mid-length by the symmetry plane y = 0 ([`Body::symmetric`]).
    pub symmetric: bool,
}

impl<S: Space> Body<S> {
    /// The body of `spec` from its geometry, at `pos` moving at `vel`.
    pub(crate) fn assemble(
        case: &Case,
        spec: &BodySpec,
        geo: Geometry<S>,
        pos: S::Vector,
        vel: S::Vector,
    ) -> Self {
        let dx = case.numerics.dx;
        let params = RepulsiveParams {
            d0: spec.d0.or(case.boundary.d0).expect("resolved"),
            r0: case.boundary.r0_over_dx * dx,
            p1: case.boundary.p1,
            p2: case.boundary.p2,
        };
        let repulsive_local = geo.repulsive;
        let (lo, hi) = bounding_box(&repulsive_local);
        let repel_box = (
            lo - S::Vector::splat(params.r0),
            hi + S::Vector::splat(params.r0),
        );
        let outline_box = bounding_box(&geo.outline);
        let world: Vec<S::Vector> = repulsive_local.iter().map(|&l| l + pos).collect();
        let nrm = vec![S::Vector::ZERO; world.len()];
        let (local, normal, ds) = geo.wall;
        let n = local.len();
        let (dummy_local, area) = geo.dummies;
        let eos = case.eos();
        let nd = dummy_local.len();
        let dummies = Dummies {
            pos: dummy_local.iter().map(|&l| l + pos).collect(),
            vel: vec![vel; nd],
            area,
            rho: vec![eos.density(eos.p0); nd],
            p: vec![eos.p0; nd],
        };
        Self {
            outline: geo.outline,
            section: geo.section,
            half_length: geo.half_length,
            mesh: geo.mesh,
            local,
            normal,
            ds,
            pos,
            vel,
            // A symmetry plane halves the particles and the mass the half's force moves.
            mass: if geo.symmetric {
                0.5 * spec.mass
            } else {
                spec.mass
            },
            motion: spec.motion,
            method: spec.force_method,
            boundary: spec.boundary,
            reflect_crossings: spec.reflects_crossings(),
            dummies,
            dummy_local,
            dummy_normal: None,
            force_pressure: S::Vector::ZERO,
            force_interaction: S::Vector::ZERO,
            dummy_force: Vec::new(),
            symmetric: geo.symmetric,
            wall_p: vec![case.fluid.p0; n],
            reading: spec.pressure_reading,
            min_kernel_sum: spec.pressure_min_kernel_sum,
            samples: vec![0; n],
            free_surface: spec.free_surface.unwrap_or_else(|| case.fluid_height()),
            pos_n: pos,
            vel_n: vel,
            gravity: case.gravity::<S>(),
            p0: case.fluid.p0,
            sensor_half_length: 0.5 * spec.sensor_length_over_dx * dx,
            sensor_depth: spec.sensor_depth_over_h * case.h(),
            repulsive_local,
            wall: RepulsiveWall::from_points(world, nrm, params),
            repel_buf: Vec::new(),
            repel_box,
            outline_box,
        }
    }
}

impl Body<D2> {
    /// The body of a validated case with a `[body]` table.
    pub fn new(case: &Case, spec: &BodySpec) -> Self {
        let dx = case.numerics.dx;
        let outline = body_outline(spec);
        let (local, normal, ds) = wall_particles(&outline, dx);
        let free_surface = spec.free_surface.unwrap_or_else(|| case.fluid_height());
        let pos = Vector::new(
            spec.x.unwrap_or(0.5 * case.tank.length),
            free_surface + spec.keel_height,
        );
        // Repulsive particles dx·wall_offset inside the surface, the vertices of the offset
        // outline included so no gap opens at a corner.
        let offset = spec.wall_offset_over_dx * dx;
        let mut repulsive: Vec<Vector> = local
            .iter()
            .zip(&normal)
            .map(|(&p, &n)| p - n * offset)
            .collect();
        repulsive.extend(inset_outline(&outline, offset));
        // Dummy rows to the depth of the kernel support.
        let dummies = if spec.boundary.has_dummies() {
            dummy_particles(&outline, dx, dummy_layers(case))
        } else {
            (Vec::new(), Vec::new())
        };
        let geo = Geometry {
            section: outline.clone(),
            half_length: f64::INFINITY,
            mesh: None,
            outline,
            wall: (local, normal, ds),
            dummies,
            repulsive,
            symmetric: false,
        };
        Self::assemble(
            case,
            spec,
            geo,
            pos,
            Vector::new(spec.velocity_x, spec.velocity),
        )
    }

    /// World positions of the outline's vertices (m).
    pub fn world_outline(&self) -> Vec<Vector> {
        self.outline.iter().map(|&v| v + self.pos).collect()
    }

    /// Lowest point of the body (the wedge's keel), world coordinates (m).
    pub fn keel(&self) -> Vector {
        self.outline
            .iter()
            .copied()
            .min_by(|a, b| a.y.total_cmp(&b.y))
            .unwrap_or(Vector::ZERO)
            + self.pos
    }

    /// Depth of the keel below the undisturbed free surface, z_D (m; negative before impact).
    pub fn penetration(&self) -> f64 {
        self.free_surface - self.keel().y
    }

    /// True if `x` is inside the body.
    pub fn contains(&self, x: Vector) -> bool {
        contains(&self.outline, x - self.pos)
    }

    /// True if `x` is inside the body, with a bounding-box test first (for many points).
    pub fn holds(&self, x: Vector) -> bool {
        let (lo, hi) = (self.outline_box.0 + self.pos, self.outline_box.1 + self.pos);
        x.cmpge(lo).all() && x.cmple(hi).all() && self.contains(x)
    }

    /// Distance from `x` to the body's surface (m).
    pub fn distance(&self, x: Vector) -> f64 {
        distance_to_outline(&self.outline, x - self.pos)
    }

    /// The surface point nearest to `x` among those `open` takes (m); none if it takes none.
    pub fn nearest_exit(&self, x: Vector, open: impl Fn(Vector) -> bool) -> Option<Vector> {
        closest_on_outline_where(&self.outline, x - self.pos, |q| open(q + self.pos))
            .map(|q| q + self.pos)
    }
}

impl<S: Space> Body<S> {
    /// World position of wall particle `k` (m).
    pub fn wall_pos(&self, k: usize) -> S::Vector {
        self.local[k] + self.pos
    }

    /// Pressure and density of every dummy particle w from the fluid around it (Adami et
    /// al. 2012, eq. 27): p_w = [Σ_f p_f W_wf + (g − a_w)·Σ_f ρ_f (x_w − x_f) W_wf] / Σ_f
    /// W_wf, a_w the body's acceleration, and ρ_w from the equation of state. Without fluid
    /// in its support a dummy carries the background pressure P0. Below, p_w is bounded by
    /// P0 when walls may not pull (`tank.wall_tension = false`), else by the lowest fluid
    /// pressure it sees (the equation of state stays invertible). With `dummy_velocity =
    /// "mirrored"` also its velocity, method.md (6.8): the fluid's û_w = Σ_f u_f W_wf /
    /// Σ_f W_wf with its normal part relative to the body V mirrored,
    /// u_w = û_w − 2 ((û_w − V)·n_w) n_w (V without fluid in the support).
    pub fn extrapolate_dummies<K: Kernel>(
        &mut self,
        kernel: &K,
        sources: &SourceSet<S>,
        eos: &Tait,
        may_pull: bool,
    ) {
        let ga = self.gravity - self.acceleration();
        let (vb, normal) = (self.vel, self.dummy_normal.as_deref());
        let d = &mut self.dummies;
        d.p.par_iter_mut()
            .zip(d.rho.par_iter_mut())
            .zip(d.vel.par_iter_mut())
            .zip(d.pos.par_iter())
            .enumerate()
            .for_each(|(k, (((p, rho), u), &xw))| {
                let e = Extrapolated::at(kernel, sources, eos, xw, ga);
                let pw = if e.sum_w > 0.0 {
                    if may_pull {
                        e.p.max(e.p_min)
                    } else {
                        e.p.max(eos.p0)
                    }
                } else {
                    eos.p0
                };
                *p = pw;
                *rho = eos.density(pw);
                if let Some(normal) = normal {
                    *u = if e.sum_w > 0.0 {
                        let (uf, n) = (e.u_sum / e.sum_w, normal[k]);
                        uf - n * (2.0 * (uf - vb).dot(n))
                    } else {
                        vb
                    };
                }
            });
    }

    /// method.md §4 repulsion of the body on every fluid particle, added to `fluid.acc`; the
    /// reaction −Σ m_i a_i over the rows `own` marks (all without) is the interaction
    /// force. The positions are those of `sources`, the evaluation's neighbour set
    /// ([`SourceSet::fluid_state`]: the fluid's arrays may hold the derivatives).
    pub fn repel(
        &mut self,
        sources: &SourceSet<S>,
        fluid: &mut Derivatives<S>,
        own: Option<&[bool]>,
    ) {
        let (lo, hi) = (self.repel_box.0 + self.pos, self.repel_box.1 + self.pos);
        let wall = &self.wall;
        // The particles the body pushes, m_i a_i in index order (rayon's `par_extend` keeps
        // the items in the iterator's order), summed serially below: the same result for
        // any thread count.
        self.repel_buf.clear();
        self.repel_buf.par_extend(
            fluid
                .acc
                .par_iter_mut()
                .zip(fluid.mass.par_iter())
                .enumerate()
                .with_min_len(4096)
                .filter_map(|(i, (acc, &m))| {
                    let x = sources.fluid_state(i).0;
                    if !(0..S::DIM).all(|d| x[d] >= lo[d] && x[d] <= hi[d]) {
                        return None;
                    }
                    let a = wall.acceleration(x);
                    *acc += a;
                    let counted = own.is_none_or(|o| o[i]);
                    (counted && a != S::Vector::ZERO).then(|| (i as u32, a * m))
                }),
        );
        self.force_interaction = Self::reaction(self.repel_buf.iter().map(|e| e.1));
    }

    /// The rows and m_i a_i of the fluid particles the last [`Body::repel`] pushed, in
    /// index order.
    pub fn repelled(&self) -> &[(u32, S::Vector)] {
        &self.repel_buf
    }

    /// The reaction −Σ m_i a_i to the pushes `am`, summed in their order.
    pub fn reaction(am: impl Iterator<Item = S::Vector>) -> S::Vector {
        let mut f = S::Vector::ZERO;
        for a in am {
            f -= a;
        }
        f
    }

    fn place_wall(&mut self) {
        let p = self.pos;
        for (w, l) in self.wall.pos.iter_mut().zip(&self.repulsive_local) {
            *w = *l + p;
        }
        self.wall.rebuild();
        for ((w, l), v) in self
            .dummies
            .pos
            .iter_mut()
            .zip(&self.dummy_local)
            .zip(self.dummies.vel.iter_mut())
        {
            *w = *l + p;
            *v = self.vel;
        }
    }
}

/// The fluid's pressure extrapolated to a point x_w of a body moving with acceleration
/// a (Adami et al. 2012, eq. 27): p = [Σ_f p_f W_wf + (g − a)·Σ_f ρ_f (x_w − x_f) W_wf] /
/// Σ_f W_wf over the fluid particles f in the support, with the sums it came from.
struct Extrapolated<S: Space> {
    /// The extrapolated pressure (Pa; meaningless where `sum_w` is 0).
    p: f64,
    /// Σ_f u_f W_wf (1/(m s) in 3D).
    u_sum: S::Vector,
    /// Σ_f W_wf (1/m²).
    sum_w: f64,
    /// Σ_f W_wf V_f (–).
    sum_wv: f64,
    /// The lowest fluid pressure seen (Pa).
    p_min: f64,
    /// Fluid particles in the support.
    count: u32,
}

/// Dummy rows to the depth of the kernel support.
pub(crate) fn dummy_layers(case: &Case) -> usize {
    let support = case.numerics.kernel.support() * case.h();
    (support / case.numerics.dx).ceil() as usize
}

impl<S: Space> Extrapolated<S> {
    fn at<K: Kernel>(
        kernel: &K,
        sources: &SourceSet<S>,
        eos: &Tait,
        xw: S::Vector,
        ga: S::Vector,
    ) -> Self {
        let (mut sp, mut sr, mut sw, mut swv) = (0.0, S::Vector::ZERO, 0.0, 0.0);
        let mut su = S::Vector::ZERO;
        let mut p_min = f64::INFINITY;
        let mut count = 0;
        sources.for_each_fluid_neighbor(xw, kernel.radius(), |xf, _, hf| {
            let w = kernel.w((xw - xf).length());
            let pf = eos.pressure(hf.rho);
            sp += pf * w;
            sr += (xw - xf) * (hf.rho * w);
            sw += w;
            su += hf.vel * w;
            swv += w * hf.vol();
            p_min = p_min.min(pf);
            count += 1;
        });
        Self {
            p: (sp + ga.dot(sr)) / sw,
            u_sum: su,
            sum_w: sw,
            sum_wv: swv,
            p_min,
            count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polygon::signed_area;

    fn wedge() -> BodySpec {
        toml::from_str("").expect("all body keys have defaults")
    }

    #[test]
    fn wedge_outline_is_counter_clockwise_with_keel_at_origin() {
        let v = body_outline(&wedge());
        assert!(signed_area(&v) > 0.0);
        assert_eq!(v[0], Vector::ZERO);
        // Knuckles at half-breadth 0.25 m, 0.25 tan 30° above the keel.
        assert!((v[1].x - 0.25).abs() < 1e-12);
        assert!((v[1].y - 0.25 * 30f64.to_radians().tan()).abs() < 1e-12);
    }

    #[test]
    fn wall_particles_cover_the_perimeter_with_outward_normals() {
        let v = body_outline(&wedge());
        let (pos, nrm, ds) = wall_particles(&v, 0.01);
        let perimeter: f64 = (0..v.len())
            .map(|i| (v[(i + 1) % v.len()] - v[i]).length())
            .sum();
        assert!((ds.iter().sum::<f64>() - perimeter).abs() < 1e-12);
        for (p, n) in pos.iter().zip(&nrm) {
            assert!((n.length() - 1.0).abs() < 1e-12);
            assert!(
                !contains(&v, *p + *n * 1e-3),
                "normal points inside at {p:?}"
            );
            assert!(
                contains(&v, *p - *n * 1e-3),
                "normal points outside at {p:?}"
            );
        }
        // A closed outline: Σ n dS = 0.
        let s: Vector = nrm.iter().zip(&ds).map(|(n, d)| *n * *d).sum();
        assert!(s.length() < 1e-12);
    }
}

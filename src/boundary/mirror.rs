//! method.md §4 image (mirror) boundaries for straight, axis-aligned walls.
//!
//! Every fluid particle closer to a wall than the kernel support gets an image mirrored
//! across it, with the same density, pressure and mass. No-slip reverses both velocity
//! components; free-slip reverses only the normal one. A particle near two perpendicular
//! walls also gets the corner image (mirrored across both), whose velocity is the two
//! reflections applied in turn; in a 3D box a particle near three walls on three axes
//! also gets the image across all three.

pub use crate::neighbors::Images;
use crate::neighbors::images::IMAGE_BLOCK;
use crate::space::{Coords, D2, Space};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::marker::PhantomData;

/// Velocity condition at a mirror wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Slip {
    /// Image velocity −u (the paper's choice).
    #[default]
    NoSlip,
    /// Image velocity with the normal component reversed.
    FreeSlip,
}

/// An axis-aligned wall: the plane `x[axis] = coord`, with the fluid on the side `inward`
/// (+1: fluid at larger coordinates, −1: at smaller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Axis normal to the wall (0 = x, 1 = z).
    pub axis: usize,
    /// Position of the wall on that axis (m).
    pub coord: f64,
    /// +1 or −1: the side the fluid is on.
    pub inward: f64,
}

impl Wall {
    /// Signed distance of `x` from the wall, positive on the fluid side.
    #[inline(always)]
    pub fn distance<V: Coords>(&self, x: V) -> f64 {
        (x[self.axis] - self.coord) * self.inward
    }

    /// Mirror image of a position.
    #[inline(always)]
    pub fn mirror_pos<V: Coords>(&self, mut x: V) -> V {
        x[self.axis] = 2.0 * self.coord - x[self.axis];
        x
    }

    /// Diagonal of the position reflection R: −1 on the wall's axis.
    #[inline(always)]
    pub fn pos_signs<V: Coords>(&self) -> V {
        let mut s = V::splat(1.0);
        s[self.axis] = -1.0;
        s
    }

    /// Diagonal of the velocity map V: all −1 for no-slip, −1 on the normal for free-slip.
    #[inline(always)]
    pub fn vel_signs<V: Coords>(&self, slip: Slip) -> V {
        match slip {
            Slip::NoSlip => -V::splat(1.0),
            Slip::FreeSlip => self.pos_signs(),
        }
    }
}

/// The mirror walls of a case, in the space `S`: the walls of a box tank, their images
/// (faces, and in 3D the edges and corners) and the crossings, written for any space.
#[derive(Debug, Clone)]
pub struct MirrorWalls<S: Space = D2> {
    /// The walls.
    pub walls: Vec<Wall>,
    /// Velocity condition on all of them.
    pub slip: Slip,
    /// Period along x (m) when the domain is periodic in x (then there are no x walls).
    pub period_x: Option<f64>,
    /// Period along y (m) of a 3D domain periodic in y (then there are no y walls).
    pub period_y: Option<f64>,
    /// Whether a particle that a step carried across a wall is put back
    /// ([`MirrorWalls::enforce`]; `tank.reflect_crossings`).
    pub reflect: bool,
    space: PhantomData<S>,
}

impl<S: Space> MirrorWalls<S> {
    /// The walls of a rectangular tank `[lo, hi]`: both side walls and the bottom, plus the
    /// lid when `closed_top`; crossings reflected.
    pub fn rectangular_tank(lo: S::Vector, hi: S::Vector, closed_top: bool, slip: Slip) -> Self {
        let mut walls = Vec::new();
        for axis in 0..S::DIM {
            walls.push(Wall {
                axis,
                coord: lo[axis],
                inward: 1.0,
            });
            let is_top = axis == S::DIM - 1;
            if !is_top || closed_top {
                walls.push(Wall {
                    axis,
                    coord: hi[axis],
                    inward: -1.0,
                });
            }
        }
        Self {
            walls,
            slip,
            period_x: None,
            period_y: None,
            reflect: true,
            space: PhantomData,
        }
    }

    /// The same walls with crossings reflected or not ([`MirrorWalls::enforce`]).
    pub fn reflecting(mut self, reflect: bool) -> Self {
        self.reflect = reflect;
        self
    }

    /// The same walls made periodic along x with period `length` (m): the x walls go.
    pub fn periodic_x(mut self, length: f64) -> Self {
        self.walls.retain(|w| w.axis != 0);
        self.period_x = Some(length);
        self
    }

    /// The same 3D walls made periodic along y with period `length` (m): the y walls go.
    pub fn periodic_y(mut self, length: f64) -> Self {
        assert!(
            S::DIM == 3,
            "periodic along y needs a horizontal y axis (3D)"
        );
        self.walls.retain(|w| w.axis != 1);
        self.period_y = Some(length);
        self
    }

    /// Generates the images of all fluid particles within `radius` of a wall (m), and, in a
    /// periodic domain, the periodic copies of the particles within `radius` of either end
    /// (with the wall images of those copies). Rebuilt at every force evaluation; the
    /// buffers are reused.
    pub fn generate(&self, pos: &[S::Vector], vel: &[S::Vector], radius: f64, out: &mut Images<S>) {
        let mut parts = std::mem::take(&mut out.parts);
        parts.resize_with(pos.len().div_ceil(IMAGE_BLOCK), Images::default);
        let (inner_lo, inner_hi) = self.imageless_box(radius);
        parts.par_iter_mut().enumerate().for_each(|(b, part)| {
            part.clear();
            let lo = b * IMAGE_BLOCK;
            let hi = (lo + IMAGE_BLOCK).min(pos.len());
            for i in lo..hi {
                let x = pos[i];
                let inside = (0..S::DIM).all(|d| x[d] > inner_lo[d] && x[d] < inner_hi[d]);
                if !inside {
                    self.images_of(i, x, vel[i], radius, part);
                }
            }
        });
        out.clear();
        for part in &parts {
            out.extend(part);
        }
        out.parts = parts;
    }

    /// A box whose particles have no image and no periodic copy: farther than `radius` from
    /// every wall and from both periodic ends, with a margin of 1e-9 `radius` so that the
    /// exact tests of [`MirrorWalls::images_of`] (which particles outside it go through)
    /// would give none either, whatever the rounding.
    fn imageless_box(&self, radius: f64) -> (S::Vector, S::Vector) {
        let reach = radius * (1.0 + 1e-9);
        let mut lo = S::Vector::splat(f64::NEG_INFINITY);
        let mut hi = S::Vector::splat(f64::INFINITY);
        for w in &self.walls {
            if w.inward > 0.0 {
                lo[w.axis] = lo[w.axis].max(w.coord + reach);
            } else {
                hi[w.axis] = hi[w.axis].min(w.coord - reach);
            }
        }
        if let Some(l) = self.period_x {
            lo[0] = lo[0].max(reach);
            hi[0] = hi[0].min(l - reach);
        }
        if let Some(l) = self.period_y {
            lo[1] = lo[1].max(reach);
            hi[1] = hi[1].min(l - reach);
        }
        (lo, hi)
    }

    /// The images of fluid particle `i` (at `x`, moving at `u`), periodic copies included:
    /// across the x ends, then across the y ends (each also shifted across an x end when
    /// the particle is near both), each copy with its wall images.
    #[inline]
    fn images_of(&self, i: usize, x: S::Vector, u: S::Vector, radius: f64, out: &mut Images<S>) {
        self.mirror_images(i, x, u, radius, out);
        // The shifts along `axis` of period `l` that bring a copy within `radius` of x.
        let shifts = |axis: usize, l: f64| {
            [l, -l].into_iter().filter(move |&shift| {
                (shift > 0.0 && x[axis] < radius) || (shift < 0.0 && x[axis] > l - radius)
            })
        };
        let copy = |sx: f64, sy: f64, out: &mut Images<S>| {
            let one = S::Vector::splat(1.0);
            let mut xc = x;
            xc[0] = x[0] + sx;
            if sy != 0.0 {
                xc[1] = x[1] + sy;
            }
            out.push(i, xc, u, one, one);
            self.mirror_images(i, xc, u, radius, out);
        };
        if let Some(lx) = self.period_x {
            for sx in shifts(0, lx) {
                copy(sx, 0.0, out);
            }
        }
        if let Some(ly) = self.period_y {
            for sy in shifts(1, ly) {
                copy(0.0, sy, out);
                if let Some(lx) = self.period_x {
                    for sx in shifts(0, lx) {
                        copy(sx, sy, out);
                    }
                }
            }
        }
    }

    /// The wall images of fluid particle `i` seen at `x`: across each wall within `radius`,
    /// then across each pair of such walls on different axes (the corner images of the
    /// plane, the edge images of a box), then, in 3D, across each three on three axes (the
    /// corner images of a box). An image across several walls has their reflections and
    /// velocity maps applied in turn.
    fn mirror_images(
        &self,
        i: usize,
        x: S::Vector,
        u: S::Vector,
        radius: f64,
        out: &mut Images<S>,
    ) {
        let slip = self.slip;
        // The image across walls `ws` (on distinct axes): their reflections and velocity
        // maps applied in turn.
        let across = |ws: &[&Wall], out: &mut Images<S>| {
            let one = S::Vector::splat(1.0);
            let (mut xi, mut sp, mut sv) = (x, one, one);
            for w in ws {
                xi = w.mirror_pos(xi);
                sp = sp * w.pos_signs::<S::Vector>();
                sv = sv * w.vel_signs::<S::Vector>(slip);
            }
            out.push(i, xi, u, sp, sv);
        };
        // At most two walls a particle is near on each axis.
        let mut near = [0usize; 6];
        let mut n_near = 0;
        for (w, wall) in self.walls.iter().enumerate() {
            let d = wall.distance(x);
            if d >= 0.0 && d < radius {
                near[n_near] = w;
                n_near += 1;
                across(&[wall], out);
            }
        }
        let near = &near[..n_near];
        for (a, &na) in near.iter().enumerate() {
            for &nb in &near[a + 1..] {
                let (wa, wb) = (&self.walls[na], &self.walls[nb]);
                if wa.axis != wb.axis {
                    across(&[wa, wb], out);
                }
            }
        }
        for (a, &na) in near.iter().enumerate() {
            for (b, &nb) in near.iter().enumerate().skip(a + 1) {
                for &nc in &near[b + 1..] {
                    let (wa, wb, wc) = (&self.walls[na], &self.walls[nb], &self.walls[nc]);
                    if wa.axis != wb.axis && wa.axis != wc.axis && wb.axis != wc.axis {
                        across(&[wa, wb, wc], out);
                    }
                }
            }
        }
    }

    /// Whether `x` lies on the fluid side of every wall.
    #[inline]
    pub fn holds(&self, x: S::Vector) -> bool {
        self.walls.iter().all(|w| w.distance(x) >= 0.0)
    }

    /// Keeps one particle in the domain after a step moved it: in a periodic domain a
    /// particle that left through one end comes back in at the other; then, when the walls
    /// `reflect`, a particle that the step carried across a wall is put back: its position mirrored
    /// into the fluid and its normal velocity reversed. Mirror images do not make a wall
    /// impermeable in the discrete scheme (a free-surface particle with negative pressure
    /// is pulled towards its own image), so without this a splash can leak. Returns the
    /// number of reflections; `series.csv` reports their sum as `wall_reflections`.
    #[inline(always)]
    pub fn enforce(&self, x: &mut S::Vector, u: &mut S::Vector) -> usize {
        for (axis, period) in [(0, self.period_x), (1, self.period_y)] {
            if let Some(l) = period {
                if x[axis] < 0.0 {
                    x[axis] += l;
                } else if x[axis] >= l {
                    x[axis] -= l;
                }
            }
        }
        let mut n = 0;
        if self.reflect {
            for wall in &self.walls {
                if wall.distance(*x) < 0.0 {
                    *x = wall.mirror_pos(*x);
                    if u[wall.axis] * wall.inward < 0.0 {
                        u[wall.axis] = -u[wall.axis];
                    }
                    n += 1;
                }
            }
        }
        n
    }
}

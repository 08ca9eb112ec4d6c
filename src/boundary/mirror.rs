//! SPEC §4 image (mirror) boundaries for straight, axis-aligned walls.
//!
//! Every fluid particle closer to a wall than the kernel support gets an image mirrored
//! across it, with the same density, pressure and mass. No-slip reverses both velocity
//! components; free-slip reverses only the normal one. A particle near two perpendicular
//! walls also gets the corner image (mirrored across both), whose velocity is the two
//! reflections applied in turn.

use crate::dim::{DIM, Vector};
use serde::{Deserialize, Serialize};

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
    pub fn distance(&self, x: Vector) -> f64 {
        (x[self.axis] - self.coord) * self.inward
    }

    /// Mirror image of a position.
    #[inline(always)]
    pub fn mirror_pos(&self, mut x: Vector) -> Vector {
        x[self.axis] = 2.0 * self.coord - x[self.axis];
        x
    }

    /// Image velocity for the slip condition.
    #[inline(always)]
    pub fn mirror_vel(&self, mut u: Vector, slip: Slip) -> Vector {
        match slip {
            Slip::NoSlip => -u,
            Slip::FreeSlip => {
                u[self.axis] = -u[self.axis];
                u
            }
        }
    }
}

/// The mirror walls of a case.
#[derive(Debug, Clone)]
pub struct MirrorWalls {
    /// The walls.
    pub walls: Vec<Wall>,
    /// Velocity condition on all of them.
    pub slip: Slip,
}

/// Image particles of one evaluation: `source[k]` is the fluid particle image `k` mirrors.
#[derive(Debug, Default, Clone)]
pub struct Images {
    /// Fluid index each image mirrors.
    pub source: Vec<u32>,
    /// Image position (m).
    pub pos: Vec<Vector>,
    /// Image velocity (m/s).
    pub vel: Vec<Vector>,
}

impl Images {
    /// Number of images.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    fn clear(&mut self) {
        self.source.clear();
        self.pos.clear();
        self.vel.clear();
    }
    fn push(&mut self, source: usize, pos: Vector, vel: Vector) {
        self.source.push(source as u32);
        self.pos.push(pos);
        self.vel.push(vel);
    }
}

impl MirrorWalls {
    /// The walls of a rectangular tank `[lo, hi]`: both side walls and the bottom, plus the
    /// lid when `closed_top`.
    pub fn rectangular_tank(lo: Vector, hi: Vector, closed_top: bool, slip: Slip) -> Self {
        let mut walls = Vec::new();
        for axis in 0..DIM {
            walls.push(Wall {
                axis,
                coord: lo[axis],
                inward: 1.0,
            });
            let is_top = axis == DIM - 1;
            if !is_top || closed_top {
                walls.push(Wall {
                    axis,
                    coord: hi[axis],
                    inward: -1.0,
                });
            }
        }
        Self { walls, slip }
    }

    /// Generates the images of all fluid particles within `radius` of a wall (m).
    /// Rebuilt at every force evaluation; the buffers are reused.
    pub fn generate(&self, pos: &[Vector], vel: &[Vector], radius: f64, out: &mut Images) {
        out.clear();
        let mut near: [usize; 2 * DIM] = [0; 2 * DIM];
        for (i, (&x, &u)) in pos.iter().zip(vel).enumerate() {
            let mut n_near = 0;
            for (w, wall) in self.walls.iter().enumerate() {
                let d = wall.distance(x);
                if d >= 0.0 && d < radius {
                    near[n_near] = w;
                    n_near += 1;
                    out.push(i, wall.mirror_pos(x), wall.mirror_vel(u, self.slip));
                }
            }
            // Corner images: across each pair of near walls on different axes.
            for a in 0..n_near {
                for b in a + 1..n_near {
                    let (wa, wb) = (&self.walls[near[a]], &self.walls[near[b]]);
                    if wa.axis != wb.axis {
                        let xi = wb.mirror_pos(wa.mirror_pos(x));
                        let ui = wb.mirror_vel(wa.mirror_vel(u, self.slip), self.slip);
                        out.push(i, xi, ui);
                    }
                }
            }
        }
    }

    /// Puts back a particle that a step carried across a wall: its position is mirrored
    /// into the fluid and its normal velocity reversed. Mirror images do not make a wall
    /// impermeable in the discrete scheme (a free-surface particle with negative pressure
    /// is pulled towards its own image), so without this a splash can leak. Returns the
    /// number of particles reflected; `series.csv` reports it as `wall_reflections`.
    pub fn reflect_crossings(&self, pos: &mut [Vector], vel: &mut [Vector]) -> usize {
        let mut n = 0;
        for (x, u) in pos.iter_mut().zip(vel.iter_mut()) {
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

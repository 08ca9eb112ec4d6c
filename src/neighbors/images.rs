//! The mirror images of one evaluation (method.md §4): what the mirror walls
//! ([`crate::boundary::MirrorWalls`]) generate and the neighbour set takes in as sources.

use crate::space::{D2, Space};

/// Image particles of one evaluation: `source[k]` is the fluid particle image `k` mirrors.
///
/// An image's velocity field is u_img(x) = V u(R x) with R and V diagonal sign matrices:
/// `sign_pos` holds the diagonal of R (−1 on the axes mirrored), `sign_vel` that of V
/// (−1 on the velocity components reversed). Periodic copies have both +1. The image's
/// velocity gradient is then V (∇u) R, which [`super::SourceSet`] uses to give
/// images their viscous stress.
#[derive(Debug, Default, Clone)]
pub struct Images<S: Space = D2> {
    /// Fluid index each image mirrors.
    pub source: Vec<u32>,
    /// Image position (m).
    pub pos: Vec<S::Vector>,
    /// Image velocity (m/s).
    pub vel: Vec<S::Vector>,
    /// Diagonal of R (±1 per axis).
    pub sign_pos: Vec<S::Vector>,
    /// Diagonal of V (±1 per velocity component).
    pub sign_vel: Vec<S::Vector>,
    /// The images of each block of [`IMAGE_BLOCK`] fluid particles, built in parallel and
    /// joined in order (kept between evaluations for their capacity).
    pub(crate) parts: Vec<Images<S>>,
}

/// Fluid particles per block of the parallel image generation (a constant, so the images
/// come out in the same order for any number of threads).
pub(crate) const IMAGE_BLOCK: usize = 16_384;

impl<S: Space> Images<S> {
    /// Number of images.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Heap bytes of the image arrays.
    pub fn heap_bytes(&self) -> usize {
        use crate::particles::vec_bytes;
        vec_bytes(&self.source)
            + vec_bytes(&self.pos)
            + vec_bytes(&self.vel)
            + vec_bytes(&self.sign_pos)
            + vec_bytes(&self.sign_vel)
            + self
                .parts
                .iter()
                .map(Images::<S>::heap_bytes)
                .sum::<usize>()
    }
    /// Appends the images of `other`.
    pub(crate) fn extend(&mut self, other: &Images<S>) {
        self.source.extend_from_slice(&other.source);
        self.pos.extend_from_slice(&other.pos);
        self.vel.extend_from_slice(&other.vel);
        self.sign_pos.extend_from_slice(&other.sign_pos);
        self.sign_vel.extend_from_slice(&other.sign_vel);
    }

    pub(crate) fn clear(&mut self) {
        self.source.clear();
        self.pos.clear();
        self.vel.clear();
        self.sign_pos.clear();
        self.sign_vel.clear();
    }
    pub(crate) fn push(
        &mut self,
        source: usize,
        pos: S::Vector,
        u: S::Vector,
        sign_pos: S::Vector,
        sign_vel: S::Vector,
    ) {
        self.source.push(source as u32);
        self.pos.push(pos);
        self.vel.push(u * sign_vel);
        self.sign_pos.push(sign_pos);
        self.sign_vel.push(sign_vel);
    }
}

//! The fluid particle behind each sorted slot of the neighbour set, as the passes that
//! evaluate each pair once ([`super::symmetric`], [`super::viscous_pass`]) scatter the
//! partner's share to it.

use crate::neighbors::SourceSet;
use crate::space::Space;

/// Marks a sorted slot that is not a fluid particle (an image or a dummy).
pub(super) const NOT_FLUID: u32 = u32::MAX;

/// Checks that `src` was built for a fluid of `nf` particles: the fluid indices it maps
/// slots to are written to without bounds checks by the passes of each pair once.
pub(super) fn assert_built_for<S: Space>(src: &SourceSet<S>, nf: usize) {
    assert_eq!(
        src.len() - src.n_images() - src.n_dummies(),
        nf,
        "the neighbour set was built for another fluid"
    );
}

/// Fluid index of a sorted slot, [`NOT_FLUID`] for images and dummies.
#[derive(Clone, Copy)]
pub(super) struct FluidOfSlot<'a> {
    pub(super) order: &'a [u32],
    pub(super) n_fluid: usize,
}

impl FluidOfSlot<'_> {
    #[inline(always)]
    pub(super) fn get(&self, slot: usize) -> u32 {
        let idx = self.order[slot];
        if (idx as usize) < self.n_fluid {
            idx
        } else {
            NOT_FLUID
        }
    }
}

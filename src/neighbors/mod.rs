//! The neighbour search (method.md §2 sums run over the neighbours within the support): the
//! cell grid and its stencils ([`grid`], in 3D [`stencil3`]), and the neighbour set of a force evaluation built
//! on it ([`set`]) with what it holds of each source ([`fields`]), the mirror images among
//! them included ([`images`]).

pub mod fields;
pub mod grid;
pub mod images;
pub mod set;
pub mod stencil3;

pub use fields::{Dummies, Hot, ImageParams, NO_FLUID, Source, ViscHot};
pub use grid::*;
pub use images::Images;
pub use set::{POSITION_PADDING, SourceSet};
pub use stencil3::{HalfStencil3, SlabSlots};

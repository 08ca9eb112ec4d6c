//! What a pair term is: a mass-free value of the pair (i, j), from which particle i's share
//! follows with j's weight (mass or volume) and particle j's with i's weight and the sign
//! [`PairTerm::PARTNER`].
//!
//! Every method.md §2 and §7 pair term is symmetric or antisymmetric in the pair: with
//! r_ji = −r_ij, u_ji = −u_ij and ∇_j W_ji = −∇_i W_ij, particle j's term follows from
//! particle i's by swapping the weights and, for an antisymmetric term, flipping the sign.
//! A gather pass adds [`PairTerm::share`] to particle i; the symmetric pass also adds
//! [`PairTerm::partner_share`] to particle j. The sign is a negation, which is exact, so
//! both passes add the same values.

use crate::real::Real;
use std::ops::{AddAssign, Neg};

/// How the partner's share follows from particle i's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partner {
    /// The same function of the pair with i's weight (a symmetric term).
    Same,
    /// Minus the same function of the pair with i's weight (an antisymmetric term).
    Opposite,
}

/// A pair term's mass-free value.
pub trait PairTerm<T: Real>: Copy {
    /// What a share is: a scalar, a vector or a tensor over `T`.
    type Share: Copy + Neg<Output = Self::Share> + AddAssign;
    /// The sign of the partner's share.
    const PARTNER: Partner;
    /// Particle i's share, given its partner's weight.
    fn share(&self, weight: T) -> Self::Share;
    /// Particle j's share, given particle i's weight.
    #[inline(always)]
    fn partner_share(&self, weight: T) -> Self::Share {
        match Self::PARTNER {
            Partner::Same => self.share(weight),
            Partner::Opposite => -self.share(weight),
        }
    }
}

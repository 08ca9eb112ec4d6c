//! Analysis outside the time loop: reference data and error metrics.

pub mod channel;
pub mod front;
pub mod reference;
pub mod signal;
pub mod trends;
pub mod wedge;

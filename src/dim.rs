//! The spatial dimension, behind one type.
//!
//! Every module works with [`Vector`] and [`Tensor`] and the constant [`DIM`]; none of them
//! stores coordinate pairs as separate scalars. A 3D build replaces these aliases (glam's
//! `DVec3`/`DMat3`), the kernel normalisations of [`crate::kernel`] for `DIM = 3`, and the
//! cell indexing of [`crate::neighbors`]; the physics terms are written dimension-free.

/// A position, velocity or acceleration (m, m/s, m/s²). f64 throughout.
pub type Vector = glam::DVec2;

/// A second-order tensor such as the velocity gradient ∂u_a/∂x_b (column b holds ∂u/∂x_b).
pub type Tensor = glam::DMat2;

/// Number of space dimensions.
pub const DIM: usize = 2;

/// Builds a vector from a case-file coordinate list, checking the length.
pub fn vector_from_slice(v: &[f64]) -> Option<Vector> {
    (v.len() == DIM).then(|| Vector::new(v[0], v[1]))
}

/// The tensor `a ⊗ b` (element (r, c) = a_r b_c).
#[inline(always)]
pub fn outer(a: Vector, b: Vector) -> Tensor {
    Tensor::from_cols(a * b.x, a * b.y)
}

/// Double contraction `A : A = Σ_ab A_ab²`.
#[inline(always)]
pub fn double_dot_self(a: &Tensor) -> f64 {
    a.x_axis.length_squared() + a.y_axis.length_squared()
}

/// Trace of a tensor.
#[inline(always)]
pub fn trace(a: &Tensor) -> f64 {
    a.x_axis.x + a.y_axis.y
}

//! The spatial dimension as a type (method.md §1).
//!
//! A [`Space`] names everything that depends on the number of dimensions: the `f64`
//! vector and tensor the particles store ([`Space::Vector`], [`Space::Tensor`]), the vector
//! over any [`Real`] that the pair terms are written with ([`Space::Vec`], whose tensor and
//! symmetric tensor follow from it), `DIM`, the cell index of the neighbour grid
//! ([`Space::Cell`]) and the kernel normalisations ([`Space::gaussian_norm`] and the
//! others). Code written
//! over `S: Space` serves every dimension. [`D2`] is the space every case runs in so far;
//! [`D3`] (issue 27) has its types and kernel normalisations, and docs/dimensions.md lists
//! the code that is still written for the plane alone.

use crate::real::{Mat2, Real, RealVector, Sym2, Vec2};
use crate::real3::{Mat3, Sym3, Vec3};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::f64::consts::PI;
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Index, IndexMut, Mul, Neg, Sub, SubAssign};

/// An `f64` vector of a space: a position, velocity or acceleration (m, m/s, m/s²); the
/// product of two is componentwise.
pub trait Coords:
    Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + Serialize
    + DeserializeOwned
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Mul<Output = Self>
    + Div<f64, Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + Index<usize, Output = f64>
    + IndexMut<usize>
    + bytemuck::Pod
    + 'static
{
    /// The zero vector.
    const ZERO: Self;
    /// Every component `x`.
    fn splat(x: f64) -> Self;
    /// a · b.
    fn dot(self, b: Self) -> f64;
    /// |a|².
    fn length_squared(self) -> f64;
    /// |a|, as glam computes it (√(a · a)).
    #[inline(always)]
    fn length(self) -> f64 {
        self.length_squared().sqrt()
    }
    /// The componentwise minimum.
    fn min(self, b: Self) -> Self;
    /// The componentwise maximum.
    fn max(self, b: Self) -> Self;
    /// Whether every component is finite.
    fn is_finite(self) -> bool;
    /// The vertical component (z, the last axis: y of the plane's glam vector).
    fn vertical(self) -> f64;
}

/// An `f64` second-order tensor of a space, such as the velocity gradient ∂u_a/∂x_b.
pub trait CoordsTensor:
    Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + Serialize
    + DeserializeOwned
    + Add<Output = Self>
    + AddAssign
    + Mul<f64, Output = Self>
    + bytemuck::Pod
    + 'static
{
    /// The zero tensor.
    const ZERO: Self;
    /// The transpose.
    fn transpose(&self) -> Self;
    /// The trace Σ_a A_aa.
    fn trace(&self) -> f64;
    /// The double contraction A : A = Σ_ab A_ab².
    fn double_dot_self(&self) -> f64;
    /// The tensor of elements (r, c) = `f(r, c)`.
    fn from_fn(f: impl FnMut(usize, usize) -> f64) -> Self;
    /// Element (r, c).
    fn get(&self, r: usize, c: usize) -> f64;
}

/// A number of space dimensions and the types and constants that depend on it.
pub trait Space: Copy + Debug + Default + Send + Sync + 'static {
    /// Number of dimensions.
    const DIM: usize;
    /// The `f64` vector the particles store.
    type Vector: Coords;
    /// The `f64` tensor the particles store (column b holds ∂/∂x_b).
    type Tensor: CoordsTensor;
    /// The vector over a [`Real`] the pair terms are written with; its tensor and
    /// symmetric tensor are [`RealVector::Tensor`] and [`RealVector::Sym`].
    type Vec<T: Real>: RealVector<Real = T>;
    /// A cell's integer coordinates, or the grid's number of cells along each axis.
    type Cell: Copy + Debug + Default + PartialEq + Send + Sync + AsRef<[usize]> + AsMut<[usize]>;

    /// The stored vector as a vector over `f64` for the pair terms (the same bits).
    fn real(v: Self::Vector) -> Self::Vec<f64>;
    /// The pair terms' vector back as the stored one (the same bits).
    fn coords(v: Self::Vec<f64>) -> Self::Vector;
    /// The pair terms' tensor (a sum such as ∇u) as the stored one (the same bits).
    fn tensor(t: <Self::Vec<f64> as RealVector>::Tensor) -> Self::Tensor;
    /// A stored symmetric tensor (τ/ρ²) as the pair terms' symmetric tensor, its
    /// off-diagonal taken from the upper triangle (the same bits).
    fn sym(t: &Self::Tensor) -> <Self::Vec<f64> as RealVector>::Sym;
    /// V G R for the diagonal sign maps `v` (of the velocity) and `r` (of the position) of a
    /// mirror image: (V G R)_ab = v_a G_ab r_b, the velocity gradient of the image of a
    /// particle whose gradient is `g` (method.md §4).
    fn reflect_gradient(g: &Self::Tensor, v: Self::Vector, r: Self::Vector) -> Self::Tensor;
    /// A case-file coordinate list as a vector, `None` unless it has `DIM` entries.
    fn vector_from_slice(v: &[f64]) -> Option<Self::Vector>;
    /// α/(1 − C_b) of the method.md §2 Gaussian at smoothing length `h` (1/m^DIM), truncated
    /// where exp(−q²) = `ca` (C_a): α normalises exp(−q²) over the space, and C_b makes the
    /// integral of the truncated kernel one.
    fn gaussian_norm(h: f64, ca: f64) -> f64;
    /// α_d of the Wendland C2 kernel (1/m^DIM).
    fn wendland_c2_norm(h: f64) -> f64;
    /// σ of the cubic B-spline (1/m^DIM).
    fn cubic_spline_norm(h: f64) -> f64;
}

/// The plane: the vertical is the second coordinate, called z in case files and
/// outputs and `y` in glam's vector.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct D2;

impl Space for D2 {
    const DIM: usize = 2;
    type Vector = glam::DVec2;
    type Tensor = glam::DMat2;
    type Vec<T: Real> = Vec2<T>;
    type Cell = [usize; 2];

    #[inline(always)]
    fn real(v: glam::DVec2) -> Vec2<f64> {
        Vec2::new(v.x, v.y)
    }
    #[inline(always)]
    fn coords(v: Vec2<f64>) -> glam::DVec2 {
        glam::DVec2::new(v.x, v.y)
    }
    #[inline(always)]
    fn tensor(t: Mat2<f64>) -> glam::DMat2 {
        t.into()
    }
    #[inline(always)]
    fn sym(t: &glam::DMat2) -> Sym2<f64> {
        Sym2::of(t)
    }
    #[inline(always)]
    fn reflect_gradient(g: &glam::DMat2, v: glam::DVec2, r: glam::DVec2) -> glam::DMat2 {
        glam::DMat2::from_cols(v * g.x_axis * r.x, v * g.y_axis * r.y)
    }
    fn vector_from_slice(v: &[f64]) -> Option<glam::DVec2> {
        (v.len() == 2).then(|| glam::DVec2::new(v[0], v[1]))
    }
    /// α = 1/(π h²); C_b = 10 C_a for the truncation at q = 3 (C_a = e⁻⁹).
    fn gaussian_norm(h: f64, ca: f64) -> f64 {
        let cb = 10.0 * ca;
        1.0 / (PI * h * h) / (1.0 - cb)
    }
    /// 7/(4π h²).
    fn wendland_c2_norm(h: f64) -> f64 {
        7.0 / (4.0 * PI * h * h)
    }
    /// 10/(7π h²).
    fn cubic_spline_norm(h: f64) -> f64 {
        10.0 / (7.0 * PI * h * h)
    }
}

/// [`Coords`] for a glam vector: every method is glam's own.
macro_rules! glam_coords {
    ($v:ty) => {
        impl Coords for $v {
            const ZERO: Self = <$v>::ZERO;
            #[inline(always)]
            fn splat(x: f64) -> Self {
                <$v>::splat(x)
            }
            #[inline(always)]
            fn dot(self, b: Self) -> f64 {
                <$v>::dot(self, b)
            }
            #[inline(always)]
            fn length_squared(self) -> f64 {
                <$v>::length_squared(self)
            }
            #[inline(always)]
            fn min(self, b: Self) -> Self {
                <$v>::min(self, b)
            }
            #[inline(always)]
            fn max(self, b: Self) -> Self {
                <$v>::max(self, b)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$v>::is_finite(self)
            }
            #[inline(always)]
            fn vertical(self) -> f64 {
                self[<$v>::AXES.len() - 1]
            }
        }
    };
}

glam_coords!(glam::DVec2);
glam_coords!(glam::DVec3);

impl CoordsTensor for glam::DMat2 {
    const ZERO: Self = glam::DMat2::ZERO;
    #[inline(always)]
    fn transpose(&self) -> Self {
        glam::DMat2::transpose(self)
    }
    #[inline(always)]
    fn trace(&self) -> f64 {
        self.x_axis.x + self.y_axis.y
    }
    #[inline(always)]
    fn double_dot_self(&self) -> f64 {
        self.x_axis.length_squared() + self.y_axis.length_squared()
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize, usize) -> f64) -> Self {
        let mut col = |c| glam::DVec2::new(f(0, c), f(1, c));
        let x = col(0);
        glam::DMat2::from_cols(x, col(1))
    }
    #[inline(always)]
    fn get(&self, r: usize, c: usize) -> f64 {
        self.col(c)[r]
    }
}

/// Space: x and y horizontal, z the vertical (glam's `z`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct D3;

impl Space for D3 {
    const DIM: usize = 3;
    type Vector = glam::DVec3;
    type Tensor = glam::DMat3;
    type Vec<T: Real> = Vec3<T>;
    type Cell = [usize; 3];

    #[inline(always)]
    fn real(v: glam::DVec3) -> Vec3<f64> {
        Vec3::new(v.x, v.y, v.z)
    }
    #[inline(always)]
    fn coords(v: Vec3<f64>) -> glam::DVec3 {
        glam::DVec3::new(v.x, v.y, v.z)
    }
    #[inline(always)]
    fn tensor(t: Mat3<f64>) -> glam::DMat3 {
        t.into()
    }
    #[inline(always)]
    fn sym(t: &glam::DMat3) -> Sym3<f64> {
        Sym3::of(t)
    }
    #[inline(always)]
    fn reflect_gradient(g: &glam::DMat3, v: glam::DVec3, r: glam::DVec3) -> glam::DMat3 {
        glam::DMat3::from_cols(v * g.x_axis * r.x, v * g.y_axis * r.y, v * g.z_axis * r.z)
    }
    fn vector_from_slice(v: &[f64]) -> Option<glam::DVec3> {
        (v.len() == 3).then(|| glam::DVec3::new(v[0], v[1], v[2]))
    }
    /// method.md (2.1) in 3D: α = 1/(π^(3/2) h³); over the ball q < 3,
    /// ∫ (exp(−q²) − C_a) α d³r = erf(3) − 6 e⁻⁹/√π − 36 C_a/√π = erf(3) − 42 C_a/√π
    /// (C_a = e⁻⁹), the 3D counterpart of 1 − C_b = 1 − 10 C_a in the plane.
    fn gaussian_norm(h: f64, ca: f64) -> f64 {
        let sqrt_pi = PI.sqrt();
        let integral = erf(3.0) - 42.0 * ca / sqrt_pi;
        1.0 / (PI * sqrt_pi * h * h * h) / integral
    }
    /// method.md (2.2) in 3D: 21/(16π h³).
    fn wendland_c2_norm(h: f64) -> f64 {
        21.0 / (16.0 * PI * h * h * h)
    }
    /// method.md (2.3) in 3D: 1/(π h³).
    fn cubic_spline_norm(h: f64) -> f64 {
        1.0 / (PI * h * h * h)
    }
}

/// erf(x) = 2/√π Σ_n (−1)ⁿ x^(2n+1)/(n! (2n+1)), summed until the terms stop changing the
/// sum (for the Gaussian's truncation at x = 3 the largest term is about 10³, so the sum
/// keeps about 13 digits, more than the normalisation needs).
fn erf(x: f64) -> f64 {
    let (mut term, mut sum, x2) = (x, x, x * x);
    for n in 1..200 {
        term *= -x2 / n as f64;
        let add = term / (2 * n + 1) as f64;
        if sum + add == sum {
            break;
        }
        sum += add;
    }
    2.0 / PI.sqrt() * sum
}

impl CoordsTensor for glam::DMat3 {
    const ZERO: Self = glam::DMat3::ZERO;
    #[inline(always)]
    fn transpose(&self) -> Self {
        glam::DMat3::transpose(self)
    }
    #[inline(always)]
    fn trace(&self) -> f64 {
        self.x_axis.x + self.y_axis.y + self.z_axis.z
    }
    #[inline(always)]
    fn double_dot_self(&self) -> f64 {
        self.x_axis.length_squared() + self.y_axis.length_squared() + self.z_axis.length_squared()
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize, usize) -> f64) -> Self {
        let mut col = |c| glam::DVec3::new(f(0, c), f(1, c), f(2, c));
        let x = col(0);
        let y = col(1);
        glam::DMat3::from_cols(x, y, col(2))
    }
    #[inline(always)]
    fn get(&self, r: usize, c: usize) -> f64 {
        self.col(c)[r]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_keep_the_bits() {
        let v = glam::DVec2::new(0.1, -3.7e-9);
        assert_eq!(D2::coords(D2::real(v)), v);
        assert_eq!(D2::vector_from_slice(&[0.1, -3.7e-9]), Some(v));
        assert_eq!(D2::vector_from_slice(&[1.0, 2.0, 3.0]), None);
    }

    #[test]
    fn tensor_contractions() {
        let a = glam::DMat2::from_cols(glam::DVec2::new(1.0, 2.0), glam::DVec2::new(3.0, 4.0));
        assert_eq!(a.trace(), 5.0);
        assert_eq!(a.double_dot_self(), 30.0);
        let b = glam::DMat3::from_cols(
            glam::DVec3::new(1.0, 2.0, 3.0),
            glam::DVec3::new(4.0, 5.0, 6.0),
            glam::DVec3::new(7.0, 8.0, 9.0),
        );
        assert_eq!(b.trace(), 15.0);
        assert_eq!(b.double_dot_self(), 285.0);
        assert_eq!(b.transpose().x_axis, glam::DVec3::new(1.0, 4.0, 7.0));
    }

    #[test]
    fn conversions_keep_the_bits_in_3d() {
        let v = glam::DVec3::new(0.1, -3.7e-9, 2.5);
        assert_eq!(D3::coords(D3::real(v)), v);
        assert_eq!(D3::vector_from_slice(&[0.1, -3.7e-9, 2.5]), Some(v));
        assert_eq!(D3::vector_from_slice(&[1.0, 2.0]), None);
    }

    #[test]
    fn the_series_gives_erf() {
        // erf(0) = 0; erf is odd; erf(1) and erf(3) to 13 digits (Abramowitz & Stegun,
        // Table 7.1: erf(1) = 0.8427007929497149, erfc(3) = 2.209049699858544e-5).
        assert_eq!(erf(0.0), 0.0);
        assert_eq!(erf(-0.5), -erf(0.5));
        assert!((erf(1.0) - 0.842_700_792_949_714_9).abs() < 1e-13);
        assert!((1.0 - erf(3.0) - 2.209_049_699_858_544e-5).abs() < 1e-13);
    }
}

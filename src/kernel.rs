//! Smoothing kernels (method.md §2).
//!
//! Kernels are a trait with monomorphised implementations so the pair loops inline the
//! kernel evaluation; [`KernelKind`] is the case-file choice, turned into a concrete type
//! once per stage by [`with_kernel!`](crate::with_kernel).

use crate::dim::{DIM, Vector};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A radially symmetric smoothing kernel W(r, h) with compact support `SUPPORT · h`.
pub trait Kernel: Copy + Send + Sync {
    /// Name used in case files and reports.
    const NAME: &'static str;
    /// Support radius in units of h.
    const SUPPORT: f64;
    /// Builds the kernel for smoothing length `h` (m).
    fn new(h: f64) -> Self;
    /// Smoothing length h (m).
    fn h(&self) -> f64;
    /// W(r) (1/m^DIM); zero beyond the support.
    fn w(&self, r: f64) -> f64;
    /// dW/dr (1/m^(DIM+1)); zero beyond the support.
    fn dw_dr(&self, r: f64) -> f64;

    /// Support radius (m).
    #[inline(always)]
    fn radius(&self) -> f64 {
        Self::SUPPORT * self.h()
    }
    /// W and dW/dr together (one transcendental evaluation where the kernel has one).
    #[inline(always)]
    fn w_and_dw(&self, r: f64) -> (f64, f64) {
        (self.w(r), self.dw_dr(r))
    }
    /// W and F = (dW/dr)/r from the squared distance, so that ∇_i W_ij = F r_ij. Kernels
    /// override it to avoid the square root and the division where they can. F(0) is the
    /// limit r → 0 (finite for these kernels); r_ij = 0 makes the gradient zero anyway.
    #[inline(always)]
    fn w_and_f(&self, r2: f64) -> (f64, f64) {
        let r = r2.sqrt();
        let (w, dw) = self.w_and_dw(r);
        (w, if r > 0.0 { dw / r } else { 0.0 })
    }
    /// ∇_i W_ij = dW/dr · r_ij/|r_ij| (zero at r = 0).
    #[inline(always)]
    fn grad(&self, rij: Vector, r: f64) -> Vector {
        if r > 0.0 {
            rij * (self.dw_dr(r) / r)
        } else {
            Vector::ZERO
        }
    }
}

/// The kernel chosen in a case file (`numerics.kernel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// method.md §2 modified Gaussian, support 3h (the paper's kernel).
    #[default]
    Gaussian,
    /// Wendland C2 (quintic), support 2h.
    WendlandC2,
    /// Monaghan's cubic B-spline, support 2h.
    CubicSpline,
}

impl KernelKind {
    /// Support radius in units of h.
    pub fn support(self) -> f64 {
        match self {
            KernelKind::Gaussian => Gaussian::SUPPORT,
            KernelKind::WendlandC2 => WendlandC2::SUPPORT,
            KernelKind::CubicSpline => CubicSpline::SUPPORT,
        }
    }
    /// The h/dx range in which the kernel is known to behave (used for warnings).
    pub fn sensible_h_over_dx(self) -> (f64, f64) {
        match self {
            KernelKind::Gaussian => (0.9, 1.5),
            KernelKind::WendlandC2 => (1.2, 2.2),
            KernelKind::CubicSpline => (1.0, 1.5),
        }
    }
}

/// Runs `$body` with `$k` bound to the concrete kernel of `$kind` and smoothing length `$h`.
#[macro_export]
macro_rules! with_kernel {
    ($kind:expr, $h:expr, $k:ident => $body:expr) => {
        match $kind {
            $crate::kernel::KernelKind::Gaussian => {
                let $k = <$crate::kernel::Gaussian as $crate::kernel::Kernel>::new($h);
                $body
            }
            $crate::kernel::KernelKind::WendlandC2 => {
                let $k = <$crate::kernel::WendlandC2 as $crate::kernel::Kernel>::new($h);
                $body
            }
            $crate::kernel::KernelKind::CubicSpline => {
                let $k = <$crate::kernel::CubicSpline as $crate::kernel::Kernel>::new($h);
                $body
            }
        }
    };
}

/// method.md §2: the truncated, renormalised Gaussian
/// W = α (exp(−q²) − C_a)/(1 − C_b) for q = r/h ≤ 3, C_a = e⁻⁹, C_b = 10 C_a, α = 1/(π h²).
/// C_b makes the 2D integral exactly one.
#[derive(Debug, Clone, Copy)]
pub struct Gaussian {
    h: f64,
    inv_h: f64,
    norm: f64,
    ca: f64,
}

impl Gaussian {
    /// (α/(1 − C_b), 1/h, C_a) of the method.md §2 formula, for the lane-wise evaluation.
    pub fn coefficients(&self) -> (f64, f64, f64) {
        (self.norm, self.inv_h, self.ca)
    }
}

impl Kernel for Gaussian {
    const NAME: &'static str = "gaussian";
    const SUPPORT: f64 = 3.0;
    fn new(h: f64) -> Self {
        const {
            assert!(
                DIM == 2,
                "the method.md §2 Gaussian normalisation is the 2D one"
            )
        };
        let ca = (-9.0f64).exp();
        let cb = 10.0 * ca;
        Self {
            h,
            inv_h: 1.0 / h,
            norm: 1.0 / (PI * h * h) / (1.0 - cb),
            ca,
        }
    }
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q > 3.0 {
            0.0
        } else {
            self.norm * ((-q * q).exp() - self.ca)
        }
    }
    #[inline(always)]
    fn dw_dr(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q > 3.0 {
            0.0
        } else {
            -2.0 * q * self.inv_h * self.norm * (-q * q).exp()
        }
    }
    #[inline(always)]
    fn w_and_dw(&self, r: f64) -> (f64, f64) {
        let q = r * self.inv_h;
        if q > 3.0 {
            (0.0, 0.0)
        } else {
            let e = self.norm * (-q * q).exp();
            (e - self.norm * self.ca, -2.0 * q * self.inv_h * e)
        }
    }
    #[inline(always)]
    fn w_and_f(&self, r2: f64) -> (f64, f64) {
        let q2 = r2 * self.inv_h * self.inv_h;
        if q2 > 9.0 {
            (0.0, 0.0)
        } else {
            let e = self.norm * (-q2).exp();
            (e - self.norm * self.ca, -2.0 * self.inv_h * self.inv_h * e)
        }
    }
}

/// Wendland C2: W = α_d (1 − q/2)⁴ (2q + 1) for q ≤ 2, α_d = 7/(4π h²) in 2D.
#[derive(Debug, Clone, Copy)]
pub struct WendlandC2 {
    h: f64,
    inv_h: f64,
    norm: f64,
}

impl WendlandC2 {
    /// (α_d, 1/h), for the lane-wise evaluation.
    pub fn coefficients(&self) -> (f64, f64) {
        (self.norm, self.inv_h)
    }
}

impl Kernel for WendlandC2 {
    const NAME: &'static str = "wendland-c2";
    const SUPPORT: f64 = 2.0;
    fn new(h: f64) -> Self {
        let norm = match DIM {
            2 => 7.0 / (4.0 * PI * h * h),
            _ => 21.0 / (16.0 * PI * h * h * h),
        };
        Self {
            h,
            inv_h: 1.0 / h,
            norm,
        }
    }
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            0.0
        } else {
            let t = 1.0 - 0.5 * q;
            let t2 = t * t;
            self.norm * t2 * t2 * (2.0 * q + 1.0)
        }
    }
    #[inline(always)]
    fn dw_dr(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            0.0
        } else {
            let t = 1.0 - 0.5 * q;
            -5.0 * q * t * t * t * self.norm * self.inv_h
        }
    }
    #[inline(always)]
    fn w_and_f(&self, r2: f64) -> (f64, f64) {
        let q = r2.sqrt() * self.inv_h;
        if q >= 2.0 {
            (0.0, 0.0)
        } else {
            let t = 1.0 - 0.5 * q;
            let t3 = t * t * t;
            (
                self.norm * t3 * t * (2.0 * q + 1.0),
                -5.0 * t3 * self.norm * self.inv_h * self.inv_h,
            )
        }
    }
}

/// Monaghan's cubic spline: σ [1 − 1.5q² + 0.75q³] for q < 1, σ 0.25 (2 − q)³ for 1 ≤ q < 2,
/// σ = 10/(7π h²) in 2D.
#[derive(Debug, Clone, Copy)]
pub struct CubicSpline {
    h: f64,
    inv_h: f64,
    norm: f64,
}

impl Kernel for CubicSpline {
    const NAME: &'static str = "cubic-spline";
    const SUPPORT: f64 = 2.0;
    fn new(h: f64) -> Self {
        let norm = match DIM {
            2 => 10.0 / (7.0 * PI * h * h),
            _ => 1.0 / (PI * h * h * h),
        };
        Self {
            h,
            inv_h: 1.0 / h,
            norm,
        }
    }
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q < 1.0 {
            self.norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            self.norm * 0.25 * t * t * t
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn dw_dr(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let d = if q < 1.0 {
            -3.0 * q + 2.25 * q * q
        } else if q < 2.0 {
            let t = 2.0 - q;
            -0.75 * t * t
        } else {
            0.0
        };
        self.norm * self.inv_h * d
    }
}

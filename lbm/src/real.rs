//! Storage precision and the arithmetic type of the kernels.
//!
//! Populations are stored as `f32` or `f64` ([`Storage`]) and always computed
//! on in `f64`. They are stored shifted by their rest-state weight,
//! $\tilde f_i = f_i - w_i$, so that `f32` storage keeps the small deviations
//! from rest that carry the flow (the "DDF shifting" of FluidX3D).
//!
//! The collision code is written once, generic over [`Num`]: `f64` for single
//! cells (boundary-adjacent cells, post-processing, the portable sweep) and
//! the SIMD bundles of [`crate::lanes`] for the bulk.

use crate::collision::Operator;
use crate::kernel::{ObstacleMomentum, Simd, Sweep};
use crate::sparse::SparseSweep;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// Storage precision of the populations and stored macroscopic fields.
pub trait Storage:
    Copy
    + Send
    + Sync
    + Default
    + PartialEq
    + std::fmt::Debug
    + serde::Serialize
    + serde::de::DeserializeOwned
    + 'static
{
    /// Name used in reports: `f32` or `f64`.
    const NAME: &'static str;
    /// Bytes per stored value.
    const BYTES: usize;
    fn to_f64(self) -> f64;
    fn from_f64(v: f64) -> Self;
    /// One stream-collide sweep over every row ([`crate::kernel::sweep`]).
    /// A method of the two (non-generic) implementations so that the
    /// kernels are compiled once, in this crate, and not again in every
    /// crate that steps a [`crate::Fluid`].
    #[doc(hidden)]
    fn sweep(s: &Sweep<Self>, op: Operator, odd: bool, les: bool, simd: Simd) -> ObstacleMomentum;
    /// One stream-collide sweep of the sparse layout ([`crate::sparse::sweep`]),
    /// compiled in this crate for the same reason.
    #[doc(hidden)]
    fn sparse_sweep(s: &SparseSweep<Self>, op: Operator, odd: bool, les: bool, simd: Simd);
}

impl Storage for f64 {
    const NAME: &'static str = "f64";
    const BYTES: usize = 8;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    fn sweep(s: &Sweep<f64>, op: Operator, odd: bool, les: bool, simd: Simd) -> ObstacleMomentum {
        crate::kernel::sweep(s, op, odd, les, simd)
    }
    fn sparse_sweep(s: &SparseSweep<f64>, op: Operator, odd: bool, les: bool, simd: Simd) {
        crate::sparse::sweep(s, op, odd, les, simd)
    }
}

impl Storage for f32 {
    const NAME: &'static str = "f32";
    const BYTES: usize = 4;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    fn sweep(s: &Sweep<f32>, op: Operator, odd: bool, les: bool, simd: Simd) -> ObstacleMomentum {
        crate::kernel::sweep(s, op, odd, les, simd)
    }
    fn sparse_sweep(s: &SparseSweep<f32>, op: Operator, odd: bool, les: bool, simd: Simd) {
        crate::sparse::sweep(s, op, odd, les, simd)
    }
}

/// Arithmetic the collision kernels are written in.
pub trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    fn splat(v: f64) -> Self;
    fn sqrt(self) -> Self;
    fn max(self, other: Self) -> Self;
    /// `self * a + b` with one rounding (fused multiply-add).
    fn mul_add(self, a: Self, b: Self) -> Self;
}

impl Num for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    /// `self > other ? self : other`, the per-lane rule of the SIMD bundles.
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if self > other { self } else { other }
    }
    /// One `vfmadd` where the sweep is compiled for AVX2/AVX-512; the
    /// (exactly rounded, slower) library `fma` on the portable path.
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f64::mul_add(self, a, b)
    }
}

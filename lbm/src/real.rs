//! Storage precision and the arithmetic type of the kernels.
//!
//! Populations are stored as `f32` or `f64` ([`Storage`]). They are computed
//! on in `f64` unless the fluid asks for [`Arithmetic::F32`] with `f32`
//! storage: then the bulk cells of the dense sweep are computed in `f32`
//! (twice the cells per SIMD register). They are stored shifted by their
//! rest-state weight,
//! $\tilde f_i = f_i - w_i$, so that `f32` storage keeps the small deviations
//! from rest that carry the flow (the "DDF shifting" of FluidX3D).
//!
//! The collision code is written once, generic over [`Num`]: `f64` for single
//! cells (post-processing, the portable sweep), `f32` for the portable
//! sweep in `f32` arithmetic, and the SIMD bundles of [`crate::lanes`] for
//! the vector sweeps.

use crate::collision::Operator;
use crate::kernel::{ObstacleMomentum, Simd, Sweep};
use crate::lanes::{F32Lanes, F64Lanes};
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
    /// `arith` is the arithmetic of the bulk cells; `f64` storage always
    /// computes in `f64` ([`crate::Fluid`] refuses [`Arithmetic::F32`] with it).
    #[doc(hidden)]
    fn sweep(
        s: &Sweep<Self>,
        op: Operator,
        odd: bool,
        les: bool,
        simd: Simd,
        arith: Arithmetic,
    ) -> ObstacleMomentum;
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
    fn sweep(
        s: &Sweep<f64>,
        op: Operator,
        odd: bool,
        les: bool,
        simd: Simd,
        _arith: Arithmetic,
    ) -> ObstacleMomentum {
        crate::kernel::sweep::<f64, F64Lanes>(s, op, odd, les, simd)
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
    fn sweep(
        s: &Sweep<f32>,
        op: Operator,
        odd: bool,
        les: bool,
        simd: Simd,
        arith: Arithmetic,
    ) -> ObstacleMomentum {
        match arith {
            Arithmetic::F64 => crate::kernel::sweep::<f32, F64Lanes>(s, op, odd, les, simd),
            Arithmetic::F32 => crate::kernel::sweep::<f32, F32Lanes>(s, op, odd, les, simd),
        }
    }
    fn sparse_sweep(s: &SparseSweep<f32>, op: Operator, odd: bool, les: bool, simd: Simd) {
        crate::sparse::sweep(s, op, odd, les, simd)
    }
}

/// Arithmetic of the bulk cells of the dense sweep ([`crate::kernel`]).
///
/// - `F64` (the default): every cell is computed in `f64`, whatever the
///   storage; the results do not depend on the instruction set.
/// - `F32`: with `f32` storage, the dense sweep's cells are computed in
///   `f32`, 16 cells per AVX-512 register and 8 per AVX2 register, which
///   roughly halves the instructions of the bulk sweep. The cells next to
///   walls and faces take the per-link path in the same `f32` lanes (its
///   bounce-back terms and wall momentum in `f64`); the post-processing
///   (fields, stress, eddy viscosity), the open boundaries' reconstruction
///   and the sparse layout stay `f64`. Results are bitwise the same on every
///   instruction set (portable scalar `f32`, AVX2, AVX-512), but not the
///   same as with `F64`.
///
/// `F32` with `f64` storage is refused by [`crate::Fluid::new`] and
/// [`crate::Fluid::set_arithmetic`]: `f64` storage is for `f64` results.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Arithmetic {
    #[default]
    F64,
    F32,
}

impl Arithmetic {
    /// `f64` or `f32`.
    pub fn name(self) -> &'static str {
        match self {
            Arithmetic::F64 => "f64",
            Arithmetic::F32 => "f32",
        }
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
    /// The smallest value a denominator of the kernels is clamped to (the
    /// WALE ratio, [`crate::wale::eddy_viscosity_ratio`]): `1e-300` for `f64`
    /// arithmetic, `1e-36` for `f32` (normal in `f32`, whose smallest normal
    /// is 1.2e-38; `1e-300` would round to 0 there and give 0/0).
    const TINY: f64;
    /// `v` rounded to the arithmetic's precision, in every lane.
    fn splat(v: f64) -> Self;
    fn sqrt(self) -> Self;
    fn max(self, other: Self) -> Self;
    /// `self * a + b` with one rounding (fused multiply-add).
    fn mul_add(self, a: Self, b: Self) -> Self;
}

impl Num for f64 {
    const TINY: f64 = 1e-300;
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

impl Num for f32 {
    const TINY: f64 = 1e-36;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    /// `self > other ? self : other`, as the SIMD bundles.
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if self > other { self } else { other }
    }
    /// Exactly rounded, as `vfmadd` of the bundles (the library `fmaf` on
    /// the portable path).
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f32::mul_add(self, a, b)
    }
}

//! Storage precision and the arithmetic type of the kernels.
//!
//! Populations are stored as `f32` or `f64` ([`Storage`]) and always computed
//! on in `f64`. They are stored shifted by their rest-state weight,
//! $\tilde f_i = f_i - w_i$, so that `f32` storage keeps the small deviations
//! from rest that carry the flow (the "DDF shifting" of FluidX3D).
//!
//! The collision code is written once, generic over [`Num`]: `f64` for single
//! cells (boundary-adjacent cells, post-processing) and [`Lanes`], a bundle of
//! [`LANES`] consecutive cells whose element-wise loops the compiler turns into
//! SIMD instructions, for the bulk.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// Storage precision of the populations and stored macroscopic fields.
pub trait Storage: Copy + Send + Sync + Default + PartialEq + std::fmt::Debug + 'static {
    /// Name used in reports: `f32` or `f64`.
    const NAME: &'static str;
    /// Bytes per stored value.
    const BYTES: usize;
    fn to_f64(self) -> f64;
    fn from_f64(v: f64) -> Self;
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
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
}

/// Number of consecutive cells processed together in the bulk kernel.
pub const LANES: usize = 8;

/// [`LANES`] values, one per cell, combined element by element.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(64))]
pub struct Lanes(pub [f64; LANES]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                let mut r = [0.0; LANES];
                for l in 0..LANES {
                    r[l] = self.0[l] $op o.0[l];
                }
                Lanes(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        let mut r = self.0;
        for v in r.iter_mut() {
            *v = -*v;
        }
        Lanes(r)
    }
}

impl AddAssign for Lanes {
    #[inline(always)]
    fn add_assign(&mut self, o: Lanes) {
        for l in 0..LANES {
            self.0[l] += o.0[l];
        }
    }
}

impl Num for Lanes {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let mut r = self.0;
        for v in r.iter_mut() {
            *v = v.sqrt();
        }
        Lanes(r)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let mut r = self.0;
        for l in 0..LANES {
            r[l] = if r[l] > o.0[l] { r[l] } else { o.0[l] };
        }
        Lanes(r)
    }
}

//! Bundles of consecutive cells for the bulk sweep: one SIMD register of
//! `f64` or `f32`, one value per cell.
//!
//! The collision ([`crate::collision::collide`]) is written once, generic
//! over [`Num`]; the sweep runs it on a [`Bundle`] of [`Bundle::LANES`]
//! cells:
//!
//! | bundle | lanes | instruction set |
//! |---|---|---|
//! | `f64` | 1 | any (the portable path) |
//! | [`F64x4`] | 4 | AVX2 + FMA (`__m256d`) |
//! | [`F64x8`] | 8 | AVX-512F (`__m512d`) |
//! | `f32` | 1 | any (the portable path in `f32` arithmetic) |
//! | [`F32x8`] | 8 | AVX2 + FMA (`__m256`) |
//! | [`F32x16`] | 16 | AVX-512F (`__m512`) |
//!
//! The `f32` bundles are the bulk arithmetic of [`crate::Arithmetic::F32`]
//! ([`F32Lanes`]); the `f64` ones that of [`crate::Arithmetic::F64`]
//! ([`F64Lanes`]). Both load and store arrays of either [`Storage`] type
//! (the populations and the WALE velocity are of the storage type, the
//! force field is `f64`), converting with round-to-nearest as `as` does.
//!
//! Every operation is the IEEE operation of the scalar code (add, sub, mul,
//! div, sqrt, max, and fused multiply-add, exactly rounded everywhere), so
//! all bundles give bitwise the same results. The vector types wrap `std::arch` intrinsics: the compiler
//! gets vector code directly instead of re-vectorizing long scalar blocks.
//!
//! **Invariant.** A value of [`F64x4`], [`F64x8`], [`F32x8`] or [`F32x16`] may only be made inside
//! code that runs after [`crate::kernel::Simd::detect`] found the instruction
//! set (the sweep's `row_avx2` / `row_avx512` and tests that check first).

use crate::real::{Num, Storage};

/// A bundle of [`Bundle::LANES`] cells, loaded from and stored to the
/// population arrays.
pub trait Bundle: Num + Send + Sync + 'static {
    /// Cells per bundle.
    const LANES: usize;
    /// `LANES` consecutive values of an array of `T` from `p`, widened to `f64`.
    ///
    /// # Safety
    /// `p .. p + LANES` must be readable.
    unsafe fn load<T: Storage>(p: *const T) -> Self;
    /// Store the bundle to `p .. p + LANES`, rounded to `T`.
    ///
    /// # Safety
    /// `p .. p + LANES` must be writable, and no other thread may access it.
    unsafe fn store<T: Storage>(self, p: *mut T);
    /// The first `k <= LANES` values from `p` (the other lanes 0; nothing
    /// beyond `p + k` is touched).
    ///
    /// # Safety
    /// `p .. p + k` must be readable.
    unsafe fn load_n<T: Storage>(p: *const T, k: usize) -> Self;
    /// Store the first `k <= LANES` lanes to `p .. p + k`.
    ///
    /// # Safety
    /// As [`Bundle::store`] for `p .. p + k`.
    unsafe fn store_n<T: Storage>(self, p: *mut T, k: usize);
    /// The bundle with lane `l < LANES` replaced by `e`.
    fn set_lane(self, l: usize, e: f64) -> Self;
    /// $[e, v_0, \dots, v_{L-2}]$: every lane moved up by one, `e` in lane 0.
    fn shift_up(self, e: f64) -> Self;
    /// $[v_1, \dots, v_{L-1}, e]$: every lane moved down by one, `e` in the last lane.
    fn shift_down(self, e: f64) -> Self;
    /// Lane `l < LANES`.
    fn lane(self, l: usize) -> f64;
    /// Lane `l` of `other` where bit `l` of `mask` is set, else of `self`.
    fn blend(self, other: Self, mask: u32) -> Self;
    /// Lane `l` from `base[idx[l]]`, widened to `f64` (the sparse layout's
    /// neighbour reads).
    ///
    /// # Safety
    /// `idx .. idx + LANES` must be readable and every `base + idx[l]` too.
    unsafe fn gather<T: Storage>(base: *const T, idx: *const i32) -> Self;
    /// Lane `l` to `base[idx[l]]`, rounded to `T`; the indices must differ.
    ///
    /// # Safety
    /// As [`Bundle::gather`], writable, and no other thread may access the
    /// targets.
    unsafe fn scatter<T: Storage>(self, base: *mut T, idx: *const i32);
}

impl Bundle for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    unsafe fn load<T: Storage>(p: *const T) -> f64 {
        unsafe { *p }.to_f64()
    }
    #[inline(always)]
    unsafe fn store<T: Storage>(self, p: *mut T) {
        unsafe { *p = T::from_f64(self) }
    }
    #[inline(always)]
    unsafe fn load_n<T: Storage>(p: *const T, k: usize) -> f64 {
        if k > 0 { unsafe { *p }.to_f64() } else { 0.0 }
    }
    #[inline(always)]
    unsafe fn store_n<T: Storage>(self, p: *mut T, k: usize) {
        if k > 0 {
            unsafe { *p = T::from_f64(self) }
        }
    }
    #[inline(always)]
    fn set_lane(self, _: usize, e: f64) -> f64 {
        e
    }
    #[inline(always)]
    fn shift_up(self, e: f64) -> f64 {
        e
    }
    #[inline(always)]
    fn shift_down(self, e: f64) -> f64 {
        e
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn blend(self, other: f64, mask: u32) -> f64 {
        if mask & 1 != 0 { other } else { self }
    }
    #[inline(always)]
    unsafe fn gather<T: Storage>(base: *const T, idx: *const i32) -> f64 {
        unsafe { *base.offset(*idx as isize) }.to_f64()
    }
    #[inline(always)]
    unsafe fn scatter<T: Storage>(self, base: *mut T, idx: *const i32) {
        unsafe { *base.offset(*idx as isize) = T::from_f64(self) }
    }
}

/// The bundles of one arithmetic, per instruction set: what the sweep
/// ([`crate::kernel::sweep`]) runs its bulk cells on.
pub trait Lanes: 'static {
    /// Portable path (one cell).
    type Portable: Bundle;
    /// AVX2 + FMA.
    #[cfg(target_arch = "x86_64")]
    type Avx2: Bundle;
    /// AVX-512F.
    #[cfg(target_arch = "x86_64")]
    type Avx512: Bundle;
}

/// `f64` arithmetic: `f64`, [`F64x4`], [`F64x8`].
pub struct F64Lanes;

/// `f32` arithmetic: `f32`, [`F32x8`], [`F32x16`].
pub struct F32Lanes;

impl Lanes for F64Lanes {
    type Portable = f64;
    #[cfg(target_arch = "x86_64")]
    type Avx2 = F64x4;
    #[cfg(target_arch = "x86_64")]
    type Avx512 = F64x8;
}

impl Lanes for F32Lanes {
    type Portable = f32;
    #[cfg(target_arch = "x86_64")]
    type Avx2 = F32x8;
    #[cfg(target_arch = "x86_64")]
    type Avx512 = F32x16;
}

/// One `f32` cell: the portable path of `f32` arithmetic. Conversions from
/// and to `f64` arrays round to nearest, as the vector conversions.
impl Bundle for f32 {
    const LANES: usize = 1;
    #[inline(always)]
    unsafe fn load<T: Storage>(p: *const T) -> f32 {
        unsafe { *p }.to_f64() as f32
    }
    #[inline(always)]
    unsafe fn store<T: Storage>(self, p: *mut T) {
        unsafe { *p = T::from_f64(self as f64) }
    }
    #[inline(always)]
    unsafe fn load_n<T: Storage>(p: *const T, k: usize) -> f32 {
        if k > 0 {
            unsafe { *p }.to_f64() as f32
        } else {
            0.0
        }
    }
    #[inline(always)]
    unsafe fn store_n<T: Storage>(self, p: *mut T, k: usize) {
        if k > 0 {
            unsafe { *p = T::from_f64(self as f64) }
        }
    }
    #[inline(always)]
    fn set_lane(self, _: usize, e: f64) -> f32 {
        e as f32
    }
    #[inline(always)]
    fn shift_up(self, e: f64) -> f32 {
        e as f32
    }
    #[inline(always)]
    fn shift_down(self, e: f64) -> f32 {
        e as f32
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn blend(self, other: f32, mask: u32) -> f32 {
        if mask & 1 != 0 { other } else { self }
    }
    #[inline(always)]
    unsafe fn gather<T: Storage>(base: *const T, idx: *const i32) -> f32 {
        unsafe { *base.offset(*idx as isize) }.to_f64() as f32
    }
    #[inline(always)]
    unsafe fn scatter<T: Storage>(self, base: *mut T, idx: *const i32) {
        unsafe { *base.offset(*idx as isize) = T::from_f64(self as f64) }
    }
}

/// Lane `l` of a bundle, through memory (for the rare single-lane stores).
#[inline(always)]
fn lane_of<V: Bundle>(v: V, l: usize) -> f64 {
    let mut buf = [0.0f64; 16];
    debug_assert!(V::LANES <= buf.len() && l < V::LANES);
    // SAFETY: the buffer holds 16 >= LANES values
    unsafe { v.store(buf.as_mut_ptr()) };
    buf[l]
}

#[cfg(target_arch = "x86_64")]
pub use x86::{F32x8, F32x16, F64x4, F64x8};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Bundle, lane_of};
    use crate::real::{Num, Storage};
    use std::arch::x86_64::*;
    use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

    /// Four cells in an AVX register.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4(__m256d);

    /// Eight cells in an AVX-512 register.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x8(__m512d);

    /// Eight `f32` cells in an AVX register.
    #[derive(Clone, Copy, Debug)]
    pub struct F32x8(__m256);

    /// Sixteen `f32` cells in an AVX-512 register.
    #[derive(Clone, Copy, Debug)]
    pub struct F32x16(__m512);

    /// The arithmetic of a bundle type from its intrinsics.
    macro_rules! bundle_arith {
        ($t:ident, $scalar:ty, $add:ident, $sub:ident, $mul:ident, $div:ident, $xor:ident, $set1:ident,
         $sqrt:ident, $max:ident, $fma:ident) => {
            // SAFETY (all blocks below): values of this type exist only on a
            // CPU with the instruction set (module invariant).
            impl Add for $t {
                type Output = $t;
                #[inline(always)]
                fn add(self, o: $t) -> $t {
                    $t(unsafe { $add(self.0, o.0) })
                }
            }
            impl Sub for $t {
                type Output = $t;
                #[inline(always)]
                fn sub(self, o: $t) -> $t {
                    $t(unsafe { $sub(self.0, o.0) })
                }
            }
            impl Mul for $t {
                type Output = $t;
                #[inline(always)]
                fn mul(self, o: $t) -> $t {
                    $t(unsafe { $mul(self.0, o.0) })
                }
            }
            impl Div for $t {
                type Output = $t;
                #[inline(always)]
                fn div(self, o: $t) -> $t {
                    $t(unsafe { $div(self.0, o.0) })
                }
            }
            impl Neg for $t {
                type Output = $t;
                /// Sign flip, as scalar negation.
                #[inline(always)]
                fn neg(self) -> $t {
                    $t(unsafe { $xor(self.0, $set1(-0.0 as $scalar)) })
                }
            }
            impl AddAssign for $t {
                #[inline(always)]
                fn add_assign(&mut self, o: $t) {
                    *self = *self + o;
                }
            }
            impl Num for $t {
                const TINY: f64 = <$scalar as Num>::TINY;
                #[inline(always)]
                fn splat(v: f64) -> $t {
                    $t(unsafe { $set1(v as $scalar) })
                }
                #[inline(always)]
                fn sqrt(self) -> $t {
                    $t(unsafe { $sqrt(self.0) })
                }
                /// `self > o ? self : o` per lane, as [`f64::max`] on
                /// non-NaN input.
                #[inline(always)]
                fn max(self, o: $t) -> $t {
                    $t(unsafe { $max(self.0, o.0) })
                }
                #[inline(always)]
                fn mul_add(self, a: $t, b: $t) -> $t {
                    $t(unsafe { $fma(self.0, a.0, b.0) })
                }
            }
        };
    }

    bundle_arith!(
        F64x4,
        f64,
        _mm256_add_pd,
        _mm256_sub_pd,
        _mm256_mul_pd,
        _mm256_div_pd,
        _mm256_xor_pd,
        _mm256_set1_pd,
        _mm256_sqrt_pd,
        _mm256_max_pd,
        _mm256_fmadd_pd
    );
    bundle_arith!(
        F64x8,
        f64,
        _mm512_add_pd,
        _mm512_sub_pd,
        _mm512_mul_pd,
        _mm512_div_pd,
        xor512,
        _mm512_set1_pd,
        _mm512_sqrt_pd,
        _mm512_max_pd,
        _mm512_fmadd_pd
    );

    bundle_arith!(
        F32x8,
        f32,
        _mm256_add_ps,
        _mm256_sub_ps,
        _mm256_mul_ps,
        _mm256_div_ps,
        _mm256_xor_ps,
        _mm256_set1_ps,
        _mm256_sqrt_ps,
        _mm256_max_ps,
        _mm256_fmadd_ps
    );
    bundle_arith!(
        F32x16,
        f32,
        _mm512_add_ps,
        _mm512_sub_ps,
        _mm512_mul_ps,
        _mm512_div_ps,
        xor512_ps,
        _mm512_set1_ps,
        _mm512_sqrt_ps,
        _mm512_max_ps,
        _mm512_fmadd_ps
    );

    /// Bitwise xor of floats with AVX-512F alone (`_mm512_xor_ps` needs DQ).
    #[inline(always)]
    unsafe fn xor512_ps(a: __m512, b: __m512) -> __m512 {
        unsafe {
            _mm512_castsi512_ps(_mm512_xor_si512(
                _mm512_castps_si512(a),
                _mm512_castps_si512(b),
            ))
        }
    }

    /// Bitwise xor of doubles with AVX-512F alone (`_mm512_xor_pd` needs DQ).
    #[inline(always)]
    unsafe fn xor512(a: __m512d, b: __m512d) -> __m512d {
        unsafe {
            _mm512_castsi512_pd(_mm512_xor_si512(
                _mm512_castpd_si512(a),
                _mm512_castpd_si512(b),
            ))
        }
    }

    impl Bundle for F64x4 {
        const LANES: usize = 4;
        #[inline(always)]
        unsafe fn load<T: Storage>(p: *const T) -> F64x4 {
            unsafe {
                if T::BYTES == 8 {
                    F64x4(_mm256_loadu_pd(p.cast()))
                } else {
                    F64x4(_mm256_cvtps_pd(_mm_loadu_ps(p.cast())))
                }
            }
        }
        #[inline(always)]
        unsafe fn store<T: Storage>(self, p: *mut T) {
            unsafe {
                if T::BYTES == 8 {
                    _mm256_storeu_pd(p.cast(), self.0)
                } else {
                    _mm_storeu_ps(p.cast(), _mm256_cvtpd_ps(self.0))
                }
            }
        }
        #[inline(always)]
        unsafe fn load_n<T: Storage>(p: *const T, k: usize) -> F64x4 {
            unsafe {
                let k = _mm_set1_epi32(k as i32);
                let m = _mm_cmpgt_epi32(k, _mm_setr_epi32(0, 1, 2, 3));
                if T::BYTES == 8 {
                    F64x4(_mm256_maskload_pd(p.cast(), _mm256_cvtepi32_epi64(m)))
                } else {
                    F64x4(_mm256_cvtps_pd(_mm_maskload_ps(p.cast(), m)))
                }
            }
        }
        #[inline(always)]
        unsafe fn store_n<T: Storage>(self, p: *mut T, k: usize) {
            unsafe {
                let k = _mm_set1_epi32(k as i32);
                let m = _mm_cmpgt_epi32(k, _mm_setr_epi32(0, 1, 2, 3));
                if T::BYTES == 8 {
                    _mm256_maskstore_pd(p.cast(), _mm256_cvtepi32_epi64(m), self.0)
                } else {
                    _mm_maskstore_ps(p.cast(), m, _mm256_cvtpd_ps(self.0))
                }
            }
        }
        #[inline(always)]
        fn set_lane(self, l: usize, e: f64) -> F64x4 {
            unsafe {
                let at = _mm256_cmpeq_epi64(
                    _mm256_set1_epi64x(l as i64),
                    _mm256_setr_epi64x(0, 1, 2, 3),
                );
                F64x4(_mm256_blendv_pd(
                    self.0,
                    _mm256_set1_pd(e),
                    _mm256_castsi256_pd(at),
                ))
            }
        }
        #[inline(always)]
        fn shift_up(self, e: f64) -> F64x4 {
            // [v3, v0, v1, v2], then e into lane 0
            unsafe {
                let r = _mm256_permute4x64_pd::<0b10_01_00_11>(self.0);
                F64x4(_mm256_blend_pd::<0b0001>(r, _mm256_set1_pd(e)))
            }
        }
        #[inline(always)]
        fn shift_down(self, e: f64) -> F64x4 {
            // [v1, v2, v3, v0], then e into lane 3
            unsafe {
                let r = _mm256_permute4x64_pd::<0b00_11_10_01>(self.0);
                F64x4(_mm256_blend_pd::<0b1000>(r, _mm256_set1_pd(e)))
            }
        }
        #[inline(always)]
        fn lane(self, l: usize) -> f64 {
            lane_of(self, l)
        }
        #[inline(always)]
        fn blend(self, other: F64x4, mask: u32) -> F64x4 {
            unsafe {
                let bits = _mm256_setr_epi64x(1, 2, 4, 8);
                let on = _mm256_cmpeq_epi64(
                    _mm256_and_si256(_mm256_set1_epi64x(mask as i64), bits),
                    bits,
                );
                F64x4(_mm256_blendv_pd(self.0, other.0, _mm256_castsi256_pd(on)))
            }
        }
        #[inline(always)]
        unsafe fn gather<T: Storage>(base: *const T, idx: *const i32) -> F64x4 {
            unsafe {
                let i = _mm_loadu_si128(idx.cast());
                if T::BYTES == 8 {
                    F64x4(_mm256_i32gather_pd::<8>(base.cast(), i))
                } else {
                    F64x4(_mm256_cvtps_pd(_mm_i32gather_ps::<4>(base.cast(), i)))
                }
            }
        }
        /// AVX2 has no scatter: four scalar stores.
        #[inline(always)]
        unsafe fn scatter<T: Storage>(self, base: *mut T, idx: *const i32) {
            let mut v = [0.0f64; 4];
            unsafe {
                self.store(v.as_mut_ptr());
                for (l, &vl) in v.iter().enumerate() {
                    *base.offset(*idx.add(l) as isize) = T::from_f64(vl);
                }
            }
        }
    }

    impl Bundle for F64x8 {
        const LANES: usize = 8;
        #[inline(always)]
        unsafe fn load<T: Storage>(p: *const T) -> F64x8 {
            unsafe {
                if T::BYTES == 8 {
                    F64x8(_mm512_loadu_pd(p.cast()))
                } else {
                    F64x8(_mm512_cvtps_pd(_mm256_loadu_ps(p.cast())))
                }
            }
        }
        #[inline(always)]
        unsafe fn store<T: Storage>(self, p: *mut T) {
            unsafe {
                if T::BYTES == 8 {
                    _mm512_storeu_pd(p.cast(), self.0)
                } else {
                    _mm256_storeu_ps(p.cast(), _mm512_cvtpd_ps(self.0))
                }
            }
        }
        #[inline(always)]
        unsafe fn load_n<T: Storage>(p: *const T, k: usize) -> F64x8 {
            let m = ((1u32 << k) - 1) as u16;
            unsafe {
                if T::BYTES == 8 {
                    F64x8(_mm512_maskz_loadu_pd(m as u8, p.cast()))
                } else {
                    let v = _mm512_maskz_loadu_ps(m, p.cast());
                    F64x8(_mm512_cvtps_pd(_mm512_castps512_ps256(v)))
                }
            }
        }
        #[inline(always)]
        unsafe fn store_n<T: Storage>(self, p: *mut T, k: usize) {
            let m = ((1u32 << k) - 1) as u16;
            unsafe {
                if T::BYTES == 8 {
                    _mm512_mask_storeu_pd(p.cast(), m as u8, self.0)
                } else {
                    let v = _mm512_castps256_ps512(_mm512_cvtpd_ps(self.0));
                    _mm512_mask_storeu_ps(p.cast(), m, v)
                }
            }
        }
        #[inline(always)]
        fn set_lane(self, l: usize, e: f64) -> F64x8 {
            unsafe { F64x8(_mm512_mask_broadcastsd_pd(self.0, 1u8 << l, _mm_set_sd(e))) }
        }
        #[inline(always)]
        fn shift_up(self, e: f64) -> F64x8 {
            // lanes 7.. of the 16-lane concatenation [e x 8, v]
            unsafe {
                let (v, e) = (
                    _mm512_castpd_si512(self.0),
                    _mm512_castpd_si512(_mm512_set1_pd(e)),
                );
                F64x8(_mm512_castsi512_pd(_mm512_alignr_epi64::<7>(v, e)))
            }
        }
        #[inline(always)]
        fn shift_down(self, e: f64) -> F64x8 {
            // lanes 1.. of the 16-lane concatenation [v, e x 8]
            unsafe {
                let (v, e) = (
                    _mm512_castpd_si512(self.0),
                    _mm512_castpd_si512(_mm512_set1_pd(e)),
                );
                F64x8(_mm512_castsi512_pd(_mm512_alignr_epi64::<1>(e, v)))
            }
        }
        #[inline(always)]
        fn lane(self, l: usize) -> f64 {
            lane_of(self, l)
        }
        #[inline(always)]
        fn blend(self, other: F64x8, mask: u32) -> F64x8 {
            unsafe { F64x8(_mm512_mask_blend_pd(mask as u8, self.0, other.0)) }
        }
        #[inline(always)]
        unsafe fn gather<T: Storage>(base: *const T, idx: *const i32) -> F64x8 {
            unsafe {
                let i = _mm256_loadu_si256(idx.cast());
                if T::BYTES == 8 {
                    F64x8(_mm512_i32gather_pd::<8>(i, base.cast()))
                } else {
                    F64x8(_mm512_cvtps_pd(_mm256_i32gather_ps::<4>(base.cast(), i)))
                }
            }
        }
        #[inline(always)]
        unsafe fn scatter<T: Storage>(self, base: *mut T, idx: *const i32) {
            unsafe {
                let i = _mm256_loadu_si256(idx.cast());
                if T::BYTES == 8 {
                    _mm512_i32scatter_pd::<8>(base.cast(), i, self.0)
                } else {
                    // the low 8 of 16 f32 lanes
                    let v = _mm512_castps256_ps512(_mm512_cvtpd_ps(self.0));
                    _mm512_mask_i32scatter_ps::<4>(
                        base.cast(),
                        0x00ff,
                        _mm512_castsi256_si512(i),
                        v,
                    )
                }
            }
        }
    }

    /// Lane `l` from `base[idx[l]]` for the `f32` bundles, one lane at a
    /// time (the sparse layout, their only user of gathers, runs in `f64`).
    #[inline(always)]
    unsafe fn gather_f32<V: Bundle, T: Storage>(base: *const T, idx: *const i32) -> V {
        let mut buf = [0.0f32; 16];
        for (l, b) in buf.iter_mut().enumerate().take(V::LANES) {
            *b = unsafe { *base.offset(*idx.add(l) as isize) }.to_f64() as f32;
        }
        unsafe { V::load(buf.as_ptr()) }
    }

    /// Scatter counterpart of [`gather_f32`].
    #[inline(always)]
    unsafe fn scatter_f32<V: Bundle, T: Storage>(v: V, base: *mut T, idx: *const i32) {
        let mut buf = [0.0f32; 16];
        unsafe { v.store(buf.as_mut_ptr()) };
        for (l, &b) in buf.iter().enumerate().take(V::LANES) {
            unsafe { *base.offset(*idx.add(l) as isize) = T::from_f64(b as f64) };
        }
    }

    /// Lanes `k < 8` of an AVX2 `f32` mask as two masks of four `f64`.
    #[inline(always)]
    unsafe fn split_mask(m: __m256i) -> (__m256i, __m256i) {
        unsafe {
            (
                _mm256_cvtepi32_epi64(_mm256_castsi256_si128(m)),
                _mm256_cvtepi32_epi64(_mm256_extracti128_si256::<1>(m)),
            )
        }
    }

    /// Lanes `0 .. k` set, of eight 32-bit lanes.
    #[inline(always)]
    unsafe fn mask8(k: usize) -> __m256i {
        unsafe {
            _mm256_cmpgt_epi32(
                _mm256_set1_epi32(k as i32),
                _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
            )
        }
    }

    impl Bundle for F32x8 {
        const LANES: usize = 8;
        #[inline(always)]
        unsafe fn load<T: Storage>(p: *const T) -> F32x8 {
            unsafe {
                if T::BYTES == 4 {
                    F32x8(_mm256_loadu_ps(p.cast()))
                } else {
                    let p: *const f64 = p.cast();
                    let lo = _mm256_cvtpd_ps(_mm256_loadu_pd(p));
                    let hi = _mm256_cvtpd_ps(_mm256_loadu_pd(p.add(4)));
                    F32x8(_mm256_set_m128(hi, lo))
                }
            }
        }
        #[inline(always)]
        unsafe fn store<T: Storage>(self, p: *mut T) {
            unsafe {
                if T::BYTES == 4 {
                    _mm256_storeu_ps(p.cast(), self.0)
                } else {
                    let p: *mut f64 = p.cast();
                    _mm256_storeu_pd(p, _mm256_cvtps_pd(_mm256_castps256_ps128(self.0)));
                    _mm256_storeu_pd(
                        p.add(4),
                        _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(self.0)),
                    );
                }
            }
        }
        #[inline(always)]
        unsafe fn load_n<T: Storage>(p: *const T, k: usize) -> F32x8 {
            unsafe {
                let m = mask8(k);
                if T::BYTES == 4 {
                    F32x8(_mm256_maskload_ps(p.cast(), m))
                } else {
                    let p: *const f64 = p.cast();
                    let (ml, mh) = split_mask(m);
                    let lo = _mm256_cvtpd_ps(_mm256_maskload_pd(p, ml));
                    let hi = _mm256_cvtpd_ps(_mm256_maskload_pd(p.wrapping_add(4), mh));
                    F32x8(_mm256_set_m128(hi, lo))
                }
            }
        }
        #[inline(always)]
        unsafe fn store_n<T: Storage>(self, p: *mut T, k: usize) {
            unsafe {
                let m = mask8(k);
                if T::BYTES == 4 {
                    _mm256_maskstore_ps(p.cast(), m, self.0)
                } else {
                    let p: *mut f64 = p.cast();
                    let (ml, mh) = split_mask(m);
                    let lo = _mm256_cvtps_pd(_mm256_castps256_ps128(self.0));
                    let hi = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(self.0));
                    _mm256_maskstore_pd(p, ml, lo);
                    _mm256_maskstore_pd(p.wrapping_add(4), mh, hi);
                }
            }
        }
        #[inline(always)]
        fn set_lane(self, l: usize, e: f64) -> F32x8 {
            unsafe {
                let at = _mm256_cmpeq_epi32(
                    _mm256_set1_epi32(l as i32),
                    _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                );
                F32x8(_mm256_blendv_ps(
                    self.0,
                    _mm256_set1_ps(e as f32),
                    _mm256_castsi256_ps(at),
                ))
            }
        }
        #[inline(always)]
        fn shift_up(self, e: f64) -> F32x8 {
            // [v7, v0, .., v6], then e into lane 0
            unsafe {
                let r = _mm256_permutevar8x32_ps(self.0, _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6));
                F32x8(_mm256_blend_ps::<0b0000_0001>(r, _mm256_set1_ps(e as f32)))
            }
        }
        #[inline(always)]
        fn shift_down(self, e: f64) -> F32x8 {
            // [v1, .., v7, v0], then e into lane 7
            unsafe {
                let r = _mm256_permutevar8x32_ps(self.0, _mm256_setr_epi32(1, 2, 3, 4, 5, 6, 7, 0));
                F32x8(_mm256_blend_ps::<0b1000_0000>(r, _mm256_set1_ps(e as f32)))
            }
        }
        #[inline(always)]
        fn lane(self, l: usize) -> f64 {
            lane_of(self, l)
        }
        #[inline(always)]
        fn blend(self, other: F32x8, mask: u32) -> F32x8 {
            unsafe {
                let bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
                let on = _mm256_cmpeq_epi32(
                    _mm256_and_si256(_mm256_set1_epi32(mask as i32), bits),
                    bits,
                );
                F32x8(_mm256_blendv_ps(self.0, other.0, _mm256_castsi256_ps(on)))
            }
        }
        #[inline(always)]
        unsafe fn gather<T: Storage>(base: *const T, idx: *const i32) -> F32x8 {
            unsafe { gather_f32(base, idx) }
        }
        #[inline(always)]
        unsafe fn scatter<T: Storage>(self, base: *mut T, idx: *const i32) {
            unsafe { scatter_f32(self, base, idx) }
        }
    }

    /// Two `__m256` as the low and high halves of one `__m512` (AVX-512F alone).
    #[inline(always)]
    unsafe fn join256(lo: __m256, hi: __m256) -> __m512 {
        unsafe {
            _mm512_castpd_ps(_mm512_insertf64x4::<1>(
                _mm512_castpd256_pd512(_mm256_castps_pd(lo)),
                _mm256_castps_pd(hi),
            ))
        }
    }

    /// The high half of an `__m512` (AVX-512F alone).
    #[inline(always)]
    unsafe fn high256(v: __m512) -> __m256 {
        unsafe { _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(v))) }
    }

    impl Bundle for F32x16 {
        const LANES: usize = 16;
        #[inline(always)]
        unsafe fn load<T: Storage>(p: *const T) -> F32x16 {
            unsafe {
                if T::BYTES == 4 {
                    F32x16(_mm512_loadu_ps(p.cast()))
                } else {
                    let p: *const f64 = p.cast();
                    let lo = _mm512_cvtpd_ps(_mm512_loadu_pd(p));
                    let hi = _mm512_cvtpd_ps(_mm512_loadu_pd(p.add(8)));
                    F32x16(join256(lo, hi))
                }
            }
        }
        #[inline(always)]
        unsafe fn store<T: Storage>(self, p: *mut T) {
            unsafe {
                if T::BYTES == 4 {
                    _mm512_storeu_ps(p.cast(), self.0)
                } else {
                    let p: *mut f64 = p.cast();
                    _mm512_storeu_pd(p, _mm512_cvtps_pd(_mm512_castps512_ps256(self.0)));
                    _mm512_storeu_pd(p.add(8), _mm512_cvtps_pd(high256(self.0)));
                }
            }
        }
        #[inline(always)]
        unsafe fn load_n<T: Storage>(p: *const T, k: usize) -> F32x16 {
            let m = ((1u32 << k) - 1) as u16;
            unsafe {
                if T::BYTES == 4 {
                    F32x16(_mm512_maskz_loadu_ps(m, p.cast()))
                } else {
                    let p: *const f64 = p.cast();
                    let lo = _mm512_cvtpd_ps(_mm512_maskz_loadu_pd(m as u8, p));
                    let hi =
                        _mm512_cvtpd_ps(_mm512_maskz_loadu_pd((m >> 8) as u8, p.wrapping_add(8)));
                    F32x16(join256(lo, hi))
                }
            }
        }
        #[inline(always)]
        unsafe fn store_n<T: Storage>(self, p: *mut T, k: usize) {
            let m = ((1u32 << k) - 1) as u16;
            unsafe {
                if T::BYTES == 4 {
                    _mm512_mask_storeu_ps(p.cast(), m, self.0)
                } else {
                    let p: *mut f64 = p.cast();
                    let lo = _mm512_cvtps_pd(_mm512_castps512_ps256(self.0));
                    let hi = _mm512_cvtps_pd(high256(self.0));
                    _mm512_mask_storeu_pd(p, m as u8, lo);
                    _mm512_mask_storeu_pd(p.wrapping_add(8), (m >> 8) as u8, hi);
                }
            }
        }
        #[inline(always)]
        fn set_lane(self, l: usize, e: f64) -> F32x16 {
            unsafe {
                F32x16(_mm512_mask_broadcastss_ps(
                    self.0,
                    1u16 << l,
                    _mm_set_ss(e as f32),
                ))
            }
        }
        #[inline(always)]
        fn shift_up(self, e: f64) -> F32x16 {
            // lanes 15.. of the 32-lane concatenation [e x 16, v]
            unsafe {
                let (v, e) = (
                    _mm512_castps_si512(self.0),
                    _mm512_castps_si512(_mm512_set1_ps(e as f32)),
                );
                F32x16(_mm512_castsi512_ps(_mm512_alignr_epi32::<15>(v, e)))
            }
        }
        #[inline(always)]
        fn shift_down(self, e: f64) -> F32x16 {
            // lanes 1.. of the 32-lane concatenation [v, e x 16]
            unsafe {
                let (v, e) = (
                    _mm512_castps_si512(self.0),
                    _mm512_castps_si512(_mm512_set1_ps(e as f32)),
                );
                F32x16(_mm512_castsi512_ps(_mm512_alignr_epi32::<1>(e, v)))
            }
        }
        #[inline(always)]
        fn lane(self, l: usize) -> f64 {
            lane_of(self, l)
        }
        #[inline(always)]
        fn blend(self, other: F32x16, mask: u32) -> F32x16 {
            unsafe { F32x16(_mm512_mask_blend_ps(mask as u16, self.0, other.0)) }
        }
        #[inline(always)]
        unsafe fn gather<T: Storage>(base: *const T, idx: *const i32) -> F32x16 {
            unsafe { gather_f32(base, idx) }
        }
        #[inline(always)]
        unsafe fn scatter<T: Storage>(self, base: *mut T, idx: *const i32) {
            unsafe { scatter_f32(self, base, idx) }
        }
    }
}

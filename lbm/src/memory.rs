//! Large lattice fields: aligned to whole cache lines and backed by
//! transparent huge pages.
//!
//! A sweep streams each of the 19 population arrays, plus the velocity and
//! force fields, through the cores at once. Two properties of the memory
//! under them set the speed as much as the arithmetic does:
//!
//! - **Alignment.** The sweep loads and stores a whole register of cells per
//!   direction (64 bytes with AVX-512). An allocation from the system
//!   allocator starts 16 bytes into a page, so every such access straddled
//!   two cache lines and cost two. A [`Field`] starts on a 2 MiB boundary
//!   (64 bytes when small), so that rows whose length is a multiple of the
//!   register width start on a line.
//! - **Pages.** With 4 KiB pages a 256^3 f64 box is 620,000 pages, each
//!   stream crosses a page every 512 values, and the second-level TLB (a few
//!   thousand entries) cannot hold the pages in use. With 2 MiB pages the
//!   same box needs 1,200 entries. Linux backs anonymous memory with 2 MiB
//!   pages where the process asks for it (`madvise(MADV_HUGEPAGE)`); Debian's
//!   default, `/sys/kernel/mm/transparent_hugepage/enabled = madvise`, gives
//!   them to no one else. The advice must come before the first touch, which
//!   allocates the pages. Where the kernel refuses (`never`, another OS) the
//!   field is ordinary memory: the advice changes speed, never values.
//!
//! Measured on the 2-core benchmark machine (`examples/sweep_rate`, 256^3
//! periodic, TRT f64): huge pages 89 -> 104 MLUPS (2 threads, THP switched
//! in /sys with one binary); line alignment on top, two interleaved rounds
//! of the binaries before and after: 1 thread 50.5 / 55.5 -> 70.1 / 72.2,
//! 2 threads 86.6 / 96.0 -> 110.2 / 138.9 (a noisy day on a shared host).

use rayon::prelude::*;
use std::alloc::{Layout, alloc, dealloc};
use std::mem::MaybeUninit;
use std::ops::{Deref, DerefMut};
use std::ptr::NonNull;

/// Fields at least this long start on a 2 MiB boundary and are advised to
/// huge pages; shorter ones start on a 64-byte cache line.
pub const HUGE_PAGE_BYTES: usize = 2 << 20;

/// Alignment of fields shorter than [`HUGE_PAGE_BYTES`].
pub const LINE_BYTES: usize = 64;

/// A fixed-length, zero-copy-indexable field of `Copy` values whose first
/// element starts on a 2 MiB boundary (a 64-byte line when small), backed by
/// huge pages where the kernel grants them. It dereferences to a slice.
pub struct Field<T> {
    ptr: NonNull<T>,
    len: usize,
}

// SAFETY: a Field owns its buffer exactly as a Vec does.
unsafe impl<T: Send> Send for Field<T> {}
unsafe impl<T: Sync> Sync for Field<T> {}

impl<T> Field<T> {
    /// The allocation layout of `len` values (None for a zero-sized one).
    fn layout(len: usize) -> Option<Layout> {
        let bytes = len.checked_mul(std::mem::size_of::<T>())?;
        if bytes == 0 {
            return None;
        }
        let align = if bytes >= HUGE_PAGE_BYTES {
            HUGE_PAGE_BYTES
        } else {
            LINE_BYTES
        }
        .max(std::mem::align_of::<T>());
        Layout::from_size_align(bytes, align).ok()
    }
}

/// Values per task of a parallel fill or copy (512 KiB of `f64`).
const CHUNK: usize = 1 << 16;

impl<T: Copy + Send + Sync> Field<T> {
    /// A field of `len` values, each chunk of [`CHUNK`] slots starting at
    /// offset `at` written by `init(at, slots)` in parallel on the current
    /// rayon pool. That write is the first touch, which places the pages.
    fn first_touch(len: usize, init: impl Fn(usize, &mut [MaybeUninit<T>]) + Sync) -> Self {
        let Some(layout) = Self::layout(len) else {
            return Field {
                ptr: NonNull::dangling(),
                len,
            };
        };
        // SAFETY: the layout has a non-zero size.
        let raw = unsafe { alloc(layout) }.cast::<T>();
        let Some(ptr) = NonNull::new(raw) else {
            std::alloc::handle_alloc_error(layout);
        };
        if layout.size() >= HUGE_PAGE_BYTES {
            advise_huge_pages(raw.cast(), layout.size());
        }
        // SAFETY: the allocation holds `len` values of T, not yet initialised.
        let slots = unsafe { std::slice::from_raw_parts_mut(raw.cast::<MaybeUninit<T>>(), len) };
        slots
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(k, chunk)| init(k * CHUNK, chunk));
        Field { ptr, len }
    }

    /// `len` copies of `value`.
    ///
    /// # Panics
    /// If the size overflows `isize` or the allocation fails (as `vec!`).
    pub fn new(len: usize, value: T) -> Self {
        Self::first_touch(len, |_, chunk| {
            for slot in chunk {
                slot.write(value);
            }
        })
    }

    /// A field holding a copy of `values` (copied once, as the first touch).
    pub fn from_slice(values: &[T]) -> Self {
        Self::first_touch(values.len(), |at, chunk| {
            for (slot, &v) in chunk.iter_mut().zip(&values[at..]) {
                slot.write(v);
            }
        })
    }

    /// `self = values`, in parallel chunks; reallocates if the lengths differ.
    pub fn copy_from_parallel(&mut self, values: &[T]) {
        if self.len != values.len() {
            *self = Field::from_slice(values);
            return;
        }
        self.par_chunks_mut(CHUNK)
            .zip(values.par_chunks(CHUNK))
            .for_each(|(d, s)| d.copy_from_slice(s));
    }
}

impl<T> Drop for Field<T> {
    fn drop(&mut self) {
        if let Some(layout) = Self::layout(self.len) {
            // SAFETY: allocated in `Field::new` with this layout; T is Copy
            // (no destructors to run) in every constructor.
            unsafe { dealloc(self.ptr.as_ptr().cast(), layout) };
        }
    }
}

impl<T> Deref for Field<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        // SAFETY: `len` initialised values (or a dangling pointer with len 0,
        // or zero-sized values).
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<T> DerefMut for Field<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in `deref`, and `&mut self` is unique.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.as_ptr(), self.len) }
    }
}

impl<T> Default for Field<T> {
    fn default() -> Self {
        Field {
            ptr: NonNull::dangling(),
            len: 0,
        }
    }
}

impl<T: Copy + Send + Sync> Clone for Field<T> {
    fn clone(&self) -> Self {
        Field::from_slice(self)
    }
}

impl<T: std::fmt::Debug> std::fmt::Debug for Field<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Field").field("len", &self.len).finish()
    }
}

impl<T: PartialEq> PartialEq for Field<T> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T: serde::Serialize> serde::Serialize for Field<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (**self).serialize(s)
    }
}

impl<'de, T> serde::Deserialize<'de> for Field<T>
where
    T: serde::Deserialize<'de> + Copy + Send + Sync,
{
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<T>::deserialize(d)?;
        Ok(Field::from_slice(&v))
    }
}

/// Ask the kernel for huge pages on the whole 4 KiB pages of `[ptr, ptr + bytes)`.
#[cfg(target_os = "linux")]
fn advise_huge_pages(ptr: *mut u8, bytes: usize) {
    const PAGE: usize = 4096;
    let start = (ptr as usize).next_multiple_of(PAGE);
    let end = (ptr as usize + bytes) / PAGE * PAGE;
    if end > start {
        // SAFETY: the range lies inside an allocation this process owns;
        // MADV_HUGEPAGE changes how it is backed, not its contents. A
        // refusal (THP disabled) leaves an ordinary mapping.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages(_ptr: *mut u8, _bytes: usize) {}

#[cfg(test)]
mod tests {
    use super::*;

    const LENGTHS: [usize; 5] = [0, 1, 1000, HUGE_PAGE_BYTES / 8 + 3, 3 * HUGE_PAGE_BYTES / 8];

    #[test]
    fn fields_are_aligned_hold_their_values_and_copy() {
        for len in LENGTHS {
            let mut f = Field::new(len, 1.25f64);
            assert_eq!(f.len(), len);
            assert!(f.iter().all(|&x| x == 1.25));
            let align = if len * 8 >= HUGE_PAGE_BYTES {
                HUGE_PAGE_BYTES
            } else {
                LINE_BYTES
            };
            if len > 0 {
                assert_eq!(f.as_ptr() as usize % align, 0, "len {len}");
            }
            let src: Vec<f64> = (0..len).map(|i| i as f64).collect();
            f.copy_from_parallel(&src);
            assert_eq!(&f[..], &src[..]);
            let g = f.clone();
            assert!(g == f);
            f.copy_from_parallel(&src[..len / 2]);
            assert_eq!(f.len(), len / 2);
            assert_eq!(&f[..], &src[..len / 2]);
        }
    }

    #[test]
    fn fields_round_trip_through_serde() {
        let f = Field::from_slice(&[1.0f32, -2.5, 3.25]);
        let json = serde_json::to_string(&f).unwrap();
        assert_eq!(json, "[1.0,-2.5,3.25]");
        let back: Field<f32> = serde_json::from_str(&json).unwrap();
        assert!(back == f);
    }
}

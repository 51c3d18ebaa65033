//! Large lattice fields backed by transparent huge pages.
//!
//! A sweep streams each of the 19 population arrays, plus the velocity and
//! force fields, through the cores at once. With 4 KiB pages a 256^3 f64
//! box is 620,000 pages, each stream crosses a page every 512 values, and the
//! second-level TLB (a few thousand entries) cannot hold the pages in use:
//! every crossing is a page walk that stalls its stream. With 2 MiB pages the
//! same box needs 1,200 entries.
//!
//! Linux backs anonymous memory with 2 MiB pages where the process asks for
//! it (`madvise(MADV_HUGEPAGE)`); Debian's default,
//! `/sys/kernel/mm/transparent_hugepage/enabled = madvise`, gives them to no
//! one else. The advice must come before the first touch, which allocates
//! the pages. Where the kernel refuses (`never`, another OS) the field is an
//! ordinary allocation: the advice changes speed, never values.
//!
//! Measured on the 2-core benchmark machine (`sweep_rate`, 256^3 periodic,
//! 2 threads): BGK f64 93 -> 107 MLUPS, TRT f64 89 -> 104 MLUPS.

use rayon::prelude::*;

/// Fields smaller than this are allocated as usual (one huge page).
pub const HUGE_PAGE_BYTES: usize = 2 << 20;

/// A vector of `len` copies of `value`, asked to be backed by huge pages
/// when it is at least [`HUGE_PAGE_BYTES`] long. The first touch (the fill)
/// runs in parallel on the current rayon pool.
pub fn field_vec<T: Copy + Send + Sync>(len: usize, value: T) -> Vec<T> {
    let bytes = len.saturating_mul(std::mem::size_of::<T>());
    if bytes < HUGE_PAGE_BYTES {
        return vec![value; len];
    }
    let mut v: Vec<T> = Vec::with_capacity(len);
    advise_huge_pages(v.as_mut_ptr().cast(), bytes);
    v.spare_capacity_mut()
        .par_chunks_mut(1 << 16)
        .for_each(|chunk| {
            for slot in chunk {
                slot.write(value);
            }
        });
    // SAFETY: the `len` slots of the capacity were all written above.
    unsafe { v.set_len(len) };
    v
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

    #[test]
    fn fields_hold_their_value_above_and_below_the_huge_page_size() {
        for len in [0, 1, 1000, HUGE_PAGE_BYTES / 8 + 3, 3 * HUGE_PAGE_BYTES / 8] {
            let v = field_vec(len, 1.25f64);
            assert_eq!(v.len(), len);
            assert!(v.iter().all(|&x| x == 1.25));
        }
        let b = field_vec(HUGE_PAGE_BYTES + 17, 7u8);
        assert_eq!(b.len(), HUGE_PAGE_BYTES + 17);
        assert!(b.iter().all(|&x| x == 7));
    }
}

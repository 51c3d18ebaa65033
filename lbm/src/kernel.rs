//! The fused stream-collide sweep, AA pattern (Bailey et al. 2009, "Accelerating
//! lattice Boltzmann fluid flow simulations using graphics processors").
//!
//! One population array, 19 values per cell, structure of arrays
//! (`pops[i * n + cell]`). Each update reads 19 and writes 19 values:
//!
//! - **even step** (local): read $f_i$ from slot $i$ of the cell, collide,
//!   write $f^*_i$ to slot $\bar i$ of the same cell;
//! - **odd step**: read $f_i(\mathbf x) = $ slot $\bar i$ of $\mathbf x - \mathbf c_i$, collide,
//!   write $f^*_i$ to slot $i$ of $\mathbf x + \mathbf c_i$.
//!
//! Both streaming moves of a pair of steps happen in the odd step's index
//! pattern, so walls are handled there only. Half-way bounce-back with the
//! moving-wall term of Ladd (1994), $f_{\bar i} = f^*_i - 2 w_i \rho_0\,(\mathbf c_i\cdot\mathbf u_w)/c_s^2$
//! ($\rho_0 = 1$), applied when a read comes from, or a write goes to, a solid node.
//! The momentum given to the wall by each such link,
//! $(f^*_{out} + f_{in})\,\mathbf c_{out}$, is summed per obstacle; one odd step sums the
//! bounces of two time steps.
//!
//! Each slot is read and written by exactly one cell in a step, so cells can
//! be updated in any order and in parallel.
//!
//! **Paths.** The sweep goes row by row (x-rows, rows in parallel). The nine
//! neighbour rows of a row are found once, so a bulk cell's 19 sources and
//! destinations are fixed offsets from it. The row is cut into runs by cell
//! kind (8 flags per compare):
//!
//! - [`Bundle::LANES`] bulk cells (fluid, 18 fluid neighbours, not on a
//!   non-periodic face) go through [`Sweep::chunk`]: one vector load and one
//!   vector store per direction (in the odd step at x offsets -1, 0, +1
//!   within the neighbour rows), no per-cell checks;
//! - the same, as an *edge* bundle, where a run of bulk cells ends before a
//!   full bundle (masked loads and stores), or where the bundle touches an end
//!   of a periodic row (the one lane that wraps around is moved in or out
//!   alone);
//! - solid cells are skipped;
//! - runs of the other fluid cells (next to a solid node, or on a
//!   non-periodic face) go through [`Sweep::wall_chunk`], the per-link path,
//!   in bundles of the same lanes: vector loads and stores as in the bulk,
//!   with the links to solid nodes bounced lane by lane and the WALE
//!   gradient one-sided where a neighbour is missing (lane blends). Its bits
//!   are those of a scalar loop over the cells in the same arithmetic (the
//!   tests keep that loop as the reference). A per-link bundle is filled up
//!   with the bulk cells next to its run, which get the same bits as on the
//!   bulk path: a wall across the rows (a side face) leaves one per-link
//!   cell at each end of every row, and a bundle does the work of all its
//!   lanes whatever the number of cells in it.
//!
//! Both paths call the same [`collide`]. The bundle is an AVX-512 or AVX2
//! register, or a single `f64` on the portable path ([`crate::lanes`]); in
//! `f32` arithmetic ([`crate::Arithmetic::F32`], `f32` storage only) it is
//! an `f32` one ([`F32Lanes`]: 16 cells per AVX-512 register, 8 per AVX2
//! register, one `f32` on the portable path), on both paths; the bounce-back
//! terms and the momentum given to the walls stay `f64`. Every instruction
//! set gives the same bits.

use crate::collision::{Bgk, Operator, RecursiveRegularized, Relaxation, Trt, collide, unroll};
#[cfg(doc)]
use crate::lanes::F32Lanes;
use crate::lanes::{Bundle, Lanes};
use crate::lattice::{C, CF, OPP, Q, W};
use crate::real::{Num, Storage};
#[cfg(test)]
use crate::wale::derivative;
use crate::wale::{relaxation_rate, relaxation_rate_wale};
use rayon::prelude::*;
use std::mem::MaybeUninit;

/// Cell kinds in the flag field.
pub mod kind {
    pub const SOLID: u8 = 0;
    /// Fluid with 18 fluid neighbours, not on a non-periodic face.
    pub const BULK: u8 = 1;
    /// Any other fluid cell (next to a wall, on a face, open boundary).
    pub const EDGE: u8 = 2;
}

/// Most obstacles (including id 0, the domain walls) tracked at once.
pub const MAX_OBSTACLES: usize = 16;

/// The most lanes of a bundle (16 `f32` cells in AVX-512).
const MAX_LANES: usize = 16;

/// Momentum given to each obstacle in one sweep (lattice units).
pub type ObstacleMomentum = [[f64; 3]; MAX_OBSTACLES];

/// Raw view of the state for one sweep. Shared between threads: the AA
/// pattern guarantees that no two cells touch the same slot.
#[doc(hidden)]
pub struct Sweep<T> {
    pub pops: *mut T,
    pub n: usize,
    pub dims: [usize; 3],
    pub periodic: [bool; 3],
    pub kind: *const u8,
    pub obstacle: *const u8,
    pub wall_velocity: [[f64; 3]; MAX_OBSTACLES],
    /// Per-cell body force (3 n, lattice units) or null.
    pub force_field: *const f64,
    pub uniform_force: [f64; 3],
    /// Velocity of the previous step (3 n), read for the WALE gradient.
    pub u_prev: *const T,
    /// Velocity written by this step (3 n).
    pub u_next: *mut T,
    pub nu: f64,
    pub cw_delta_sq: f64,
}

unsafe impl<T> Send for Sweep<T> {}
unsafe impl<T> Sync for Sweep<T> {}

#[inline(always)]
fn wrap(v: isize, n: usize) -> usize {
    if v < 0 {
        (v + n as isize) as usize
    } else if v >= n as isize {
        (v - n as isize) as usize
    } else {
        v as usize
    }
}

/// The population streaming into a fluid cell along `i` from a solid node
/// moving at `uw`, given the cell's own post-collision population `out` in
/// the opposite direction: half-way bounce-back with Ladd's moving-wall term.
#[inline(always)]
fn bounce_in(out: f64, i: usize, uw: [f64; 3]) -> f64 {
    out + 6.0 * W[i] * (CF[i][0] * uw[0] + CF[i][1] * uw[1] + CF[i][2] * uw[2])
}

/// The population bounced back into the cell by a solid node moving at
/// `uw` that the post-collision population `f` along `i` runs into.
#[inline(always)]
fn bounce_out(f: f64, i: usize, uw: [f64; 3]) -> f64 {
    f - 6.0 * W[i] * (CF[i][0] * uw[0] + CF[i][1] * uw[1] + CF[i][2] * uw[2])
}

/// Row offset of direction i in the 3 x 3 table of (dy, dz) row bases.
const fn row_slot(i: usize) -> usize {
    ((C[i][1] + 1) + 3 * (C[i][2] + 1)) as usize
}

/// Every lattice direction, for [`unroll`].
macro_rules! each_direction {
    ($i:ident $body:block) => {
        unroll!($i in [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18] $body)
    };
}
pub(crate) use each_direction;

impl<T: Storage> Sweep<T> {
    /// Update one x-row `(y, z)`: bulk cells in bundles `V`
    /// ([`Sweep::chunk`]), the others in bundles of the same lanes with
    /// per-link checks ([`Sweep::wall_chunk`]); momentum exchanged with
    /// walls is added to `acc`.
    ///
    /// # Safety
    /// The pointers must be valid for the sizes in `self`, and no other
    /// thread may update the same row in this sweep.
    #[inline(always)]
    pub unsafe fn row<
        V: Bundle,
        R: Relaxation,
        const ODD: bool,
        const LES: bool,
        const FORCE: bool,
    >(
        &self,
        op: &R,
        row: usize,
        acc: &mut ObstacleMomentum,
    ) {
        let [nx, ny, nz] = self.dims;
        let (y, z) = (row % ny, row / ny);
        let mut bases = [0usize; 9];
        for dz in -1..=1isize {
            for dy in -1..=1isize {
                let yy = wrap(y as isize + dy, ny);
                let zz = wrap(z as isize + dz, nz);
                bases[((dy + 1) + 3 * (dz + 1)) as usize] = nx * (yy + ny * zz);
            }
        }
        let row0 = bases[4];
        let mut x = 0;
        while x < nx {
            let room = nx - x;
            let k = unsafe { self.run_of(row0 + x, room.min(V::LANES), kind::BULK) };
            if k == V::LANES {
                // the odd step's streaming and the WALE gradient reach one
                // cell past the bundle: across the row's ends at x = 0, nx - 1
                if (ODD || LES) && (x == 0 || x + k == nx) {
                    unsafe { self.chunk::<V, R, ODD, LES, FORCE, true>(op, &bases, x, k) };
                } else {
                    unsafe { self.chunk::<V, R, ODD, LES, FORCE, false>(op, &bases, x, k) };
                }
                x += k;
            } else if k > 0 {
                // the end of a run of bulk cells: with the per-link cells
                // after it in one per-link bundle (both paths give a bulk
                // cell the same bits: the kernel tests), else one masked
                // bundle
                let edge = if k < room {
                    unsafe { self.run_of(row0 + x + k, (V::LANES - k).min(room - k), kind::EDGE) }
                } else {
                    0
                };
                if edge > 0 {
                    unsafe {
                        self.wall_chunk::<V, R, ODD, LES, FORCE>(
                            op,
                            &bases,
                            (x, k + edge),
                            [y, z],
                            acc,
                        )
                    };
                    x += k + edge;
                } else {
                    unsafe { self.chunk::<V, R, ODD, LES, FORCE, true>(op, &bases, x, k) };
                    x += k;
                }
            } else if unsafe { *self.kind.add(row0 + x) } == kind::SOLID {
                x += unsafe { self.run_of(row0 + x, room, kind::SOLID) };
            } else {
                // a run of cells with per-link checks, as one bundle,
                // filled up with the bulk cells after it: next to a wall
                // across the row (a side face) the run is a single cell, and
                // one per-link bundle costs as much for one cell as for all
                // its lanes
                let k = unsafe { self.run_of(row0 + x, room.min(V::LANES), kind::EDGE) };
                debug_assert!(k > 0);
                let fill = if k < room {
                    unsafe { self.run_of(row0 + x + k, (V::LANES - k).min(room - k), kind::BULK) }
                } else {
                    0
                };
                unsafe {
                    self.wall_chunk::<V, R, ODD, LES, FORCE>(op, &bases, (x, k + fill), [y, z], acc)
                };
                x += k + fill;
            }
        }
    }

    /// How many of the `most` cells from `c` on, counted from `c`, are of
    /// kind `k` before the first that is not (8 flags per compare).
    #[inline(always)]
    unsafe fn run_of(&self, c: usize, most: usize, k: u8) -> usize {
        let mut run = 0;
        while run < most {
            let at = c + run;
            if at + 8 <= self.n {
                let w = u64::from_le_bytes(unsafe {
                    self.kind.add(at).cast::<[u8; 8]>().read_unaligned()
                });
                let other = w ^ u64::from_le_bytes([k; 8]);
                if other != 0 {
                    return (run + other.trailing_zeros() as usize / 8).min(most);
                }
                run += 8;
            } else if unsafe { *self.kind.add(at) } == k {
                run += 1;
            } else {
                return run;
            }
        }
        most
    }

    #[cfg(test)]
    #[inline(always)]
    fn force_at<N: Num>(&self, get: impl Fn(usize) -> N) -> [N; 3] {
        let mut f = [N::splat(0.0); 3];
        for (a, fa) in f.iter_mut().enumerate() {
            *fa = N::splat(self.uniform_force[a]);
            if !self.force_field.is_null() {
                *fa += get(a * self.n);
            }
        }
        f
    }

    /// $\omega$ without a subgrid model ([`relaxation_rate`]).
    #[inline(always)]
    fn omega_molecular<N: Num>(&self) -> N {
        relaxation_rate(self.nu)
    }

    /// $\omega$ with the WALE eddy viscosity of the gradient `g` ([`relaxation_rate_wale`]).
    #[inline(always)]
    fn omega_wale<N: Num>(&self, g: &[[N; 3]; 3]) -> N {
        relaxation_rate_wale(g, self.nu, self.cw_delta_sq)
    }

    /// Cells `x0 + shift .. x0 + shift + k` of the row starting at `base` in
    /// the array `p`, `shift` in -1, 0, 1, as a bundle (lanes past `k` are 0).
    /// Without `EDGE`, `k` is the full bundle and the cells lie inside the
    /// row. With `EDGE` the bundle may be partial (masked load), and at the
    /// row's ends it takes one cell from across the other end (the axis is
    /// periodic there, or the cells would not be bulk).
    ///
    /// # Safety
    /// The cells (after wrapping) must lie in the array.
    #[inline(always)]
    unsafe fn load_row<V: Bundle, U: Storage, const EDGE: bool>(
        &self,
        p: *const U,
        base: usize,
        (x0, k): (usize, usize),
        shift: i32,
    ) -> V {
        let nx = self.dims[0];
        unsafe {
            if !EDGE {
                V::load(p.offset((base + x0) as isize + shift as isize))
            } else if shift < 0 && x0 == 0 {
                V::load_n(p.add(base), k - 1).shift_up((*p.add(base + nx - 1)).to_f64())
            } else if shift > 0 && x0 + k == nx {
                V::load_n(p.add(base + x0 + 1), k - 1).set_lane(k - 1, (*p.add(base)).to_f64())
            } else {
                V::load_n(p.offset((base + x0) as isize + shift as isize), k)
            }
        }
    }

    /// Store counterpart of [`Sweep::load_row`], into the populations: the
    /// lane that wraps around a row end is stored alone, the others by one
    /// masked store.
    ///
    /// # Safety
    /// As [`Sweep::load_row`]; the slots must be this bundle's to write.
    #[inline(always)]
    unsafe fn store_row<V: Bundle, const EDGE: bool>(
        &self,
        base: usize,
        (x0, k): (usize, usize),
        shift: i32,
        v: V,
    ) {
        let nx = self.dims[0];
        let p = self.pops;
        unsafe {
            if !EDGE {
                v.store(p.offset((base + x0) as isize + shift as isize))
            } else if shift < 0 && x0 == 0 {
                v.shift_down(0.0).store_n(p.add(base), k - 1);
                *p.add(base + nx - 1) = T::from_f64(v.lane(0));
            } else if shift > 0 && x0 + k == nx {
                v.store_n(p.add(base + x0 + 1), k - 1);
                *p.add(base) = T::from_f64(v.lane(k - 1));
            } else {
                v.store_n(p.offset((base + x0) as isize + shift as isize), k)
            }
        }
    }

    /// The body force of the bundle's cells (uniform plus the per-cell
    /// field), `None` without `FORCE`.
    ///
    /// # Safety
    /// As [`Sweep::load_row`] on the row at `row0`.
    #[inline(always)]
    unsafe fn bundle_force<V: Bundle, const FORCE: bool, const EDGE: bool>(
        &self,
        row0: usize,
        cells: (usize, usize),
    ) -> Option<[V; 3]> {
        if !FORCE {
            return None;
        }
        let uf = self.uniform_force;
        let mut force = [V::splat(uf[0]), V::splat(uf[1]), V::splat(uf[2])];
        if !self.force_field.is_null() {
            for (a, fa) in force.iter_mut().enumerate() {
                let at = a * self.n + row0;
                *fa += unsafe { self.load_row::<V, f64, EDGE>(self.force_field, at, cells, 0) };
            }
        }
        Some(force)
    }

    /// One bundle of `k` bulk cells starting at `x0` of the row; `EDGE` if it
    /// is partial (`k < LANES`) or touches either end of the row (x is then
    /// periodic).
    ///
    /// # Safety
    /// As [`Sweep::row`]; the cells `x0 .. x0 + k` must be bulk.
    #[inline(always)]
    unsafe fn chunk<
        V: Bundle,
        R: Relaxation,
        const ODD: bool,
        const LES: bool,
        const FORCE: bool,
        const EDGE: bool,
    >(
        &self,
        op: &R,
        bases: &[usize; 9],
        x0: usize,
        k: usize,
    ) {
        let n = self.n;
        let here = bases[4] + x0;
        let mut f = [V::splat(0.0); Q];
        each_direction!(i {
            f[i] = if ODD {
                // f_i(x) sits in slot OPP[i] of x - c_i
                let j = OPP[i];
                let base = j * n + bases[row_slot(j)];
                unsafe { self.load_row::<V, T, EDGE>(self.pops, base, (x0, k), C[j][0]) }
            } else {
                unsafe { self.load_row::<V, T, EDGE>(self.pops, i * n + bases[4], (x0, k), 0) }
            };
        });
        let force = unsafe { self.bundle_force::<V, FORCE, EDGE>(bases[4], (x0, k)) };
        let omega = if LES {
            // neighbours along x, y, z: (row base, x shift) of minus and plus
            let nb = [
                ((bases[4], -1), (bases[4], 1)),
                ((bases[3], 0), (bases[5], 0)),
                ((bases[1], 0), (bases[7], 0)),
            ];
            let mut g = [[V::splat(0.0); 3]; 3];
            for a in 0..3 {
                for (b, &((bm, sm), (bp, sp))) in nb.iter().enumerate() {
                    let up: V = unsafe {
                        self.load_row::<V, T, EDGE>(self.u_prev, a * n + bp, (x0, k), sp)
                    };
                    let um: V = unsafe {
                        self.load_row::<V, T, EDGE>(self.u_prev, a * n + bm, (x0, k), sm)
                    };
                    g[a][b] = V::splat(0.5) * (up - um);
                }
            }
            self.omega_wale(&g)
        } else {
            self.omega_molecular()
        };
        let (_, u) = collide(op, &mut f, force, omega);
        each_direction!(i {
            if ODD {
                // f*_i goes to slot i of x + c_i
                let base = i * n + bases[row_slot(i)];
                unsafe { self.store_row::<V, EDGE>(base, (x0, k), C[i][0], f[i]) };
            } else {
                unsafe { self.store_row::<V, EDGE>(OPP[i] * n + bases[4], (x0, k), 0, f[i]) };
            }
        });
        if LES {
            for (a, &ua) in u.iter().enumerate() {
                let at = unsafe { self.u_next.add(a * n + here) };
                if EDGE {
                    unsafe { ua.store_n(at, k) };
                } else {
                    unsafe { ua.store(at) };
                }
            }
        }
    }

    #[inline(always)]
    fn neighbour(&self, bases: &[usize; 9], x: usize, i: usize) -> usize {
        bases[row_slot(i)] + wrap(x as isize + C[i][0] as isize, self.dims[0])
    }

    /// Whether the neighbour of `ijk` one step along `axis` in `sign` is a
    /// usable fluid node for a finite difference.
    #[cfg(test)]
    #[inline(always)]
    fn gradient_neighbour(&self, ijk: [usize; 3], axis: usize, sign: isize) -> Option<usize> {
        let mut p = ijk;
        let v = ijk[axis] as isize + sign;
        let d = self.dims[axis];
        if (v < 0 || v >= d as isize) && !self.periodic[axis] {
            return None;
        }
        p[axis] = wrap(v, d);
        let c = p[0] + self.dims[0] * (p[1] + self.dims[1] * p[2]);
        (unsafe { *self.kind.add(c) } != kind::SOLID).then_some(c)
    }

    /// The cells `x0 - 1 ..= x0 + k` of the row at `base` (wrapped in x)
    /// that are solid, as bits: bit `l + 1` for cell `x0 + l`. The lanes of
    /// a bundle whose neighbour at x shift `s` is solid are then
    /// `(bits >> (1 + s)) & lanes`. Where the cells do not wrap, two 16-byte
    /// compares of the kind bytes (32 bytes: up to 16 cells and their two
    /// neighbours along x).
    #[inline(always)]
    unsafe fn solid_cells_around(&self, base: usize, (x0, k): (usize, usize)) -> u32 {
        let nx = self.dims[0];
        #[cfg(target_arch = "x86_64")]
        if x0 >= 1 && x0 + k < nx && base + x0 + 31 <= self.n && k <= 16 {
            use std::arch::x86_64::*;
            // SAFETY: the 32 bytes from base + x0 - 1 lie in the kind array
            // (checked); SSE2 is part of x86_64
            let zero = unsafe {
                let solid = _mm_set1_epi8(kind::SOLID as i8);
                let at = self.kind.add(base + x0 - 1);
                let lo = _mm_loadu_si128(at.cast());
                let hi = _mm_loadu_si128(at.add(16).cast());
                let lo = _mm_movemask_epi8(_mm_cmpeq_epi8(lo, solid)) as u32;
                let hi = _mm_movemask_epi8(_mm_cmpeq_epi8(hi, solid)) as u32;
                lo | (hi << 16)
            };
            return zero & ((1u32 << (k + 2)) - 1);
        }
        let mut bits = 0u32;
        for l in 0..k + 2 {
            let x = wrap(x0 as isize + l as isize - 1, nx);
            if unsafe { *self.kind.add(base + x) } == kind::SOLID {
                bits |= 1 << l;
            }
        }
        bits
    }

    /// `k` consecutive fluid cells from `x0` of the row `(y, z)`, in one
    /// bundle `E` (the bulk path's lanes): the per-link path (cells that are
    /// not bulk, and the bulk cells [`Sweep::row`] fills the bundle up
    /// with).
    ///
    /// Each lane does what [`Sweep::cell`] does for its cell, with the same
    /// operations in the same order, so the bits are those of the scalar
    /// path: the odd step's links to solid nodes are bounced lane by lane
    /// (the vector loads and stores of those links are replaced, or write
    /// back the value that was there), and the WALE gradient is one-sided
    /// where a neighbour is missing ([`derivative`], as lane blends). The
    /// momentum given to the walls is summed cell by cell, reads before
    /// writes, as in [`Sweep::cell`].
    ///
    /// # Safety
    /// As [`Sweep::row`]; the cells must be fluid, `1 <= k <= E::LANES`.
    #[inline(always)]
    unsafe fn wall_chunk<
        E: Bundle,
        R: Relaxation,
        const ODD: bool,
        const LES: bool,
        const FORCE: bool,
    >(
        &self,
        op: &R,
        bases: &[usize; 9],
        (x0, k): (usize, usize),
        [y, z]: [usize; 2],
        acc: &mut ObstacleMomentum,
    ) {
        let (n, nx) = (self.n, self.dims[0]);
        let here = bases[4] + x0;
        let lanes = (1u32 << k) - 1;
        // solid[d]: lanes whose neighbour x + c_d is solid (odd step only)
        // around[r]: solid cells around the bundle in neighbour row r
        let mut around = [0u32; 9];
        if ODD || LES {
            for (r, a) in around.iter_mut().enumerate() {
                // the even step's gradient needs the axis rows only
                if ODD || matches!(r, 1 | 3 | 4 | 5 | 7) {
                    *a = unsafe { self.solid_cells_around(bases[r], (x0, k)) };
                }
            }
        }
        let solid_at = |d: usize| (around[row_slot(d)] >> (1 + C[d][0])) & lanes;
        let mut solid = [0u32; Q];
        if ODD {
            for (d, m) in solid.iter_mut().enumerate().skip(1) {
                *m = solid_at(d);
            }
        }
        // bounced links: the momentum term and the obstacle of each, per
        // direction and lane (written before read, at the bits of `solid`:
        // left uninitialised), and per lane the directions bounced in the
        // reads and the writes, for the sum in the scalar order after the
        // writes
        debug_assert!(E::LANES <= MAX_LANES);
        let mut p_in = [[MaybeUninit::<(f64, u8)>::uninit(); MAX_LANES]; Q];
        let mut p_out = [[MaybeUninit::<(f64, u8)>::uninit(); MAX_LANES]; Q];
        let mut read_dirs = [0u32; MAX_LANES];
        let mut write_dirs = [0u32; MAX_LANES];
        let mut f = [E::splat(0.0); Q];
        each_direction!(i {
            f[i] = if ODD {
                let j = OPP[i];
                let base = j * n + bases[row_slot(j)];
                let v = unsafe { self.load_row::<E, T, true>(self.pops, base, (x0, k), C[j][0]) };
                if solid[j] == 0 {
                    v
                } else {
                    let mut bounce = [0.0f64; MAX_LANES];
                    let mut bounced = solid[j];
                    while bounced != 0 {
                        let l = bounced.trailing_zeros() as usize;
                        bounced &= bounced - 1;
                        let m = self.neighbour(bases, x0 + l, j);
                        let o = unsafe { *self.obstacle.add(m) };
                        let out = unsafe { *self.pops.add(i * n + here + l) }.to_f64();
                        let inn = bounce_in(out, i, self.wall_velocity[o as usize]);
                        p_in[i][l].write((out + inn + 2.0 * W[i], o));
                        read_dirs[l] |= 1 << i;
                        bounce[l] = inn;
                    }
                    // SAFETY: MAX_LANES >= LANES values
                    v.blend(unsafe { E::load(bounce.as_ptr()) }, solid[j])
                }
            } else {
                unsafe { self.load_row::<E, T, true>(self.pops, i * n + bases[4], (x0, k), 0) }
            };
        });
        let force = unsafe { self.bundle_force::<E, FORCE, true>(bases[4], (x0, k)) };
        let omega = if LES {
            // per axis: (neighbour row, x shift) of the minus and plus
            // neighbours, and whether the row's own y or z lies on a
            // non-periodic face
            let [ny, nz] = [self.dims[1], self.dims[2]];
            let axes = [
                ((4, -1), (4, 1), false, false),
                (
                    (3, 0),
                    (5, 0),
                    y == 0 && !self.periodic[1],
                    y + 1 == ny && !self.periodic[1],
                ),
                (
                    (1, 0),
                    (7, 0),
                    z == 0 && !self.periodic[2],
                    z + 1 == nz && !self.periodic[2],
                ),
            ];
            let mut g = [[E::splat(0.0); 3]; 3];
            for (b, &((rm, sm), (rp, sp), face_m, face_p)) in axes.iter().enumerate() {
                let (bm, bp) = (bases[rm], bases[rp]);
                // lanes whose minus / plus neighbour is missing
                let side = |r: usize, s: i32, face: bool| {
                    if face {
                        lanes
                    } else {
                        (around[r] >> (1 + s)) & lanes
                    }
                };
                let mut miss_m = side(rm, sm, face_m);
                let mut miss_p = side(rp, sp, face_p);
                if b == 0 && !self.periodic[0] {
                    if x0 == 0 {
                        miss_m |= 1;
                    }
                    if x0 + k == nx {
                        miss_p |= 1 << (k - 1);
                    }
                }
                for (a, row) in g.iter_mut().enumerate() {
                    let c: E = unsafe {
                        self.load_row::<E, T, true>(self.u_prev, a * n + bases[4], (x0, k), 0)
                    };
                    let um: E = unsafe {
                        self.load_row::<E, T, true>(self.u_prev, a * n + bm, (x0, k), sm)
                    };
                    let up: E = unsafe {
                        self.load_row::<E, T, true>(self.u_prev, a * n + bp, (x0, k), sp)
                    };
                    // derivative(): central, one-sided, or zero
                    let central = E::splat(0.5) * (up - um);
                    row[b] = central
                        .blend(up - c, miss_m)
                        .blend(c - um, miss_p)
                        .blend(E::splat(0.0), miss_m & miss_p);
                }
            }
            self.omega_wale(&g)
        } else {
            self.omega_molecular()
        };
        let (_, u) = collide(op, &mut f, force, omega);
        each_direction!(i {
            if ODD {
                let base = i * n + bases[row_slot(i)];
                if solid[i] == 0 {
                    unsafe { self.store_row::<E, true>(base, (x0, k), C[i][0], f[i]) };
                } else {
                    // a bounced lane's neighbour slot is its own to write: it
                    // keeps its value, and the bounce goes to the lane's own slot
                    let mut fi = [0.0f64; MAX_LANES];
                    // SAFETY: MAX_LANES >= LANES values
                    unsafe { f[i].store(fi.as_mut_ptr()) };
                    let mut kept = fi;
                    let mut bounced = solid[i];
                    while bounced != 0 {
                        let l = bounced.trailing_zeros() as usize;
                        bounced &= bounced - 1;
                        let m = self.neighbour(bases, x0 + l, i);
                        kept[l] = unsafe { *self.pops.add(i * n + m) }.to_f64();
                        let o = unsafe { *self.obstacle.add(m) };
                        let inn = bounce_out(fi[l], i, self.wall_velocity[o as usize]);
                        p_out[i][l].write((fi[l] + inn + 2.0 * W[i], o));
                        write_dirs[l] |= 1 << i;
                        unsafe { *self.pops.add(OPP[i] * n + here + l) = T::from_f64(inn) };
                    }
                    let v = unsafe { E::load(kept.as_ptr()) };
                    unsafe { self.store_row::<E, true>(base, (x0, k), C[i][0], v) };
                }
            } else {
                unsafe { self.store_row::<E, true>(OPP[i] * n + bases[4], (x0, k), 0, f[i]) };
            }
        });
        if ODD {
            for l in 0..k {
                let mut dirs = read_dirs[l];
                while dirs != 0 {
                    let i = dirs.trailing_zeros() as usize;
                    dirs &= dirs - 1;
                    // SAFETY: written in the reads with this bit
                    let (p, o) = unsafe { p_in[i][l].assume_init() };
                    for a in 0..3 {
                        acc[o as usize][a] += p * CF[OPP[i]][a];
                    }
                }
                let mut dirs = write_dirs[l];
                while dirs != 0 {
                    let i = dirs.trailing_zeros() as usize;
                    dirs &= dirs - 1;
                    // SAFETY: written in the writes with this bit
                    let (p, o) = unsafe { p_out[i][l].assume_init() };
                    for a in 0..3 {
                        acc[o as usize][a] += p * CF[i][a];
                    }
                }
            }
        }
        if LES {
            for (a, &ua) in u.iter().enumerate() {
                unsafe { ua.store_n(self.u_next.add(a * n + here), k) };
            }
        }
    }

    /// One fluid cell with per-link wall checks, in the scalar arithmetic
    /// `N` (`f64` or `f32`): the reference of [`Sweep::wall_chunk`] (tests).
    /// The bounce-back terms and the wall momentum are `f64`, as there.
    #[cfg(test)]
    #[inline(always)]
    unsafe fn cell<
        N: Bundle,
        R: Relaxation,
        const ODD: bool,
        const LES: bool,
        const FORCE: bool,
    >(
        &self,
        op: &R,
        bases: &[usize; 9],
        x: usize,
        ijk: [usize; 3],
        acc: &mut ObstacleMomentum,
    ) {
        let n = self.n;
        let here = bases[4] + x;
        let mut f = [0.0f64; Q];
        for i in 0..Q {
            f[i] = if ODD {
                let j = OPP[i];
                let m = self.neighbour(bases, x, j);
                if unsafe { *self.kind.add(m) } == kind::SOLID {
                    let o = unsafe { *self.obstacle.add(m) } as usize;
                    let uw = self.wall_velocity[o];
                    let out = unsafe { *self.pops.add(i * n + here) }.to_f64();
                    let inn = bounce_in(out, i, uw);
                    let p = out + inn + 2.0 * W[i];
                    for a in 0..3 {
                        acc[o][a] += p * CF[j][a];
                    }
                    inn
                } else {
                    unsafe { *self.pops.add(j * n + m) }.to_f64()
                }
            } else {
                unsafe { *self.pops.add(i * n + here) }.to_f64()
            };
        }
        let mut f = f.map(N::splat);
        let force = FORCE
            .then(|| self.force_at(|off| N::splat(unsafe { *self.force_field.add(off + here) })));
        let omega = if LES {
            let up = |c: usize, a: usize| N::splat(unsafe { *self.u_prev.add(a * n + c) }.to_f64());
            let mut g = [[N::splat(0.0); 3]; 3];
            for b in 0..3 {
                let m = self.gradient_neighbour(ijk, b, -1);
                let p = self.gradient_neighbour(ijk, b, 1);
                for (a, row) in g.iter_mut().enumerate() {
                    row[b] = derivative(m.map(|c| up(c, a)), up(here, a), p.map(|c| up(c, a)));
                }
            }
            self.omega_wale(&g)
        } else {
            self.omega_molecular()
        };
        let (_, u) = collide(op, &mut f, force, omega);
        let f = f.map(|v| v.lane(0));
        let u = u.map(|v| v.lane(0));
        for i in 0..Q {
            if ODD {
                let m = self.neighbour(bases, x, i);
                if unsafe { *self.kind.add(m) } == kind::SOLID {
                    let o = unsafe { *self.obstacle.add(m) } as usize;
                    let uw = self.wall_velocity[o];
                    let inn = bounce_out(f[i], i, uw);
                    let p = f[i] + inn + 2.0 * W[i];
                    for a in 0..3 {
                        acc[o][a] += p * CF[i][a];
                    }
                    unsafe { *self.pops.add(OPP[i] * n + here) = T::from_f64(inn) };
                } else {
                    unsafe { *self.pops.add(i * n + m) = T::from_f64(f[i]) };
                }
            } else {
                unsafe { *self.pops.add(OPP[i] * n + here) = T::from_f64(f[i]) };
            }
        }
        if LES {
            for (a, ua) in u.iter().enumerate() {
                unsafe { *self.u_next.add(a * n + here) = T::from_f64(*ua) };
            }
        }
    }
}

/// The row update compiled for AVX2 + FMA, with bundles `V` of
/// [`Lanes::Avx2`] (4 `f64` or 8 `f32` cells).
///
/// # Safety
/// As [`Sweep::row`], and the CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn row_avx2<
    T: Storage,
    V: Bundle,
    R: Relaxation,
    const ODD: bool,
    const LES: bool,
    const FORCE: bool,
>(
    s: &Sweep<T>,
    op: &R,
    row: usize,
    acc: &mut ObstacleMomentum,
) {
    unsafe { s.row::<V, R, ODD, LES, FORCE>(op, row, acc) }
}

/// The row update compiled for AVX-512, with bundles `V` of
/// [`Lanes::Avx512`] (8 `f64` or 16 `f32` cells).
///
/// # Safety
/// As [`Sweep::row`], and the CPU must support AVX-512F and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn row_avx512<
    T: Storage,
    V: Bundle,
    R: Relaxation,
    const ODD: bool,
    const LES: bool,
    const FORCE: bool,
>(
    s: &Sweep<T>,
    op: &R,
    row: usize,
    acc: &mut ObstacleMomentum,
) {
    unsafe { s.row::<V, R, ODD, LES, FORCE>(op, row, acc) }
}

/// The row update of the portable path (single-cell bundles, `f64` or `f32`).
///
/// # Safety
/// As [`Sweep::row`].
unsafe fn row_portable<
    T: Storage,
    V: Bundle,
    R: Relaxation,
    const ODD: bool,
    const LES: bool,
    const FORCE: bool,
>(
    s: &Sweep<T>,
    op: &R,
    row: usize,
    acc: &mut ObstacleMomentum,
) {
    unsafe { s.row::<V, R, ODD, LES, FORCE>(op, row, acc) }
}

/// Instruction set the sweep uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simd {
    Portable,
    Avx2,
    Avx512,
}

impl Simd {
    pub fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            let fma = std::arch::is_x86_feature_detected!("fma");
            if fma && std::arch::is_x86_feature_detected!("avx512f") {
                return Simd::Avx512;
            }
            if fma && std::arch::is_x86_feature_detected!("avx2") {
                return Simd::Avx2;
            }
        }
        Simd::Portable
    }
}

/// Pointers into the double-buffered WALE velocity field: the previous
/// step's (`velocity[current]`, read for the gradients) and the other one
/// (written by this sweep); both null when `les` is off.
pub(crate) fn velocity_buffers<T>(
    velocity: &mut [crate::memory::Field<T>; 2],
    current: usize,
    les: bool,
) -> (*const T, *mut T) {
    if !les {
        return (std::ptr::null(), std::ptr::null_mut());
    }
    let [a, b] = velocity;
    if current == 0 {
        (a.as_ptr(), b.as_mut_ptr())
    } else {
        (b.as_ptr(), a.as_mut_ptr())
    }
}

/// One sweep over all rows in parallel, the bulk cells on the bundles of
/// `L`; returns the momentum given to each obstacle. Called through
/// [`Storage::sweep`], so that it is compiled in this crate once per
/// precision and arithmetic.
pub fn sweep<T: Storage, L: Lanes>(
    s: &Sweep<T>,
    op: Operator,
    odd: bool,
    les: bool,
    simd: Simd,
) -> ObstacleMomentum {
    match op {
        Operator::Bgk => sweep_with::<T, L, _>(s, Bgk, odd, les, simd),
        Operator::Trt => sweep_with::<T, L, _>(s, Trt::default(), odd, les, simd),
        Operator::RecursiveRegularized => {
            sweep_with::<T, L, _>(s, RecursiveRegularized, odd, les, simd)
        }
    }
}

fn sweep_with<T: Storage, L: Lanes, R: Relaxation>(
    s: &Sweep<T>,
    op: R,
    odd: bool,
    les: bool,
    simd: Simd,
) -> ObstacleMomentum {
    // whether any body force acts; without one the forcing terms are not computed
    let force = !s.force_field.is_null() || s.uniform_force != [0.0; 3];
    match (odd, les, force) {
        (false, false, false) => sweep_rows::<T, L, R, false, false, false>(s, op, simd),
        (false, false, true) => sweep_rows::<T, L, R, false, false, true>(s, op, simd),
        (false, true, false) => sweep_rows::<T, L, R, false, true, false>(s, op, simd),
        (false, true, true) => sweep_rows::<T, L, R, false, true, true>(s, op, simd),
        (true, false, false) => sweep_rows::<T, L, R, true, false, false>(s, op, simd),
        (true, false, true) => sweep_rows::<T, L, R, true, false, true>(s, op, simd),
        (true, true, false) => sweep_rows::<T, L, R, true, true, false>(s, op, simd),
        (true, true, true) => sweep_rows::<T, L, R, true, true, true>(s, op, simd),
    }
}

fn sweep_rows<
    T: Storage,
    L: Lanes,
    R: Relaxation,
    const ODD: bool,
    const LES: bool,
    const FORCE: bool,
>(
    s: &Sweep<T>,
    op: R,
    simd: Simd,
) -> ObstacleMomentum {
    let rows = s.dims[1] * s.dims[2];
    let zero = || [[0.0; 3]; MAX_OBSTACLES];
    (0..rows)
        .into_par_iter()
        .with_min_len(4)
        .fold(zero, |mut acc, row| {
            // SAFETY: each row is visited once, so rows are disjoint per
            // call, and `simd` was detected on this CPU.
            unsafe {
                match simd {
                    #[cfg(target_arch = "x86_64")]
                    Simd::Avx512 => {
                        row_avx512::<T, L::Avx512, R, ODD, LES, FORCE>(s, &op, row, &mut acc)
                    }
                    #[cfg(target_arch = "x86_64")]
                    Simd::Avx2 => row_avx2::<T, L::Avx2, R, ODD, LES, FORCE>(s, &op, row, &mut acc),
                    _ => row_portable::<T, L::Portable, R, ODD, LES, FORCE>(s, &op, row, &mut acc),
                }
            }
            acc
        })
        .reduce(zero, |mut a, b| {
            for (x, y) in a.iter_mut().zip(b.iter()) {
                for k in 0..3 {
                    x[k] += y[k];
                }
            }
            a
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::{F32Lanes, F64Lanes};

    /// (WALE, force field, uniform force) combinations the sweep tests run.
    const LES_AND_FORCES: [(bool, bool, bool); 5] = [
        (false, false, false),
        (true, false, false),
        (false, false, true),
        (true, true, true),
        (false, true, false),
    ];

    /// The vector instruction sets this CPU has (AVX2, then AVX-512).
    fn vector_sets() -> Vec<Simd> {
        match Simd::detect() {
            Simd::Avx512 => vec![Simd::Avx2, Simd::Avx512],
            Simd::Avx2 => vec![Simd::Avx2],
            Simd::Portable => vec![],
        }
    }

    /// Populations, previous velocity and force field of a pseudo-random
    /// periodic state.
    fn random_state(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut x = seed.wrapping_add(0x9e3779b97f4a7c15);
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let pops = (0..Q * n).map(|_| 1e-2 * next()).collect();
        let u = (0..3 * n).map(|_| 0.05 * next()).collect();
        let force = (0..3 * n).map(|_| 1e-4 * next()).collect();
        (pops, u, force)
    }

    /// Two sweeps (even, odd) of one state, stored as `T`, the bulk cells on
    /// the bundles `L` of `simd`. `cell_kind` BULK: every cell bulk except a
    /// scattered few (`(c * 7919) % edge_period < 3`) marked EDGE (partial
    /// bundles at runs' ends); EDGE: every cell through the per-link path.
    #[allow(clippy::too_many_arguments)]
    fn two_sweeps<T: Storage, L: Lanes>(
        dims: [usize; 3],
        cell_kind: u8,
        edge_period: usize,
        op: Operator,
        les: bool,
        field: bool,
        uniform: bool,
        simd: Simd,
        state: &(Vec<f64>, Vec<f64>, Vec<f64>),
    ) -> (Vec<T>, Vec<T>) {
        let n = dims[0] * dims[1] * dims[2];
        let mut pops: Vec<T> = state.0.iter().map(|&v| T::from_f64(v)).collect();
        let u_prev: Vec<T> = state.1.iter().map(|&v| T::from_f64(v)).collect();
        let force = &state.2;
        let mut u_next = vec![T::default(); 3 * n];
        let kinds: Vec<u8> = (0..n)
            .map(|c| {
                if cell_kind == kind::BULK && (c * 7919) % edge_period < 3 {
                    kind::EDGE
                } else {
                    cell_kind
                }
            })
            .collect();
        let obstacle = vec![0u8; n];
        for odd in [false, true] {
            let s = Sweep {
                pops: pops.as_mut_ptr(),
                n,
                dims,
                periodic: [true; 3],
                kind: kinds.as_ptr(),
                obstacle: obstacle.as_ptr(),
                wall_velocity: [[0.0; 3]; MAX_OBSTACLES],
                force_field: if field {
                    force.as_ptr()
                } else {
                    std::ptr::null()
                },
                uniform_force: if uniform {
                    [2e-5, -1e-5, 3e-5]
                } else {
                    [0.0; 3]
                },
                u_prev: u_prev.as_ptr(),
                u_next: u_next.as_mut_ptr(),
                nu: 0.01,
                cw_delta_sq: if les { 0.1 } else { 0.0 },
            };
            let acc = sweep::<T, L>(&s, op, odd, les, simd);
            assert!(
                acc.iter().flatten().all(|&v| v == 0.0),
                "no walls, no momentum"
            );
        }
        (pops, u_next)
    }

    /// The bulk path (bundles, wrapped at the row ends, partial where a run
    /// of bulk cells ends) against the per-link path (every cell checked),
    /// bitwise, in a periodic box, in `f64` and in `f32` arithmetic.
    #[test]
    fn bulk_bundles_equal_the_per_link_path_in_a_periodic_box() {
        bulk_against_per_link::<f64, F64Lanes>();
        bulk_against_per_link::<f32, F32Lanes>();
    }

    fn bulk_against_per_link<T: Storage, L: Lanes>() {
        let mut sets = vec![Simd::Portable];
        sets.extend(vector_sets());
        // row lengths: tails after the bundles (19), one bundle wrapping at
        // both ends (8), bundles wrapping at either end (16), 16-lane f32
        // bundles inside the row (35)
        for dims in [[19, 4, 3], [8, 3, 3], [16, 3, 4], [35, 3, 2]] {
            let n = dims[0] * dims[1] * dims[2];
            let state = random_state(n, dims[0] as u64);
            for op in Operator::ALL {
                for (les, field, uniform) in LES_AND_FORCES {
                    let sweep = |cells, simd| {
                        two_sweeps::<T, L>(dims, cells, 23, op, les, field, uniform, simd, &state)
                    };
                    let want = sweep(kind::EDGE, Simd::Portable);
                    for &simd in &sets {
                        let got = sweep(kind::BULK, simd);
                        let what =
                            format!("{dims:?} {op:?} les {les} force {field} {uniform} {simd:?}");
                        for (k, (a, b)) in got.0.iter().zip(&want.0).enumerate() {
                            assert_eq!(
                                a.to_f64().to_bits(),
                                b.to_f64().to_bits(),
                                "{what}: slot {k}"
                            );
                        }
                        if les {
                            for (k, (a, b)) in got.1.iter().zip(&want.1).enumerate() {
                                assert_eq!(
                                    a.to_f64().to_bits(),
                                    b.to_f64().to_bits(),
                                    "{what}: u {k}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    /// `f32` arithmetic: every instruction set (one `f32`, 8 in AVX2, 16 in
    /// AVX-512, full, partial and wrapping bundles) gives the same bits, and
    /// the result is within `f32` round-off of the `f64` arithmetic.
    #[test]
    fn f32_arithmetic_is_the_same_on_every_instruction_set() {
        let sets = vector_sets();
        // rows: one partial bundle wrapping at both ends (8, 12), one full
        // 16-bundle wrapping at both ends (16), bundles and tails (19, 35),
        // two 16-bundles wrapping at either end (32)
        for dims in [
            [8, 3, 3],
            [12, 3, 2],
            [16, 3, 3],
            [19, 4, 3],
            [32, 3, 2],
            [35, 2, 3],
        ] {
            let n = dims[0] * dims[1] * dims[2];
            let state = random_state(n, 100 + dims[0] as u64);
            for op in Operator::ALL {
                for (les, field, uniform) in LES_AND_FORCES {
                    let sweep = |simd| {
                        two_sweeps::<f32, F32Lanes>(
                            dims,
                            kind::BULK,
                            41,
                            op,
                            les,
                            field,
                            uniform,
                            simd,
                            &state,
                        )
                    };
                    let want = sweep(Simd::Portable);
                    let what = format!("{dims:?} {op:?} les {les} force {field} {uniform}");
                    // against f64 arithmetic on f64 storage of the same state
                    let (f64_pops, _) = two_sweeps::<f64, F64Lanes>(
                        dims,
                        kind::BULK,
                        23,
                        op,
                        les,
                        field,
                        uniform,
                        Simd::Portable,
                        &(
                            state.0.iter().map(|&v| v as f32 as f64).collect(),
                            state.1.iter().map(|&v| v as f32 as f64).collect(),
                            state.2.clone(),
                        ),
                    );
                    let worst = want
                        .0
                        .iter()
                        .zip(&f64_pops)
                        .map(|(&a, &b)| (a as f64 - b).abs())
                        .fold(0.0, f64::max);
                    // populations O(1e-2), two steps: a few f32 ulps of O(1) sums
                    assert!(worst < 1e-6, "{what}: f32 vs f64 arithmetic {worst:e}");
                    for &simd in &sets {
                        let got = sweep(simd);
                        for (k, (a, b)) in got.0.iter().zip(&want.0).enumerate() {
                            assert_eq!(a.to_bits(), b.to_bits(), "{what} {simd:?}: slot {k}");
                        }
                        if les {
                            for (k, (a, b)) in got.1.iter().zip(&want.1).enumerate() {
                                assert_eq!(a.to_bits(), b.to_bits(), "{what} {simd:?}: u {k}");
                            }
                        }
                    }
                }
            }
        }
    }

    /// The scalar per-link path over every fluid cell, rows in order: the
    /// reference of the bundled wall path.
    fn reference_rows<
        T: Storage,
        N: Bundle,
        R: Relaxation,
        const ODD: bool,
        const LES: bool,
        const FORCE: bool,
    >(
        s: &Sweep<T>,
        op: &R,
    ) -> ObstacleMomentum {
        let [nx, ny, nz] = s.dims;
        let mut acc = [[0.0; 3]; MAX_OBSTACLES];
        for row in 0..ny * nz {
            let (y, z) = (row % ny, row / ny);
            let mut bases = [0usize; 9];
            for dz in -1..=1isize {
                for dy in -1..=1isize {
                    let yy = wrap(y as isize + dy, ny);
                    let zz = wrap(z as isize + dz, nz);
                    bases[((dy + 1) + 3 * (dz + 1)) as usize] = nx * (yy + ny * zz);
                }
            }
            for x in 0..nx {
                if unsafe { *s.kind.add(bases[4] + x) } != kind::SOLID {
                    unsafe { s.cell::<N, R, ODD, LES, FORCE>(op, &bases, x, [x, y, z], &mut acc) };
                }
            }
        }
        acc
    }

    /// The scalar reference in the arithmetic `N`.
    fn reference_sweep<T: Storage, N: Bundle>(
        s: &Sweep<T>,
        op: Operator,
        odd: bool,
        les: bool,
        force: bool,
    ) -> ObstacleMomentum {
        fn with<T: Storage, N: Bundle, R: Relaxation>(
            s: &Sweep<T>,
            op: &R,
            odd: bool,
            les: bool,
            force: bool,
        ) -> ObstacleMomentum {
            match (odd, les, force) {
                (false, false, false) => reference_rows::<T, N, R, false, false, false>(s, op),
                (false, false, true) => reference_rows::<T, N, R, false, false, true>(s, op),
                (false, true, false) => reference_rows::<T, N, R, false, true, false>(s, op),
                (false, true, true) => reference_rows::<T, N, R, false, true, true>(s, op),
                (true, false, false) => reference_rows::<T, N, R, true, false, false>(s, op),
                (true, false, true) => reference_rows::<T, N, R, true, false, true>(s, op),
                (true, true, false) => reference_rows::<T, N, R, true, true, false>(s, op),
                (true, true, true) => reference_rows::<T, N, R, true, true, true>(s, op),
            }
        }
        match op {
            Operator::Bgk => with::<T, N, _>(s, &Bgk, odd, les, force),
            Operator::Trt => with::<T, N, _>(s, &Trt::default(), odd, les, force),
            Operator::RecursiveRegularized => {
                with::<T, N, _>(s, &RecursiveRegularized, odd, les, force)
            }
        }
    }

    /// Cells next to walls and on non-periodic faces, in bundles of the bulk
    /// path's lanes on every instruction set, against the scalar per-link
    /// path, in `f64` arithmetic (`f64` storage) and in `f32` arithmetic
    /// (`f32` storage):
    /// the same populations and WALE velocities bit for bit, and the same
    /// wall momentum to round-off (summed per row in other groupings), with
    /// solid cells of four obstacles moving at their own velocities, faces
    /// open or periodic, rows that end in solid cells or wrap.
    #[test]
    fn wall_bundles_equal_the_scalar_per_link_path() {
        wall_bundles_against_the_scalar_path::<f64, F64Lanes, f64>();
        wall_bundles_against_the_scalar_path::<f32, F32Lanes, f32>();
    }

    fn wall_bundles_against_the_scalar_path<T: Storage, L: Lanes, N: Bundle>() {
        let mut sets = vec![Simd::Portable];
        sets.extend(vector_sets());
        // (35: 16-lane f32 bundles that neither wrap nor touch a face)
        let cases: [([usize; 3], [bool; 3]); 5] = [
            ([19, 5, 4], [false, true, false]),
            ([8, 4, 3], [true, false, true]),
            ([16, 3, 5], [false, false, false]),
            ([21, 4, 4], [true, true, true]),
            ([35, 4, 3], [false, true, true]),
        ];
        for (dims, periodic) in cases {
            let [nx, ny, nz] = dims;
            let n = nx * ny * nz;
            let state = random_state(n, 7 + nx as u64);
            let mut h = 0x2545f4914f6cdd1du64 ^ n as u64;
            let mut next = move || {
                h ^= h << 13;
                h ^= h >> 7;
                h ^= h << 17;
                h
            };
            // a plate over two thirds of a z plane (long runs of wall cells
            // above and below it) and one cell in 40 solid, in four obstacles
            let solid: Vec<bool> = (0..n)
                .map(|c| (c / (nx * ny) == nz / 2 && c % nx < 2 * nx / 3) | (next() % 40 == 0))
                .collect();
            let obstacle: Vec<u8> = (0..n).map(|_| (next() % 4) as u8).collect();
            let at = |x: isize, y: isize, z: isize| {
                let w = |v: isize, d: usize| v.rem_euclid(d as isize) as usize;
                w(x, nx) + nx * (w(y, ny) + ny * w(z, nz))
            };
            let kinds: Vec<u8> = (0..n)
                .map(|c| {
                    if solid[c] {
                        return kind::SOLID;
                    }
                    let p = [c % nx, (c / nx) % ny, c / (nx * ny)];
                    let on_face =
                        (0..3).any(|a| !periodic[a] && (p[a] == 0 || p[a] + 1 == dims[a]));
                    let walled = C.iter().any(|d| {
                        solid[at(
                            p[0] as isize + d[0] as isize,
                            p[1] as isize + d[1] as isize,
                            p[2] as isize + d[2] as isize,
                        )]
                    });
                    if on_face || walled {
                        kind::EDGE
                    } else {
                        kind::BULK
                    }
                })
                .collect();
            assert!(kinds.contains(&kind::BULK), "{dims:?}: some bulk cells");
            let mut wall_velocity = [[0.0; 3]; MAX_OBSTACLES];
            for (o, w) in wall_velocity.iter_mut().enumerate().take(4) {
                *w = [0.01 * o as f64, -0.02 + 0.005 * o as f64, 0.015];
            }
            for op in Operator::ALL {
                for (les, field, uniform) in LES_AND_FORCES {
                    let run = |simd: Option<Simd>| {
                        let mut pops: Vec<T> = state.0.iter().map(|&v| T::from_f64(v)).collect();
                        let u_prev: Vec<T> = state.1.iter().map(|&v| T::from_f64(v)).collect();
                        let mut u_next = vec![T::default(); 3 * n];
                        let mut momentum = Vec::new();
                        for odd in [false, true] {
                            let s = Sweep {
                                pops: pops.as_mut_ptr(),
                                n,
                                dims,
                                periodic,
                                kind: kinds.as_ptr(),
                                obstacle: obstacle.as_ptr(),
                                wall_velocity,
                                force_field: if field {
                                    state.2.as_ptr()
                                } else {
                                    std::ptr::null()
                                },
                                uniform_force: if uniform {
                                    [2e-5, -1e-5, 3e-5]
                                } else {
                                    [0.0; 3]
                                },
                                u_prev: u_prev.as_ptr(),
                                u_next: u_next.as_mut_ptr(),
                                nu: 0.01,
                                cw_delta_sq: if les { 0.1 } else { 0.0 },
                            };
                            let force = field || uniform;
                            momentum.push(match simd {
                                Some(simd) => sweep::<T, L>(&s, op, odd, les, simd),
                                None => reference_sweep::<T, N>(&s, op, odd, les, force),
                            });
                        }
                        (pops, u_next, momentum)
                    };
                    let want = run(None);
                    assert!(
                        want.2[1].iter().flatten().any(|&v| v != 0.0),
                        "the odd step exchanges momentum with the walls"
                    );
                    for &simd in &sets {
                        let got = run(Some(simd));
                        let what = format!(
                            "{dims:?} {periodic:?} {op:?} les {les} force {field} {uniform} {simd:?}"
                        );
                        for (k, (a, b)) in got.0.iter().zip(&want.0).enumerate() {
                            assert_eq!(
                                a.to_f64().to_bits(),
                                b.to_f64().to_bits(),
                                "{what}: slot {k}"
                            );
                        }
                        if les {
                            for (k, (a, b)) in got.1.iter().zip(&want.1).enumerate() {
                                assert_eq!(
                                    a.to_f64().to_bits(),
                                    b.to_f64().to_bits(),
                                    "{what}: u {k}"
                                );
                            }
                        }
                        for (g, w) in got.2.iter().zip(&want.2) {
                            for (a, b) in g.iter().flatten().zip(w.iter().flatten()) {
                                assert!(
                                    (a - b).abs() <= 1e-13 * (1.0 + b.abs()),
                                    "{what}: momentum {a} vs {b}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

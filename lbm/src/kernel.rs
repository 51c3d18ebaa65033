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
//! be updated in any order and in parallel. Runs of [`LANES`] bulk cells
//! (fluid, with 18 fluid neighbours, away from non-periodic faces) go
//! through the [`Lanes`] path, compiled for AVX2+FMA when the CPU has it;
//! all other fluid cells go through the scalar path with per-link checks.
//! Both call the same [`collide`].

use crate::collision::{Relaxation, collide};
use crate::lattice::{C, CF, OPP, Q, W};
use crate::real::{LANES, Lanes, Num, Storage};
use crate::wale::{derivative, eddy_viscosity};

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

/// Momentum given to each obstacle in one sweep (lattice units).
pub type ObstacleMomentum = [[f64; 3]; MAX_OBSTACLES];

/// Raw view of the state for one sweep. Shared between threads: the AA
/// pattern guarantees that no two cells touch the same slot.
pub(crate) struct Sweep<T> {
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

/// Row offset of direction i in the 3 x 3 table of (dy, dz) row bases.
const fn row_slot(i: usize) -> usize {
    ((C[i][1] + 1) + 3 * (C[i][2] + 1)) as usize
}

impl<T: Storage> Sweep<T> {
    /// Update one x-row `(y, z)`; momentum exchanged with walls is added to `acc`.
    ///
    /// # Safety
    /// The pointers must be valid for the sizes in `self`, and no other
    /// thread may update the same row in this sweep.
    #[inline(always)]
    pub unsafe fn row<R: Relaxation, const ODD: bool, const LES: bool, const FIELD: bool>(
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
            if x >= 1 && x + LANES < nx && unsafe { self.all_bulk(row0 + x) } {
                unsafe { self.chunk::<R, ODD, LES, FIELD>(op, &bases, x) };
                x += LANES;
            } else {
                if unsafe { *self.kind.add(row0 + x) } != kind::SOLID {
                    unsafe { self.cell::<R, ODD, LES, FIELD>(op, &bases, x, [x, y, z], acc) };
                }
                x += 1;
            }
        }
    }

    #[inline(always)]
    unsafe fn all_bulk(&self, c: usize) -> bool {
        let mut all = true;
        for l in 0..LANES {
            all &= unsafe { *self.kind.add(c + l) } == kind::BULK;
        }
        all
    }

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

    #[inline(always)]
    fn omega_of<N: Num>(&self, nu_t: N) -> N {
        N::splat(1.0) / (N::splat(3.0) * (N::splat(self.nu) + nu_t) + N::splat(0.5))
    }

    /// LANES bulk cells starting at x0 of the row.
    #[inline(always)]
    unsafe fn chunk<R: Relaxation, const ODD: bool, const LES: bool, const FIELD: bool>(
        &self,
        op: &R,
        bases: &[usize; 9],
        x0: usize,
    ) {
        let n = self.n;
        let here = bases[4] + x0;
        let mut f = [Lanes::splat(0.0); Q];
        for i in 0..Q {
            let src = if ODD {
                let j = OPP[i];
                j * n + (bases[row_slot(j)] as isize + x0 as isize + C[j][0] as isize) as usize
            } else {
                i * n + here
            };
            for l in 0..LANES {
                f[i].0[l] = unsafe { *self.pops.add(src + l) }.to_f64();
            }
        }
        let load = |p: *const f64, off: usize| {
            let mut v = Lanes::splat(0.0);
            for l in 0..LANES {
                v.0[l] = unsafe { *p.add(off + l) };
            }
            v
        };
        let force = if FIELD {
            self.force_at(|off| load(self.force_field, off + here))
        } else {
            [
                Lanes::splat(self.uniform_force[0]),
                Lanes::splat(self.uniform_force[1]),
                Lanes::splat(self.uniform_force[2]),
            ]
        };
        let omega = if LES {
            let up = |off: usize| {
                let mut v = Lanes::splat(0.0);
                for l in 0..LANES {
                    v.0[l] = unsafe { *self.u_prev.add(off + l) }.to_f64();
                }
                v
            };
            // neighbours along x, y, z: (minus, plus) starts of the lane run
            let nb = [
                (here - 1, here + 1),
                (bases[3] + x0, bases[5] + x0),
                (bases[1] + x0, bases[7] + x0),
            ];
            let mut g = [[Lanes::splat(0.0); 3]; 3];
            for a in 0..3 {
                for (b, &(m, p)) in nb.iter().enumerate() {
                    g[a][b] = Lanes::splat(0.5) * (up(a * n + p) - up(a * n + m));
                }
            }
            self.omega_of(eddy_viscosity(&g, self.cw_delta_sq))
        } else {
            self.omega_of(Lanes::splat(0.0))
        };
        let (_, u) = collide(op, &mut f, force, omega);
        for i in 0..Q {
            let dst = if ODD {
                i * n + (bases[row_slot(i)] as isize + x0 as isize + C[i][0] as isize) as usize
            } else {
                OPP[i] * n + here
            };
            for l in 0..LANES {
                unsafe { *self.pops.add(dst + l) = T::from_f64(f[i].0[l]) };
            }
        }
        if LES {
            for (a, ua) in u.iter().enumerate() {
                for l in 0..LANES {
                    unsafe { *self.u_next.add(a * n + here + l) = T::from_f64(ua.0[l]) };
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

    /// One fluid cell with per-link wall checks.
    #[inline(always)]
    unsafe fn cell<R: Relaxation, const ODD: bool, const LES: bool, const FIELD: bool>(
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
                    let inn =
                        out + 6.0 * W[i] * (CF[i][0] * uw[0] + CF[i][1] * uw[1] + CF[i][2] * uw[2]);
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
        let force = if FIELD {
            self.force_at(|off| unsafe { *self.force_field.add(off + here) })
        } else {
            self.uniform_force
        };
        let omega = if LES {
            let up = |c: usize, a: usize| unsafe { *self.u_prev.add(a * n + c) }.to_f64();
            let mut g = [[0.0; 3]; 3];
            for b in 0..3 {
                let m = self.gradient_neighbour(ijk, b, -1);
                let p = self.gradient_neighbour(ijk, b, 1);
                for (a, row) in g.iter_mut().enumerate() {
                    row[b] = derivative(m.map(|c| up(c, a)), up(here, a), p.map(|c| up(c, a)));
                }
            }
            self.omega_of(eddy_viscosity(&g, self.cw_delta_sq))
        } else {
            self.omega_of(0.0)
        };
        let (_, u) = collide(op, &mut f, force, omega);
        for i in 0..Q {
            if ODD {
                let m = self.neighbour(bases, x, i);
                if unsafe { *self.kind.add(m) } == kind::SOLID {
                    let o = unsafe { *self.obstacle.add(m) } as usize;
                    let uw = self.wall_velocity[o];
                    let inn = f[i]
                        - 6.0 * W[i] * (CF[i][0] * uw[0] + CF[i][1] * uw[1] + CF[i][2] * uw[2]);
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

/// The row update compiled for AVX2 + FMA.
///
/// # Safety
/// As [`Sweep::row`], and the CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn row_avx2<
    T: Storage,
    R: Relaxation,
    const ODD: bool,
    const LES: bool,
    const FIELD: bool,
>(
    s: &Sweep<T>,
    op: &R,
    row: usize,
    acc: &mut ObstacleMomentum,
) {
    unsafe { s.row::<R, ODD, LES, FIELD>(op, row, acc) }
}

/// The row update compiled for AVX-512.
///
/// # Safety
/// As [`Sweep::row`], and the CPU must support AVX-512F/VL and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
pub(crate) unsafe fn row_avx512<
    T: Storage,
    R: Relaxation,
    const ODD: bool,
    const LES: bool,
    const FIELD: bool,
>(
    s: &Sweep<T>,
    op: &R,
    row: usize,
    acc: &mut ObstacleMomentum,
) {
    unsafe { s.row::<R, ODD, LES, FIELD>(op, row, acc) }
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
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Simd::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Simd::Avx2;
            }
        }
        Simd::Portable
    }
}

/// Update one row with the chosen instruction set.
#[inline(always)]
pub(crate) fn dispatch_row<
    T: Storage,
    R: Relaxation,
    const ODD: bool,
    const LES: bool,
    const FIELD: bool,
>(
    s: &Sweep<T>,
    op: &R,
    simd: Simd,
    row: usize,
    acc: &mut ObstacleMomentum,
) {
    // SAFETY: rows are disjoint per call (the caller iterates each row once),
    // and `simd` was detected on this CPU.
    unsafe {
        match simd {
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => row_avx512::<T, R, ODD, LES, FIELD>(s, op, row, acc),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => row_avx2::<T, R, ODD, LES, FIELD>(s, op, row, acc),
            _ => s.row::<R, ODD, LES, FIELD>(op, row, acc),
        }
    }
}

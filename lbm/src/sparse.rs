//! The AA-pattern sweep of [`crate::kernel`] on a list of fluid cells
//! ("sparse" or indirect layout), for domains that are mostly solid.
//!
//! **Layout.** Only fluid cells are stored, in the dense grid's order
//! (x fastest, then y, z), so a bulk x-row stays a run of consecutive list
//! entries. With $n_f$ fluid cells, population $i$ of list cell $k$ is
//! `pops[i * n_f + k]` (structure of arrays, as the dense layout), and one
//! table of `i32`, `neighbour[d * n_f + k]`, gives the list index of
//! $\mathbf x_k + \mathbf c_d$, or $k + (\bar d - d)\,n_f$ when that node is solid.
//!
//! **Streaming.** The even step is local, as in the dense kernel. The odd
//! step reads $f_i(\mathbf x)$ from slot $\bar i$ of $\mathbf x - \mathbf c_i = \mathbf x + \mathbf c_{\bar i}$,
//! i.e. `pops[d n_f + neighbour[d n_f + k]]` with $d = \bar i$, and writes $f^*_d$
//! to slot $d$ of $\mathbf x + \mathbf c_d$, the same address. At a solid node both
//! become slot $i$ of the cell itself: the read takes the cell's own
//! post-collision $f^*_i$ and the write leaves $f^*_d$ in its own slot $\bar d$, which
//! is half-way bounce-back, with no test in the kernel. The moving-wall term
//! and the momentum exchange of the odd step (as in [`crate::kernel`]) are added in
//! two passes over the list of wall links, before and after the sweep: the
//! slot of a bounced link is read and written by its own cell only, so the
//! populations come out bitwise as in the dense kernel (the momentum to
//! round-off: it is summed in another order).
//!
//! **Bundles.** The sweep works on blocks of [`BLOCK`] consecutive list cells,
//! as SIMD bundles of [`crate::lanes`]. A block whose 19 neighbour indices are
//! consecutive in every direction (bulk cells of one row whose neighbour rows
//! are bulk too, or next to a plane wall) is *regular*: one contiguous load
//! or store per direction from a per-block base index, as the dense bulk
//! path. Other blocks gather and scatter through the table. The WALE gradient
//! ([`crate::wale`]) reads the previous velocity of the six axis neighbours;
//! where one is missing (solid, or across a non-periodic face) the cell
//! itself stands in for it and the difference is not halved, which is
//! [`crate::wale::derivative`] exactly. The collision is the same
//! [`collide`] as the dense kernel's, with the same operators.
//!
//! **Work split.** Chunks of blocks in parallel: every thread gets the same
//! number of fluid cells whatever the shape (the dense sweep splits by rows).
//!
//! **Supported.** Periodic axes, closed non-periodic faces, solid obstacles
//! with moving-wall bounce-back and momentum exchange, BGK / TRT / recursive
//! regularized, WALE, `f32`/`f64` storage. **Not supported** (refused by
//! [`SparseFluid::from_fluid`]): open (velocity / pressure) boundaries, curved
//! (interpolated bounce-back) obstacles and body forces (uniform or per
//! cell); there is no fault check. A case is set up on a dense [`Fluid`] and
//! converted.

use crate::collision::{Bgk, Operator, RecursiveRegularized, Relaxation, Trt, collide, unroll};
use crate::error::InputError;
use crate::fluid::Fluid;
use crate::kernel::{MAX_OBSTACLES, ObstacleMomentum, Simd, each_direction, kind};
use crate::lanes::Bundle;
use crate::lattice::{C, CF, OPP, Q, W};
use crate::memory::Field;
use crate::real::Storage;
use crate::wale::{relaxation_rate, relaxation_rate_wale};
use rayon::prelude::*;

/// Cells per block: the unit of the regularity flags and of the work split
/// (a multiple of every bundle width).
pub const BLOCK: usize = 8;

/// Block flag: every direction's neighbour indices are consecutive.
const REGULAR_STREAM: u8 = 1;
/// Block flag: besides, every cell has both neighbours along each axis.
const REGULAR_GRADIENT: u8 = 2;

/// Blocks per parallel task.
const BLOCKS_PER_TASK: usize = 128;

/// A link from a fluid cell to a solid node along $\mathbf c_d$.
#[derive(Debug, Clone, Copy)]
struct WallLink {
    cell: u32,
    dir: u8,
    obstacle: u8,
}

/// Fluid state on the fluid cells of a grid, populations stored as `T`.
pub struct SparseFluid<T: Storage> {
    dims: [usize; 3],
    nf: usize,
    operator: Operator,
    nu: f64,
    cw_delta_sq: Option<f64>,
    /// Dense index of each list cell.
    cell: Vec<u32>,
    /// `Q * nf`: see the module docs.
    neighbour: Vec<i32>,
    /// `6 * nf`: list index of the neighbour along +axis (row `2 axis`) and
    /// -axis (row `2 axis + 1`) for the WALE gradient, the cell itself if missing.
    gradient: Vec<i32>,
    /// Per cell, bit `axis`: a gradient neighbour along `axis` is missing.
    one_sided: Vec<u8>,
    block_flags: Vec<u8>,
    /// Per block, `neighbour[d * nf + first cell]` for every d.
    block_base: Vec<[i32; Q]>,
    /// Sorted by direction, then cell.
    walls: Vec<WallLink>,
    wall_velocity: [[f64; 3]; MAX_OBSTACLES],
    pops: Field<T>,
    velocity: [Field<T>; 2],
    current_velocity: usize,
    time_step: u64,
    obstacle_force: ObstacleMomentum,
    simd: Simd,
}

/// Raw view of the state for one sweep, shared between threads (the AA
/// pattern: no two cells touch the same slot).
#[doc(hidden)]
pub struct SparseSweep<T> {
    pub pops: *mut T,
    pub nf: usize,
    pub neighbour: *const i32,
    pub gradient: *const i32,
    pub one_sided: *const u8,
    pub block_flags: *const u8,
    pub block_base: *const [i32; Q],
    /// Velocity of the previous step (3 nf), read for the WALE gradient.
    pub u_prev: *const T,
    /// Velocity written by this step (3 nf).
    pub u_next: *mut T,
    pub nu: f64,
    pub cw_delta_sq: f64,
}

unsafe impl<T> Send for SparseSweep<T> {}
unsafe impl<T> Sync for SparseSweep<T> {}

impl<T: Storage> SparseFluid<T> {
    /// The fluid cells of `fluid` (geometry, parameters and current state,
    /// bitwise), finalizing its geometry first. Refuses open boundaries and
    /// body forces.
    pub fn from_fluid(fluid: &mut Fluid<T>) -> Result<Self, InputError> {
        if !fluid.ready {
            fluid.finalize_geometry()?;
        }
        if !fluid.open.is_empty() {
            return Err(InputError::Geometry {
                what: format!(
                    "sparse layout: {} open boundaries; it supports walls and periodic axes only \
                     (use the dense Fluid)",
                    fluid.open.len()
                ),
            });
        }
        if !fluid.curved.is_empty() {
            return Err(InputError::Geometry {
                what: format!(
                    "sparse layout: {} curved (interpolated bounce-back) obstacles; it has \
                     half-way bounce-back only (use the dense Fluid)",
                    fluid.curved.len()
                ),
            });
        }
        if !fluid.force_field.is_empty() || fluid.uniform_force != [0.0; 3] {
            return Err(InputError::Geometry {
                what: "sparse layout: body forces are not supported (use the dense Fluid)".into(),
            });
        }
        let (dims, n) = (fluid.dims, fluid.n);
        let cell: Vec<u32> = (0..n)
            .filter(|&c| fluid.kind[c] != kind::SOLID)
            .map(|c| c as u32)
            .collect();
        let nf = cell.len();
        let most = (i32::MAX as usize) / Q - 1;
        if nf > most {
            return Err(InputError::OutOfRange {
                name: "fluid cells",
                value: nf as f64,
                allowed: format!("<= {most} for the sparse layout's 32-bit indices"),
            });
        }
        let mut list_index = vec![u32::MAX; n];
        for (k, &c) in cell.iter().enumerate() {
            list_index[c as usize] = k as u32;
        }
        let ijk = |c: usize| {
            [
                c % dims[0],
                (c / dims[0]) % dims[1],
                c / (dims[0] * dims[1]),
            ]
        };
        let at = |p: [usize; 3]| p[0] + dims[0] * (p[1] + dims[1] * p[2]);
        let mut neighbour = vec![0i32; Q * nf];
        let mut gradient = vec![0i32; 6 * nf];
        let mut one_sided = vec![0u8; nf];
        let mut walls = Vec::new();
        for (k, &c) in cell.iter().enumerate() {
            let p = ijk(c as usize);
            for d in 0..Q {
                // every axis wraps, as the dense kernel's neighbour()
                let q = [0, 1, 2].map(|a| {
                    (p[a] as isize + C[d][a] as isize).rem_euclid(dims[a] as isize) as usize
                });
                let m = at(q);
                neighbour[d * nf + k] = if fluid.kind[m] == kind::SOLID {
                    walls.push(WallLink {
                        cell: k as u32,
                        dir: d as u8,
                        obstacle: fluid.obstacle[m],
                    });
                    k as i32 + (OPP[d] as i32 - d as i32) * nf as i32
                } else {
                    list_index[m] as i32
                };
            }
            for axis in 0..3 {
                for (row, sign) in [(2 * axis, 1isize), (2 * axis + 1, -1)] {
                    let v = p[axis] as isize + sign;
                    let d = dims[axis] as isize;
                    let inside = fluid.periodic[axis] || (0..d).contains(&v);
                    let mut q = p;
                    q[axis] = v.rem_euclid(d) as usize;
                    let m = at(q);
                    gradient[row * nf + k] = if inside && fluid.kind[m] != kind::SOLID {
                        list_index[m] as i32
                    } else {
                        one_sided[k] |= 1 << axis;
                        k as i32
                    };
                }
            }
        }
        walls.sort_by_key(|w| (w.dir, w.cell));
        let blocks = nf / BLOCK;
        let mut block_flags = vec![0u8; blocks];
        let mut block_base = vec![[0i32; Q]; blocks];
        for b in 0..blocks {
            let k0 = b * BLOCK;
            let base: [i32; Q] = std::array::from_fn(|d| neighbour[d * nf + k0]);
            let stream = (0..Q)
                .all(|d| (0..BLOCK).all(|l| neighbour[d * nf + k0 + l] == base[d] + l as i32));
            let central = (0..BLOCK).all(|l| one_sided[k0 + l] == 0);
            block_base[b] = base;
            block_flags[b] = if stream {
                REGULAR_STREAM | if central { REGULAR_GRADIENT } else { 0 }
            } else {
                0
            };
        }
        let mut pops = Field::new(Q * nf, T::default());
        for (k, &c) in cell.iter().enumerate() {
            for i in 0..Q {
                pops[i * nf + k] = fluid.pops[i * n + c as usize];
            }
        }
        let les = fluid.cw_delta_sq.is_some();
        let velocity = if les {
            fluid.velocity.each_ref().map(|v| {
                let mut out = Field::new(3 * nf, T::default());
                for (k, &c) in cell.iter().enumerate() {
                    for a in 0..3 {
                        out[a * nf + k] = v[a * n + c as usize];
                    }
                }
                out
            })
        } else {
            [Field::default(), Field::default()]
        };
        Ok(SparseFluid {
            dims,
            nf,
            operator: fluid.operator,
            nu: fluid.units.nu_lattice,
            cw_delta_sq: fluid.cw_delta_sq,
            cell,
            neighbour,
            gradient,
            one_sided,
            block_flags,
            block_base,
            walls,
            wall_velocity: fluid.wall_velocity,
            pops,
            velocity,
            current_velocity: fluid.current_velocity,
            time_step: fluid.time_step,
            obstacle_force: [[0.0; 3]; MAX_OBSTACLES],
            simd: fluid.simd,
        })
    }

    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
    pub fn fluid_cells(&self) -> usize {
        self.nf
    }
    /// Dense index (as [`Fluid::cell_index`]) of list cell `k`.
    pub fn dense_index(&self, k: usize) -> usize {
        self.cell[k] as usize
    }
    pub fn time_step(&self) -> u64 {
        self.time_step
    }
    /// Blocks of [`BLOCK`] cells, and how many of them stream with
    /// contiguous loads and stores.
    pub fn regular_blocks(&self) -> (usize, usize) {
        let regular = self
            .block_flags
            .iter()
            .filter(|&&f| f & REGULAR_STREAM != 0)
            .count();
        (self.block_flags.len(), regular)
    }
    pub fn simd(&self) -> Simd {
        self.simd
    }
    /// Restrict the instruction set, as [`Fluid::set_simd`].
    pub fn set_simd(&mut self, simd: Simd) {
        if simd == Simd::Portable || Simd::detect() == Simd::Avx512 || simd == Simd::detect() {
            self.simd = simd;
        }
    }
    /// Velocity [lattice] of the walls of obstacle `id` (0: domain walls).
    pub fn set_wall_velocity_lattice(&mut self, id: usize, u: [f64; 3]) -> Result<(), InputError> {
        if id >= MAX_OBSTACLES {
            return Err(InputError::OutOfRange {
                name: "obstacle id",
                value: id as f64,
                allowed: format!("0 ..= {}", MAX_OBSTACLES - 1),
            });
        }
        self.wall_velocity[id] = u;
        Ok(())
    }
    /// Momentum per step given to obstacle `id` (lattice units), averaged
    /// over the last two steps, as [`Fluid::obstacle_force_lattice`].
    pub fn obstacle_force_lattice(&self, id: usize) -> [f64; 3] {
        self.obstacle_force.get(id).copied().unwrap_or([0.0; 3])
    }

    /// Shifted pre-collision populations $\tilde f_i$ of list cell `k`.
    pub fn populations(&self, k: usize) -> [f64; Q] {
        let nf = self.nf;
        std::array::from_fn(|i| {
            if self.time_step.is_multiple_of(2) {
                return self.pops[i * nf + k].to_f64();
            }
            let d = OPP[i];
            let m = self.neighbour[d * nf + k];
            let v = self.pops[((d * nf) as isize + m as isize) as usize].to_f64();
            if (0..nf as i32).contains(&m) {
                v
            } else {
                // bounce-back from a solid node: the moving-wall term of the read
                let at = self
                    .walls
                    .binary_search_by_key(&(d as u8, k as u32), |w| (w.dir, w.cell))
                    .expect("a solid neighbour has a wall link");
                let uw = self.wall_velocity[self.walls[at].obstacle as usize];
                v + 6.0 * W[i] * (CF[i][0] * uw[0] + CF[i][1] * uw[1] + CF[i][2] * uw[2])
            }
        })
    }

    /// Lattice density and velocity of list cell `k` (no body force).
    pub fn density_velocity_lattice(&self, k: usize) -> (f64, [f64; 3]) {
        crate::collision::moments(&self.populations(k), [0.0; 3])
    }

    /// Advance one time step.
    pub fn step(&mut self) {
        let odd = self.time_step % 2 == 1;
        let les = self.cw_delta_sq.is_some();
        let mut acc = [[0.0; 3]; MAX_OBSTACLES];
        if odd {
            acc = self.bounce(true);
        }
        let (u_prev, u_next) =
            crate::kernel::velocity_buffers(&mut self.velocity, self.current_velocity, les);
        let s = SparseSweep {
            pops: self.pops.as_mut_ptr(),
            nf: self.nf,
            neighbour: self.neighbour.as_ptr(),
            gradient: self.gradient.as_ptr(),
            one_sided: self.one_sided.as_ptr(),
            block_flags: self.block_flags.as_ptr(),
            block_base: self.block_base.as_ptr(),
            u_prev,
            u_next,
            nu: self.nu,
            cw_delta_sq: self.cw_delta_sq.unwrap_or(0.0),
        };
        T::sparse_sweep(&s, self.operator, odd, les, self.simd);
        if odd {
            let after = self.bounce(false);
            for ((o, a), b) in self.obstacle_force.iter_mut().zip(&acc).zip(&after) {
                for k in 0..3 {
                    o[k] = 0.5 * (a[k] + b[k]);
                }
            }
        }
        if les {
            self.current_velocity ^= 1;
        }
        self.time_step += 1;
    }

    /// Advance `steps` time steps.
    pub fn run(&mut self, steps: u64) {
        for _ in 0..steps {
            self.step();
        }
    }

    /// The wall links' pass of an odd step, before the sweep (`before`) or
    /// after it; returns the momentum given to each obstacle.
    ///
    /// A link along $\mathbf c_d$ to a solid node owns slot $i = \bar d$ of its
    /// cell (nobody else reads or writes it in the odd step). Before the
    /// sweep the slot holds the cell's $f^*_i$ of the last step, which the
    /// sweep will read as $f_i$: it gets the moving-wall term
    /// $+6 w_i\,\mathbf c_i\cdot\mathbf u_w$. After the sweep it holds this step's $f^*_d$,
    /// which becomes $f^*_d - 6 w_d\,\mathbf c_d\cdot\mathbf u_w$. Both give the wall
    /// $(f + f')\,\mathbf c_d$, with the terms of [`crate::kernel`].
    fn bounce(&mut self, before: bool) -> ObstacleMomentum {
        struct Slots<T>(*mut T);
        unsafe impl<T> Send for Slots<T> {}
        unsafe impl<T> Sync for Slots<T> {}
        let slots = Slots(self.pops.as_mut_ptr());
        let (nf, uw_all) = (self.nf, self.wall_velocity);
        let zero = || [[0.0; 3]; MAX_OBSTACLES];
        self.walls
            .par_chunks(4096)
            .fold(zero, |mut acc, links| {
                let slots = &slots;
                for w in links {
                    let d = w.dir as usize;
                    let o = w.obstacle as usize;
                    let uw = uw_all[o];
                    // the direction whose term is added: i = OPP[d] before, d after
                    let i = if before { OPP[d] } else { d };
                    let term =
                        6.0 * W[i] * (CF[i][0] * uw[0] + CF[i][1] * uw[1] + CF[i][2] * uw[2]);
                    // SAFETY: the slot is in the array and owned by this link
                    let slot = unsafe { &mut *slots.0.add(OPP[d] * nf + w.cell as usize) };
                    let f = slot.to_f64();
                    let f2 = if before { f + term } else { f - term };
                    let p = f + f2 + 2.0 * W[i];
                    for k in 0..3 {
                        acc[o][k] += p * CF[d][k];
                    }
                    *slot = T::from_f64(f2);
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
}

impl<T: Storage> SparseSweep<T> {
    /// Update block `b` (list cells `b BLOCK ..`) with bundles `V`.
    ///
    /// # Safety
    /// The pointers must be valid for the sizes in `self`, `b` a full
    /// block, and no other thread may update the same block in this sweep.
    #[inline(always)]
    unsafe fn block<V: Bundle, R: Relaxation, const ODD: bool, const LES: bool>(
        &self,
        op: &R,
        b: usize,
    ) {
        let k0 = b * BLOCK;
        let flags = unsafe { *self.block_flags.add(b) };
        let base = unsafe { &*self.block_base.add(b) };
        let grad = flags & REGULAR_GRADIENT != 0;
        let mut s = 0;
        while s < BLOCK {
            if ODD && flags & REGULAR_STREAM != 0 {
                unsafe { self.bundle::<V, R, ODD, LES, true>(op, k0 + s, base, s as i32, grad) };
            } else {
                unsafe { self.bundle::<V, R, ODD, LES, false>(op, k0 + s, base, s as i32, grad) };
            }
            s += V::LANES;
        }
    }

    /// The cells after the last full block, one at a time (table path).
    ///
    /// # Safety
    /// As [`SparseSweep::block`].
    #[inline(always)]
    unsafe fn tail<R: Relaxation, const ODD: bool, const LES: bool>(&self, op: &R) {
        for k in (self.nf / BLOCK) * BLOCK..self.nf {
            unsafe { self.bundle::<f64, R, ODD, LES, false>(op, k, &[0; Q], 0, false) };
        }
    }

    /// One bundle of `V::LANES` list cells from `k`: with `REG`, the odd
    /// step's neighbours are `base[d] + shift + lane`; with `grad`, so are
    /// the WALE gradient's, all present.
    ///
    /// # Safety
    /// As [`SparseSweep::block`].
    #[inline(always)]
    unsafe fn bundle<
        V: Bundle,
        R: Relaxation,
        const ODD: bool,
        const LES: bool,
        const REG: bool,
    >(
        &self,
        op: &R,
        k: usize,
        base: &[i32; Q],
        shift: i32,
        grad: bool,
    ) {
        let nf = self.nf;
        let p = self.pops;
        let at = |d: usize| (base[d] + shift) as isize;
        let mut f = [V::splat(0.0); Q];
        each_direction!(i {
            f[i] = unsafe {
                if ODD {
                    // f_i(x) sits in slot d = OPP[i] of x + c_d (the table
                    // sends a solid node to slot i of x itself)
                    let d = OPP[i];
                    if REG {
                        V::load(p.add(d * nf).offset(at(d)))
                    } else {
                        V::gather(p.add(d * nf), self.neighbour.add(d * nf + k))
                    }
                } else {
                    V::load(p.add(i * nf + k))
                }
            };
        });
        let omega = if LES {
            let mut g = [[V::splat(0.0); 3]; 3];
            for b in 0..3 {
                // directions 1 + 2b and 2 + 2b are +axis and -axis
                let (plus, minus) = (1 + 2 * b, 2 + 2 * b);
                let scale = if grad {
                    V::splat(0.5)
                } else {
                    let mut s = [0.0f64; 8];
                    for (l, sl) in s.iter_mut().enumerate().take(V::LANES) {
                        let missing = unsafe { *self.one_sided.add(k + l) } & (1 << b) != 0;
                        *sl = if missing { 1.0 } else { 0.5 };
                    }
                    unsafe { V::load(s.as_ptr()) }
                };
                for (a, row) in g.iter_mut().enumerate() {
                    let u = unsafe { self.u_prev.add(a * nf) };
                    let (up, um): (V, V) = unsafe {
                        if grad {
                            (V::load(u.offset(at(plus))), V::load(u.offset(at(minus))))
                        } else {
                            (
                                V::gather(u, self.gradient.add(2 * b * nf + k)),
                                V::gather(u, self.gradient.add((2 * b + 1) * nf + k)),
                            )
                        }
                    };
                    row[b] = scale * (up - um);
                }
            }
            relaxation_rate_wale(&g, self.nu, self.cw_delta_sq)
        } else {
            relaxation_rate(self.nu)
        };
        let (_, u) = collide(op, &mut f, None, omega);
        each_direction!(i {
            unsafe {
                if ODD {
                    // f*_i goes to slot i of x + c_i (of x itself, slot
                    // OPP[i], at a solid node)
                    if REG {
                        f[i].store(p.add(i * nf).offset(at(i)))
                    } else {
                        f[i].scatter(p.add(i * nf), self.neighbour.add(i * nf + k))
                    }
                } else {
                    f[i].store(p.add(OPP[i] * nf + k))
                }
            }
        });
        if LES {
            for (a, &ua) in u.iter().enumerate() {
                unsafe { ua.store(self.u_next.add(a * nf + k)) };
            }
        }
    }
}

/// Blocks `blocks` (and the tail cells with `tail`) with bundles `V`.
///
/// # Safety
/// As [`SparseSweep::block`] for every block of the range.
#[inline(always)]
unsafe fn blocks<V: Bundle, T: Storage, R: Relaxation, const ODD: bool, const LES: bool>(
    s: &SparseSweep<T>,
    op: &R,
    blocks: std::ops::Range<usize>,
    tail: bool,
) {
    for b in blocks {
        unsafe { s.block::<V, R, ODD, LES>(op, b) };
    }
    if tail {
        unsafe { s.tail::<R, ODD, LES>(op) };
    }
}

/// [`blocks`] compiled for AVX2 + FMA, 4-cell bundles.
///
/// # Safety
/// As [`blocks`], and the CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn blocks_avx2<T: Storage, R: Relaxation, const ODD: bool, const LES: bool>(
    s: &SparseSweep<T>,
    op: &R,
    range: std::ops::Range<usize>,
    tail: bool,
) {
    unsafe { blocks::<crate::lanes::F64x4, T, R, ODD, LES>(s, op, range, tail) }
}

/// [`blocks`] compiled for AVX-512, 8-cell bundles.
///
/// # Safety
/// As [`blocks`], and the CPU must support AVX-512F and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn blocks_avx512<T: Storage, R: Relaxation, const ODD: bool, const LES: bool>(
    s: &SparseSweep<T>,
    op: &R,
    range: std::ops::Range<usize>,
    tail: bool,
) {
    unsafe { blocks::<crate::lanes::F64x8, T, R, ODD, LES>(s, op, range, tail) }
}

/// [`blocks`] on the portable path (single cells).
///
/// # Safety
/// As [`blocks`].
unsafe fn blocks_portable<T: Storage, R: Relaxation, const ODD: bool, const LES: bool>(
    s: &SparseSweep<T>,
    op: &R,
    range: std::ops::Range<usize>,
    tail: bool,
) {
    unsafe { blocks::<f64, T, R, ODD, LES>(s, op, range, tail) }
}

/// One sweep over every fluid cell in parallel. Called through
/// [`Storage::sparse_sweep`], so that it is compiled in this crate once per
/// precision.
pub fn sweep<T: Storage>(s: &SparseSweep<T>, op: Operator, odd: bool, les: bool, simd: Simd) {
    match op {
        Operator::Bgk => sweep_with(s, Bgk, odd, les, simd),
        Operator::Trt => sweep_with(s, Trt::default(), odd, les, simd),
        Operator::RecursiveRegularized => sweep_with(s, RecursiveRegularized, odd, les, simd),
    }
}

fn sweep_with<T: Storage, R: Relaxation>(
    s: &SparseSweep<T>,
    op: R,
    odd: bool,
    les: bool,
    simd: Simd,
) {
    match (odd, les) {
        (false, false) => sweep_blocks::<T, R, false, false>(s, op, simd),
        (false, true) => sweep_blocks::<T, R, false, true>(s, op, simd),
        (true, false) => sweep_blocks::<T, R, true, false>(s, op, simd),
        (true, true) => sweep_blocks::<T, R, true, true>(s, op, simd),
    }
}

fn sweep_blocks<T: Storage, R: Relaxation, const ODD: bool, const LES: bool>(
    s: &SparseSweep<T>,
    op: R,
    simd: Simd,
) {
    let blocks = s.nf / BLOCK;
    // at least one task, which also runs the tail
    let tasks = blocks.div_ceil(BLOCKS_PER_TASK).max(1);
    (0..tasks).into_par_iter().for_each(|t| {
        let range = t * BLOCKS_PER_TASK..((t + 1) * BLOCKS_PER_TASK).min(blocks);
        let tail = t + 1 == tasks;
        // SAFETY: the tasks' block ranges are disjoint, the tail is run
        // once, and `simd` was detected on this CPU.
        unsafe {
            match simd {
                #[cfg(target_arch = "x86_64")]
                Simd::Avx512 => blocks_avx512::<T, R, ODD, LES>(s, &op, range, tail),
                #[cfg(target_arch = "x86_64")]
                Simd::Avx2 => blocks_avx2::<T, R, ODD, LES>(s, &op, range, tail),
                _ => blocks_portable::<T, R, ODD, LES>(s, &op, range, tail),
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FluidConfig;
    use crate::boundary::Face;
    use crate::geometry::Shape;

    /// An ellipsoidal cavity (semi-axes 0.4, 0.36, 0.4 of the box) in a
    /// `dims` box with a closed z axis, a small sphere (obstacle 1) inside
    /// and, with `moving`, moving walls on both; a swirling start.
    fn cavity(dims: [usize; 3], op: Operator, wale: bool, moving: bool) -> Fluid<f64> {
        let mut cfg = FluidConfig::lattice(dims, 0.01, op);
        cfg.periodic = [true, true, false];
        cfg.wale_cw = wale.then_some(0.5);
        let mut f = Fluid::<f64>::new(&cfg).expect("valid config");
        f.close_non_periodic_faces();
        let c = dims.map(|d| 0.5 * (d as f64 - 1.0));
        let r = [
            0.4 * dims[0] as f64,
            0.36 * dims[1] as f64,
            0.4 * dims[2] as f64,
        ];
        for z in 0..dims[2] {
            for y in 0..dims[1] {
                for x in 0..dims[0] {
                    let p = [x as f64, y as f64, z as f64];
                    let e: f64 = (0..3).map(|a| ((p[a] - c[a]) / r[a]).powi(2)).sum();
                    if e > 1.0 {
                        f.set_solid([x, y, z], 0).expect("inside");
                    }
                }
            }
        }
        let sphere = Shape::Sphere {
            centre: [c[0] + 3.3, c[1] - 1.2, c[2] + 0.7],
            radius: 2.6,
        };
        let wall = if moving {
            [0.0, 0.01, -0.006]
        } else {
            [0.0; 3]
        };
        f.add_obstacle(&sphere, wall).expect("sphere");
        if moving {
            f.set_wall_velocity(0, [0.008, 0.0, 0.004])
                .expect("domain walls");
        }
        f.initialise(|p| {
            let (x, y, z) = (p[0] - c[0], p[1] - c[1], p[2] - c[2]);
            let u = [
                0.03 * (0.3 * y).sin() - 0.01 * z / r[2],
                0.02 * (0.25 * x + 0.2 * z).cos(),
                0.015 * (0.2 * x * y / r[0]).sin(),
            ];
            (1.0 + 0.01 * (0.3 * z).sin(), u)
        });
        f
    }

    fn simd_sets() -> Vec<Simd> {
        let mut sets = vec![Simd::Portable];
        match Simd::detect() {
            Simd::Avx512 => sets.extend([Simd::Avx2, Simd::Avx512]),
            Simd::Avx2 => sets.push(Simd::Avx2),
            Simd::Portable => {}
        }
        sets
    }

    /// Every stored population (and, with WALE, velocity) of every fluid
    /// cell after each of five steps (even, odd, ...) equals the dense
    /// kernel's, on a cavity with regular and gathered blocks; the obstacle
    /// momentum agrees to round-off.
    #[test]
    fn sparse_sweep_reproduces_the_dense_sweep_on_a_cavity() {
        let dims = [40, 26, 30];
        for simd in simd_sets() {
            for op in Operator::ALL {
                for (wale, moving) in [(false, false), (true, true), (false, true), (true, false)] {
                    let what = format!("{simd:?} {op:?} wale {wale} moving walls {moving}");
                    let mut dense = cavity(dims, op, wale, moving);
                    dense.set_simd(simd);
                    let mut sparse = SparseFluid::from_fluid(&mut dense).expect("supported");
                    assert_eq!(sparse.simd(), simd);
                    let (blocks, regular) = sparse.regular_blocks();
                    assert!(
                        regular > blocks / 4 && regular < blocks,
                        "{what}: both block paths must run ({regular} of {blocks} regular)"
                    );
                    assert!(
                        !sparse.fluid_cells().is_multiple_of(BLOCK),
                        "the tail must run"
                    );
                    let n = dense.cells();
                    let nf = sparse.fluid_cells();
                    for step in 0..5 {
                        dense.step().expect("dense step");
                        sparse.step();
                        for k in 0..nf {
                            let c = sparse.dense_index(k);
                            for i in 0..Q {
                                let (a, b) = (sparse.pops[i * nf + k], dense.pops[i * n + c]);
                                assert!(a == b, "{what}: step {step} cell {k} slot {i}: {a} {b}");
                            }
                            if wale {
                                let v = sparse.current_velocity;
                                for a in 0..3 {
                                    let (x, y) = (
                                        sparse.velocity[v][a * nf + k],
                                        dense.velocity[v][a * n + c],
                                    );
                                    assert!(x == y, "{what}: step {step} cell {k} u{a}");
                                }
                            }
                        }
                        assert_eq!(sparse.current_velocity, dense.current_velocity);
                        let k = nf / 3;
                        assert_eq!(
                            sparse.density_velocity_lattice(k),
                            dense.density_velocity_lattice(sparse.dense_index(k)),
                            "{what}: step {step} moments"
                        );
                        for o in 0..2 {
                            let (a, b) = (
                                sparse.obstacle_force_lattice(o),
                                dense.obstacle_force_lattice(o),
                            );
                            let scale = b.iter().map(|v| v.abs()).fold(1e-300, f64::max);
                            assert!(
                                step == 0 || scale > 1e-12,
                                "{what}: the obstacle {o} must feel the flow"
                            );
                            for k in 0..3 {
                                assert!(
                                    (a[k] - b[k]).abs() <= 1e-12 * scale,
                                    "{what}: step {step} obstacle {o}: {a:?} vs {b:?}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn open_boundaries_and_body_forces_are_refused() {
        let mut cfg = FluidConfig::lattice([12, 8, 8], 0.01, Operator::Bgk);
        cfg.periodic = [false, true, true];
        let mut f = Fluid::<f64>::new(&cfg).expect("valid config");
        f.close_non_periodic_faces();
        f.add_pressure_boundary(Face::XMin, 0.0).expect("face");
        f.add_pressure_boundary(Face::XMax, 0.0).expect("face");
        let e = SparseFluid::from_fluid(&mut f).err().expect("refused");
        assert!(e.to_string().contains("open boundaries"), "{e}");
        let mut g = Fluid::<f64>::new(&FluidConfig::lattice([8; 3], 0.01, Operator::Bgk))
            .expect("valid config");
        g.set_uniform_force_density([1e-5, 0.0, 0.0]);
        let e = SparseFluid::from_fluid(&mut g).err().expect("refused");
        assert!(e.to_string().contains("body forces"), "{e}");
    }
}

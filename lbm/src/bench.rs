//! Measurement kernels for `systole bench lbm` (never timed tests).
//!
//! - [`stream_bandwidth`]: the in-place read-modify-write kernel
//!   $a_i \leftarrow c\,a_i + b_i$, counted as 3 streams of 8 bytes per element
//!   (no write-allocate, as in AA streaming).
//! - [`sweep_mlups`]: million lattice-node updates per second of a periodic box.
//! - [`cavity_mlups`]: the same on an ellipsoid filling about a quarter of its
//!   box, counting fluid updates only, to price skipping solid nodes.

use crate::collision::Operator;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidConfig};
use crate::real::{Arithmetic, Storage};
use rayon::prelude::*;
use std::time::Instant;

/// A configuration of the measurement examples, written
/// `operator[+wale][:precision]` (`rr+wale:f32`; precision `f64` when
/// omitted): the operator, the WALE constant (the default $C_w$ with `+wale`)
/// and the bytes per stored population (8 or 4).
pub fn parse_config(spec: &str) -> Result<(Operator, Option<f64>, usize), String> {
    let (op, prec) = spec.split_once(':').unwrap_or((spec, "f64"));
    let (op, wale) = match op.strip_suffix("+wale") {
        Some(o) => (o, Some(crate::wale::DEFAULT_CW)),
        None => (op, None),
    };
    let operator = Operator::from_name(op)
        .ok_or_else(|| format!("unknown operator {op:?} (bgk, trt, rr, optionally +wale)"))?;
    let bytes = match prec {
        "f64" => 8,
        "f32" => 4,
        _ => return Err(format!("unknown precision {prec:?} (f32, f64)")),
    };
    Ok((operator, wale, bytes))
}

/// Bytes one node update moves: 19 populations read and written, plus the
/// WALE velocity (3 read, 3 written; neighbours come from cache).
pub fn bytes_per_update(storage_bytes: usize, les: bool) -> usize {
    2 * 19 * storage_bytes + if les { 6 * storage_bytes } else { 0 }
}

/// Best bandwidth [B/s] of `a = c a + b` over `repeats` passes on two arrays
/// of `len` f64, on the current rayon pool.
pub fn stream_bandwidth(len: usize, repeats: usize) -> f64 {
    // allocated as the lattice fields are (aligned, huge pages), so that
    // the fraction compares like with like
    let mut a = crate::memory::Field::new(len, 1.0f64);
    let b = crate::memory::Field::new(len, 0.5f64);
    let c = 0.999;
    let chunk = 1 << 16;
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t = Instant::now();
        a.par_chunks_mut(chunk)
            .zip(b.par_chunks(chunk))
            .for_each(|(a, b)| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x = c * *x + *y;
                }
            });
        best = best.min(t.elapsed().as_secs_f64());
    }
    std::hint::black_box(&a);
    (3 * 8 * len) as f64 / best
}

/// Measured rate of one configuration: the fastest of [`REPEATS`] blocks of
/// `steps` steps.
#[derive(Debug, Clone)]
pub struct Rate {
    pub mlups: f64,
    pub steps: u64,
    pub seconds: f64,
}

/// Timing repeats per configuration: the rate is that of the fastest block,
/// since other tenants of a shared memory system only ever slow a block down.
pub const REPEATS: usize = 3;

/// Rate of `advance(k)` (k steps of either layout): a warm-up even-odd pair,
/// then the fastest of [`REPEATS`] blocks of `steps` (rounded up to whole
/// pairs).
fn time_blocks(
    steps: u64,
    updates_per_step: f64,
    mut advance: impl FnMut(u64) -> Result<(), LbmError>,
) -> Result<Rate, LbmError> {
    advance(2)?;
    let steps = steps + steps % 2;
    let mut seconds = f64::INFINITY;
    for _ in 0..REPEATS {
        let t = Instant::now();
        advance(steps)?;
        seconds = seconds.min(t.elapsed().as_secs_f64());
    }
    Ok(Rate {
        mlups: updates_per_step * steps as f64 / seconds / 1e6,
        steps,
        seconds,
    })
}

/// MLUPS of a periodic `n`^3 box (a decaying shear wave, so the collision
/// works on non-trivial values) on the current rayon pool.
pub fn sweep_mlups<T: Storage>(
    n: usize,
    operator: Operator,
    wale: Option<f64>,
    steps: u64,
) -> Result<Rate, LbmError> {
    sweep_mlups_with::<T>(n, operator, wale, Arithmetic::F64, steps)
}

/// [`sweep_mlups`] with the bulk cells in `arithmetic` (`F32` needs `T = f32`).
pub fn sweep_mlups_with<T: Storage>(
    n: usize,
    operator: Operator,
    wale: Option<f64>,
    arithmetic: Arithmetic,
    steps: u64,
) -> Result<Rate, LbmError> {
    let mut cfg = FluidConfig::lattice([n, n, n], 1e-3, operator);
    cfg.wale_cw = wale;
    cfg.arithmetic = arithmetic;
    let mut f = Fluid::<T>::new(&cfg)?;
    let k = 2.0 * std::f64::consts::PI / n as f64;
    f.initialise(|p| (1.0, [0.03 * (k * p[1]).sin(), 0.01 * (k * p[2]).cos(), 0.0]));
    time_blocks(steps, (n * n * n) as f64, |k| f.run(k))
}

/// Fluid-node MLUPS in an `n`^3 box holding a fluid ellipsoid with
/// semi-axes (0.28, 0.28, 0.45) n: about 15 % of the box is fluid (the
/// systolic cavity is about 25 %).
pub fn cavity_mlups<T: Storage>(
    n: usize,
    operator: Operator,
    wale: Option<f64>,
    steps: u64,
) -> Result<(Rate, f64), LbmError> {
    ellipsoid_mlups::<T>(n, CAVITY_SEMI_AXES, Layout::Dense, operator, wale, steps)
}

/// Semi-axes $(a, b)$ of [`cavity_mlups`]'s ellipsoid, as fractions of the box
/// (14.8 % fluid).
pub const CAVITY_SEMI_AXES: (f64, f64) = (0.28, 0.45);

/// Semi-axes of an ellipsoid with about the systolic cavity's fluid
/// fraction, $\tfrac43\pi a^2 b = 0.246$ of the box.
pub const SYSTOLIC_FRACTION_SEMI_AXES: (f64, f64) = (0.35, 0.48);

/// Storage layout of the fluid state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Every node of the box ([`Fluid`], solid nodes skipped by the sweep).
    Dense,
    /// The fluid nodes only ([`crate::SparseFluid`]).
    Sparse,
}

/// A periodic `n`^3 box, solid outside the fluid ellipsoid
/// $((x - c)^2 + (y - c)^2)/(a n)^2 + (z - c)^2/(b n)^2 \le 1$ centred in it, with
/// a flow along x varying along z; `semi_axes` = (a, b).
pub fn ellipsoid_fluid<T: Storage>(
    n: usize,
    semi_axes: (f64, f64),
    operator: Operator,
    wale: Option<f64>,
) -> Result<Fluid<T>, LbmError> {
    let mut cfg = FluidConfig::lattice([n, n, n], 1e-3, operator);
    cfg.wale_cw = wale;
    let mut f = Fluid::<T>::new(&cfg)?;
    let c = 0.5 * (n as f64 - 1.0);
    let (a, b) = (semi_axes.0 * n as f64, semi_axes.1 * n as f64);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let (dx, dy, dz) = (x as f64 - c, y as f64 - c, z as f64 - c);
                if (dx * dx + dy * dy) / (a * a) + dz * dz / (b * b) > 1.0 {
                    f.set_solid([x, y, z], 0)?;
                }
            }
        }
    }
    f.initialise(|p| (1.0, [0.01 * ((p[2] - c) / b).sin(), 0.0, 0.0]));
    f.finalize_geometry()?;
    Ok(f)
}

/// Fluid-node MLUPS of `layout` on the ellipsoid of [`ellipsoid_fluid`], on
/// the current rayon pool, and the fluid fraction of the box.
pub fn ellipsoid_mlups<T: Storage>(
    n: usize,
    semi_axes: (f64, f64),
    layout: Layout,
    operator: Operator,
    wale: Option<f64>,
    steps: u64,
) -> Result<(Rate, f64), LbmError> {
    let mut f = ellipsoid_fluid::<T>(n, semi_axes, operator, wale)?;
    let fluid = f.fluid_cells() as f64;
    let fraction = fluid / (n * n * n) as f64;
    let rate = match layout {
        Layout::Dense => time_blocks(steps, fluid, |k| f.run(k))?,
        Layout::Sparse => {
            let mut s = crate::SparseFluid::from_fluid(&mut f)?;
            drop(f);
            time_blocks(steps, fluid, |k| {
                s.run(k);
                Ok(())
            })?
        }
    };
    Ok((rate, fraction))
}

/// User + system CPU time of this process [s] (Linux `/proc/self/stat`,
/// 10 ms ticks), less sensitive than wall time to other jobs sharing the
/// cores; `None` where it cannot be read.
pub fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the fields after the command name in parentheses; utime, stime are 14, 15
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

//! MLUPS of the periodic-box sweep at n^3 (default 192), for comparing build
//! profiles and kernel changes on the current rayon pool (set
//! `RAYON_NUM_THREADS`):
//!
//! `cargo run --release -p lbm --example sweep_rate -- 192 20 bgk:f64 rr+wale:f32`
//!
//! Configurations are `operator[+wale]:precision`; default `trt:f64 rr:f64`.
//! The precision `f32a` is f32 storage with f32 arithmetic (`lbm::Arithmetic::F32`,
//! as the systolic cases run).
//! The size is `n` (an n^3 box), `NXxNYxNZ` (e.g. `256x4x4`, long rows that
//! fit in L2: the compute cost without the memory system), or `cavityN`: the
//! ellipsoid of `lbm::bench::cavity_mlups` (`ellipsoid_fluid`) in an N^3 box, counting fluid-node
//! updates only, or `closedNXxNYxNZ`: the box with walls on its faces (the cells next to them take
//! the per-link path), counting fluid-node updates only; `closed` followed by axis letters
//! (`closedyz48x48x65`) walls only those axes' faces, the others periodic.
//! Besides wall-clock MLUPS it prints MLUPS per CPU-second of the process
//! (Linux `/proc/self/stat`, 10 ms ticks), which is less sensitive to other
//! jobs time-sharing the cores (not to their use of memory bandwidth).
//! The state is the one of `lbm::bench::sweep_mlups`.

use lbm::bench::bytes_per_update;
use lbm::real::Storage;
use lbm::{Fluid, FluidConfig, Operator};
use std::time::Instant;

/// User + system CPU time of this process [s], if /proc is readable.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the command name in parentheses; utime, stime are 14, 15
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn rate<T: Storage>(
    dims: [usize; 3],
    cavity: bool,
    closed: Option<[bool; 3]>,
    op: Operator,
    wale: Option<f64>,
    arithmetic: lbm::Arithmetic,
    steps: u64,
) -> (f64, Option<f64>) {
    let mut f = if cavity {
        lbm::bench::ellipsoid_fluid::<T>(dims[0], lbm::bench::CAVITY_SEMI_AXES, op, wale)
            .expect("valid configuration")
    } else {
        let mut cfg = FluidConfig::lattice(dims, 1e-3, op);
        cfg.wale_cw = wale;
        if let Some(walled) = closed {
            cfg.periodic = walled.map(|w| !w);
        }
        let mut f = Fluid::<T>::new(&cfg).expect("valid configuration");
        if closed.is_some() {
            f.close_non_periodic_faces();
        }
        let k = 2.0 * std::f64::consts::PI / dims[1] as f64;
        f.initialise(|p| (1.0, [0.03 * (k * p[1]).sin(), 0.01 * (k * p[2]).cos(), 0.0]));
        f
    };
    f.set_arithmetic(arithmetic)
        .expect("f32 arithmetic with f32 storage");
    f.run(2).expect("warm-up steps");
    let (t, c) = (Instant::now(), cpu_seconds());
    f.run(steps).expect("timed steps");
    let (wall, cpu) = (t.elapsed().as_secs_f64(), cpu_seconds());
    let updates = f.fluid_cells() as f64 * steps as f64 / 1e6;
    let per_cpu = c.zip(cpu).map(|(a, b)| updates / (b - a));
    (updates / wall, per_cpu)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let size = args.next().unwrap_or_else(|| "192".into());
    let cavity = size.starts_with("cavity");
    let closed = size.strip_prefix("closed").map(|rest| {
        let axes: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphabetic())
            .collect();
        if axes.is_empty() {
            [true; 3]
        } else {
            [axes.contains('x'), axes.contains('y'), axes.contains('z')]
        }
    });
    let dims: Vec<usize> = size
        .trim_start_matches("cavity")
        .trim_start_matches("closed")
        .trim_start_matches(|c: char| c.is_ascii_alphabetic())
        .split('x')
        .filter_map(|v| v.parse().ok())
        .collect();
    let dims = match dims[..] {
        [n] => [n, n, n],
        [x, y, z] => [x, y, z],
        _ => {
            eprintln!("size {size:?}: give n or NXxNYxNZ");
            std::process::exit(2);
        }
    };
    let steps: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(20);
    let mut configs: Vec<String> = args.collect();
    if configs.is_empty() {
        configs = vec!["trt:f64".into(), "rr:f64".into()];
    }
    for c in configs {
        let (spec, arithmetic) = match c.strip_suffix(":f32a") {
            Some(op) => (format!("{op}:f32"), lbm::Arithmetic::F32),
            None => (c.clone(), lbm::Arithmetic::F64),
        };
        let (operator, wale, bytes) = lbm::bench::parse_config(&spec).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
        let (mlups, per_cpu) = if bytes == 8 {
            rate::<f64>(dims, cavity, closed, operator, wale, arithmetic, steps)
        } else {
            rate::<f32>(dims, cavity, closed, operator, wale, arithmetic, steps)
        };
        let gb_s = mlups * 1e6 * bytes_per_update(bytes, wale.is_some()) as f64 / 1e9;
        let cpu = per_cpu.map_or("-".into(), |v| format!("{v:.1}"));
        println!("{c:>12} {size}: {mlups:7.2} MLUPS ({gb_s:5.1} GB/s), {cpu} MLUP per CPU-s");
    }
}

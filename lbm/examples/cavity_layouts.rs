//! Dense against sparse layout on the ellipsoids of `lbm::bench` (14.8 % and
//! 24.6 % fluid), fluid-node MLUPS per wall-clock second and per CPU-second
//! of the process, on the current rayon pool (set `RAYON_NUM_THREADS`):
//!
//! `cargo run --release -p lbm --example cavity_layouts -- 160 20 rr+wale:f64 bgk:f64`
//!
//! Configurations are `operator[+wale]:precision` (default `rr+wale:f64`).
//! Both layouts step the same state: the sparse one is converted from the
//! dense one after its timed steps.

use lbm::bench::{
    CAVITY_SEMI_AXES, SYSTOLIC_FRACTION_SEMI_AXES, ellipsoid_fluid, process_cpu_seconds,
};
use lbm::real::Storage;
use lbm::{Operator, SparseFluid};
use std::time::Instant;

/// (wall MLUPS, MLUP per CPU-second) of `steps` calls of `step`.
fn timed(updates_per_step: f64, steps: u64, mut step: impl FnMut()) -> (f64, Option<f64>) {
    let (t, c) = (Instant::now(), process_cpu_seconds());
    for _ in 0..steps {
        step();
    }
    let (wall, cpu) = (t.elapsed().as_secs_f64(), process_cpu_seconds());
    let updates = updates_per_step * steps as f64 / 1e6;
    (updates / wall, c.zip(cpu).map(|(a, b)| updates / (b - a)))
}

fn compare<T: Storage>(n: usize, op: Operator, wale: Option<f64>, steps: u64, label: &str) {
    for axes in [CAVITY_SEMI_AXES, SYSTOLIC_FRACTION_SEMI_AXES] {
        let mut dense = ellipsoid_fluid::<T>(n, axes, op, wale).expect("valid case");
        let fluid = dense.fluid_cells() as f64;
        let percent = 100.0 * fluid / (n * n * n) as f64;
        dense.run(2).expect("warm-up");
        let d = timed(fluid, steps, || dense.step().expect("dense step"));
        let mut sparse = SparseFluid::from_fluid(&mut dense).expect("supported case");
        drop(dense);
        let (blocks, regular) = sparse.regular_blocks();
        sparse.run(2);
        let s = timed(fluid, steps, || sparse.step());
        let cpu = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1}"));
        println!(
            "{label:>12} {n}^3 {percent:4.1} % fluid: dense {:6.2} MLUPS ({} per CPU-s), \
             sparse {:6.2} MLUPS ({} per CPU-s; {regular} of {blocks} blocks regular), \
             sparse/dense {:.2} wall, {} CPU",
            d.0,
            cpu(d.1),
            s.0,
            cpu(s.1),
            s.0 / d.0,
            cpu(s.1.zip(d.1).map(|(a, b)| a / b)),
        );
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(160);
    let steps: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(20);
    let mut configs: Vec<String> = args.collect();
    if configs.is_empty() {
        configs = vec!["rr+wale:f64".into()];
    }
    for c in configs {
        let (operator, wale, bytes) = lbm::bench::parse_config(&c).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
        if bytes == 8 {
            compare::<f64>(n, operator, wale, steps, &c)
        } else {
            compare::<f32>(n, operator, wale, steps, &c)
        }
    }
}

//! MLUPS of the periodic-box sweep with `f32` storage in `f64` and in `f32`
//! arithmetic, against `f64` storage, per operator (bgk, trt, rr, rr + WALE),
//! on one thread unless `RAYON_NUM_THREADS` says otherwise:
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p lbm --example f32_arithmetic_speed -- 128 10`
//!
//! Arguments: box size n (an n^3 periodic box, default 128) and steps per
//! block (default 10); each rate is the best of 3 blocks after a warm-up
//! pair of steps (`lbm::bench::sweep_mlups_with`, the state of `systole
//! bench lbm`). Prints the instruction set the sweep uses.

use lbm::bench::sweep_mlups_with;
use lbm::kernel::Simd;
use lbm::wale::DEFAULT_CW;
use lbm::{Arithmetic, Operator};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(128);
    let steps: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(10);
    println!(
        "{n}^3 periodic box, best of {} blocks of {steps} steps, {} thread(s), {:?}",
        lbm::bench::REPEATS,
        rayon::current_num_threads(),
        Simd::detect()
    );
    println!(
        "{:<10} {:>12} {:>12} {:>12} {:>10}",
        "operator", "f64/f64a", "f32/f64a", "f32/f32a", "f32a gain"
    );
    let configs = [
        ("bgk", Operator::Bgk, None),
        ("trt", Operator::Trt, None),
        ("rr", Operator::RecursiveRegularized, None),
        ("rr+wale", Operator::RecursiveRegularized, Some(DEFAULT_CW)),
    ];
    for (name, op, wale) in configs {
        let d = sweep_mlups_with::<f64>(n, op, wale, Arithmetic::F64, steps).expect("f64");
        let s = sweep_mlups_with::<f32>(n, op, wale, Arithmetic::F64, steps).expect("f32");
        let a = sweep_mlups_with::<f32>(n, op, wale, Arithmetic::F32, steps).expect("f32a");
        println!(
            "{name:<10} {:>12.1} {:>12.1} {:>12.1} {:>9.2}x",
            d.mlups,
            s.mlups,
            a.mlups,
            a.mlups / s.mlups
        );
    }
}

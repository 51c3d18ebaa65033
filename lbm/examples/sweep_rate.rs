//! MLUPS of the periodic-box sweep at n^3 (default 192), for comparing build
//! profiles: `cargo run --release -p lbm --example sweep_rate -- 192 20`.

use lbm::Operator;
use lbm::bench::sweep_mlups;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(192);
    let steps: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(20);
    for op in [Operator::Trt, Operator::RecursiveRegularized] {
        let r = sweep_mlups::<f64>(n, op, None, steps).expect("sweep runs");
        println!("{} f64 {n}^3: {:.2} MLUPS", op.name(), r.mlups);
    }
}

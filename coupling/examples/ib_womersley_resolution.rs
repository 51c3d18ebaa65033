//! Resolution study of the `ib-womersley` problem: TAWSS over the fourth
//! period of an oscillating pipe flow (alpha = 4) with an immersed wall,
//! at several radii in lattice spacings.
//!
//! `cargo run --release -p coupling --example ib_womersley_resolution -- 8 12 16 24`

use coupling::problems::ib_poiseuille::{PipeSetup, run};

fn main() {
    let radii: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("radius in lattice spacings"))
        .collect();
    println!("R/h  steps  tawss_mean_err  worst_vertex_err  osi_mean  wall_s");
    for r in radii {
        let res = run(PipeSetup {
            radius_cells: r,
            ..PipeSetup::womersley_quick()
        })
        .expect("run");
        println!(
            "{r:4} {:6} {:+.4} {:.4} {:.4} {:.1}",
            res.steps,
            res.tawss_mean_pa / res.tawss_analytic_pa - 1.0,
            res.tawss_worst_vertex_error,
            res.osi_mean,
            res.wall_time_s
        );
    }
}

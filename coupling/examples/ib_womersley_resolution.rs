//! Resolution study of the `ib-womersley` problem: TAWSS over the fourth
//! period of an oscillating pipe flow (alpha = 4, or SYSTOLE_ALPHA) with an immersed wall,
//! at several radii in lattice spacings.
//!
//! `cargo run --release -p coupling --example ib_womersley_resolution -- 8 12 16 24`

use coupling::problems::ib_poiseuille::{PipeSetup, run};

fn main() {
    // SYSTOLE_RETRACTION: marker retraction in lattice spacings (default:
    // the kernel's effective wall offset)
    let retraction: Option<f64> = std::env::var("SYSTOLE_RETRACTION")
        .ok()
        .map(|s| s.parse().expect("retraction in lattice spacings"));
    // SYSTOLE_STEADY=1: the steady Poiseuille problem instead (TAWSS
    // columns then NaN; the WSS of the last step in the Q/Q0 line)
    let steady = std::env::var("SYSTOLE_STEADY").is_ok_and(|s| s == "1");
    // SYSTOLE_KERNEL=roma3: the Roma 3-point kernel (default Peskin 4-point)
    let kernel = match std::env::var("SYSTOLE_KERNEL").as_deref() {
        Ok("roma3") => coupling::delta::Kernel::Roma3,
        _ => coupling::delta::Kernel::Peskin4,
    };
    // SYSTOLE_PROBES=a,b: probe distances from the wall in lattice spacings
    let probes = std::env::var("SYSTOLE_PROBES").ok().map(|s| {
        let v: Vec<f64> = s.split(',').map(|x| x.parse().expect("probe")).collect();
        (v[0], v[1])
    });
    // SYSTOLE_WSS_MODEL=boundary_layer: the wall-layer model
    // (coupling::wall_layer) instead of the two-probe extrapolation
    let wss_model = match std::env::var("SYSTOLE_WSS_MODEL").as_deref() {
        Ok("boundary_layer") => coupling::wss::WssModel::BoundaryLayer,
        _ => coupling::wss::WssModel::Extrapolated,
    };
    // SYSTOLE_ALPHA: the Womersley number (default 4)
    let alpha: f64 = std::env::var("SYSTOLE_ALPHA")
        .ok()
        .map_or(4.0, |s| s.parse().expect("alpha"));
    let radii: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("radius in lattice spacings"))
        .collect();
    println!("R/h  steps  tawss_mean_err  worst_vertex_err  osi_mean  wall_s");
    for r in radii {
        let res = run(PipeSetup {
            radius_cells: r,
            retraction_cells: retraction,
            kernel,
            probes_cells: probes,
            womersley_alpha: (!steady).then_some(alpha),
            wss_model,
            ..PipeSetup::womersley_quick()
        })
        .expect("run");
        println!(
            "{r:4} {:6} {:+.4} {:.4} {:.4} {:.1} Q/Q0 {:.4} wss {:+.4} worst {:.4} vs-probed {:+.4}",
            res.steps,
            res.tawss_mean_pa / res.tawss_analytic_pa - 1.0,
            res.tawss_worst_vertex_error,
            res.osi_mean,
            res.wall_time_s,
            res.flow_rate_ratio,
            res.wss_mean_pa / res.wss_analytic_pa - 1.0,
            res.wss_worst_vertex_error,
            res.tawss_mean_pa / res.tawss_probed_analytic_pa - 1.0
        );
    }
}

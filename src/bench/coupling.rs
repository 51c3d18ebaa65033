//! Benchmarks of the `coupling` crate: the cost split of an immersed wall
//! in the fluid (IB forcing stage against LBM steps).

use super::{Bench, Figure};
use coupling::problems::moving_wall_mass;

pub fn benches() -> Vec<Bench> {
    vec![Bench {
        name: "ib",
        description: "contracting half-ellipsoid (a = 16 h, one-way IB): seconds per step in the IB stage and in the LBM",
        run: ib_bench,
    }]
}

fn ib_bench() -> anyhow::Result<Vec<Figure>> {
    let s = moving_wall_mass::ContractionSetup {
        radius_cells: 16.0,
        contraction_steps: 200,
        ..moving_wall_mass::ContractionSetup::quick()
    };
    let r = moving_wall_mass::run(s)?;
    let steps = r.steps as f64;
    Ok(vec![
        Figure::new("ib_stage_ms_per_step", 1e3 * r.ib_time_s / steps, "ms").with_note(format!(
            "{} markers, Peskin 4, 5 forcing iterations",
            r.markers
        )),
        Figure::new("lbm_ms_per_step", 1e3 * r.lbm_time_s / steps, "ms"),
        Figure::new("ib_share", r.ib_time_s / (r.ib_time_s + r.lbm_time_s), "1"),
    ])
}

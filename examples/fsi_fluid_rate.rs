//! The LBM step of a systolic FSI case alone: after a few coupled steps,
//! time `N` (default 200) fluid steps without the wall, and count the fluid
//! cells the sweep takes through its per-link path (on a face of the box
//! or next to a solid cell: the plate, the valve, the closed side faces),
//! which cost many times a bulk cell.
//!
//! `N=500 cargo run --release --example fsi_fluid_rate -- cases/systolic_optimized.toml`

use coupling::systole::Systole;
use std::time::Instant;
use systole::case::Case;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let file = args
        .get(1)
        .map_or("cases/systolic_optimized.toml", |s| s.as_str());
    let case = Case::load(std::path::Path::new(file)).map_err(|e| anyhow::anyhow!("{e}"))?;
    let setup = systole::run::fsi::setup(&case).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut sys: Systole<f32> = Systole::new(setup)?;
    for _ in 0..20 {
        sys.step()?;
    }
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let t = Instant::now();
    for _ in 0..n {
        sys.fluid.step().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let per_step = t.elapsed().as_secs_f64() / n as f64;
    let cells = sys.fluid.fluid_cells();
    let (face, wall) = per_link_cells(&sys.fluid);
    println!(
        "fluid step {:.3} ms, {:.1} MLUPS ({cells} fluid cells; per-link: {face} on faces, {wall} next to solid cells)",
        per_step * 1e3,
        cells as f64 / per_step / 1e6
    );
    Ok(())
}

/// Fluid cells on a face of the box, and fluid cells off the faces with a
/// solid one among their 18 neighbours.
fn per_link_cells(f: &lbm::Fluid<f32>) -> (usize, usize) {
    let d = f.dims();
    let (mut face, mut wall) = (0, 0);
    for z in 0..d[2] {
        for y in 0..d[1] {
            for x in 0..d[0] {
                if f.is_solid(f.cell_index([x, y, z])) {
                    continue;
                }
                let p = [x, y, z];
                if (0..3).any(|a| p[a] == 0 || p[a] + 1 == d[a]) {
                    face += 1;
                    continue;
                }
                let near = lbm::lattice::C.iter().any(|c| {
                    let q = [0, 1, 2].map(|a| (p[a] as i64 + c[a] as i64) as usize);
                    f.is_solid(f.cell_index(q))
                });
                wall += near as usize;
            }
        }
    }
    (face, wall)
}

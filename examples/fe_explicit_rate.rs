//! The explicit FE step of a systolic case alone: the structure pass of the
//! coupling (restore, one step under a constant endocardial traction),
//! repeated, with the time per pass and per Gauss point.
//!
//! `cargo run --release --example fe_explicit_rate -- [case.toml] [passes]`

use fe::solver::explicit::{ExplicitCheckpoint, ExplicitDynamics, ExplicitSettings};
use std::time::Instant;
use systole::case::Case;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let file = args
        .get(1)
        .map_or("cases/systolic_optimized.toml", |s| s.as_str());
    let passes: usize = args.get(2).map_or(Ok(2000), |s| s.parse())?;
    let case = Case::load(std::path::Path::new(file)).map_err(|e| anyhow::anyhow!("{e}"))?;
    let setup = systole::run::fsi::setup(&case).map_err(|e| anyhow::anyhow!("{e}"))?;
    let settings = ExplicitSettings {
        coupling_surface: Some(setup.endocardium.clone()),
        target_time_step: Some(setup.fluid.dt_s),
        ..Default::default()
    };
    let elements = setup.structure.mesh.elements.len();
    let mut fe = ExplicitDynamics::new(setup.structure, settings)?;
    fe.set_load_factor(0.1);
    let dt = setup.fluid.dt_s;
    // a small load: the early systole, one explicit step per pass
    let traction = vec![[0.0, 0.0, 10.0]; fe.coupling_nodes().len()];
    for _ in 0..50 {
        fe.advance(dt, &traction)?;
    }
    let mut saved = ExplicitCheckpoint::default();
    fe.save_checkpoint(&mut saved);
    let t = Instant::now();
    for _ in 0..passes {
        fe.restore_checkpoint(&saved)?;
        fe.advance(dt, &traction)?;
    }
    let per = t.elapsed().as_secs_f64() / passes as f64;
    println!(
        "stable step / coupling step {:.4}",
        fe.stable_time_step() / dt
    );
    println!(
        "structure pass {:.3} ms ({elements} hexahedra, {:.0} ns per element, {} threads); checksum {:016x}",
        per * 1e3,
        per * 1e9 / elements as f64,
        rayon::current_num_threads(),
        fe.positions()
            .iter()
            .flatten()
            .fold(0xcbf29ce484222325u64, |h, v| (h ^ v.to_bits())
                .wrapping_mul(0x100000001b3))
    );
    Ok(())
}

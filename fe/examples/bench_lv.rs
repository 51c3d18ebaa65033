//! Same as `systole bench fe` at a chosen resolution: cargo run --release -p fe --example bench_lv -- 60 52 4
use fe::solver::explicit::{ExplicitDynamics, ExplicitSettings};
use fe::{StaticSettings, StaticSolver};
use std::time::Instant;
fn main() {
    let d: Vec<usize> = std::env::args()
        .skip(1)
        .take(3)
        .map(|a| a.parse().unwrap())
        .collect();
    let threads: usize = std::env::args()
        .nth(4)
        .map(|a| a.parse().unwrap())
        .unwrap_or(2);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let model = fe::verification::seed_lv_model([d[0], d[1], d[2]], 2000.0).unwrap();
        let t0 = Instant::now();
        let mut solver = StaticSolver::new(
            &model,
            StaticSettings {
                initial_increment: 1.0,
                ..Default::default()
            },
        )
        .unwrap();
        let setup = t0.elapsed().as_secs_f64();
        let sol = solver.solve(&model).unwrap();
        let st = sol.stats.clone();
        println!(
            "elements {} setup {setup:.2} s {:?}",
            model.mesh.elements.len(),
            st
        );
        let mut ex = ExplicitDynamics::new(model.clone(), ExplicitSettings::default()).unwrap();
        ex.set_load_factor(1.0);
        let dt = ex.dt_s;
        ex.advance(5.0 * dt, &[]).unwrap();
        let s0 = ex.steps;
        let t = Instant::now();
        ex.advance(20.0 * dt, &[]).unwrap();
        println!(
            "explicit dt {dt:.3e} s, {:.1} ns per element-step",
            t.elapsed().as_secs_f64() * 1e9
                / ((ex.steps - s0) as f64 * model.mesh.elements.len() as f64)
        );
    });
}

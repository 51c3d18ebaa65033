//! Newton work of the dog-bone pull (46 x 4 x 1 cells, 12 mm in 4 increments)
//! with and without factor reuse:
//! cargo run --release -p fe --example dogbone_newton
use fe::verification::dogbone_pull_model;
use fe::{StaticSettings, solve_static};
fn main() {
    let (_, model) = dogbone_pull_model([46, 4, 1], 12e-3).unwrap();
    for reuse in [None, Some(Default::default())] {
        let s = StaticSettings {
            initial_increment: 0.25,
            max_increment: 0.25,
            factor_reuse: reuse,
            ..Default::default()
        };
        let st = solve_static(&model, &s).unwrap().stats;
        println!(
            "reuse {:?}: {} load steps, {} cut-backs, {} Newton, {} Cholesky, {} LU, {} CG solves, history {:?}",
            reuse.is_some(),
            st.load_steps,
            st.cutbacks,
            st.newton_iterations,
            st.cholesky_factorizations,
            st.lu_factorizations,
            st.reused_factor_solves,
            st.history
        );
        println!(
            "residuals of the last increment [N]: {:?}",
            st.last_increment_residuals
        );
    }
}

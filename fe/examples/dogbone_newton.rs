//! Newton work of the dog-bone pull with and without factor reuse:
//! cargo run --release -p fe --example dogbone_newton
use fe::verification::ECOFLEX;
use fe::{Constraint, DogboneSpec, Model, Part, StaticSettings, solve_static};
fn main() {
    let mesh = DogboneSpec::d412_c([46, 4, 1]).build().unwrap();
    let model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![],
        vec![
            Constraint::fixed("x_min"),
            Constraint {
                node_set: "x_max".into(),
                components: [true; 3],
                displacement_m: [12e-3, 0.0, 0.0],
            },
        ],
    )
    .unwrap();
    for reuse in [None, Some(Default::default())] {
        let s = StaticSettings {
            initial_increment: 0.25,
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
    }
}

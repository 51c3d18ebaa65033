//! Viscous stabilization of the quasi-static solve (`StaticSettings::
//! stabilization`): where plain load-controlled Newton stalls at a local
//! instability of the wall, the stabilized solve reaches the full load, and
//! what it returns is a static equilibrium whose value does not depend on
//! the damping that led to it.
//!
//! The problem: seed 1's endo + mid design on the CI mesh with free strain
//! s = 0.40 (the cases use 0.3116), no load. Plain Newton stalls near load
//! factor 0.93, where the endocardium near the apex is compressed to a
//! principal stretch of about 0.4. The endocardium's self-contact is off
//! here: the equilibrium the stabilized solve reaches has the apex's
//! endocardium passed through itself (81 node-facet pairs, up to 15 mm
//! deep), a static equilibrium of the model without contact, which is what
//! this test is about. With the contact on, this design at s = 0.40 finds no
//! equilibrium after stabilization (measured; see cases/README.md).

use fe::assembly::global::{Pattern, assemble};
use fe::myocardium::presets::{self, CI_MESH};
use fe::myocardium::{BuiltMyocardium, CavityMode};
use fe::*;

fn design() -> BuiltMyocardium {
    let d = presets::seed1_endo_mid(CI_MESH, 0.40, CavityMode::NoLoad);
    fe::myocardium::Myocardium {
        self_contact: None,
        ..d
    }
    .build()
    .unwrap()
}

/// Cut-backs stop at 1 % of the load (the default 1e-4 only spends more
/// Newton iterations before the same stall).
fn settings(stabilization: Option<Stabilization>) -> StaticSettings {
    StaticSettings {
        min_increment: 1e-2,
        stabilization,
        ..Default::default()
    }
}

/// |R(x)| at full load [N].
fn residual_norm(model: &Model, x: &[[f64; 3]]) -> f64 {
    let pat = Pattern::new(model);
    let mut r = vec![0.0; pat.n];
    assemble::<false>(model, &pat, x, 1.0, &mut [], &mut r).unwrap();
    r.iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[test]
fn a_solve_that_stalls_is_carried_to_an_equilibrium_that_does_not_depend_on_the_damping() {
    let d = design();
    let err = StaticSolver::new(&d.model, settings(None))
        .unwrap()
        .solve(&d.model)
        .unwrap_err();
    println!("plain: {err}");
    let stalled = match err {
        FeError::StaticSolveFailed { load_factor, .. } => load_factor,
        other => panic!("expected a stalled solve, got {other:?}"),
    };
    assert!(stalled > 0.5 && stalled < 1.0, "{stalled}");

    let sol = StaticSolver::new(&d.model, settings(Some(Stabilization::default())))
        .unwrap()
        .solve(&d.model)
        .unwrap();
    let st = &sol.stats;
    let ratio = st.stabilization_dissipation / st.strain_energy;
    // the unbalanced force of the full active strain at the reference state
    let r0 = residual_norm(&d.model, &d.model.mesh.nodes);
    let r = residual_norm(&d.model, &sol.position);
    println!(
        "stabilized from {:?}, c {:.3e} Pa, dissipated {:.3e} J = {:.2} % of {:.3e} J, relaxation steps {}, |R| {r:.3e} N of {r0:.3e} N",
        st.stabilized_from,
        st.stabilization_coefficient,
        st.stabilization_dissipation,
        100.0 * ratio,
        st.strain_energy,
        st.relaxation_steps
    );
    assert_eq!(st.stabilized_from, Some(stalled));
    assert!(st.stabilization_dissipation > 0.0);
    assert!(ratio < 0.05, "dissipation {ratio} of the strain energy");
    // a static equilibrium: Newton's relative tolerance is 1e-8
    assert!(r < 1e-6 * r0, "|R| {r} of {r0}");
    let dissipated = st.stabilization_dissipation;
    let dlvv = d.evaluate(sol).dlvv_percent;

    // the same solve damped 100 times harder from the start takes another
    // path to the same equilibrium
    let harder = Stabilization {
        dissipated_energy_fraction: 100.0 * Stabilization::default().dissipated_energy_fraction,
        ..Default::default()
    };
    let sol = StaticSolver::new(&d.model, settings(Some(harder)))
        .unwrap()
        .solve(&d.model)
        .unwrap();
    let other = d.evaluate(sol.clone()).dlvv_percent;
    println!(
        "dLVV {dlvv:.6} % (dissipated {dissipated:.4e} J) vs {other:.6} % damped harder (dissipated {:.4e} J, {} relaxation steps)",
        sol.stats.stabilization_dissipation, sol.stats.relaxation_steps
    );
    assert!(
        (sol.stats.stabilization_dissipation - dissipated).abs() > 0.01 * dissipated,
        "the paths differ"
    );
    assert!((dlvv - other).abs() < 1e-5 * dlvv, "{dlvv} vs {other}");
}

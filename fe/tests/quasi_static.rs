//! Quasi-static explicit dynamics (`fe::quasi_static`) against the static
//! Newton solver, on seed 1's endo + mid design on the coarse CI mesh,
//! where both solve to the end of the activation.

use fe::StaticSettings;
use fe::myocardium::presets::{self, CI_MESH};
use fe::myocardium::{CavityMode, MyocardiumResult};
use fe::quasi_static::QuasiStaticSettings;

/// The cases' calibrated free strain.
const S: f64 = 0.3116;

fn both(cavity: CavityMode) -> (MyocardiumResult, MyocardiumResult) {
    let built = presets::seed1_endo_mid(CI_MESH, S, cavity).build().unwrap();
    let st = built.solve(&StaticSettings::default()).unwrap();
    let settings = QuasiStaticSettings {
        ramp_time_s: 0.3,
        hold_time_s: 0.3,
        target_time_step_s: Some(2e-5),
        ..Default::default()
    };
    let (qs, rep) = built.solve_quasi_static(&settings).unwrap();
    println!(
        "static {:.4} % {:.3} mmHg {:.4} deg; quasi-static {:.4} % {:.3} mmHg {:.4} deg; {rep:?}",
        st.dlvv_percent,
        st.dlvp_mmhg,
        st.rotations[0].mean_deg,
        qs.dlvv_percent,
        qs.dlvp_mmhg,
        qs.rotations[0].mean_deg
    );
    assert!(rep.at_rest, "not at rest: {rep:?}");
    assert!(rep.ramp_kinetic_fraction < 0.01, "seed 1's 1 % criterion");
    (st, qs)
}

/// The end state is at rest with an out-of-balance force below 1e-3 of the
/// activation's force scale (`QuasiStaticSettings::equilibrium_tolerance`),
/// so it may differ from the static equilibrium (1e-8) by about that
/// fraction of the response: 2e-3 relative is allowed (measured: 1e-4).
#[test]
fn quasi_static_no_load_matches_the_static_equilibrium() {
    let (st, qs) = both(CavityMode::NoLoad);
    let rel = (qs.dlvv_percent - st.dlvv_percent).abs() / st.dlvv_percent;
    assert!(
        rel < 2e-3,
        "dLVV {} vs {}",
        qs.dlvv_percent,
        st.dlvv_percent
    );
    let (a, b) = (qs.rotations[0].mean_deg, st.rotations[0].mean_deg);
    assert!((a - b).abs() < 2e-3 * b.abs(), "rotation {a} vs {b}");
}

/// Blocked: the explicit solver applies the cavity's follower pressure
/// p = -K (V - V0) / V0 at every step; its end pressure is the static one.
#[test]
fn quasi_static_blocked_matches_the_static_equilibrium() {
    let (st, qs) = both(CavityMode::Blocked {
        bulk_modulus_pa: 2.4e6,
    });
    let rel = (qs.dlvp_mmhg - st.dlvp_mmhg).abs() / st.dlvp_mmhg;
    assert!(rel < 2e-3, "dLVP {} vs {}", qs.dlvp_mmhg, st.dlvp_mmhg);
    // the pressure recorded over the ramp and hold rises to its end as the
    // static ramp's does: no overshoot past the run's 1 % warning
    let (lambda, peak) = qs.blocked_pressure_peak().expect("recorded");
    let (_, static_peak) = st.blocked_pressure_peak().expect("recorded");
    println!("quasi-static peak {peak:.3} mmHg at {lambda:.4}; static {static_peak:.3} mmHg");
    assert!(peak < 1.01 * qs.dlvp_mmhg && peak >= qs.dlvp_mmhg, "{peak}");
    assert!((static_peak - st.dlvp_mmhg).abs() < 1e-9 * static_peak);
}

#[test]
fn bad_quasi_static_settings_are_refused_by_name() {
    let built = presets::seed1_endo_mid(presets::CI_MESH, S, CavityMode::NoLoad)
        .build()
        .unwrap();
    for (s, key) in [
        (
            QuasiStaticSettings {
                ramp_time_s: 0.0,
                ..Default::default()
            },
            "ramp_time_s",
        ),
        (
            QuasiStaticSettings {
                damping_per_s: -1.0,
                ..Default::default()
            },
            "damping_per_s",
        ),
        (
            QuasiStaticSettings {
                contact_search_interval: 0,
                ..Default::default()
            },
            "contact_search_interval",
        ),
        (
            QuasiStaticSettings {
                ramp_time_s: 0.3,
                hold_time_s: 0.02,
                ..Default::default()
            },
            "hold_time_s",
        ),
    ] {
        let e = built.solve_quasi_static(&s).unwrap_err().to_string();
        assert!(e.contains(key), "{e}");
    }
}

/// The stable step counts the embedded actuators' stiffness: on 56 x 23 x 7
/// whole elements lie inside the 3 mm McKibbens, whose mixed-in shear
/// modulus (5.9 MPa against the matrix's 0.023 MPa) raises the dilatational
/// wave speed 2.9-fold. Mass-scaled to 2e-5 s with the matrix's speed alone
/// the quasi-static run of the optimized design inverted an element at step
/// 43 (2026-12-24); with the actuators counted it runs.
#[test]
fn the_stable_step_counts_the_embedded_actuators() {
    use fe::solver::explicit::{ExplicitDynamics, ExplicitSettings};
    let mesh = fe::myocardium::LvMesh {
        circumferential: 56,
        longitudinal: 23,
        transmural: 7,
        apex: fe::mesh::ApexCap::Pole,
    };
    let built = presets::seed1_optimized(mesh, S, CavityMode::NoLoad)
        .build()
        .unwrap();
    let mut ex = ExplicitDynamics::new(
        built.model.clone(),
        ExplicitSettings {
            target_time_step: Some(2e-5),
            ..Default::default()
        },
    )
    .unwrap();
    ex.run_steps(300, |_| 0.01).unwrap();
    let e = ex.energy;
    println!("{} steps, dt {:.3e} s: {e:?}", ex.steps, ex.dt_s);
    assert!(e.kinetic_j.is_finite() && e.kinetic_j < e.internal_j.max(1e-12));
}

/// A run that cannot reach the end of its ramp stops with the activation it
/// reached and the likely cause: the optimized design on the CI mesh at
/// twice the cases' free strain crushes its wall (an inverted element).
#[test]
fn a_crushed_wall_stops_the_run_with_the_activation_and_the_cause() {
    let built = presets::seed1_optimized(CI_MESH, 2.0 * S, CavityMode::NoLoad)
        .build()
        .unwrap();
    let settings = QuasiStaticSettings {
        ramp_time_s: 0.2,
        target_time_step_s: Some(2e-5),
        ..Default::default()
    };
    match built.solve_quasi_static(&settings) {
        Err(fe::FeError::QuasiStaticFailed {
            activation,
            cause,
            likely,
        }) => {
            println!("stopped at {activation}: {cause}; {likely}");
            assert!(activation > 0.0 && activation < 1.0, "{activation}");
            assert!(cause.to_string().contains("inverted"), "{cause}");
            assert!(likely.contains("crease"), "{likely}");
        }
        other => panic!(
            "expected a failed run, got {:?}",
            other.map(|(r, _)| r.dlvv_percent)
        ),
    }
}

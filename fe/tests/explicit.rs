//! Explicit dynamics: agreement with the static solution on a slow ramp,
//! energy balance, and the allocation-free coupling API.

use fe::solver::explicit::{ExplicitDynamics, ExplicitSettings};
use fe::verification::{ECOFLEX, explicit_vs_implicit};
use fe::*;

#[test]
fn slow_ramp_matches_static_within_one_percent() {
    let r = explicit_vs_implicit(0.4, 0.2).unwrap();
    println!("{r:?}");
    let rel = ((r.tip_explicit_m - r.tip_static_m) / r.tip_static_m).abs();
    assert!(rel < 0.01, "explicit vs static {rel}");
    assert!(r.max_kinetic_over_internal < 0.01, "{r:?}");
    assert!(r.energy_balance_error < 0.01, "{r:?}");
}

/// A 4 mm Ecoflex cube of 2 x 2 x 2 elements clamped at z = 0.
fn clamped_cube() -> Model {
    let mesh = BoxSpec::new([4e-3, 4e-3, 4e-3], [2, 2, 2]).build().unwrap();
    Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![],
        vec![Constraint::fixed("z_min")],
    )
    .unwrap()
}

#[test]
fn coupling_traction_pushes_surface_and_checks_lengths() {
    let model = clamped_cube();
    let settings = ExplicitSettings {
        coupling_surface: Some("z_max".into()),
        mass_damping_per_s: 200.0,
        ..Default::default()
    };
    let mut ex = ExplicitDynamics::new(model, settings).unwrap();
    let n = ex.coupling_nodes().len();
    assert_eq!(n, 9);
    // compressive traction (pointing -z) of 1 kPa
    let t = vec![[0.0, 0.0, -1000.0]; n];
    let s = ex.advance(0.05, &t).unwrap();
    let mean_z: f64 = s.positions.iter().map(|p| p[2]).sum::<f64>() / n as f64;
    assert!(mean_z < 4e-3, "top face moved down: {mean_z}");
    // small-strain estimate of the confined-ish compression: between the
    // uniaxial (E) and the fully confined (K + 4/3 mu) responses
    let strain = (4e-3 - mean_z) / 4e-3;
    let mu = 2.0 * 11_333.3;
    let k = 2.0 / 1.96e-6;
    let e = 9.0 * k * mu / (3.0 * k + mu);
    assert!(
        strain < 1000.0 / e * 1.2 && strain > 1000.0 / (k + 4.0 / 3.0 * mu),
        "strain {strain}"
    );
    assert!(matches!(
        ex.advance(1e-3, &t[..3]),
        Err(FeError::WrongLength {
            name: "tractions",
            ..
        })
    ));
    let mut bad = t.clone();
    bad[0][1] = f64::NAN;
    assert!(matches!(
        ex.advance(1e-3, &bad),
        Err(FeError::InvalidParameter { .. })
    ));
}

#[test]
fn mass_scaling_reaches_target_step_and_reports_added_mass() {
    let model = clamped_cube();
    let plain = ExplicitDynamics::new(model.clone(), ExplicitSettings::default()).unwrap();
    let target = 4.0 * plain.dt_s;
    let scaled = ExplicitDynamics::new(
        model,
        ExplicitSettings {
            target_time_step: Some(target),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        (scaled.dt_s - target).abs() < 1e-9 * target,
        "{} vs {target}",
        scaled.dt_s
    );
    // density x16 everywhere: added mass 15 times the physical mass
    assert!((scaled.added_mass_kg / scaled.total_mass_kg - 15.0).abs() < 1e-9);
}

/// The FSI sub-iteration advances the structure several times from one
/// checkpoint: each pass must respond to its own traction from the first
/// sub-step on, and a restored checkpoint must replay bitwise.
#[test]
fn checkpoint_replays_and_the_first_substep_feels_the_new_traction() {
    let model = clamped_cube();
    let settings = ExplicitSettings {
        coupling_surface: Some("z_max".into()),
        ..Default::default()
    };
    let mut ex = ExplicitDynamics::new(model, settings).unwrap();
    let n = ex.coupling_nodes().len();
    let dt = ex.dt_s;
    ex.advance(10.0 * dt, &vec![[0.0, 0.0, -500.0]; n]).unwrap();
    let mut cp = fe::solver::explicit::ExplicitCheckpoint::default();
    ex.save_checkpoint(&mut cp);
    let v_of = |ex: &mut ExplicitDynamics, t: f64| -> f64 {
        let s = ex.advance(dt, &vec![[0.0, 0.0, t]; n]).unwrap();
        s.velocities.iter().map(|v| v[2]).sum::<f64>()
    };
    let a = v_of(&mut ex, -500.0);
    ex.restore_checkpoint(&cp).unwrap();
    let b = v_of(&mut ex, -1500.0);
    ex.restore_checkpoint(&cp).unwrap();
    let a2 = v_of(&mut ex, -500.0);
    assert_eq!(a, a2, "replay from the checkpoint differs");
    // one sub-step: the velocity change is dt * (extra force) / mass, downwards
    assert!(
        b < a,
        "a larger compressive traction must speed the face down: {a} vs {b}"
    );
}

/// An interval a little longer than the stable step is one step (not a
/// full step and a sliver); a longer one splits into equal steps no longer
/// than (1 + stretch) stable steps.
#[test]
fn intervals_split_into_equal_steps_within_the_stretch() {
    let mut ex = ExplicitDynamics::new(
        clamped_cube(),
        ExplicitSettings {
            coupling_surface: Some("z_max".into()),
            dt_update_interval: 1_000_000,
            ..Default::default()
        },
    )
    .unwrap();
    let dt = ex.dt_s;
    let t = vec![[0.0, 0.0, -10.0]; ex.coupling_nodes().len()];
    for (interval, steps) in [(1.03 * dt, 1), (1.06 * dt, 2), (2.5 * dt, 3), (0.4 * dt, 1)] {
        let before = (ex.steps, ex.time_s);
        ex.advance(interval, &t).unwrap();
        assert_eq!(
            ex.steps - before.0,
            steps,
            "interval {} stable steps",
            interval / dt
        );
        assert!((ex.time_s - before.1 - interval).abs() < 1e-12 * interval);
    }
    assert!(
        ExplicitDynamics::new(
            clamped_cube(),
            ExplicitSettings {
                interval_stretch: 0.5,
                ..Default::default()
            }
        )
        .is_err()
    );
}

/// Dynamic mass scaling: a cube compressed by a tenth of its height has
/// its elements' stable step fall below the target, so without rescaling
/// each interval of the target takes two steps; with it, one, with mass
/// added only as the elements shorten. The settled state is a static
/// equilibrium, which no mass changes; the energy balance holds (the
/// kinetic energy the joining mass takes counts as dissipated); and a
/// checkpoint restores the masses, so a replay is bitwise.
/// Long enough for both runs to settle (their kinetic energy falls below
/// 1e-30 J by 0.07 s).
const T_SETTLE: f64 = 0.1;

#[test]
fn dynamic_mass_scaling_keeps_one_step_per_interval() {
    let target = ExplicitDynamics::new(clamped_cube(), ExplicitSettings::default())
        .unwrap()
        .dt_s;
    let run = |rescale: bool| {
        let mut ex = ExplicitDynamics::new(
            clamped_cube(),
            ExplicitSettings {
                coupling_surface: Some("z_max".into()),
                target_time_step: Some(target),
                mass_damping_per_s: 1500.0,
                dt_update_interval: 5,
                rescale_mass: rescale,
                ..Default::default()
            },
        )
        .unwrap();
        let added0 = ex.added_mass_kg;
        let t = vec![[0.0, 0.0, -8000.0]; ex.coupling_nodes().len()];
        let mut most_steps = 0;
        for _ in 0..(T_SETTLE / target) as usize {
            let before = ex.steps;
            ex.advance(target, &t).unwrap();

            most_steps = most_steps.max(ex.steps - before);
        }
        let mean_z = ex
            .coupling_nodes()
            .iter()
            .map(|&n| ex.positions()[n][2])
            .sum::<f64>()
            / ex.coupling_nodes().len() as f64;
        (ex, added0, most_steps, mean_z)
    };
    let (fixed, _, fixed_steps, z_fixed) = run(false);
    let (mut scaled, added0, scaled_steps, z_scaled) = run(true);
    let shortening = 1.0 - z_fixed / 4e-3;
    assert!(shortening > 0.08, "compressed by {shortening}");
    assert_eq!(
        fixed_steps, 2,
        "without rescaling the step falls below the target"
    );
    assert_eq!(scaled_steps, 1, "with it, one step per interval");
    let added = scaled.added_mass_kg - added0;
    assert!(
        added > 0.01 * scaled.total_mass_kg && added < scaled.total_mass_kg,
        "added {added} kg of {} kg",
        scaled.total_mass_kg
    );
    assert_eq!(fixed.added_mass_kg, added0);
    // the same static equilibrium
    assert!(
        ((z_scaled - z_fixed) / (4e-3 - z_fixed)).abs() < 1e-3,
        "{z_scaled} vs {z_fixed}"
    );
    // the rescaling adds no energy error of its own: relative to the
    // work done, the balance is no worse than the fixed-mass run's (the
    // central-difference scheme's own)
    let rel = |e: fe::solver::explicit::EnergySample| e.balance_error_j().abs() / e.external_work_j;
    assert!(
        rel(scaled.energy) <= rel(fixed.energy),
        "balance {:?} against {:?}",
        scaled.energy,
        fixed.energy
    );
    // a checkpoint carries the masses: replay bitwise
    let mut cp = fe::solver::explicit::ExplicitCheckpoint::default();
    scaled.save_checkpoint(&mut cp);
    let t = vec![[0.0, 0.0, -16000.0]; scaled.coupling_nodes().len()];
    let replay = |ex: &mut ExplicitDynamics| {
        for _ in 0..200 {
            ex.advance(target, &t).unwrap();
        }
        (ex.positions().to_vec(), ex.added_mass_kg)
    };
    let first = replay(&mut scaled);
    assert!(first.1 > added0 + added, "the harder push adds mass");
    scaled.restore_checkpoint(&cp).unwrap();
    assert_eq!(scaled.added_mass_kg, added0 + added);
    assert_eq!(replay(&mut scaled), first);
}

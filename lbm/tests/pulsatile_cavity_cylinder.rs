//! Womersley, lid-driven cavity, Schaefer-Turek 2D-1 on CI grids.

use lbm::Operator;
use lbm::problems::{cavity, schaefer_turek, womersley};

#[test]
fn womersley_profile_and_wall_shear_within_two_percent() {
    let r = womersley::channel(32, 4.0, 0.05, 0.02, Operator::RecursiveRegularized).unwrap();
    eprintln!("{r:?}");
    assert!(r.profile_error < 0.02, "{r:?}");
    assert!(r.wall_shear_amplitude_error.abs() < 0.02, "{r:?}");
    // the phase lag of the wall shear behind the force, within 2 %
    assert!(
        r.wall_shear_phase_error_rad.abs() < 0.02 * r.wall_shear_phase_exact_rad.abs(),
        "{r:?}"
    );
}

#[test]
fn cavity_re100_within_two_percent_of_ghia() {
    let r = cavity::cavity(100.0, 64, 0.05, Operator::RecursiveRegularized, 200_000).unwrap();
    eprintln!("{r:?}");
    assert!(r.max_error_u < 0.02 && r.max_error_v < 0.02, "{r:?}");
}

/// 2D-1 at 20 nodes per diameter (CI size), extrapolated to Ma 0 from
/// lattice speeds 0.1 and 0.05. The benchmark's bounds need 40 nodes per
/// diameter (`systole validate schaefer-turek-2d1 --full`); here the drag
/// must be within 1 % and the lift within 10 % of the reference values.
#[test]
fn schaefer_turek_2d1() {
    let (r, fast, slow) =
        schaefer_turek::benchmark_2d1_extrapolated(20, 0.1, Operator::RecursiveRegularized)
            .unwrap();
    eprintln!("{r:?}\n{fast:?}\n{slow:?}");
    assert!(r.settled, "{r:?}");
    let drag = (r.drag - schaefer_turek::DRAG_REFERENCE) / schaefer_turek::DRAG_REFERENCE;
    let lift = (r.lift - schaefer_turek::LIFT_REFERENCE) / schaefer_turek::LIFT_REFERENCE;
    assert!(drag.abs() < 0.01, "c_D {} ({drag:+.4})", r.drag);
    assert!(lift.abs() < 0.1, "c_L {} ({lift:+.4})", r.lift);
}

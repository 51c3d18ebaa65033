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

/// Too slow for CI as it stands: the drag does not settle to 1e-4 per
/// D / U_mean (acoustic waves between the NEE inlet and outlet), so it runs
/// to the 200 D / U_mean cap (about 1.2e5 steps on 37k nodes). Run with
/// `cargo test --release -p lbm -- --ignored schaefer` or `systole validate schaefer-turek-2d1`.
#[test]
#[ignore]
fn schaefer_turek_2d1() {
    let r = schaefer_turek::benchmark_2d1(20, 0.05, Operator::RecursiveRegularized).unwrap();
    eprintln!("{r:?}");
    let (lo, hi) = schaefer_turek::DRAG_BOUNDS;
    assert!(r.drag >= lo && r.drag <= hi, "{r:?}");
    let (lo, hi) = schaefer_turek::LIFT_BOUNDS;
    assert!(r.lift >= lo && r.lift <= hi, "{r:?}");
}

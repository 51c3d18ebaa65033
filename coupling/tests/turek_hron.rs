//! The Turek-Hron FSI benchmark (`coupling::problems::turek_hron`).
//!
//! CI runs the short checks; the comparisons with the benchmark's
//! reference need minutes to hours and are `#[ignore]`d here (run them
//! with `cargo test --release -p coupling --test turek_hron -- --ignored`)
//! and registered as `systole validate --full turek-hron-fsi1 / -fsi3`.

use coupling::problems::turek_hron::{self, TurekHronSetup, reference};

/// The set-up is quasi-2D: one or three lattice nodes across the periodic
/// depth give the same flag response and forces per unit depth (the
/// markers differ: their sub-triangles follow the depth). The first 0.3 s
/// of FSI1 at D = 10 h, every coupling step converged.
#[test]
fn fsi1_is_quasi_two_dimensional() {
    let run = |depth: usize| {
        let s = TurekHronSetup {
            depth_cells: depth,
            end_time_s: 0.6,
            steady: None,
            ..TurekHronSetup::fsi1(10)
        };
        turek_hron::run(s).unwrap()
    };
    let (a, b) = (run(1), run(3));
    let (sa, sb) = (a.samples.last().unwrap(), b.samples.last().unwrap());
    eprintln!("depth 1: {sa:?}\ndepth 3: {sb:?}");
    eprintln!(
        "iterations: mean {:.2} / {:.2}, max {} / {}",
        a.mean_iterations, b.mean_iterations, a.max_iterations, b.max_iterations
    );
    assert!(sa.drag_n_m > 1.0, "the flow reached the cylinder: {sa:?}");
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    assert!(rel(sa.drag_n_m, sb.drag_n_m) < 0.01, "{sa:?} {sb:?}");
    assert!(rel(sa.flag_drag_n_m, sb.flag_drag_n_m) < 0.02, "{sa:?} {sb:?}");
    assert!(rel(sa.ux_a_m, sb.ux_a_m) < 0.02, "{sa:?} {sb:?}");
    assert!(a.max_iterations < 20 && b.max_iterations < 20);
}

/// FSI1 at D = 20 h, the cheapest resolution that resolves the flag
/// (4 lattice spacings thick), against the reference.
#[test]
#[ignore = "about 10 min on 2 idle cores; see the measured numbers in the doc"]
fn fsi1_at_d20_against_reference() {
    let r = turek_hron::run(TurekHronSetup::fsi1(20)).unwrap();
    let m = r.mean_over_last(1.0);
    eprintln!("{m:?}, settled at {:?}, {:.0} s", r.settled_at_s, r.wall_s);
    let err = |x: f64, reference: f64| (x - reference) / reference;
    eprintln!(
        "drag {:+.2} %, lift {:+.2} %, uy(A) {:+.2} %, ux(A) {:+.2} %",
        100.0 * err(m.drag_n_m, reference::FSI1_DRAG_N_M),
        100.0 * err(m.lift_n_m, reference::FSI1_LIFT_N_M),
        100.0 * err(m.uy_a_m, reference::FSI1_UY_A_M),
        100.0 * err(m.ux_a_m, reference::FSI1_UX_A_M)
    );
    assert!(r.settled_at_s.is_some());
    assert!(err(m.drag_n_m, reference::FSI1_DRAG_N_M).abs() < 0.08);
    assert!(err(m.lift_n_m, reference::FSI1_LIFT_N_M).abs() < 0.08);
    assert!(err(m.uy_a_m, reference::FSI1_UY_A_M).abs() < 0.05);
}

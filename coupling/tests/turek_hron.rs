//! The Turek-Hron benchmark (`coupling::problems::turek_hron`).
//!
//! CI runs FSI1 at D = 10 h (the CI size, also `systole validate
//! turek-hron-fsi1`), the quasi-2D check and FSI3's first 0.3 s at
//! D = 10 h; FSI1 at D = 20 h is `#[ignore]`d here (`cargo test --release
//! -p coupling --test turek_hron -- --ignored`); both are `systole validate
//! --full turek-hron-fsi1` / `turek-hron-fsi3` (FSI3's periodic state at
//! D = 20 h, 10 s of flow).

use coupling::problems::turek_hron::{self, TurekHronRun, TurekHronSetup, reference};

/// (measured - reference) / reference.
fn rel(measured: f64, reference: f64) -> f64 {
    (measured - reference) / reference
}

/// The steady FSI1 values of a run, printed against the reference.
fn fsi1_steady(r: &TurekHronRun) -> turek_hron::FlagSample {
    let window = r.setup.steady.map_or(1.0, |s| s.window_s);
    let m = r.mean_over_last(window);
    eprintln!(
        "D = {} h: settled at {:?} s, {:.0} s wall; drag {:.4} ({:+.2} %), lift {:.4} ({:+.2} %), \
         uy(A) {:.4e} ({:+.2} %), ux(A) {:.4e} ({:+.2} %)",
        r.setup.diameter_cells,
        r.settled_at_s,
        r.wall_s,
        m.drag_n_m,
        100.0 * rel(m.drag_n_m, reference::FSI1_DRAG_N_M),
        m.lift_n_m,
        100.0 * rel(m.lift_n_m, reference::FSI1_LIFT_N_M),
        m.uy_a_m,
        100.0 * rel(m.uy_a_m, reference::FSI1_UY_A_M),
        m.ux_a_m,
        100.0 * rel(m.ux_a_m, reference::FSI1_UX_A_M),
    );
    m
}

/// The set-up is quasi-2D: one or three lattice nodes across the periodic
/// depth give the same flag response and forces per unit depth (the
/// markers differ: their sub-triangles follow the depth). The first 0.6 s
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
    assert!(sa.drag_n_m > 1.0, "the flow reached the cylinder: {sa:?}");
    let close = |x: f64, y: f64, tol: f64| rel(x, y).abs() < tol;
    assert!(close(sa.drag_n_m, sb.drag_n_m, 0.01), "{sa:?} {sb:?}");
    assert!(
        close(sa.flag_drag_n_m, sb.flag_drag_n_m, 0.02),
        "{sa:?} {sb:?}"
    );
    assert!(close(sa.ux_a_m, sb.ux_a_m, 0.02), "{sa:?} {sb:?}");
    assert!(a.max_iterations < 20 && b.max_iterations < 20);
}

/// FSI1 at D = 10 h (the flag 2 lattice spacings thick) reaches a steady
/// state and lands within coarse bounds of the reference: drag 15 %,
/// lift 10 %, uy(A) 5 %, ux(A) in (0, 2] times the reference (it is a
/// quarter of a lattice spacing). The bounds are those of `systole
/// validate turek-hron-fsi1` at the quick level. The drag and lift bounds
/// are wide for the fluid's resolution: a cylinder 10 spacings across and
/// a flag 2 spacings thick (measured with the curved cylinder: drag
/// +8.9 %, lift +3.6 %, uy(A) -3.8 %, ux(A) +52 %; with the staircase
/// cylinder it was +10.4 / +5.8 / -2.5 / +48 %; at D = 20 h see
/// `fsi1_at_d20_against_reference`).
#[test]
fn fsi1_at_d10_against_reference() {
    let r = turek_hron::run(TurekHronSetup::fsi1(10)).unwrap();
    let m = fsi1_steady(&r);
    assert!(
        r.settled_at_s.is_some(),
        "not steady: {:?}",
        r.samples.last()
    );
    assert!(rel(m.drag_n_m, reference::FSI1_DRAG_N_M).abs() < 0.15);
    assert!(rel(m.lift_n_m, reference::FSI1_LIFT_N_M).abs() < 0.10);
    assert!(rel(m.uy_a_m, reference::FSI1_UY_A_M).abs() < 0.05);
    assert!(m.ux_a_m > 0.0 && m.ux_a_m <= 2.0 * reference::FSI1_UX_A_M);
}

/// FSI1 at D = 20 h (`systole validate --full turek-hron-fsi1`): drag,
/// lift and uy(A) within 5 %. Measured with the curved cylinder (settled
/// at t = 7.8 s, 242 s wall on a loaded machine): drag 14.868 N/m
/// (+4.0 %), lift 0.7722 (+1.1 %), uy(A) 7.980e-4 m (-2.8 %), ux(A)
/// 2.902e-5 m (+28 %). With the staircase cylinder the drag was +5.2 %.
#[test]
#[ignore = "about 4 min on 2 loaded cores"]
fn fsi1_at_d20_against_reference() {
    let r = turek_hron::run(TurekHronSetup::fsi1(20)).unwrap();
    let m = fsi1_steady(&r);
    assert!(
        r.settled_at_s.is_some(),
        "not steady: {:?}",
        r.samples.last()
    );
    assert!(rel(m.drag_n_m, reference::FSI1_DRAG_N_M).abs() < 0.05);
    assert!(rel(m.lift_n_m, reference::FSI1_LIFT_N_M).abs() < 0.05);
    assert!(rel(m.uy_a_m, reference::FSI1_UY_A_M).abs() < 0.05);
    assert!(m.ux_a_m > 0.0 && m.ux_a_m <= 2.0 * reference::FSI1_UX_A_M);
}

/// FSI3's start at D = 10 h (`TurekHronSetup::fsi3`, 35 FE columns, each
/// one lattice spacing long) stays stable and symmetric through the
/// first 0.3 s of the ramp: every coupling step converges (the run
/// stops otherwise) and the lift
/// stays below 0.1 N/m while the drag has grown past 30 N/m (measured
/// 0.011 and 44.6 N/m at 0.3 s). With 70 columns, half a spacing each, the
/// lift grew tenfold every 8 ms from t = 0.025 s and an element by the
/// tail inverted at t = 0.062 s (0.075 s without the internal-mass
/// correction). The periodic state is `systole validate --full
/// turek-hron-fsi3`.
#[test]
fn fsi3_start_at_d10_is_stable_and_symmetric() {
    let setup = TurekHronSetup {
        end_time_s: 0.3,
        ..TurekHronSetup::fsi3(10)
    };
    let r = turek_hron::run(setup).unwrap();
    let last = r.samples.last().unwrap();
    eprintln!(
        "FSI3 D = 10 h at t = {:.3} s: {last:?}; iterations mean {:.2}, max {}",
        last.time_s, r.mean_iterations, r.max_iterations
    );
    assert!(last.drag_n_m > 30.0, "{last:?}");
    let worst_lift = r
        .samples
        .iter()
        .map(|s| s.lift_n_m.abs())
        .fold(0.0, f64::max);
    assert!(worst_lift < 0.1, "lift up to {worst_lift} N/m");
}

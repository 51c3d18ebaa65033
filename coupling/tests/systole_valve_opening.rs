//! The valve opens over its opening time: once open, the number of the
//! opening's lattice nodes that are fluid follows the open-area fraction
//! $\min((t - t_{open})/T_{open}, 1)$ within half a ring of nodes, never
//! shrinks while the valve stays open, opens innermost rings first (the
//! first at once), and
//! reaches the whole opening after $T_{open}$; a zero opening time opens
//! every node at once.

mod support;

use coupling::aortic::{AorticLoad, SystolicWaveform};
use coupling::systole::{Systole, SystoleSetup};
use coupling::valve::{OutletShape, ValveState};

/// The CI set-up with a 22 mm orifice and an aortic pressure near zero, so
/// that the valve opens within a few steps.
fn setup(opening_time_s: f64) -> SystoleSetup {
    let mut s = support::setup(0.0);
    s.aortic = AorticLoad::Waveform(SystolicWaveform {
        start_mmhg: 0.0,
        peak_mmhg: 0.5,
        end_mmhg: 0.5,
        ..SystolicWaveform::default()
    });
    s.outlet = OutletShape::Orifice {
        centre_m: [0.0, 0.0, 0.0],
        diameter_m: 0.022,
    };
    s.valve_opening_time_s = opening_time_s;
    s
}

/// Distance of a cap-plane node from the opening's centre [m].
fn radius_m(s: &Systole<f32>, cell: usize) -> f64 {
    let x = s.fluid.position_m(s.fluid.cell_ijk(cell));
    (x[0] * x[0] + x[1] * x[1]).sqrt()
}

#[test]
fn the_valve_opens_ring_by_ring_over_its_opening_time() {
    let t_open = 1.0e-3; // 25 fluid steps
    let dt = 4e-5;
    let mut s: Systole<f32> = Systole::new(setup(t_open)).unwrap();
    let n = s.layout.valve_cells.len();
    let largest_ring = s
        .layout
        .valve_ring_ends
        .iter()
        .scan(0, |start, &end| {
            let len = end - *start;
            *start = end;
            Some(len)
        })
        .max()
        .unwrap();
    assert!(s.layout.valve_ring_ends.len() >= 4, "the opening has rings");
    let mut opened_at = None;
    let mut last_open = 0;
    let mut partly_open_steps = 0;
    for _ in 0..120 {
        let r = s.step().unwrap();
        let open = s.layout.valve_cells_open(&s.fluid);
        // the open nodes are the prefix of valve_cells; every other one is solid
        assert!(
            s.layout.valve_cells[open..]
                .iter()
                .all(|&c| s.fluid.is_solid(c)),
            "open nodes are a prefix (innermost first)"
        );
        if r.valve != ValveState::Open {
            assert_eq!(open, 0, "a closed valve has no open node");
            assert!(opened_at.is_none(), "the valve closed again in this run");
            continue;
        }
        // the valve opened at the start of this report's step
        let t0 = *opened_at.get_or_insert(r.time_s - dt);
        let elapsed = r.time_s - t0;
        let fraction = s.valve_open_area_fraction();
        assert!(
            (fraction - (elapsed / t_open).min(1.0)).abs() < 1e-9,
            "{fraction}"
        );
        // the nodes follow the area asked for by the end of the step, set
        // on even fluid steps: at most one step behind `fraction`; the
        // innermost ring opens at once
        let first_ring = s.layout.valve_ring_ends[0];
        assert!(open >= first_ring, "an open valve has its first ring open");
        let lag = dt / t_open * n as f64;
        let expected = fraction * n as f64;
        assert!(
            open as f64 <= (expected + 0.5 * largest_ring as f64).max(first_ring as f64)
                && open as f64 >= expected - lag - 0.5 * largest_ring as f64,
            "t {elapsed:.2e} s after opening: {open} of {n} nodes open, area asks {expected:.1}"
        );
        assert!(open >= last_open, "the opening never shrinks while open");
        if open > 0 && open < n {
            partly_open_steps += 1;
            // every open node is at least as near the centre as every closed one
            let r_open = radius_m(&s, s.layout.valve_cells[open - 1]);
            let r_closed = radius_m(&s, s.layout.valve_cells[open]);
            assert!(r_open <= r_closed + 1e-9);
        }
        if elapsed > t_open + 1e-4 {
            assert_eq!(open, n, "fully open after the opening time");
        }
        last_open = open;
    }
    assert!(opened_at.is_some(), "the valve opened in the run");
    assert_eq!(last_open, n, "fully open by the end");
    // the time series records the open share of the opening
    let samples = &s.series.samples;
    assert!(
        samples
            .iter()
            .all(|x| x.valve_open || x.valve_open_area == 0.0)
    );
    assert!(
        samples
            .iter()
            .any(|x| x.valve_open_area > 0.0 && x.valve_open_area < 1.0),
        "a sample part-way open"
    );
    assert_eq!(samples.last().unwrap().valve_open_area, 1.0);
    assert!(
        partly_open_steps >= 10,
        "the opening took several steps ({partly_open_steps})"
    );
}

#[test]
fn a_zero_opening_time_opens_the_whole_valve_at_once() {
    let mut s: Systole<f32> = Systole::new(setup(0.0)).unwrap();
    let n = s.layout.valve_cells.len();
    let mut saw_open = false;
    for _ in 0..60 {
        s.step().unwrap();
        let open = s.layout.valve_cells_open(&s.fluid);
        if s.valve.is_open() {
            assert_eq!(open, n);
            saw_open = true;
        } else {
            assert_eq!(open, 0);
        }
    }
    assert!(saw_open, "the valve opened in the run");
}

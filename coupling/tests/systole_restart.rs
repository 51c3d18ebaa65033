//! A systolic run stopped after some steps and resumed from its restart
//! state (serialized to bytes and read back, as `systole run --resume`
//! does with its restart file) continues bit for bit as the run that never
//! stopped: the same coupling history, fluid, structure, wall forces,
//! tracers, time series and TAWSS integrals. A state of another lattice is
//! refused and leaves the run as it was.

mod support;

use coupling::aortic::{AorticLoad, SystolicWaveform};
use coupling::systole::{Systole, SystoleRestart};

/// The CI set-up with an aortic pressure near zero, so that the valve
/// opens within a few steps and the run samples particles and wall shear
/// stress with the valve open; the valve opens over `opening_time_s`.
fn setup(opening_time_s: f64) -> coupling::systole::SystoleSetup {
    let mut s = support::setup(0.0);
    s.valve_opening_time_s = opening_time_s;
    s.aortic = AorticLoad::Waveform(SystolicWaveform {
        start_mmhg: 0.0,
        peak_mmhg: 0.5,
        end_mmhg: 0.5,
        ..SystolicWaveform::default()
    });
    s.sample_interval_steps = 4;
    s
}

/// Bit patterns of everything the run holds after its steps so far.
fn state_bits(s: &Systole<f32>, history: &[u64]) -> Vec<u64> {
    let mut bits = history.to_vec();
    for c in 0..s.fluid.cells() {
        let (rho, u) = s.fluid.density_velocity_lattice(c);
        bits.extend([rho, u[0], u[1], u[2]].map(f64::to_bits));
    }
    for &x in s.structure.positions() {
        bits.extend(x.map(f64::to_bits));
    }
    for &f in &s.wall.forcing.marker_force_n {
        bits.extend(f.map(f64::to_bits));
    }
    for &x in &s.tracers.position_m {
        bits.extend(x.map(f64::to_bits));
    }
    bits.extend(s.shear.integral_magnitude.iter().map(|v| v.to_bits()));
    for sample in &s.series.samples {
        bits.extend(
            [
                sample.time_s,
                sample.lv_pressure_pa,
                sample.outflow_m3_s,
                sample.lv_volume_m3,
            ]
            .map(f64::to_bits),
        );
    }
    bits.extend(s.low_velocity_series.iter().map(|v| v.1.to_bits()));
    bits
}

/// Take `steps` steps, appending each step's report bits to `history`.
fn advance(s: &mut Systole<f32>, steps: usize, history: &mut Vec<u64>) {
    for _ in 0..steps {
        let r = s.step().unwrap();
        history.push(r.coupling.iterations as u64);
        history.push(u64::from(r.valve == coupling::valve::ValveState::Open));
        for v in [r.coupling.residual, r.lv_pressure_pa, r.outflow_m3_s] {
            history.push(v.to_bits());
        }
    }
}

/// Run `before + after` steps straight, and `before`, restart, `after`:
/// the two end states agree bit for bit.
fn resumed_run_continues_bit_for_bit(opening_time_s: f64) {
    let (before, after) = (13, 19);
    let mut straight: Systole<f32> = Systole::new(setup(opening_time_s)).unwrap();
    let mut history = Vec::new();
    advance(&mut straight, before + after, &mut history);
    let expected = state_bits(&straight, &history);
    assert!(straight.valve.openings > 0, "the valve opened in the run");
    assert!(
        straight.shear.integral_magnitude.iter().any(|&v| v > 0.0),
        "wall shear stress was integrated"
    );

    let mut first: Systole<f32> = Systole::new(setup(opening_time_s)).unwrap();
    let mut resumed_history = Vec::new();
    advance(&mut first, before, &mut resumed_history);
    if opening_time_s > 0.0 {
        let open = first.layout.valve_cells_open(&first.fluid);
        let n = first.layout.valve_cells.len();
        assert!(open > 0 && open < n, "stopped part-way open: {open} of {n}");
    }
    let bytes = postcard::to_stdvec(&first.restart_state()).unwrap();
    drop(first);
    let state: SystoleRestart<f32> = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(state.steps(), before as u64);
    let mut second: Systole<f32> = Systole::new(setup(opening_time_s)).unwrap();
    second.resume(state).unwrap();
    advance(&mut second, after, &mut resumed_history);
    let got = state_bits(&second, &resumed_history);
    assert_eq!(got.len(), expected.len());
    let first_difference = got.iter().zip(&expected).position(|(a, b)| a != b);
    assert_eq!(first_difference, None);
}

#[test]
fn a_resumed_run_continues_bit_for_bit() {
    resumed_run_continues_bit_for_bit(0.0);
}

/// Stopped while the valve is part-way open (a 1 ms opening is 25 steps):
/// the open nodes and the opening's clock come back with the state.
#[test]
fn a_run_resumed_while_the_valve_opens_continues_bit_for_bit() {
    resumed_run_continues_bit_for_bit(1.0e-3);
}

#[test]
fn a_state_of_another_lattice_is_refused() {
    let mut coarse = setup(0.0);
    coarse.fluid.dx_m = 4.0e-3;
    coarse.fluid.dt_s = 5.0e-5;
    let mut other: Systole<f32> = Systole::new(coarse).unwrap();
    other.step().unwrap();
    let state = other.restart_state();
    let mut run: Systole<f32> = Systole::new(setup(0.0)).unwrap();
    let e = run.resume(state).unwrap_err();
    assert!(e.to_string().contains("restart"), "{e}");
    assert_eq!(run.steps, 0);
    run.step().unwrap();
}

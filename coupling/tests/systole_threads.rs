//! The systolic step does not depend on the number of threads: the same
//! short run on a one-thread and on a two-thread rayon pool gives the same
//! coupling history, the same fluid and structure state and the same wall
//! forces, bit for bit (the interpolation is per marker, the spreading per
//! grid plane in the serial order, the LBM sweep per cell, the FE assembly
//! by element colours).

mod support;

use coupling::systole::Systole;

/// Bit patterns of everything a run leaves behind after `steps` steps on a
/// pool of `threads` threads.
fn run_on(threads: usize, steps: usize) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut s: Systole<f32> = Systole::new(support::setup(0.0)).unwrap();
        let mut bits = Vec::new();
        for _ in 0..steps {
            let r = s.step().unwrap();
            bits.push(r.coupling.iterations as u64);
            for v in [
                r.coupling.residual,
                r.lv_pressure_pa,
                r.outflow_m3_s,
                r.lv_volume_m3,
            ] {
                bits.push(v.to_bits());
            }
        }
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
        bits
    })
}

#[test]
fn one_and_two_threads_give_the_same_run_bit_for_bit() {
    let steps = 12;
    let one = run_on(1, steps);
    let two = run_on(2, steps);
    assert_eq!(one.len(), two.len());
    // the run moved: the wall force is not all zero
    assert!(
        one.iter()
            .rev()
            .take(100)
            .any(|&b| f64::from_bits(b) != 0.0)
    );
    let first = one.iter().zip(&two).position(|(a, b)| a != b);
    assert_eq!(first, None, "first differing value at {first:?}");
}

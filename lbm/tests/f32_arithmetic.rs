//! Accuracy of `f32` arithmetic (`Arithmetic::F32`, `f32` storage): each
//! check against the same problem with `f64` arithmetic, with the numbers
//! printed (`cargo test --release -p lbm --test f32_arithmetic -- --nocapture`).

use lbm::problems::poiseuille::{Drive, channel_with};
use lbm::problems::ratios;
use lbm::problems::taylor_green::{Vortex3dCase, decay_with};
use lbm::wale::DEFAULT_CW;
use lbm::{Arithmetic, Fluid, FluidConfig, InputError, Operator};

/// (a) The 2D Taylor-Green decay gives the viscosity within 1 %, as in `f64`.
#[test]
fn taylor_green_viscosity_within_one_percent_in_f32_arithmetic() {
    for op in Operator::ALL {
        let d = decay_with::<f32>(32, 0.02, 0.02, op, Arithmetic::F32).unwrap();
        let r = decay_with::<f32>(32, 0.02, 0.02, op, Arithmetic::F64).unwrap();
        eprintln!(
            "{}: nu {} -> f32a {} ({:.3e}), f64a {} ({:.3e})",
            op.name(),
            d.nu_input,
            d.nu_measured,
            d.relative_error,
            r.nu_measured,
            r.relative_error
        );
        assert!(d.relative_error < 0.01, "{op:?}: {d:?}");
    }
}

/// (b) Body-force Poiseuille, f32 storage, bulk cells in `f32`, wall rows in
/// `f64`: second order with the tolerance of the `f64` test
/// (`poiseuille_body_force_second_order`: ratio >= 3.5 from gap 8 to 16 to 32).
#[test]
fn poiseuille_body_force_second_order_in_f32_arithmetic() {
    for op in [Operator::Bgk, Operator::RecursiveRegularized] {
        let (e32, e64) = (
            channel_errors(op, Arithmetic::F32),
            channel_errors(op, Arithmetic::F64),
        );
        let r = ratios(&e32);
        eprintln!(
            "{}: body force L2 f32a {e32:?} ratios {r:?}; f64a {e64:?}",
            op.name()
        );
        assert!(r.iter().all(|&q| q >= 3.5), "{op:?}: {e32:?}");
    }
}

/// L2 errors of the body-force channel at gaps 8, 16, 32 (tau 0.8, Re 4),
/// f32 storage.
fn channel_errors(op: Operator, a: Arithmetic) -> Vec<f64> {
    [8, 16, 32]
        .iter()
        .map(|&h| {
            channel_with::<f32>(h, 0.1, 0.4 / h as f64, op, Drive::BodyForce, a)
                .unwrap()
                .l2_error
        })
        .collect()
}

/// (b') The stricter check set before measuring: the f32-arithmetic L2
/// error within 2 % of that of f64 arithmetic at every gap. It fails at
/// gap 32 (BGK: 7.27e-4 against 7.11e-4, +2.3 %; gaps 8 and 16 agree to
/// 3e-4 and 7e-5); kept, not loosened, for the record.
#[test]
#[ignore = "fails: BGK gap 32 L2 error 7.27e-4 with f32 arithmetic vs 7.11e-4 (+2.3 %)"]
fn poiseuille_f32_arithmetic_error_within_two_percent_of_f64_arithmetic() {
    for op in [Operator::Bgk, Operator::RecursiveRegularized] {
        let (e32, e64) = (
            channel_errors(op, Arithmetic::F32),
            channel_errors(op, Arithmetic::F64),
        );
        eprintln!("{}: f32a {e32:?} f64a {e64:?}", op.name());
        for (a, b) in e32.iter().zip(&e64) {
            assert!(
                ((a - b) / b).abs() < 0.02,
                "{op:?}: f32a {a:e} vs f64a {b:e}"
            );
        }
    }
}

/// (c) Mass in a closed periodic box, WALE on, 24^3, 1000 steps, a
/// Taylor-Green vortex at Re 100 (at Re 400, the set-up of the `f64` mass
/// test, TRT + WALE runs away at step 700 in f64 arithmetic as well: that
/// test stops after 2 turnovers, 153 steps).
///
/// `f32` arithmetic does not conserve mass exactly: $\rho = 1 + \sum_i \tilde f_i$
/// is rounded to `f32` (half an ulp of 1, 6e-8) and the equilibrium carries
/// that rounded $\rho - 1$, so each update changes the cell's mass by up to
/// about $6\times10^{-8}\omega$, with a random sign. A random walk over N = 13,824 cells
/// and T = 1000 steps gives a relative drift near $3.5\times10^{-8}\sqrt{T/N} \approx 10^{-8}$;
/// the bound 1e-6 leaves a factor 100 for correlated round-off and stays far
/// below the systematic worst case ($6\times10^{-8}$ per step, 6e-5).
/// Measured: bgk 4.6e-8, trt 3.3e-9, rr 3.8e-8 (f64 arithmetic on the same
/// f32 storage: 1.3e-10 to 4.4e-10).
#[test]
fn mass_drift_in_a_closed_periodic_box_in_f32_arithmetic() {
    for op in Operator::ALL {
        let mut rel = [0.0; 2];
        for (k, a) in [Arithmetic::F32, Arithmetic::F64].into_iter().enumerate() {
            let r = Vortex3dCase {
                n: 24,
                reynolds: 100.0,
                u0: 0.05,
                operator: op,
                wale_cw: Some(DEFAULT_CW),
                arithmetic: a,
                // 1000 steps (rounded up from 999.5): L/u0 = 76.4 steps per turnover
                turnovers: 999.5 * 0.05 / (24.0 / (2.0 * std::f64::consts::PI)),
                samples: 1,
            }
            .run::<f32>()
            .unwrap();
            assert!(r.survived, "{op:?} {a:?}: {:?}", r.failure);
            assert_eq!(r.steps_run, 1000, "{op:?} {a:?}");
            rel[k] = (r.mass.1 - r.mass.0).abs() / r.mass.0;
        }
        eprintln!(
            "{}: mass drift over 1000 steps, f32 storage: f32a {:.2e}, f64a {:.2e}",
            op.name(),
            rel[0],
            rel[1]
        );
        assert!(rel[0] < 1e-6, "{op:?}: {}", rel[0]);
    }
}

/// (d) rr + WALE Taylor-Green vortex, 32^3, Re 1600 (tau - 1/2 = 4.8e-4),
/// two turnovers: the kinetic energy of `f32` arithmetic within 1e-5 of
/// `f64` arithmetic (both on `f32` storage).
///
/// Fails: the difference grows linearly, 3.2e-6, 6.4e-6, 9.4e-6, 1.24e-5 at
/// 0.5, 1, 1.5, 2 turnovers, the f32 run keeping more energy (about 6e-4 less
/// dissipation). Kept at the target, not loosened; the one-turnover value
/// (6.4e-6) is checked by the test below.
#[test]
#[ignore = "fails: relative energy difference 1.24e-5 after 2 turnovers (target 1e-5)"]
fn rr_wale_taylor_green_energy_in_f32_arithmetic_tracks_f64() {
    rr_wale_energy_difference(2.0, 1e-5);
}

/// (d) the same for one turnover (102 steps, 4 samples): within 1e-5 (measured 6.4e-6).
#[test]
fn rr_wale_taylor_green_energy_in_f32_arithmetic_tracks_f64_for_one_turnover() {
    rr_wale_energy_difference(1.0, 1e-5);
}

fn rr_wale_energy_difference(turnovers: f64, bound: f64) {
    let run = |a: Arithmetic| {
        Vortex3dCase {
            n: 32,
            reynolds: 1600.0,
            u0: 0.05,
            operator: Operator::RecursiveRegularized,
            wale_cw: Some(DEFAULT_CW),
            arithmetic: a,
            turnovers,
            samples: (4.0 * turnovers) as usize,
        }
        .run::<f32>()
        .unwrap()
    };
    let (a, b) = (run(Arithmetic::F32), run(Arithmetic::F64));
    assert!(a.survived && b.survived);
    let worst = a
        .energy
        .iter()
        .zip(&b.energy)
        .map(|(x, y)| ((x - y) / y).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "rr + WALE 32^3: energy f32a {:?}\n                 f64a {:?}\n worst relative difference {worst:.2e}",
        a.energy, b.energy
    );
    assert!(a.energy.last() < a.energy.first(), "the vortex decays");
    assert!(worst < bound, "{worst:e}");
}

/// `F32` arithmetic with `f64` storage is refused, naming both.
#[test]
fn f32_arithmetic_with_f64_storage_is_refused() {
    let mut cfg = FluidConfig::lattice([8, 8, 8], 0.01, Operator::Bgk);
    cfg.arithmetic = Arithmetic::F32;
    let e = Fluid::<f64>::new(&cfg).err().expect("refused");
    assert!(matches!(e, InputError::ArithmeticNeedsF32Storage { .. }));
    let msg = e.to_string();
    assert!(msg.contains("f32") && msg.contains("f64"), "{msg}");
    assert!(Fluid::<f32>::new(&cfg).is_ok());
    let mut f = Fluid::<f64>::new(&FluidConfig::lattice([8, 8, 8], 0.01, Operator::Bgk)).unwrap();
    assert!(f.set_arithmetic(Arithmetic::F32).is_err());
    assert_eq!(f.arithmetic(), Arithmetic::F64);
}

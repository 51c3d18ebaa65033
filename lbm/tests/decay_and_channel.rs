//! Taylor-Green decay and Poiseuille convergence.

use lbm::Operator;
use lbm::problems::poiseuille::{Drive, channel};
use lbm::problems::{ratios, taylor_green};

#[test]
fn taylor_green_viscosity_within_one_percent() {
    for op in Operator::ALL {
        let d = taylor_green::decay(32, 0.02, 0.02, op).unwrap();
        eprintln!(
            "{}: nu {} -> {} ({:.3e})",
            op.name(),
            d.nu_input,
            d.nu_measured,
            d.relative_error
        );
        assert!(d.relative_error < 0.01, "{op:?}: {d:?}");
    }
}

#[test]
fn poiseuille_body_force_second_order() {
    for op in [Operator::Bgk, Operator::RecursiveRegularized] {
        let e: Vec<f64> = [8, 16, 32]
            .iter()
            .map(|&h| {
                channel(h, 0.1, 0.4 / h as f64, op, Drive::BodyForce)
                    .unwrap()
                    .l2_error
            })
            .collect();
        let r = ratios(&e);
        eprintln!("{}: body force L2 {e:?} ratios {r:?}", op.name());
        assert!(r.iter().all(|&q| q >= 3.5), "{op:?}: {e:?}");
    }
}

#[test]
fn poiseuille_pressure_second_order() {
    for op in [Operator::Bgk, Operator::RecursiveRegularized] {
        let e: Vec<f64> = [8, 16, 32]
            .iter()
            .map(|&h| {
                channel(h, 0.1, 0.4 / h as f64, op, Drive::Pressure)
                    .unwrap()
                    .l2_error
            })
            .collect();
        let r = ratios(&e);
        eprintln!("{}: pressure L2 {e:?} ratios {r:?}", op.name());
        assert!(r.iter().all(|&q| q >= 3.5), "{op:?}: {e:?}");
    }
}

//! Calibration of an actuator type's free-strain magnitude s (axial -s,
//! transverse +s) on ONE published configuration of its own device, by a
//! secant iteration on s; prints every evaluation.
//!
//! - `seed1` (default): seed 1's 3D McKibben on the endo + mid design,
//!   blocked dLVP = 256.5 mmHg.
//! - `seed0`: seed 0's 2014 PAM (a different actuator: 5 mm, E = 1.78 MPa,
//!   20 psi) on its LV with the base rigidly fixed, apical rotation
//!   7.78 deg (FE; 7.89 deg measured).
//!
//! Usage: myocardium_calibrate [seed1|seed0] [nc nl nt]
use fe::StaticSettings;
use fe::myocardium::{CavityMode, LvMesh, Support, presets};

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let which = if args.first().is_some_and(|a| a.starts_with("seed")) {
        args.remove(0)
    } else {
        "seed1".to_string()
    };
    let a: Vec<usize> = args.iter().map(|s| s.parse().unwrap()).collect();
    let mesh = if a.len() == 3 {
        LvMesh {
            circumferential: a[0],
            longitudinal: a[1],
            transmural: a[2],
            apex: fe::mesh::ApexCap::Pole,
        }
    } else {
        presets::CASE_MESH
    };
    let (target, start): (f64, (f64, f64)) = match which.as_str() {
        "seed1" => (256.5, (0.25, 0.35)),
        "seed0" => (7.78, (0.05, 0.12)),
        other => panic!("unknown configuration {other}: seed1 or seed0"),
    };
    let f = |s: f64| {
        let value = if which == "seed1" {
            let d = presets::seed1_endo_mid(
                mesh,
                s,
                CavityMode::Blocked {
                    bulk_modulus_pa: 2.4e6,
                },
            );
            let (_, r) = d.run(&StaticSettings::default()).unwrap();
            println!(
                "s = {s:.5}: dLVP = {:.3} mmHg, rotation {:.3} deg",
                r.dlvp_mmhg, r.rotations[0].mean_deg
            );
            r.dlvp_mmhg
        } else {
            let d = presets::seed0(mesh, 8, s, vec![], Support::FixedBase);
            let (_, r) = d.run(&StaticSettings::default()).unwrap();
            println!(
                "s = {s:.5}: apical rotation {:.3} +- {:.3} deg, dLVV {:.2} %",
                r.rotations[0].mean_deg, r.rotations[0].sd_deg, r.dlvv_percent
            );
            r.rotations[0].mean_deg
        };
        value - target
    };
    let tol = if which == "seed1" { 0.05 } else { 0.005 };
    let (mut s0, mut s1) = start;
    let (mut f0, mut f1) = (f(s0), f(s1));
    for _ in 0..6 {
        if f1.abs() < tol {
            break;
        }
        let s2 = s1 - f1 * (s1 - s0) / (f1 - f0);
        s0 = s1;
        f0 = f1;
        s1 = s2;
        f1 = f(s1);
    }
    println!("calibrated s = {s1:.5} (error {f1:.4} against {target})");
}

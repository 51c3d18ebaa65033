//! Calibration of the 3D McKibben free-strain magnitude s (axial -s,
//! transverse +s) on ONE published configuration: seed 1's endo + mid design,
//! blocked dLVP = 256.5 mmHg. Secant iteration on s; prints every evaluation.
//! Usage: myocardium_calibrate [nc nl nt]
use fe::StaticSettings;
use fe::myocardium::presets;

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let mesh = if a.len() == 3 {
        fe::myocardium::LvMesh {
            circumferential: a[0],
            longitudinal: a[1],
            transmural: a[2],
        }
    } else {
        presets::CASE_MESH
    };
    let target = 256.5;
    let f = |s: f64| {
        let d = presets::seed1_endo_mid(
            mesh,
            s,
            fe::myocardium::CavityMode::Blocked {
                bulk_modulus_pa: 2.4e6,
            },
        );
        let (_, r) = d.run(&StaticSettings::default()).unwrap();
        println!(
            "s = {s:.5}: dLVP = {:.3} mmHg, rotation {:.3} deg",
            r.dlvp_mmhg, r.rotations[0].mean_deg
        );
        r.dlvp_mmhg - target
    };
    let (mut s0, mut s1) = (0.25, 0.35);
    let (mut f0, mut f1) = (f(s0), f(s1));
    for _ in 0..4 {
        if f1.abs() < 0.05 {
            break;
        }
        let s2 = s1 - f1 * (s1 - s0) / (f1 - f0);
        s0 = s1;
        f0 = f1;
        s1 = s2;
        f1 = f(s1);
    }
    println!("calibrated s = {s1:.5} (dLVP error {f1:.3} mmHg)");
}

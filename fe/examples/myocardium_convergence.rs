//! Prints one resolution level of seed 1's optimized or endo + mid design
//! (s = 0.3116, the cases' calibrated value): dLVV, dLVP, sub-apical
//! rotation, captured actuator volume and wall time. The registered study is
//! `systole validate myocardium-convergence` (this is the measurement aid).
//! Usage: myocardium_convergence optimized|endo_mid NC NL NT M [ACTIVATION]
//! [sampled|nominal]
//! (ACTIVATION scales the design's activation, 1 by default: below the
//! load at which the finest meshes crease, the mesh sequence can be run
//! through; the last argument is the actuator volume the Gauss points carry,
//! `fe::actuator::ActuatorVolume`, sampled by default).
use fe::StaticSettings;
use fe::actuator::ActuatorVolume;
use fe::convergence::{Resolution, run_level};
use fe::myocardium::{CavityMode, LvMesh, presets};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let n = |i: usize, d: usize| a.get(i).map_or(d, |v| v.parse().expect("integer"));
    let mesh = LvMesh {
        circumferential: n(1, 24),
        longitudinal: n(2, 10),
        transmural: n(3, 3),
        apex: if std::env::var("APEX").as_deref() == Ok("square") {
            fe::mesh::ApexCap::Square
        } else {
            fe::mesh::ApexCap::Pole
        },
    };
    let s = 0.3116;
    let mut design = match a.first().map(String::as_str) {
        Some("endo_mid") => presets::seed1_endo_mid(mesh, s, CavityMode::NoLoad),
        _ => presets::seed1_optimized(mesh, s, CavityMode::NoLoad),
    };
    if let Some(act) = a.get(5) {
        design.activation = act.parse().expect("activation: a number");
    }
    design.actuator_volume = match a.get(6).map(String::as_str) {
        None | Some("sampled") => ActuatorVolume::Sampled,
        Some("nominal") => ActuatorVolume::Nominal,
        Some(v) => panic!("actuator volume {v}: sampled or nominal"),
    };
    let res = Resolution {
        mesh,
        subsamples: n(4, 3),
    };
    let r = match run_level(&design, res, 2.4e6, &StaticSettings::default()) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("level did not solve: {e}");
            std::process::exit(1);
        }
    };
    println!("{} {r}", a.first().map_or("optimized", String::as_str));
}

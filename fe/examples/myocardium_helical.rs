//! Helical-count trend of seed 1 (section 3.1): N 3DMcK helices on one
//! layer, no other actuators; prints dLVV, dLVP, sub-apical rotation and the
//! captured volume for each N (the measurement aid behind the helical-count
//! paragraph of cases/README.md and fe/tests/myocardium_trends.rs).
//! Usage: myocardium_helical NC NL NT M S RATIO DIAMETER_MM DEPTH S_LO ANGLE_DEG N...
//! (defaults: 24 10 3 3 0.3 1 3 0.5 0.3 60 3 6; RATIO = transverse / |axial|
//! free strain, S_LO = apical end of the helices as a fraction of the meridian)
use fe::StaticSettings;
use fe::actuator::CrossSection;
use fe::convergence::{Resolution, run_level};
use fe::myocardium::{CavityMode, LvMesh, presets};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let f = |i: usize, d: f64| a.get(i).map_or(d, |v| v.parse().expect("number"));
    let mesh = LvMesh {
        circumferential: f(0, 24.0) as usize,
        longitudinal: f(1, 10.0) as usize,
        transmural: f(2, 3.0) as usize,
        apex: fe::mesh::ApexCap::Pole,
    };
    let m = f(3, 3.0) as usize;
    let (s, ratio, d_mm, depth, s_lo, angle) = (
        f(4, 0.3),
        f(5, 1.0),
        f(6, 3.0),
        f(7, 0.5),
        f(8, 0.3),
        f(9, 60.0),
    );
    let counts: Vec<usize> = if a.len() > 10 {
        a[10..].iter().map(|v| v.parse().expect("count")).collect()
    } else {
        vec![3, 6]
    };
    for n in counts {
        let mut kind = presets::mckibben_3d(s);
        kind.free_strain.transverse_1 = ratio * s;
        kind.free_strain.transverse_2 = ratio * s;
        kind.cross_section = CrossSection::Circular {
            diameter_m: d_mm * 1e-3,
        };
        let mut fam = presets::family("mid", kind, angle, n);
        fam.placement.depth = depth;
        fam.placement.s_lo = s_lo;
        let design = presets::seed1(mesh, vec![fam], CavityMode::NoLoad);
        let r = run_level(
            &design,
            Resolution {
                mesh,
                subsamples: m,
            },
            2.4e6,
            &StaticSettings::default(),
        );
        match r {
            Ok(r) => println!(
                "s={s} ratio={ratio} d={d_mm}mm depth={depth:.3} s_lo={s_lo} angle={angle} N={n}: {r}"
            ),
            Err(e) => println!("N={n}: {e}"),
        }
    }
}

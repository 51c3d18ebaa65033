//! Quick exploration of seed-1 designs on a coarse mesh (not a test).
use fe::actuator::lv::LvPlacement;
use fe::actuator::{ActuatorType, CrossSection, FreeStrain};
use fe::myocardium::*;
use fe::{MaterialSpec, StaticSettings};

fn mck(d: f64, ax: f64, tr: f64) -> ActuatorType {
    ActuatorType {
        name: "3DMcK".into(),
        material: MaterialSpec::NeoHookeanFromYoungs {
            youngs_modulus_pa: 15.34e6,
            poisson_ratio: 0.3,
            density_kg_m3: 1100.0,
        },
        cross_section: CrossSection::Circular { diameter_m: d },
        free_strain: FreeStrain {
            axial: ax,
            transverse_1: tr,
            transverse_2: tr,
        },
    }
}
fn fam(name: &str, k: ActuatorType, depth: f64, ang: f64, n: usize) -> ActuatorFamily {
    ActuatorFamily {
        name: name.into(),
        kind: k,
        placement: LvPlacement {
            depth,
            helix_angle_rad: ang.to_radians(),
            count: n,
            s_lo: 0.3,
            s_hi: 0.95,
            phase_rad: 0.0,
        },
        scales: vec![],
    }
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let d: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(3e-3);
    let ax: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(-0.25);
    let tr: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(0.25);
    let nc: usize = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(24);
    let nl: usize = args.get(5).map(|s| s.parse().unwrap()).unwrap_or(10);
    let nt: usize = args.get(6).map(|s| s.parse().unwrap()).unwrap_or(3);
    let k = mck(d, ax, tr);
    let designs: Vec<(&str, Vec<ActuatorFamily>)> = vec![
        ("control mid3", vec![fam("mid", k.clone(), 0.5, 0.0, 3)]),
        (
            "endo+mid",
            vec![
                fam("endo", k.clone(), 1.0 / 6.0, 60.0, 3),
                fam("mid", k.clone(), 0.5, 0.0, 3),
            ],
        ),
        (
            "mid+epi",
            vec![
                fam("mid", k.clone(), 0.5, 0.0, 3),
                fam("epi", k.clone(), 5.0 / 6.0, -60.0, 3),
            ],
        ),
        (
            "simpl -60",
            vec![
                fam("endo", k.clone(), 1.0 / 6.0, -60.0, 3),
                fam("mid", k.clone(), 0.5, 0.0, 3),
            ],
        ),
    ];
    for (name, fams) in designs {
        for cav in [
            CavityMode::NoLoad,
            CavityMode::Blocked {
                bulk_modulus_pa: 2.4e6,
            },
        ] {
            let m = Myocardium {
                shape: LvShape {
                    outer_radius_m: 42e-3,
                    base_to_apex_m: 71e-3,
                    wall_thickness_m: 13.4e-3,
                },
                mesh: LvMesh {
                    circumferential: nc,
                    longitudinal: nl,
                    transmural: nt,
                    apex: fe::mesh::ApexCap::Pole,
                },
                matrix: MaterialSpec::NeoHookeanAbaqus {
                    c10_pa: 11333.3,
                    d1_per_pa: 1.96e-6,
                    density_kg_m3: 1070.0,
                },
                families: fams.clone(),
                restraint: None,
                support: Support::FixedBase,
                cavity: cav,
                marker_planes: vec![("subapical".into(), 0.25 * 71e-3)],
                marker_phase_rad: std::f64::consts::FRAC_PI_4,
                activation: 1.0,
                subsamples: 3,
                actuator_volume: fe::actuator::ActuatorVolume::Sampled,
                self_contact: Some(Default::default()),
            };
            let t = std::time::Instant::now();
            match m.run(&StaticSettings::default()) {
                Ok((b, r)) => {
                    let cap: f64 = b.embed.captured_volume_m3.iter().sum::<f64>()
                        / b.embed.nominal_volume_m3.iter().sum::<f64>();
                    println!(
                        "{name:12} {:?}: dLVV {:6.2} %  dLVP {:7.2} mmHg  rot {:6.2} +- {:5.2} deg  capt {:.3}  {:.1}s",
                        matches!(cav, CavityMode::NoLoad),
                        r.dlvv_percent,
                        r.dlvp_mmhg,
                        r.rotations[0].mean_deg,
                        r.rotations[0].sd_deg,
                        cap,
                        t.elapsed().as_secs_f64()
                    );
                }
                Err(e) => println!("{name}: {e}"),
            }
        }
    }
}

//! Actuator, cavity and marker checks against exact answers.

use fe::actuator::lv::{LvPlacement, lv_position};
use fe::actuator::{
    Actuator, ActuatorType, ActuatorVolume, CrossSection, FreeStrain, embed_actuators,
};
use fe::cavity::{self, PA_PER_MMHG};
use fe::myocardium::*;
use fe::{BoxSpec, Constraint, MaterialSpec, Model, Part, StaticSettings, solve_static};

fn mckibben(axial: f64, t1: f64, t2: f64) -> ActuatorType {
    ActuatorType {
        name: "3DMcK".into(),
        material: MaterialSpec::NeoHookeanFromYoungs {
            youngs_modulus_pa: 15.34e6,
            poisson_ratio: 0.3,
            density_kg_m3: 1000.0,
        },
        cross_section: CrossSection::Circular { diameter_m: 3e-3 },
        free_strain: FreeStrain {
            axial,
            transverse_1: t1,
            transverse_2: t2,
        },
    }
}

/// A free actuator (the whole mesh is actuator, held only against rigid
/// motion) ends exactly at its free strains with zero stress, at large strain
/// and with unequal transverse strains.
#[test]
fn free_actuator_reaches_its_free_strains_with_zero_stress() {
    let (lx, ly, lz) = (20e-3, 6e-3, 4e-3);
    let mut mesh = BoxSpec::new([lx, ly, lz], [6, 3, 2]).build().unwrap();
    let find = |m: &fe::Mesh, p: [f64; 3]| {
        m.nodes
            .iter()
            .position(|q| (0..3).all(|i| (q[i] - p[i]).abs() < 1e-12))
            .unwrap()
    };
    let (n0, n1, n2) = (
        find(&mesh, [0.0; 3]),
        find(&mesh, [lx, 0.0, 0.0]),
        find(&mesh, [0.0, ly, 0.0]),
    );
    mesh.node_sets.insert("n0".into(), vec![n0]);
    mesh.node_sets.insert("n1".into(), vec![n1]);
    mesh.node_sets.insert("n2".into(), vec![n2]);
    let kind = ActuatorType {
        cross_section: CrossSection::Flat {
            width_m: 4.0 * ly,
            thickness_m: 4.0 * lz,
        },
        ..mckibben(-0.25, 0.15, 0.40)
    };
    let mut model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: kind.material,
        }],
        vec![],
        vec![
            Constraint::fixed("n0"),
            Constraint {
                node_set: "n1".into(),
                components: [false, true, true],
                displacement_m: [0.0; 3],
            },
            Constraint {
                node_set: "n2".into(),
                components: [false, false, true],
                displacement_m: [0.0; 3],
            },
        ],
    )
    .unwrap();
    // centreline along x through the box, beyond both ends; wall normal z
    let act = Actuator {
        name: "free".into(),
        kind,
        centreline: vec![[-lx, 0.5 * ly, 0.5 * lz], [2.0 * lx, 0.5 * ly, 0.5 * lz]],
        closed: false,
        wall_normal: vec![[0.0, 0.0, 1.0]; 2],
        scale: 1.0,
    };
    // the cross-section covers the box, so every point is full and the
    // nominal-volume scaling (c >= 1, capped at 1) must leave it so
    for volume in [ActuatorVolume::Sampled, ActuatorVolume::Nominal] {
        let rep = embed_actuators(&mut model, std::slice::from_ref(&act), 1.0, 2, volume).unwrap();
        assert_eq!(rep.points[0], 8 * 36, "every Gauss point is actuator");
        let sol = solve_static(&model, &StaticSettings::default()).unwrap();
        let lam = [0.75, 1.15, 1.40];
        let mut err = 0.0f64;
        for (x, x0) in sol.position.iter().zip(&model.mesh.nodes) {
            for i in 0..3 {
                err = err.max((x[i] - lam[i] * x0[i]).abs());
            }
        }
        let smax = sol
            .cauchy_stress
            .iter()
            .flatten()
            .fold(0.0f64, |a, s| a.max(s.abs()));
        println!(
            "free actuator ({volume:?}): max position error {err:.3e} m, max |stress| {smax:.3e} Pa"
        );
        assert!(err < 1e-12, "position error {err}");
        // stress scale E * strain = 15 MPa * 0.4 = 6 MPa; zero to round-off
        assert!(smax < 1e-3, "residual stress {smax} Pa");
    }
}

fn seed1_shape() -> LvShape {
    LvShape {
        outer_radius_m: 42e-3,
        base_to_apex_m: 71e-3,
        wall_thickness_m: 13.4e-3,
    }
}

fn ecoflex() -> MaterialSpec {
    MaterialSpec::NeoHookeanAbaqus {
        c10_pa: 11333.3,
        d1_per_pa: 1.96e-6,
        density_kg_m3: 1070.0,
    }
}

fn design(mesh: LvMesh, families: Vec<ActuatorFamily>, cavity: CavityMode) -> Myocardium {
    Myocardium {
        shape: seed1_shape(),
        mesh,
        matrix: ecoflex(),
        families,
        restraint: None,
        support: Support::FixedBase,
        cavity,
        marker_planes: vec![("subapical".into(), 0.25 * 71e-3)],
        marker_phase_rad: std::f64::consts::FRAC_PI_4,
        activation: 1.0,
        subsamples: 3,
        actuator_volume: fe::actuator::ActuatorVolume::Sampled,
        self_contact: Some(Default::default()),
    }
}

/// Cavity of the undeformed LV vs the half prolate ellipsoid (2/3) pi a^2 b.
#[test]
fn cavity_volume_matches_truncated_ellipsoid() {
    for apex in [fe::mesh::ApexCap::Pole, fe::mesh::ApexCap::Square] {
        let d = design(
            LvMesh {
                circumferential: 64,
                longitudinal: 32,
                transmural: 1,
                apex,
            },
            vec![],
            CavityMode::NoLoad,
        );
        let b = d.build().unwrap();
        let (a, c) = (42e-3 - 13.4e-3, 71e-3 - 13.4e-3);
        let exact = 2.0 / 3.0 * std::f64::consts::PI * a * a * c;
        let rel = (b.cavity_volume0_m3 - exact) / exact;
        println!(
            "{apex:?}: cavity volume {:.4} mL vs {:.4} mL analytic: {:.3} %",
            b.cavity_volume0_m3 * 1e6,
            exact * 1e6,
            100.0 * rel
        );
        assert!(rel.abs() < 0.005, "{apex:?}: {rel}");
    }
}

/// The square apex cap changes only the elements around the axis: on the
/// CI mesh the optimized design's passive inflation at 200 mmHg and its
/// actuated no-load state match the pole cap's to 1 % (measured 0.13 % and
/// 0.02 %; the cap is a tenth of the meridian, where the two discretize the
/// same wall differently).
#[test]
fn square_apex_cap_matches_the_pole_away_from_it() {
    let run = |apex, activation: f64, cavity| {
        let mesh = LvMesh { apex, ..COARSE };
        let mut d = presets::seed1_optimized(mesh, 0.3116, cavity);
        d.activation = activation;
        d.build()
            .unwrap()
            .solve(&StaticSettings::default())
            .unwrap()
    };
    let inflated = CavityMode::Prescribed {
        pressure_pa: 200.0 * PA_PER_MMHG,
    };
    for (activation, cavity) in [(0.0, inflated), (1.0, CavityMode::NoLoad)] {
        let pole = run(fe::mesh::ApexCap::Pole, activation, cavity);
        let square = run(fe::mesh::ApexCap::Square, activation, cavity);
        let rel = (square.dlvv_percent - pole.dlvv_percent) / pole.dlvv_percent;
        println!(
            "activation {activation}: dLVV pole {:.3} %, square {:.3} %",
            pole.dlvv_percent, square.dlvv_percent
        );
        assert!(rel.abs() < 0.01, "{rel}");
        let (rp, rs) = (&pole.rotations[0], &square.rotations[0]);
        assert!(
            (rp.mean_deg - rs.mean_deg).abs() < 0.1 * rp.sd_deg.max(0.1),
            "{rp:?} {rs:?}"
        );
    }
}

fn circumferential_family(count: usize) -> ActuatorFamily {
    ActuatorFamily {
        name: "mid".into(),
        kind: mckibben(-0.25, 0.3, 0.3),
        placement: LvPlacement {
            depth: 0.5,
            helix_angle_rad: 0.0,
            count,
            s_lo: 0.3,
            s_hi: 0.95,
            phase_rad: 0.0,
        },
        scales: vec![],
    }
}

const COARSE: LvMesh = LvMesh {
    circumferential: 24,
    longitudinal: 10,
    transmural: 3,
    apex: fe::mesh::ApexCap::Pole,
};

/// Blocked mode: the solved pressure is p = -K dV / V0 of the solved volume,
/// and the same pressure prescribed gives back the same volume (the blocked
/// residual and the prescribed-pressure load are the same physics).
#[test]
fn blocked_cavity_pressure_is_bulk_modulus_times_volume_strain() {
    let k = 2.4e6;
    let d = design(
        COARSE,
        vec![circumferential_family(3)],
        CavityMode::Blocked { bulk_modulus_pa: k },
    );
    let (built, r) = d.run(&StaticSettings::default()).unwrap();
    let dv = r.cavity_volume_m3 - r.cavity_volume0_m3;
    let p_expected = -k * dv / r.cavity_volume0_m3;
    println!(
        "blocked: dV/V0 = {:.4e}, p = {:.3} mmHg, newton {} in {} steps",
        dv / r.cavity_volume0_m3,
        r.dlvp_mmhg,
        r.solution.stats.newton_iterations,
        r.solution.stats.load_steps
    );
    assert!(r.dlvp_mmhg > 1.0, "actuation raises the blocked pressure");
    assert!((r.dlvp_mmhg * PA_PER_MMHG - p_expected).abs() < 1e-9 * p_expected.abs());
    assert!(built.model.blocked_cavity().is_some());
    // same pressure prescribed (at full ramp) gives the same volume
    let p = r.dlvp_mmhg * PA_PER_MMHG;
    let d2 = Myocardium {
        cavity: CavityMode::Prescribed { pressure_pa: p },
        ..d
    };
    let (_, r2) = d2.run(&StaticSettings::default()).unwrap();
    let rel = (r2.cavity_volume_m3 - r.cavity_volume_m3).abs() / r.cavity_volume0_m3;
    println!(
        "prescribed at {:.3} mmHg: volume differs by {rel:.3e} of V0",
        r2.dlvp_mmhg
    );
    assert!(rel < 1e-6, "{rel}");
    // a no-load run of the same design ejects; blocked it barely moves
    let d3 = Myocardium {
        cavity: CavityMode::NoLoad,
        ..d2
    };
    let (_, r3) = d3.run(&StaticSettings::default()).unwrap();
    println!(
        "no-load dLVV {:.3} %, blocked {:.4} %",
        r3.dlvv_percent, r.dlvv_percent
    );
    assert!(r3.dlvv_percent > 20.0 * r.dlvv_percent.abs());
}

/// A rigid rotation of the mesh about the long axis is read exactly, with
/// the seeds' sign (counter-clockwise seen from the apex is positive).
#[test]
fn markers_read_rigid_rotation_exactly() {
    let d = Myocardium {
        marker_planes: vec![
            ("apical".into(), 0.2 * 71e-3),
            ("mid".into(), 0.5 * 71e-3),
            ("basal".into(), 0.85 * 71e-3),
        ],
        ..design(COARSE, vec![], CavityMode::NoLoad)
    };
    let b = d.build().unwrap();
    let mesh = &b.model.mesh;
    for theta_deg in [7.78f64, -34.1, 150.0] {
        let t = theta_deg.to_radians();
        // +theta about +z is clockwise seen from the apex (from -z)
        let x: Vec<[f64; 3]> = mesh
            .nodes
            .iter()
            .map(|p| {
                [
                    t.cos() * p[0] - t.sin() * p[1],
                    t.sin() * p[0] + t.cos() * p[1],
                    p[2],
                ]
            })
            .collect();
        for pr in b.markers.plane_rotations(mesh, &x) {
            assert_eq!(pr.per_marker_deg.len(), 4);
            for r in &pr.per_marker_deg {
                assert!(
                    (r + theta_deg).abs() < 1e-9,
                    "{} {r} vs {}",
                    pr.plane,
                    -theta_deg
                );
            }
            assert!(pr.sd_deg < 1e-9);
        }
    }
    // the marker heights are on their planes (to the facet interpolation)
    let rot = b.markers.plane_rotations(mesh, &mesh.nodes);
    for (pr, f) in rot.iter().zip([0.2, 0.5, 0.85]) {
        let target = -71e-3 + f * 71e-3;
        assert!(
            (pr.height_m - target).abs() < 5e-4,
            "{} at {} vs {target}",
            pr.plane,
            pr.height_m
        );
    }
    // CSV: header with units, one row per state
    let mut buf = Vec::new();
    b.markers
        .write_csv(
            mesh,
            &[(0.0, 0.0, &mesh.nodes[..]), (0.3, 1.0, &mesh.nodes[..])],
            &mut buf,
        )
        .unwrap();
    let s = String::from_utf8(buf).unwrap();
    let head = s.lines().next().unwrap();
    assert!(head.starts_with(
        "time_s,activation,apical_1_x_m,apical_1_y_m,apical_1_z_m,apical_1_rotation_deg"
    ));
    assert_eq!(s.lines().count(), 3);
    assert_eq!(head.split(',').count(), 2 + 12 * 4);
}

/// The helix runs at its angle: along the centreline, the angle between the
/// tangent and the basal plane's circumferential direction is alpha.
#[test]
fn helical_centreline_has_its_helix_angle() {
    let d = design(COARSE, vec![], CavityMode::NoLoad);
    let wall = d.wall_spec().unwrap();
    let place = LvPlacement {
        depth: 0.25,
        helix_angle_rad: (-60.0f64).to_radians(),
        count: 3,
        s_lo: 0.3,
        s_hi: 0.95,
        phase_rad: 0.0,
    };
    let acts =
        fe::actuator::lv::lv_actuators(&wall, "endo", &mckibben(-0.2, 0.2, 0.2), &place, 400)
            .unwrap();
    assert_eq!(acts.len(), 3);
    let a = &acts[0];
    for i in (10..390).step_by(40) {
        let (p, q) = (a.centreline[i], a.centreline[i + 1]);
        let tng: Vec<f64> = (0..3).map(|k| q[k] - p[k]).collect();
        let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let r = m[0].hypot(m[1]);
        // circumferential unit vector (+v) at the midpoint
        let ec = [-m[1] / r, m[0] / r, 0.0];
        let n = tng.iter().map(|v| v * v).sum::<f64>().sqrt();
        let cosang = (tng[0] * ec[0] + tng[1] * ec[1]) / n;
        // descending from base to apex at -60 deg: moving in -s, +v... tangent
        // of the curve is +/-(cos a e_c + sin a e_l); angle to e_c is 60 deg
        let ang = cosang.abs().acos().to_degrees();
        assert!((ang - 60.0).abs() < 0.5, "angle {ang} at vertex {i}");
    }
    // the phase of actuator k at the base is 2 pi k / 3
    let b0 = lv_position(&wall, 0.25, 0.95, 2.0 * std::f64::consts::PI / 3.0);
    let c = acts[1].centreline[0];
    assert!((0..3).all(|i| (b0[i] - c[i]).abs() < 1e-12));
}

/// Volume formula of the cavity is exact for a uniformly scaled mesh.
#[test]
fn cavity_volume_scales_with_the_cube() {
    let d = design(COARSE, vec![], CavityMode::NoLoad);
    let b = d.build().unwrap();
    let faces = b.model.mesh.surface_set("endo").unwrap();
    let x: Vec<[f64; 3]> = b
        .model
        .mesh
        .nodes
        .iter()
        .map(|p| [1.1 * p[0], 1.1 * p[1], 1.1 * p[2]])
        .collect();
    let v = cavity::volume(faces, &x, 0.0);
    assert!((v / b.cavity_volume0_m3 - 1.331).abs() < 1e-12);
}

/// Without the endocardium's self-contact the values table would only be
/// physical where the endocardium does not pass through itself: the shipped
/// optimized and endo + mid designs on the case mesh and the optimized
/// design on the coarser CI mesh (whose folds near the apex are the
/// sharpest, 162 deg between neighbouring facets) keep it open with the
/// contact switched off, so their values do not hinge on it; with it (the
/// default) they keep it open too. The undeformed LV has none. (That the
/// check finds a real overlap is tested in `fe::penetration` and
/// `tests/self_contact.rs`.)
#[test]
fn the_shipped_designs_keep_the_endocardium_from_passing_through_itself() {
    use fe::myocardium::presets::{self, CASE_MESH, CI_MESH};
    use fe::penetration::surface_self_penetration;
    let s = 0.3116;
    let opt = presets::seed1_optimized(CASE_MESH, s, CavityMode::NoLoad);
    let built = opt.build().unwrap();
    let endo = built.model.mesh.surface_set("endo").unwrap();
    assert_eq!(
        surface_self_penetration(endo, &built.model.mesh.nodes).pairs,
        0
    );
    for d in [
        Myocardium {
            mesh: CI_MESH,
            ..opt.clone()
        },
        opt,
        presets::seed1_endo_mid(CASE_MESH, s, CavityMode::NoLoad),
    ] {
        for contact in [None, Some(Default::default())] {
            let d = Myocardium {
                self_contact: contact,
                ..d.clone()
            };
            let (_, r) = d.run(&StaticSettings::default()).unwrap();
            println!(
                "contact {}: dLVV {:.2} %, {} nodes in contact, {:?}",
                contact.is_some(),
                r.dlvv_percent,
                r.solution.stats.contact_active_pairs,
                r.endocardial_penetration
            );
            assert_eq!(
                r.endocardial_penetration.pairs, 0,
                "{:?}",
                r.endocardial_penetration
            );
        }
    }
}

/// A fold that closes: seed 1's endo + mid design on the CI mesh with a
/// larger free strain (s = 0.38 instead of the cases' 0.3116) folds its
/// endocardium shut near z = -46 mm (base at 0, epicardial apex at -71 mm). Without the
/// self-contact one flank passes through the other (6 node-facet pairs,
/// about 2 mm deep, measured); with it (the default) the flanks touch and
/// stay apart, and the solve still ends at a verified equilibrium.
#[test]
fn self_contact_holds_the_endocardium_where_a_fold_closes() {
    use fe::myocardium::presets::{self, CI_MESH};
    let d = presets::seed1_endo_mid(CI_MESH, 0.38, CavityMode::NoLoad);
    let without = Myocardium {
        self_contact: None,
        ..d.clone()
    };
    let (_, open) = without.run(&StaticSettings::default()).unwrap();
    println!(
        "no contact: dLVV {:.3} %, {:?}",
        open.dlvv_percent, open.endocardial_penetration
    );
    assert!(open.endocardial_penetration.pairs > 0);
    assert!(open.endocardial_penetration.max_depth_m > 1e-3);
    let (_, held) = d.run(&StaticSettings::default()).unwrap();
    let st = &held.solution.stats;
    println!(
        "contact: dLVV {:.3} %, {} nodes in contact, overlap {:.4} mm, {:?}",
        held.dlvv_percent,
        st.contact_active_pairs,
        1e3 * st.contact_max_overlap_m,
        held.endocardial_penetration
    );
    assert!(st.contact_active_pairs > 0);
    assert_eq!(held.endocardial_penetration.pairs, 0);
}

/// `ActuatorVolume::Nominal` makes each actuator's Gauss points carry its
/// nominal volume L A: on the CI mesh the sampled volume of seed 1's endo +
/// mid actuators is off by several % (0.928 of nominal in all, measured), the
/// scaled one matches per actuator to the bisection's round-off, no fraction
/// exceeds 1, and the same points are claimed.
#[test]
fn nominal_actuator_volume_carries_each_actuators_nominal_volume() {
    let mesh = LvMesh {
        circumferential: 24,
        longitudinal: 10,
        transmural: 3,
        apex: fe::mesh::ApexCap::Pole,
    };
    let mut d = presets::seed1_endo_mid(mesh, 0.3116, CavityMode::NoLoad);
    let sampled = d.build().unwrap();
    d.actuator_volume = ActuatorVolume::Nominal;
    let nominal = d.build().unwrap();
    let (rs, rn) = (&sampled.embed, &nominal.embed);
    assert_eq!(rs.points, rn.points, "the same points hold actuator");
    assert_eq!(rs.sampled_volume_m3, rn.sampled_volume_m3);
    let total = |v: &[f64]| v.iter().sum::<f64>();
    let sampled_fraction = total(&rs.captured_volume_m3) / total(&rs.nominal_volume_m3);
    println!("sampled / nominal volume {sampled_fraction:.4}");
    assert!(
        (sampled_fraction - 1.0).abs() > 0.01,
        "the CI mesh's sampling error is several %: {sampled_fraction}"
    );
    for (ia, (&c, &v)) in rn
        .captured_volume_m3
        .iter()
        .zip(&rn.nominal_volume_m3)
        .enumerate()
    {
        assert!(
            ((c - v) / v).abs() < 1e-9,
            "actuator {ia}: carries {c:e} m^3 of {v:e}"
        );
    }
    let m = &nominal.model;
    let max_fraction = (0..m.mesh.elements.len())
        .filter_map(|e| m.active_at(e, 1.0))
        .flatten()
        .fold(0.0f64, |a, p| a.max(p.fraction));
    assert!(max_fraction <= 1.0, "fraction {max_fraction}");
}

/// The blocked pressure's maximum over the load ramp: seed 1's optimized
/// design passes one on the CI mesh (measured: about 315 mmHg at half the
/// activation, 207 mmHg at full activation, where the passive apex has
/// given way), and the ramp's recorded pressure at the peak is the
/// pressure of a separate solve to that activation. Endo + mid rises to
/// the end: its peak is its final pressure.
#[test]
fn blocked_pressure_history_finds_the_limit_point() {
    let blocked = CavityMode::Blocked {
        bulk_modulus_pa: 2.4e6,
    };
    let solve = |mut d: Myocardium, activation: f64| {
        d.activation = activation;
        d.build()
            .unwrap()
            .solve(&StaticSettings::default())
            .unwrap()
    };
    let full = solve(presets::seed1_optimized(COARSE, 0.3116, blocked), 1.0);
    let (lambda, peak) = full.blocked_pressure_peak().expect("a blocked ramp");
    println!(
        "optimized: peak {peak:.2} mmHg at {lambda:.4}, final {:.2} mmHg",
        full.dlvp_mmhg
    );
    assert!(peak > 1.2 * full.dlvp_mmhg, "{peak} vs {}", full.dlvp_mmhg);
    assert!((0.3..0.8).contains(&lambda), "{lambda}");
    let at_peak = solve(presets::seed1_optimized(COARSE, 0.3116, blocked), lambda);
    println!(
        "separate solve to {lambda:.4}: {:.2} mmHg",
        at_peak.dlvp_mmhg
    );
    assert!(
        (at_peak.dlvp_mmhg - peak).abs() < 1e-3 * peak,
        "{}",
        at_peak.dlvp_mmhg
    );
    let endo_mid = solve(presets::seed1_endo_mid(COARSE, 0.3116, blocked), 1.0);
    let (l2, p2) = endo_mid.blocked_pressure_peak().unwrap();
    assert_eq!(l2, 1.0);
    assert!(
        (p2 - endo_mid.dlvp_mmhg).abs() < 1e-9 * p2,
        "{p2} {}",
        endo_mid.dlvp_mmhg
    );
    // no blocked cavity, no history
    let free = solve(
        presets::seed1_endo_mid(COARSE, 0.3116, CavityMode::NoLoad),
        1.0,
    );
    assert!(free.blocked_pressure_peak().is_none());
}

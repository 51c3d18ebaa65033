//! Analytic verification: patch test, homogeneous neo-Hookean stretches,
//! thick sphere inflation.

use fe::verification::*;

#[test]
fn patch_test_large_deformation_distorted_mesh() {
    let r = patch_test().unwrap();
    println!("{r:?}");
    assert!(r.max_position_error_m < 1e-12, "{r:?}");
    assert!(r.max_stress_error_rel < 1e-10, "{r:?}");
}

#[test]
fn neo_hookean_uniaxial_tension_and_compression() {
    for l in [2.0, 0.7] {
        let r = neo_hookean_stretch(l, false).unwrap();
        println!("{r:?}");
        assert!(
            ((r.stress_fe_pa - r.stress_analytic_pa) / r.stress_analytic_pa).abs() < 1e-9,
            "{r:?}"
        );
        assert!(
            (r.free_stretch_fe - r.free_stretch_analytic).abs() < 1e-10,
            "{r:?}"
        );
    }
}

#[test]
fn neo_hookean_equibiaxial() {
    for l in [1.5, 0.85] {
        let r = neo_hookean_stretch(l, true).unwrap();
        println!("{r:?}");
        assert!(
            ((r.stress_fe_pa - r.stress_analytic_pa) / r.stress_analytic_pa).abs() < 1e-9,
            "{r:?}"
        );
        assert!(
            (r.free_stretch_fe - r.free_stretch_analytic).abs() < 1e-10,
            "{r:?}"
        );
    }
}

#[test]
fn thick_sphere_inflation_within_one_percent() {
    let r = sphere_inflation([24, 12, 4], 1.3, 1000.0).unwrap();
    println!("{r:?}");
    let perr = (r.pressure_analytic_at_fe_radius_pa - r.pressure_pa).abs() / r.pressure_pa;
    assert!(perr < 0.01, "pressure error {perr}: {r:?}");
}

#[test]
fn free_active_strain_is_stress_free_and_exact() {
    // a McKibben-like free strain (fibre contraction, transverse expansion)
    // on a distorted block held only on three symmetry planes: the block must
    // take the active shape exactly, with zero stress
    use fe::*;
    let mut spec = BoxSpec::new([1e-2, 1e-2, 1e-2], [3, 3, 3]);
    spec.distortion = 0.2;
    let mesh = spec.build().unwrap();
    let cons = vec![
        Constraint {
            node_set: "x_min".into(),
            components: [true, false, false],
            displacement_m: [0.0; 3],
        },
        Constraint {
            node_set: "y_min".into(),
            components: [false, true, false],
            displacement_m: [0.0; 3],
        },
        Constraint {
            node_set: "z_min".into(),
            components: [false, false, true],
            displacement_m: [0.0; 3],
        },
    ];
    let mut model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![],
        cons,
    )
    .unwrap();
    let fa = [[0.8, 0.0, 0.0], [0.0, 1.1, 0.0], [0.0, 0.0, 1.15]];
    for e in 0..model.mesh.elements.len() {
        model.set_active_strain(e, [fa; 8]).unwrap();
    }
    let sol = solve_static(
        &model,
        &StaticSettings {
            residual_tolerance: 1e-12,
            ..Default::default()
        },
    )
    .unwrap();
    let mut err = 0.0f64;
    for (n, p) in model.mesh.nodes.iter().enumerate() {
        for i in 0..3 {
            err = err.max((sol.position[n][i] - fa[i][i] * p[i]).abs());
        }
    }
    let smax = sol
        .cauchy_stress
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    println!("position error {err:.3e} m, max |stress| {smax:.3e} Pa");
    assert!(err < 1e-13, "{err}");
    assert!(smax < 1e-6, "{smax}");
    let bad = [[[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]; 8];
    assert!(matches!(
        model.set_active_strain(0, bad),
        Err(FeError::InvalidParameter {
            name: "det(active_strain)",
            ..
        })
    ));
}

#[test]
fn dogbone_pull_matches_uniaxial_neo_hookean_in_the_gauge() {
    // 12 mm end displacement: about 19 % strain in the gauge section
    let r = dogbone_uniaxial([46, 4, 1], 12e-3).unwrap();
    println!("{r:?}");
    assert!(r.gauge_stretch > 1.15, "{r:?}");
    let rel = (r.force_fe_n - r.force_analytic_n) / r.force_analytic_n;
    // end effects of the fillets decay over about a width (St Venant): the
    // middle half of the gauge is 1.4 widths from them
    assert!(rel.abs() < 1e-3, "relative force error {rel}: {r:?}");
}

#[test]
fn capped_tube_matches_lame_away_from_the_caps() {
    let r = capped_tube_inflation([24, 12, 2], 100.0).unwrap();
    println!("{r:?}");
    let e_in = (r.inner_fe_m - r.inner_lame_m) / r.inner_lame_m;
    let e_out = (r.outer_fe_m - r.outer_lame_m) / r.outer_lame_m;
    // polygonal circumference (24 sides) and 2 cells through the wall
    assert!(
        e_in.abs() < 0.02 && e_out.abs() < 0.02,
        "{e_in} {e_out}: {r:?}"
    );
    // the closed-end axial strain A (1 - 2 nu) / E is a small difference for
    // this nearly incompressible law (4.7e-5 against 5.5e-3 hoop strain), of
    // the order of the neglected second-order strains: compared on the hoop
    // scale (an open end would be off by 2.1e-3)
    let hoop = r.inner_lame_m / 10e-3;
    let d_ax = r.axial_strain_fe - r.axial_strain_lame;
    assert!(d_ax.abs() < 0.05 * hoop, "{d_ax} vs hoop {hoop}: {r:?}");
}

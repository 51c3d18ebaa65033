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

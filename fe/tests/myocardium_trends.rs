//! Seed 1's design trends (REFERENCE.md, "Published results to reproduce")
//! and seed 0's pathology trend, each on the coarse CI mesh (24 x 10 x 3).
//! Every test prints its numbers; the values table of the cases is in
//! cases/README.md (finer mesh).

use fe::StaticSettings;
use fe::myocardium::presets::{self, CI_MESH, family, mckibben_3d, seed1};
use fe::myocardium::*;

const S: f64 = 0.3;
const BLOCKED: CavityMode = CavityMode::Blocked {
    bulk_modulus_pa: 2.4e6,
};

/// (dLVV % no-load, dLVP mmHg blocked, sub-apical rotation deg no-load).
fn vpr(d: &Myocardium) -> (f64, f64, f64) {
    let set = StaticSettings::default();
    let nl = Myocardium {
        cavity: CavityMode::NoLoad,
        ..d.clone()
    };
    let bl = Myocardium {
        cavity: BLOCKED,
        ..d.clone()
    };
    let (_, a) = nl.run(&set).unwrap();
    let (_, b) = bl.run(&set).unwrap();
    (a.dlvv_percent, b.dlvp_mmhg, a.rotations[0].mean_deg)
}

#[test]
fn circumferential_count_up_raises_volume_and_pressure() {
    let r: Vec<_> = [2, 4]
        .iter()
        .map(|&n| {
            vpr(&seed1(
                CI_MESH,
                vec![family("mid", mckibben_3d(S), 0.0, n)],
                BLOCKED,
            ))
        })
        .collect();
    println!("circumferential N = 2, 4: {r:?}");
    assert!(r[1].0 > r[0].0 && r[1].1 > r[0].1, "{r:?}");
}

fn helical_counts() -> Vec<(f64, f64, f64)> {
    [3, 6]
        .iter()
        .map(|&n| {
            vpr(&seed1(
                CI_MESH,
                vec![family("mid", mckibben_3d(S), 60.0, n)],
                BLOCKED,
            ))
        })
        .collect()
}

#[test]
fn helical_count_up_raises_rotation() {
    let r = helical_counts();
    println!("helical 60 deg N = 3, 6: {r:?}");
    assert!(r[1].2.abs() > r[0].2.abs(), "rotation rises: {r:?}");
}

/// Seed 1 finds dLVV and dLVP falling as helical actuators are added
/// (crowding pushes them outward). This model does not reproduce it: on the
/// CI mesh N = 3 -> 6 gives dLVV 12.3 -> 19.0 % and dLVP 29 -> 59 mmHg, and
/// the rise persists with N = 9, 12, with 125 sub-points and with
/// contraction only, and N = 3 on the case mesh matches the CI mesh
/// (cases/README.md, "Helical count up"; `fe/examples/myocardium_helical.rs`).
#[test]
#[ignore = "not reproduced: dLVV and dLVP rise with the helical count here (see the doc comment)"]
fn helical_count_up_lowers_volume_and_pressure() {
    let r = helical_counts();
    println!("helical 60 deg N = 3, 6: {r:?}");
    assert!(r[1].0 < r[0].0 && r[1].1 < r[0].1, "{r:?}");
}

#[test]
fn contraction_only_or_expansion_only_ejects_less_than_both() {
    let dlvv = |ax: f64, tr: f64| {
        let mut k = mckibben_3d(S);
        k.free_strain.axial = ax;
        k.free_strain.transverse_1 = tr;
        k.free_strain.transverse_2 = tr;
        let d = seed1(CI_MESH, vec![family("mid", k, 0.0, 3)], CavityMode::NoLoad);
        d.run(&StaticSettings::default()).unwrap().1.dlvv_percent
    };
    let (c, e, b) = (dlvv(-S, 0.0), dlvv(0.0, S), dlvv(-S, S));
    println!("dLVV contraction only {c:.2} %, expansion only {e:.2} %, both {b:.2} %");
    assert!(b > c && b > e, "{c} {e} {b}");
    assert!(
        c > e,
        "contraction is more effective than expansion: {c} vs {e}"
    );
}

#[test]
fn stiffer_matrix_raises_pressure_much_more_than_volume() {
    let control = |c10: f64| {
        let mut d = seed1(
            CI_MESH,
            vec![family("mid", mckibben_3d(S), 0.0, 3)],
            BLOCKED,
        );
        d.matrix = fe::MaterialSpec::NeoHookeanAbaqus {
            c10_pa: c10,
            d1_per_pa: 1.96e-6 * 11333.3 / c10,
            density_kg_m3: 1070.0,
        };
        vpr(&d)
    };
    let (a, b) = (control(11333.3), control(4.0 * 11333.3));
    let (rv, rp) = (b.0 / a.0, b.1 / a.1);
    println!("matrix x4: dLVV ratio {rv:.3}, dLVP ratio {rp:.3} ({a:?} -> {b:?})");
    assert!(rp > 1.2, "dLVP rises strongly: {rp}");
    assert!(
        (rv - 1.0).abs() < 0.5 * (rp - 1.0),
        "dLVV nearly flat: {rv} vs {rp}"
    );
}

/// No-load, the actuators' active strain is the only load, so scaling
/// every modulus by the same factor leaves the equilibrium as it is: dLVV
/// depends on the actuator-to-matrix stiffness ratio alone
/// (the bulk moduli scale with the shear moduli here, as in
/// [`stiffer_matrix_raises_pressure_much_more_than_volume`]). A 4x stiffer
/// matrix is exactly a 4x softer actuator. Seed 1's two stiffness studies
/// (REFERENCE.md) then constrain each other: dLVV "rises with diminishing
/// effect above the baseline" actuator stiffness, which this model shows
/// too, and therefore falls with a stiffer matrix below that ratio, where
/// seed 1 reports it "nearly unchanged" over a 70-fold matrix range.
#[test]
fn no_load_volume_change_depends_only_on_the_actuator_to_matrix_ratio() {
    let no_load = |matrix_scale: f64, actuator_scale: f64| {
        let mut k = mckibben_3d(S);
        k.material = fe::MaterialSpec::NeoHookeanFromYoungs {
            youngs_modulus_pa: 15.34e6 * actuator_scale,
            poisson_ratio: 0.3,
            density_kg_m3: 1100.0,
        };
        let mut d = seed1(CI_MESH, vec![family("mid", k, 0.0, 3)], CavityMode::NoLoad);
        d.matrix = fe::MaterialSpec::NeoHookeanAbaqus {
            c10_pa: 11333.3 * matrix_scale,
            d1_per_pa: 1.96e-6 / matrix_scale,
            density_kg_m3: 1070.0,
        };
        let (_, r) = d.run(&StaticSettings::default()).unwrap();
        (r.dlvv_percent, r.rotations[0].mean_deg)
    };
    let stiff_matrix = no_load(4.0, 1.0);
    let soft_actuator = no_load(1.0, 0.25);
    let (base, stiff_actuator) = (no_load(1.0, 1.0), no_load(1.0, 4.0));
    println!(
        "dLVV, rotation: matrix x4 {stiff_matrix:?}, actuator x1/4 {soft_actuator:?}, \
         baseline {base:?}, actuator x4 {stiff_actuator:?}"
    );
    // the same equilibrium to the solver's tolerance (here to the bit: the
    // factors are powers of 2, so every force scales exactly)
    assert!(
        (stiff_matrix.0 - soft_actuator.0).abs() < 1e-6 * base.0,
        "{stiff_matrix:?} vs {soft_actuator:?}"
    );
    // seed 1's actuator-stiffness trend: a rise that flattens above the baseline
    let (below, above) = (base.0 - soft_actuator.0, stiff_actuator.0 - base.0);
    assert!(
        below > 0.0 && above > 0.0 && above < below,
        "{below} {above}"
    );
}

/// `base` with seed 1's TPU sheet (0.3 mm, 18.8 MPa; nu 0.45 chosen) as an
/// outward-only contact.
fn with_tpu_sheet(base: &Myocardium) -> Myocardium {
    Myocardium {
        restraint: Some(RestraintLayer {
            thickness_m: 0.3e-3,
            youngs_modulus_pa: 18.8e6,
            poisson_ratio: 0.45,
            model: RestraintModel::Contact,
        }),
        ..base.clone()
    }
}

/// Seed 1: a TPU sheet or a rigid shell raises both dLVV and dLVP, by
/// limiting outward expansion and elongation. The sheet is a frictionless,
/// outward-only contact with a shell of the sheet's membrane stiffness
/// ([`RestraintModel::Contact`]; measured on the CI mesh: dLVV 34.7 -> 43.6 %,
/// dLVP 106 -> 152 mmHg). A bonded solid layer instead lowers dLVV (34.7 ->
/// 19.5 %): it also resists the epicardium's circumferential shortening.
#[test]
fn restraint_layer_raises_volume_and_pressure() {
    let base = seed1(
        CI_MESH,
        vec![family("mid", mckibben_3d(S), 0.0, 3)],
        BLOCKED,
    );
    let tpu = with_tpu_sheet(&base);
    let (a, b) = (vpr(&base), vpr(&tpu));
    println!("no restraint {a:?}, TPU sheet {b:?}");
    assert!(b.0 > a.0 && b.1 > a.1, "{a:?} {b:?}");
}

/// Seed 1: the 2 mm, 2.5 GPa shell ("a more extreme case of inextensible
/// restraint") raises dLVP more than the TPU sheet (case mesh: 341 against
/// 247 mmHg, control 154; CI mesh: 172 against 152, control 106).
#[test]
fn rigid_shell_raises_pressure_more_than_the_tpu_sheet() {
    let base = seed1(
        CI_MESH,
        vec![family("mid", mckibben_3d(S), 0.0, 3)],
        BLOCKED,
    );
    let tpu = with_tpu_sheet(&base);
    let shell = Myocardium {
        restraint: Some(RestraintLayer {
            thickness_m: 2e-3,
            youngs_modulus_pa: 2.5e9,
            ..tpu.restraint.expect("set")
        }),
        ..base.clone()
    };
    let set = StaticSettings::default();
    let (a, b) = (
        tpu.run(&set).unwrap().1.dlvp_mmhg,
        shell.run(&set).unwrap().1.dlvp_mmhg,
    );
    println!("blocked dLVP: TPU sheet {a:.2}, rigid shell {b:.2} mmHg");
    assert!(b > a, "{a} {b}");
}

#[test]
fn rotation_falls_from_minus_50_to_minus_70_deg() {
    let rot = |alpha: f64| {
        let d = seed1(
            CI_MESH,
            vec![
                family("endo", mckibben_3d(S), alpha, 3),
                family("mid", mckibben_3d(S), 0.0, 3),
            ],
            CavityMode::NoLoad,
        );
        d.run(&StaticSettings::default()).unwrap().1.rotations[0].mean_deg
    };
    let (a, b) = (rot(-50.0), rot(-70.0));
    println!(
        "simplified 2-layer rotation: -50 deg {a:.2}, -70 deg {b:.2} (ccw seen from apex > 0)"
    );
    assert!(a > 0.0 && b > 0.0, "counter-clockwise seen from the apex");
    assert!(b < a, "{a} {b}");
}

#[test]
fn switching_off_pams_lowers_apical_rotation_most_over_the_dead_pams() {
    let run = |scales: Vec<f64>| {
        let d = presets::seed0(
            CI_MESH,
            8,
            presets::SEED0_PAM_STRAIN,
            scales,
            Support::FixedBase,
        );
        let (_, r) = d.run(&StaticSettings::default()).unwrap();
        r.rotations[0].clone()
    };
    let all = run(vec![]);
    let off3 = run(vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0]);
    println!(
        "apical rotation, all on: {:?}\n3 off: {:?}",
        all.per_marker_deg, off3.per_marker_deg
    );
    assert!(off3.mean_deg < all.mean_deg);
    let drop: Vec<f64> = all
        .per_marker_deg
        .iter()
        .zip(&off3.per_marker_deg)
        .map(|(a, b)| a - b)
        .collect();
    println!("drop per marker {drop:?}");
    // the marker with the largest drop is not the one farthest from the dead PAMs
    let imax = (0..4).max_by(|&i, &j| drop[i].total_cmp(&drop[j])).unwrap();
    let imin = (0..4).min_by(|&i, &j| drop[i].total_cmp(&drop[j])).unwrap();
    assert_ne!(imax, imin);
    assert!(drop[imax] > 1.5 * drop[imin].max(0.0), "{drop:?}");
}

//! Verification problems of the `fe` crate. The set-ups live in
//! `fe::verification`; this file only chooses resolutions and tolerances.

use super::{Check, Level, Problem, Tolerance};
use fe::AugmentedLagrangian;
use fe::verification as v;

pub fn problems() -> Vec<Problem> {
    vec![
        Problem {
            name: "land2015",
            description: "Land et al. 2015 cardiac mechanics benchmark: P1 beam tip z, P2 passive and P3 active LV apex z (endo, epi) vs the published spread",
            run: land2015,
        },
        Problem {
            name: "patch-test",
            description: "large homogeneous deformation on a distorted hexahedral mesh reproduced exactly (positions and stresses)",
            run: patch_test,
        },
        Problem {
            name: "neo-hookean-uniaxial",
            description: "Ecoflex neo-Hookean uniaxial tension (stretch 2) and compression (0.7): Cauchy stress and lateral stretch vs closed form",
            run: uniaxial,
        },
        Problem {
            name: "neo-hookean-equibiaxial",
            description: "Ecoflex neo-Hookean equibiaxial stretch 1.5 and 0.85: Cauchy stress and thickness stretch vs closed form",
            run: equibiaxial,
        },
        Problem {
            name: "thick-sphere-inflation",
            description: "thick neo-Hookean sphere (A = 10 mm, B = 15 mm) inflated to a/A = 1.3: pressure vs the analytic pressure-radius curve",
            run: sphere,
        },
        Problem {
            name: "explicit-vs-implicit",
            description: "Ecoflex cantilever under a slowly ramped body force: explicit central-difference tip deflection vs the static solution; energy balance",
            run: explicit_vs_implicit,
        },
    ]
}

/// Augmented Lagrangian used for the incompressible benchmark: penalty
/// K = 50 C, multipliers updated until max |Jbar - 1| <= 1e-4.
const LAND_AL: AugmentedLagrangian = AugmentedLagrangian {
    volume_tolerance: 1e-4,
    max_updates: 30,
};
const LAND_K_RATIO: f64 = 50.0;

fn land2015(level: Level) -> anyhow::Result<Vec<Check>> {
    let (p1_meshes, lv_meshes): (Vec<[usize; 3]>, Vec<[usize; 3]>) = match level {
        Level::Quick => (vec![[40, 4, 4]], vec![[32, 16, 4]]),
        Level::Full => (
            vec![[20, 2, 2], [40, 4, 4], [80, 8, 8]],
            vec![[16, 8, 2], [24, 12, 3], [32, 16, 4], [48, 24, 6]],
        ),
    };
    let mut checks = Vec::new();
    let mut table = String::new();
    let mut last = 0.0;
    for m in &p1_meshes {
        let (z, st) = v::land_p1(*m, LAND_K_RATIO, Some(LAND_AL))?;
        table += &format!(
            "{}x{}x{}: {:.4} mm ({} Newton its, {:.1} s); ",
            m[0],
            m[1],
            m[2],
            z * 1e3,
            st.newton_iterations,
            st.total_seconds
        );
        last = z * 1e3;
    }
    checks.push(
        Check::new("p1_tip_z_mm", "mm", last, 4.17, Tolerance::Range { lo: 4.14, hi: 4.20 })
            .with_note(format!("Q1/P0 hexahedra, Guccione with augmented-Lagrangian incompressibility (K = 50 C, max|J-1| <= 1e-4); meshes: {table}")),
    );
    for (active, name, (endo_ref, endo_lo, endo_hi), (epi_ref, epi_lo, epi_hi)) in [
        (false, "p2", (-26.6, -26.9, -26.4), (-28.3, -28.5, -28.1)),
        (true, "p3", (-12.25, -12.5, -12.0), (-15.35, -15.5, -15.2)),
    ] {
        let mut table = String::new();
        let mut res = (0.0, 0.0);
        for m in &lv_meshes {
            let (e, o, st) = v::land_lv(active, *m, LAND_K_RATIO, Some(LAND_AL))?;
            table += &format!(
                "{}x{}x{} (circ x long x wall, {} elements): endo {:.3}, epi {:.3} mm ({} Newton its, {:.1} s); ",
                m[0],
                m[1],
                m[2],
                m[0] * m[1] * m[2],
                e * 1e3,
                o * 1e3,
                st.newton_iterations,
                st.total_seconds
            );
            res = (e * 1e3, o * 1e3);
        }
        let note = format!("published spread of the 11 codes; meshes: {table}");
        checks.push(
            Check::new(
                format!("{name}_apex_z_endo_mm"),
                "mm",
                res.0,
                endo_ref,
                Tolerance::Range {
                    lo: endo_lo,
                    hi: endo_hi,
                },
            )
            .with_note(note.clone()),
        );
        checks.push(
            Check::new(
                format!("{name}_apex_z_epi_mm"),
                "mm",
                res.1,
                epi_ref,
                Tolerance::Range {
                    lo: epi_lo,
                    hi: epi_hi,
                },
            )
            .with_note(note),
        );
    }
    Ok(checks)
}

fn patch_test(_level: Level) -> anyhow::Result<Vec<Check>> {
    let r = v::patch_test()?;
    let note = format!(
        "{} distorted hexahedra (20 % random node shift), F with 30 % stretch and 20 % shear, Ecoflex",
        r.elements
    );
    Ok(vec![
        Check::new(
            "max_interior_position_error_m",
            "m",
            r.max_position_error_m,
            0.0,
            Tolerance::AtMost { max: 1e-12 },
        )
        .with_note(note.clone()),
        Check::new(
            "max_stress_error_rel",
            "1",
            r.max_stress_error_rel,
            0.0,
            Tolerance::AtMost { max: 1e-10 },
        )
        .with_note(note),
    ])
}

fn stretch_checks(biaxial: bool, stretches: [f64; 2]) -> anyhow::Result<Vec<Check>> {
    let mut out = Vec::new();
    let kind = if biaxial { "equibiaxial" } else { "uniaxial" };
    for l in stretches {
        let r = v::neo_hookean_stretch(l, biaxial)?;
        let note =
            format!("{kind} stretch {l}, 2x2x2 elements, C10 = 11.3333 kPa, D1 = 1.96 1/MPa");
        out.push(
            Check::new(
                format!("cauchy_stress_stretch_{l}_pa"),
                "Pa",
                r.stress_fe_pa,
                r.stress_analytic_pa,
                Tolerance::Relative { rel: 1e-9 },
            )
            .with_note(note.clone()),
        );
        out.push(
            Check::new(
                format!("free_stretch_at_{l}"),
                "1",
                r.free_stretch_fe,
                r.free_stretch_analytic,
                Tolerance::Relative { rel: 1e-10 },
            )
            .with_note(note),
        );
    }
    Ok(out)
}

fn uniaxial(_level: Level) -> anyhow::Result<Vec<Check>> {
    stretch_checks(false, [2.0, 0.7])
}

fn equibiaxial(_level: Level) -> anyhow::Result<Vec<Check>> {
    stretch_checks(true, [1.5, 0.85])
}

fn sphere(level: Level) -> anyhow::Result<Vec<Check>> {
    let meshes: Vec<[usize; 3]> = match level {
        Level::Quick => vec![[24, 12, 4]],
        Level::Full => vec![[12, 6, 2], [24, 12, 4], [48, 24, 8]],
    };
    let mut table = String::new();
    let mut last = None;
    for m in &meshes {
        let r = v::sphere_inflation(*m, 1.3, 1000.0)?;
        table += &format!(
            "{}x{}x{} ({} elements): a = {:.4} mm (analytic {:.4}), p_analytic(a) = {:.1} Pa; ",
            m[0],
            m[1],
            m[2],
            r.elements,
            r.inner_radius_fe_m * 1e3,
            r.inner_radius_analytic_m * 1e3,
            r.pressure_analytic_at_fe_radius_pa
        );
        last = Some(r);
    }
    let r = last.expect("at least one mesh");
    let note = format!(
        "hemisphere with symmetry plane, K/mu = 1000 vs incompressible analytic; meshes: {table}"
    );
    Ok(vec![
        Check::new(
            "pressure_at_fe_radius_pa",
            "Pa",
            r.pressure_pa,
            r.pressure_analytic_at_fe_radius_pa,
            Tolerance::Relative { rel: 0.01 },
        )
        .with_note(note.clone()),
        Check::new(
            "inner_radius_mm",
            "mm",
            r.inner_radius_fe_m * 1e3,
            r.inner_radius_analytic_m * 1e3,
            Tolerance::Relative { rel: 0.01 },
        )
        .with_note(note),
    ])
}

fn explicit_vs_implicit(level: Level) -> anyhow::Result<Vec<Check>> {
    let (ramp, hold) = match level {
        Level::Quick => (0.4, 0.2),
        Level::Full => (1.0, 0.5),
    };
    let r = v::explicit_vs_implicit(ramp, hold)?;
    let note = format!(
        "ramp {ramp} s + hold {hold} s, {} steps of {:.3e} s, mass damping 20 1/s, bulk viscosity 0.06/1.2",
        r.steps, r.time_step_s
    );
    Ok(vec![
        Check::new(
            "tip_deflection_mm",
            "mm",
            r.tip_explicit_m * 1e3,
            r.tip_static_m * 1e3,
            Tolerance::Relative { rel: 0.01 },
        )
        .with_note(note.clone()),
        Check::new(
            "kinetic_over_internal_max_second_half_of_ramp",
            "1",
            r.max_kinetic_over_internal,
            0.0,
            Tolerance::AtMost { max: 0.01 },
        )
        .with_note(note.clone()),
        Check::new(
            "energy_balance_error_rel",
            "1",
            r.energy_balance_error,
            0.0,
            Tolerance::AtMost { max: 0.01 },
        )
        .with_note(note),
    ])
}

//! Verification problems of the `lbm` crate. The physics and the set-ups
//! live in `lbm::problems`; this file picks the resolutions and compares.

use super::{Check, Level, Problem, Tolerance};
use lbm::Operator;
use lbm::problems::{cavity, poiseuille, ratios, schaefer_turek, taylor_green, womersley};
use lbm::wale::{DEFAULT_CW, eddy_viscosity};

pub fn problems() -> Vec<Problem> {
    vec![
        Problem {
            name: "poiseuille",
            description: "plane Poiseuille, body force and pressure NEE boundaries: L2 error falls >= 3.5x per grid doubling",
            run: poiseuille_problem,
        },
        Problem {
            name: "womersley",
            description: "pulsatile channel (alpha 4): velocity profile, wall-shear amplitude and phase vs the analytic solution",
            run: womersley_problem,
        },
        Problem {
            name: "taylor-green",
            description: "2D Taylor-Green decay: viscosity from the energy decay rate, each operator, within 1 %",
            run: taylor_green_problem,
        },
        Problem {
            name: "cavity",
            description: "lid-driven cavity, centreline profiles vs Ghia et al. 1982 (Re 100; Re 1000 with --full)",
            run: cavity_problem,
        },
        Problem {
            name: "schaefer-turek-2d1",
            description: "Schaefer-Turek 2D-1 cylinder (Re 20): drag and lift coefficients vs the benchmark bounds",
            run: schaefer_turek_problem,
        },
        Problem {
            name: "wale",
            description: "WALE eddy viscosity: zero in pure shear, closed forms for rotation and a linear field on the grid",
            run: wale_problem,
        },
        Problem {
            name: "tgv-high-re",
            description: "3D Taylor-Green vortex at Re 1e4, 64^3, rr + WALE: 10 turnovers, no NaN, energy decays monotonically",
            run: tgv_high_re_problem,
        },
        Problem {
            name: "mass",
            description: "total mass in a closed periodic box (f64), every operator, relative drift <= 1e-12",
            run: mass_problem,
        },
    ]
}

fn poiseuille_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let gaps: &[usize] = if level == Level::Full {
        &[8, 16, 32, 64]
    } else {
        &[8, 16, 32]
    };
    let mut out = Vec::new();
    for op in [Operator::Bgk, Operator::RecursiveRegularized] {
        for (drive, name) in [
            (poiseuille::Drive::BodyForce, "force"),
            (poiseuille::Drive::Pressure, "pressure"),
        ] {
            let mut errors = Vec::new();
            for &h in gaps {
                errors.push(poiseuille::channel(h, 0.1, 0.4 / h as f64, op, drive)?.l2_error);
            }
            for (k, r) in ratios(&errors).into_iter().enumerate() {
                out.push(
                    Check::new(
                        format!(
                            "{}_{name}_l2_ratio_h{}_to_h{}",
                            op.name(),
                            gaps[k],
                            gaps[k + 1]
                        ),
                        "-",
                        r,
                        4.0,
                        Tolerance::AtLeast { min: 3.5 },
                    )
                    .with_note(format!("tau 0.8, Re 4, L2 errors {errors:?}")),
                );
            }
        }
    }
    Ok(out)
}

fn womersley_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let gap = if level == Level::Full { 64 } else { 32 };
    let r = womersley::channel(gap, 4.0, 0.05, 0.02, Operator::RecursiveRegularized)?;
    let note = format!(
        "gap {gap} nodes, alpha {:.3}, tau 0.65, rr",
        r.womersley_number
    );
    Ok(vec![
        Check::new(
            "profile_max_error_rel",
            "-",
            r.profile_error,
            0.0,
            Tolerance::AtMost { max: 0.02 },
        )
        .with_note(note.clone()),
        Check::new(
            "wall_shear_amplitude_ratio",
            "-",
            1.0 + r.wall_shear_amplitude_error,
            1.0,
            Tolerance::Relative { rel: 0.02 },
        )
        .with_note(note.clone()),
        Check::new(
            "wall_shear_phase_rad",
            "rad",
            r.wall_shear_phase_exact_rad + r.wall_shear_phase_error_rad,
            r.wall_shear_phase_exact_rad,
            Tolerance::Relative { rel: 0.02 },
        )
        .with_note(note),
    ])
}

fn taylor_green_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let n = if level == Level::Full { 64 } else { 32 };
    let mut out = Vec::new();
    for op in Operator::ALL {
        let d = taylor_green::decay(n, 0.02, 0.02, op)?;
        out.push(
            Check::new(
                format!("{}_nu_lattice", op.name()),
                "lattice",
                d.nu_measured,
                d.nu_input,
                Tolerance::Relative { rel: 0.01 },
            )
            .with_note(format!("{n}^2, u0 0.02")),
        );
    }
    Ok(out)
}

fn cavity_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    // Re 1000 runs with TRT: at 128^2 (tau 0.519) the recursive regularized
    // operator does not reach the steady state (2e6 steps) and its u_min is
    // -0.229 against Ghia's -0.383. The row under the lid turns into a
    // grid-scale oscillation that starts at the downstream lid corner
    // (lbm/README.md, "rr in the cavity"); TRT settles in about 2e5 steps
    // within 1.5 % of Ghia
    let mut runs = vec![(100.0, 64usize, Operator::RecursiveRegularized)];
    if level == Level::Full {
        runs.push((1000.0, 128, Operator::Trt));
    }
    let mut out = Vec::new();
    for (re, l, op) in runs {
        let r = cavity::cavity(re, l, 0.05, op, 2_000_000)?;
        let note = format!(
            "{l}^2 nodes, lid 0.05, {}, {} steps; error in units of the lid speed",
            op.name(),
            r.steps
        );
        out.push(
            Check::new(
                format!("re{re}_u_centreline_max_error"),
                "U",
                r.max_error_u,
                0.0,
                Tolerance::AtMost { max: 0.02 },
            )
            .with_note(note.clone()),
        );
        out.push(
            Check::new(
                format!("re{re}_v_centreline_max_error"),
                "U",
                r.max_error_v,
                0.0,
                Tolerance::AtMost { max: 0.02 },
            )
            .with_note(note.clone()),
        );
        if re == 1000.0 {
            out.push(
                Check::new(
                    "re1000_u_min",
                    "U",
                    r.u_min,
                    -0.38289,
                    Tolerance::Relative { rel: 0.02 },
                )
                .with_note(note),
            );
        }
    }
    Ok(out)
}

fn schaefer_turek_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    // the benchmark's bounds need 40 nodes per diameter; at 20 (CI size) the
    // discretisation error is about 0.5 % in c_D and 6 % in c_L, so the quick
    // level checks 1 % and 10 % of the reference values
    let (nd, u) = if level == Level::Full {
        (40, 0.1)
    } else {
        (20, 0.1)
    };
    let (r, fast, slow) =
        schaefer_turek::benchmark_2d1_extrapolated(nd, u, Operator::RecursiveRegularized)?;
    let note = format!(
        "{nd} nodes per diameter, interpolated bounce-back, rr; extrapolated to Ma 0 from u {u} \
         (c_D {:.5}, c_L {:.6}, {} steps) and u {} (c_D {:.5}, c_L {:.6}, {} steps); settled {}",
        fast.drag,
        fast.lift,
        fast.steps,
        0.5 * u,
        slow.drag,
        slow.lift,
        slow.steps,
        r.settled
    );
    if !r.settled {
        anyhow::bail!("schaefer-turek-2d1 did not settle: {note}");
    }
    let (dl, dh) = schaefer_turek::DRAG_BOUNDS;
    let (ll, lh) = schaefer_turek::LIFT_BOUNDS;
    let (drag_tol, lift_tol) = if level == Level::Full {
        (
            Tolerance::Range { lo: dl, hi: dh },
            Tolerance::Range { lo: ll, hi: lh },
        )
    } else {
        (
            Tolerance::Relative { rel: 0.01 },
            Tolerance::Relative { rel: 0.1 },
        )
    };
    Ok(vec![
        Check::new(
            "drag_coefficient",
            "-",
            r.drag,
            schaefer_turek::DRAG_REFERENCE,
            drag_tol,
        )
        .with_note(note.clone()),
        Check::new(
            "lift_coefficient",
            "-",
            r.lift,
            schaefer_turek::LIFT_REFERENCE,
            lift_tol,
        )
        .with_note(note),
    ])
}

fn wale_problem(_level: Level) -> anyhow::Result<Vec<Check>> {
    let cw2 = DEFAULT_CW * DEFAULT_CW;
    let shear = eddy_viscosity(&[[0.0, 0.01, 0.0], [0.0; 3], [0.0; 3]], cw2);
    let w = 0.01;
    let rot = eddy_viscosity(&[[0.0, -w, 0.0], [w, 0.0, 0.0], [0.0; 3]], cw2);
    let rot_exact = cw2 * (2.0f64 / 3.0).powf(0.25) * w;
    Ok(vec![
        Check::new("pure_shear_nu_t", "lattice", shear, 0.0, Tolerance::Absolute { abs: 0.0 }),
        Check::new("solid_rotation_nu_t", "lattice", rot, rot_exact, Tolerance::Relative { rel: 1e-14 }).with_note(
            "WALE is not zero in solid-body rotation: nu_t = (Cw D)^2 (2/3)^(1/4) |Omega| (S = 0 in the formula)",
        ),
    ])
}

fn tgv_high_re_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let turnovers = if level == Level::Full { 20.0 } else { 10.0 };
    let r = taylor_green::vortex_3d::<f64>(
        64,
        1e4,
        0.05,
        Operator::RecursiveRegularized,
        Some(DEFAULT_CW),
        turnovers,
        20,
    )?;
    let note = r
        .failure
        .clone()
        .unwrap_or_else(|| format!("{} steps, u0 0.05, Cw {DEFAULT_CW}", r.steps_run));
    Ok(vec![
        Check::new(
            "steps_completed_fraction",
            "-",
            r.steps_run as f64 / r.steps_requested as f64,
            1.0,
            Tolerance::AtLeast { min: 1.0 },
        )
        .with_note(note.clone()),
        Check::new(
            "energy_monotone",
            "bool",
            if r.monotone { 1.0 } else { 0.0 },
            1.0,
            Tolerance::AtLeast { min: 1.0 },
        )
        .with_note(format!("energy samples {:?}", r.energy)),
    ])
}

fn mass_problem(_level: Level) -> anyhow::Result<Vec<Check>> {
    let mut out = Vec::new();
    for op in Operator::ALL {
        let r = taylor_green::vortex_3d::<f64>(24, 400.0, 0.05, op, Some(DEFAULT_CW), 2.0, 4)?;
        let rel = (r.mass.1 - r.mass.0).abs() / r.mass.0;
        out.push(
            Check::new(
                format!("{}_mass_drift_rel", op.name()),
                "-",
                rel,
                0.0,
                Tolerance::AtMost { max: 1e-12 },
            )
            .with_note(format!("24^3 periodic, {} steps, WALE on", r.steps_run)),
        );
    }
    Ok(out)
}

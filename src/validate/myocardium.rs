//! `myocardium-convergence`: the actuator-resolution study of issue 5 ("the
//! actuator geometry must be resolved by the mesh or the quadrature").
//!
//! Seed 1's optimized design (endocardial helices at -60 deg, so it rotates)
//! and the calibration design endo + mid, read from their shipped case files
//! (`cases/seed1_optimized.toml`, `cases/seed1_endo_mid.toml`, calibrated
//! s = 0.3116), are run on a mesh sequence at fixed membership sub-sampling
//! and on a sub-sampling sequence at a fixed mesh. Each level reports dLVV
//! (no-load), dLVP (blocked), the sub-apical rotation (mean +- SD) and the
//! captured actuator volume fraction; the sequences give the observed order
//! and the Richardson value ([`fe::convergence`]).
//!
//! Checks (none tuned; each states what it asserts):
//! - differences shrink: for each quantity the last difference
//!   |f_n - f_{n-1}| is at most the previous one |f_{n-1} - f_{n-2}| (a
//!   convergent sequence, not a fitted number); for the rotation, a last
//!   difference below the finest level's marker-to-marker SD also passes
//!   (the values table reports the rotation as mean +- SD: a change below the
//!   SD is below what it resolves);
//! - the captured volume fraction approaches 1: its distance from 1 on the
//!   finest level is at most the distance on the coarsest;
//! - (`--full`) the case mesh's deviation from the finest level is at most
//!   [`CASE_MESH_ACCURACY`].
//!
//! The `--full` mesh sequence runs at 0.6 of the designs' activation, below
//! the load at which the finer meshes crease (cases/README.md, "Below the
//! crease").
//!
//! (`--full`) The optimized design's blocked pressure passes a maximum on
//! its ramp, where the passive apex starts to balloon (cases/README.md,
//! "The blocked pressure's maximum"): that maximum, not the value on the
//! falling branch, is its dLVP. A second sequence ramps it blocked to 0.9
//! of its activation on three meshes and checks that each ramp passed its
//! maximum, that the maximum's last difference is at most the previous one,
//! and that the case mesh's maximum lies within [`CASE_MESH_ACCURACY`] of
//! the finest level's. Each level also reports the parabola through the
//! largest load-step sample and its neighbours, the estimate of the
//! sampling error.

use super::{Check, Level, Problem, Tolerance};
use fe::StaticSettings;
use fe::convergence::{
    LevelResult, PeakLevel, Resolution, mesh_size, richardson, run_blocked_peak, run_level,
    subsample_size,
};
use fe::myocardium::LvMesh;

pub fn problems() -> Vec<Problem> {
    vec![Problem {
        name: "myocardium-convergence",
        description: "actuator resolution: seed 1 optimized and endo + mid designs (case files, s = 0.3116) on a mesh sequence and a membership sub-point sequence; dLVV, dLVP, sub-apical rotation and captured actuator volume converge",
        run: myocardium_convergence,
    }]
}

/// The designs of the study, as shipped.
const DESIGNS: [(&str, &str); 2] = [
    (
        "optimized",
        include_str!("../../cases/seed1_optimized.toml"),
    ),
    ("endo_mid", include_str!("../../cases/seed1_endo_mid.toml")),
];

/// Accuracy the values table of cases/README.md claims for the case mesh
/// (32 x 14 x 4, 27 sub-points) against the finest level of the `--full`
/// study, relative, per quantity.
pub const CASE_MESH_ACCURACY: f64 = 0.1;

const fn lv(circumferential: usize, longitudinal: usize, transmural: usize) -> LvMesh {
    LvMesh {
        circumferential,
        longitudinal,
        transmural,
        apex: fe::mesh::ApexCap::Pole,
    }
}

/// The case mesh of the seed 1 cases.
const CASE_MESH: LvMesh = lv(32, 14, 4);
/// Membership sub-points per direction per Gauss octant of the cases.
const CASE_SUBSAMPLES: usize = 3;

/// Levels of one run: the mesh sequence (at [`CASE_SUBSAMPLES`] and
/// `mesh_activation`) and the sub-point sequence at `subsample_mesh` (at the
/// design's activation).
struct Plan {
    meshes: Vec<LvMesh>,
    /// Activation of the mesh sequence, as a multiple of the design's.
    mesh_activation: f64,
    subsample_mesh: LvMesh,
    subsamples: Vec<usize>,
    /// Meshes of the optimized design's blocked-maximum sequence, ramped to
    /// `peak_activation` of its activation (blocked only).
    peak_meshes: Vec<LvMesh>,
    peak_activation: f64,
    /// Largest load increment of those ramps, a fraction of the ramp: the
    /// maximum is sampled at this spacing (the default stepping takes
    /// increments up to the whole ramp).
    peak_max_increment: f64,
}

fn plan(level: Level) -> Plan {
    match level {
        // CI: 27, 64 and 125 sub-points on the CI mesh (74 s for both
        // designs on the 2-core machine at load 3-5)
        Level::Quick => Plan {
            meshes: vec![],
            mesh_activation: 1.0,
            subsample_mesh: lv(24, 10, 3),
            subsamples: vec![3, 4, 5],
            peak_meshes: vec![],
            peak_activation: 0.9,
            peak_max_increment: 0.05,
        },
        // The mesh sequence runs at 0.6 of the activation: at full activation
        // the 40 x 17 x 5 and finer meshes crease and find no equilibrium
        // (cases/README.md). Ratio 1.5 between levels; 72 x 30 x 9 is
        // 19440 elements (253 s for endo + mid and 468 s for the optimized
        // design, both cavity modes, 2 threads on the slow VM).
        Level::Full => Plan {
            meshes: vec![CASE_MESH, lv(48, 20, 6), lv(72, 30, 9)],
            mesh_activation: 0.6,
            subsample_mesh: CASE_MESH,
            subsamples: vec![2, 3, 4, 5],
            // The blocked maximum's sequence, ramped to 0.9 of the activation
            // in increments of at most 0.05 of the ramp (the maximum lies at
            // 0.63-0.77 of the activation on these meshes; cases/README.md,
            // "The maximum's mesh sequence"). Measured with the probe, one
            // thread: 9.6 s, 72 s and, for 64 x 27 x 8, 23.6 min at 5.8 GB
            // resident; 72 x 30 x 9 is the longest level of this study.
            peak_meshes: vec![CASE_MESH, lv(48, 20, 6), lv(72, 30, 9)],
            peak_activation: 0.9,
            peak_max_increment: 0.05,
        },
    }
}

fn mesh_name(m: &LvMesh) -> String {
    format!("{}x{}x{}", m.circumferential, m.longitudinal, m.transmural)
}

type Quantity = (&'static str, &'static str, fn(&LevelResult) -> f64);

const QUANTITIES: [Quantity; 3] = [
    ("dlvv", "%", |r| r.dlvv_percent),
    ("dlvp", "mmHg", |r| r.dlvp_mmhg),
    ("rotation", "deg", |r| r.rotation_mean_deg),
];

/// One line per level for the notes.
fn table(rows: &[LevelResult]) -> String {
    rows.iter()
        .map(LevelResult::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// Checks of one sequence (`what` = "mesh" or "subpoints"), sizes `h`.
fn sequence_checks(design: &str, what: &str, rows: &[LevelResult], h: &[f64]) -> Vec<Check> {
    let mut checks = Vec::new();
    let n = rows.len();
    let listing = table(rows);
    if n >= 3 {
        for (q, unit, f) in QUANTITIES {
            let v: Vec<f64> = rows.iter().map(f).collect();
            let (d_prev, d_last) = ((v[n - 2] - v[n - 3]).abs(), (v[n - 1] - v[n - 2]).abs());
            let floor = if q == "rotation" {
                rows[n - 1].rotation_sd_deg
            } else {
                0.0
            };
            let rich = richardson(
                [h[n - 3], h[n - 2], h[n - 1]],
                [v[n - 3], v[n - 2], v[n - 1]],
            );
            let rich_text = match rich {
                Some(r) => format!(
                    "observed order {:.2}, Richardson value {:.3} {unit}",
                    r.order, r.extrapolated
                ),
                None => {
                    "no Richardson estimate (differences change sign or order outside [0.1, 8])"
                        .into()
                }
            };
            checks.push(
                Check::new(
                    format!("{design}_{what}_{q}_last_difference_{unit}"),
                    unit,
                    d_last,
                    0.0,
                    Tolerance::AtMost {
                        max: d_prev.max(floor),
                    },
                )
                .with_note(format!(
                    "|f_n - f_(n-1)| <= max(|f_(n-1) - f_(n-2)|, floor = {floor:.3}) over the finest three levels; {rich_text}; levels: {listing}"
                )),
            );
        }
    }
    if n >= 2 {
        let (c0, c1) = (rows[0].sampled_fraction, rows[n - 1].sampled_fraction);
        checks.push(
            Check::new(
                format!("{design}_{what}_captured_volume_error"),
                "1",
                (c1 - 1.0).abs(),
                0.0,
                Tolerance::AtMost {
                    max: (c0 - 1.0).abs(),
                },
            )
            .with_note(format!(
                "|sampled/nominal - 1| on the finest level (coarsest: {c0:.4}, finest: {c1:.4}); the bound is the coarsest level's"
            )),
        );
    }
    checks
}

/// Checks of the optimized design's blocked-maximum sequence: each level's
/// ramp passed its maximum (else the level measured no maximum), the last
/// difference is at most the previous one, and the case mesh lies within
/// [`CASE_MESH_ACCURACY`] of the finest level.
fn peak_checks(rows: &[PeakLevel], ramp_to: f64) -> Vec<Check> {
    let listing = rows
        .iter()
        .map(PeakLevel::to_string)
        .collect::<Vec<_>>()
        .join("; ");
    let mut checks = Vec::new();
    for r in rows {
        let m = mesh_name(&r.resolution.mesh);
        checks.push(
            Check::new(
                format!("optimized_peak_{m}_passed_by_the_ramp"),
                "1",
                r.peak_activation,
                ramp_to,
                Tolerance::AtMost {
                    max: ramp_to * (1.0 - 1e-3),
                },
            )
            .with_note(format!(
                "activation of the blocked maximum ({:.1} mmHg) below the ramp's end {ramp_to}: the ramp passed it (final {:.1} mmHg)",
                r.peak_mmhg, r.final_mmhg
            )),
        );
    }
    let n = rows.len();
    if n >= 3 {
        let v: Vec<f64> = rows.iter().map(|r| r.peak_mmhg).collect();
        let (d_prev, d_last) = ((v[n - 2] - v[n - 3]).abs(), (v[n - 1] - v[n - 2]).abs());
        checks.push(
            Check::new(
                "optimized_mesh_dlvp_maximum_last_difference_mmHg",
                "mmHg",
                d_last,
                0.0,
                Tolerance::AtMost { max: d_prev },
            )
            .with_note(format!(
                "|f_n - f_(n-1)| <= |f_(n-1) - f_(n-2)| for the blocked maximum over the finest three levels; levels: {listing}"
            )),
        );
    }
    if let (Some(case_level), Some(finest)) = (
        rows.iter().find(|r| r.resolution.mesh == CASE_MESH),
        rows.last().filter(|r| r.resolution.mesh != CASE_MESH),
    ) {
        checks.push(
            Check::new(
                "optimized_case_mesh_dlvp_maximum_mmHg",
                "mmHg",
                case_level.peak_mmhg,
                finest.peak_mmhg,
                Tolerance::Relative {
                    rel: CASE_MESH_ACCURACY,
                },
            )
            .with_note(format!(
                "case mesh {} vs the finest level {}: the blocked pressure's maximum over a ramp to {ramp_to} of the activation",
                mesh_name(&CASE_MESH),
                mesh_name(&finest.resolution.mesh)
            )),
        );
    }
    checks
}

fn myocardium_convergence(level: Level) -> anyhow::Result<Vec<Check>> {
    let p = plan(level);
    let settings = StaticSettings::default();
    let mut checks = Vec::new();
    for (name, text) in DESIGNS {
        let (design, k) =
            crate::run::myocardium::shipped_design(text, &format!("cases/seed1_{name}.toml"))?;
        let run = |design: &fe::myocardium::Myocardium, mesh, subsamples| {
            run_level(design, Resolution { mesh, subsamples }, k, &settings).map_err(|e| {
                anyhow::anyhow!(
                    "{name} {} m={subsamples} activation {}: {e}",
                    mesh_name(&mesh),
                    design.activation
                )
            })
        };
        let mesh_design = fe::myocardium::Myocardium {
            activation: design.activation * p.mesh_activation,
            ..design.clone()
        };
        let meshes: Vec<LevelResult> = p
            .meshes
            .iter()
            .map(|&m| run(&mesh_design, m, CASE_SUBSAMPLES))
            .collect::<anyhow::Result<_>>()?;
        let h: Vec<f64> = meshes
            .iter()
            .map(|r| mesh_size(&r.resolution.mesh))
            .collect();
        checks.extend(sequence_checks(name, "mesh", &meshes, &h));
        let subs: Vec<LevelResult> = p
            .subsamples
            .iter()
            .map(|&m| run(&design, p.subsample_mesh, m))
            .collect::<anyhow::Result<_>>()?;
        let h: Vec<f64> = subs
            .iter()
            .map(|r| subsample_size(r.resolution.subsamples))
            .collect();
        checks.extend(sequence_checks(name, "subpoints", &subs, &h));
        if let (Some(case_level), Some(finest)) = (
            meshes.iter().find(|r| r.resolution.mesh == CASE_MESH),
            meshes.last().filter(|r| r.resolution.mesh != CASE_MESH),
        ) {
            for (q, unit, f) in QUANTITIES {
                checks.push(
                    Check::new(
                        format!("{name}_case_mesh_{q}_{unit}"),
                        unit,
                        f(case_level),
                        f(finest),
                        Tolerance::Relative {
                            rel: CASE_MESH_ACCURACY,
                        },
                    )
                    .with_note(format!(
                        "case mesh {} vs the finest level {}, both at {} of the activation",
                        mesh_name(&CASE_MESH),
                        mesh_name(&finest.resolution.mesh),
                        p.mesh_activation
                    )),
                );
            }
        }
        if name == "optimized" && !p.peak_meshes.is_empty() {
            let peak_design = fe::myocardium::Myocardium {
                activation: design.activation * p.peak_activation,
                ..design.clone()
            };
            let peak_settings = StaticSettings {
                max_increment: p.peak_max_increment,
                initial_increment: settings.initial_increment.min(p.peak_max_increment),
                ..settings
            };
            let rows: Vec<PeakLevel> = p
                .peak_meshes
                .iter()
                .map(|&mesh| {
                    let res = Resolution {
                        mesh,
                        subsamples: CASE_SUBSAMPLES,
                    };
                    run_blocked_peak(&peak_design, res, k, &peak_settings).map_err(|e| {
                        anyhow::anyhow!(
                            "{name} {} blocked to {} of the activation: {e}",
                            mesh_name(&mesh),
                            p.peak_activation
                        )
                    })
                })
                .collect::<anyhow::Result<_>>()?;
            checks.extend(peak_checks(&rows, peak_design.activation));
        }
    }
    Ok(checks)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level(mesh: LvMesh, peak_mmhg: f64, peak_activation: f64) -> PeakLevel {
        PeakLevel {
            resolution: Resolution {
                mesh,
                subsamples: CASE_SUBSAMPLES,
            },
            elements: 0,
            peak_mmhg,
            peak_activation,
            parabola: None,
            final_mmhg: peak_mmhg - 50.0,
            wall_seconds: 0.0,
        }
    }

    fn check<'a>(checks: &'a [Check], quantity: &str) -> &'a Check {
        checks
            .iter()
            .find(|c| c.quantity == quantity)
            .unwrap_or_else(|| panic!("no check {quantity}"))
    }

    /// The peak checks pass a sequence whose maximum converges inside the
    /// ramp, and fail a level whose largest pressure is the ramp's end (no
    /// maximum passed), a last difference that grows, and a case mesh
    /// further than [`CASE_MESH_ACCURACY`] from the finest level.
    #[test]
    fn peak_checks_tell_a_passed_maximum_and_a_converging_sequence() {
        let ramp_to = 0.9;
        let good = [
            level(CASE_MESH, 280.0, 0.62),
            level(lv(48, 20, 6), 270.0, 0.70),
            level(lv(72, 30, 9), 266.0, 0.75),
        ];
        let checks = peak_checks(&good, ramp_to);
        assert_eq!(checks.len(), 5);
        assert!(checks.iter().all(Check::passed), "{checks:?}");

        let bad = [
            level(CASE_MESH, 280.0, 0.62),
            level(lv(48, 20, 6), 270.0, 0.70),
            level(lv(72, 30, 9), 240.0, ramp_to),
        ];
        let checks = peak_checks(&bad, ramp_to);
        assert!(!check(&checks, "optimized_peak_72x30x9_passed_by_the_ramp").passed());
        assert!(check(&checks, "optimized_peak_48x20x6_passed_by_the_ramp").passed());
        assert!(!check(&checks, "optimized_mesh_dlvp_maximum_last_difference_mmHg").passed());
        // 280 against 240: 16.7 % > 10 %.
        assert!(!check(&checks, "optimized_case_mesh_dlvp_maximum_mmHg").passed());
    }
}

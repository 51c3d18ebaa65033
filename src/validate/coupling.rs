//! Verification problems of the `coupling` crate. The set-ups live in
//! `coupling::problems`; this file picks the resolutions and compares.

use super::{Check, Level, Problem, Tolerance};
use coupling::problems::turek_hron::{self, TurekHronRun, TurekHronSetup, reference};
use coupling::problems::{ib_poiseuille, moving_wall_mass};

/// Skipped without `--full`: FSI3 needs several seconds of physical time
/// at Re 200 (10 s at D = 20 h: 2629 s on one thread, 2026-12-24).
pub const FULL_ONLY: &[&str] = &["turek-hron-fsi3"];

/// FSI1 resolution, cylinder diameter in lattice spacings: the CI size
/// (the flag 2 spacings thick) and the `--full` size.
const FSI1_DIAMETER_CELLS: [usize; 2] = [10, 20];
/// FSI3 resolution (`--full` only).
const FSI3_DIAMETER_CELLS: usize = 20;

pub fn problems() -> Vec<Problem> {
    vec![
        Problem {
            name: "ib-poiseuille",
            description: "pipe flow with an immersed-boundary wall off the grid: WSS (two-probe) within 3 % of R/2 |dp/dz|, flow rate within 1 % of Poiseuille's with the markers retracted by the kernel's wall offset (R = 8 h; 16 h with --full)",
            run: ib_poiseuille_problem,
        },
        Problem {
            name: "ib-womersley",
            description: "oscillating pipe flow (alpha 4) with an immersed wall: TAWSS over a period within 3 % of (2/pi)|tau_hat|, mean and worst vertex, at R = 24 h (Stokes layer 8.5 h; 32 h with --full); at R = 8 h (layer 2.8 h) within 1.5 % of what the exact field gives through the same probes; OSI 1/2; with the boundary-layer WSS model at alpha 8 and 12, R = 8 h (16 h with --full), within 3 %",
            run: ib_womersley_problem,
        },
        Problem {
            name: "moving-wall-mass",
            description: "prescribed contracting half-ellipsoid (IB, one way): ejected volume = displaced volume within 1 % (a = 12 h; 18 h with --full)",
            run: moving_wall_mass_problem,
        },
        Problem {
            name: "turek-hron-fsi1",
            description: "Turek-Hron FSI1 (flag behind a cylinder, steady, Re 20), quasi-2D IB-LBM + FE: drag, lift, uy(A) within 15 / 10 / 5 % at D = 10 h; with --full also D = 20 h within 5 % and the first-order extrapolation within 3 %; ux(A) sign and magnitude",
            run: turek_hron_fsi1_problem,
        },
        Problem {
            name: "turek-hron-fsi3",
            description: "[--full only] Turek-Hron FSI3 (periodic, Re 200, 10 s): mean, amplitude and frequency of uy(A), drag and lift within 10 % over the last 2 s (D = 20 h, 35 x 4 FE flag; 44-66 min on one thread on a shared machine), ux(A) amplitude",
            run: turek_hron_fsi3_problem,
        },
    ]
}

fn ib_poiseuille_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let radii: &[f64] = if level == Level::Full {
        &[8.0, 16.0]
    } else {
        &[8.0]
    };
    let mut out = Vec::new();
    for &r in radii {
        let setup = ib_poiseuille::PipeSetup {
            radius_cells: r,
            ..ib_poiseuille::PipeSetup::quick()
        };
        let res = ib_poiseuille::run(setup)?;
        let note = format!(
            "R = {r} h, h = {:.3} mm, {} steps, {} markers retracted {:.2} h, Peskin 4, 5 forcing iterations, probes 2.5 h / 3.5 h; \
             marker traction {:.4e} Pa vs G A/(2 pi R) {:.4e} Pa (fictitious outer counter-flow); Q / Q_analytic = {:.3}",
            res.dx_m * 1e3,
            res.steps,
            res.markers,
            res.retraction_cells,
            res.marker_traction_pa,
            res.marker_traction_balance_pa,
            res.flow_rate_ratio
        );
        out.push(
            Check::new(
                format!("wss_mean_r{r}h_pa"),
                "Pa",
                res.wss_mean_pa,
                res.wss_analytic_pa,
                Tolerance::Relative { rel: 0.03 },
            )
            .with_note(note),
        );
        out.push(Check::new(
            format!("wss_worst_vertex_error_r{r}h"),
            "1",
            res.wss_worst_vertex_error,
            0.0,
            Tolerance::AtMost { max: 0.03 },
        ));
        out.push(
            Check::new(
                format!("flow_rate_ratio_r{r}h"),
                "1",
                res.flow_rate_ratio,
                1.0,
                Tolerance::Relative { rel: 0.01 },
            )
            .with_note(
                "Q / (pi G R^4 / 8 mu); the retraction (0.46 h) was measured from this flow rate at 8 h and 16 h, \
                 so this is a regression of that calibration (0.79 at 8 h without it)",
            ),
        );
        out.push(
            Check::new(
                format!("momentum_balance_r{r}h_n"),
                "N",
                res.wall_force_n + res.box_force_n,
                res.drive_n,
                Tolerance::Relative { rel: 0.01 },
            )
            .with_note("force on the immersed wall + box walls = G A_driven L (steady state)"),
        );
    }
    Ok(out)
}

fn ib_womersley_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let mut out = Vec::new();
    // the Stokes layer thinner than the kernel's reach plus the probes:
    // the fluid against the exact field seen through the same probes
    let coarse = ib_poiseuille::run(ib_poiseuille::PipeSetup::womersley_quick())?;
    out.push(
        Check::new(
            "tawss_mean_vs_probed_exact_r8h_pa",
            "Pa",
            coarse.tawss_mean_pa,
            coarse.tawss_probed_analytic_pa,
            Tolerance::Relative { rel: 0.015 },
        )
        .with_note(format!(
            "alpha 4, R = 8 h (Stokes layer 2.8 h), {} steps: the exact Womersley field read by the same two probes \
             is {:+.1} % from the wall value (2/pi)|tau_hat| = {:.4e} Pa; the measured mean {:+.1} %",
            coarse.steps,
            100.0 * (coarse.tawss_probed_analytic_pa / coarse.tawss_analytic_pa - 1.0),
            coarse.tawss_analytic_pa,
            100.0 * (coarse.tawss_mean_pa / coarse.tawss_analytic_pa - 1.0),
        )),
    );
    out.push(Check::new(
        "osi_mean_r8h",
        "1",
        coarse.osi_mean,
        0.5,
        Tolerance::Absolute { abs: 0.01 },
    ));
    let radii: &[f64] = if level == Level::Full {
        &[24.0, 32.0]
    } else {
        &[24.0]
    };
    for &r in radii {
        let setup = ib_poiseuille::PipeSetup {
            radius_cells: r,
            ..ib_poiseuille::PipeSetup::womersley_quick()
        };
        let res = ib_poiseuille::run(setup)?;
        out.push(
            Check::new(
                format!("tawss_mean_r{r}h_pa"),
                "Pa",
                res.tawss_mean_pa,
                res.tawss_analytic_pa,
                Tolerance::Relative { rel: 0.03 },
            )
            .with_note(format!(
                "alpha 4, R = {r} h (Stokes layer {:.1} h), 4 periods ({} steps), TAWSS over the last; analytic (2/pi) G R |J1(L)/(L J0(L))|; \
                 markers retracted {:.2} h",
                2f64.sqrt() * r / 4.0,
                res.steps,
                res.retraction_cells
            )),
        );
        out.push(Check::new(
            format!("tawss_worst_vertex_error_r{r}h"),
            "1",
            res.tawss_worst_vertex_error,
            0.0,
            Tolerance::AtMost { max: 0.03 },
        ));
        out.push(Check::new(
            format!("osi_mean_r{r}h"),
            "1",
            res.osi_mean,
            0.5,
            Tolerance::Absolute { abs: 0.01 },
        ));
    }
    // the boundary-layer model (coupling::wall_layer) where the Stokes layer
    // is thinner than the probes' distance (2.5 h): alpha 8 and 12 at R = 8 h,
    // and at the full level R = 16 h
    let thin: &[(f64, f64)] = if level == Level::Full {
        &[(8.0, 8.0), (12.0, 8.0), (8.0, 16.0), (12.0, 16.0)]
    } else {
        &[(8.0, 8.0), (12.0, 8.0)]
    };
    for &(alpha, r) in thin {
        let res = ib_poiseuille::run(ib_poiseuille::PipeSetup {
            radius_cells: r,
            womersley_alpha: Some(alpha),
            wss_model: coupling::wss::WssModel::BoundaryLayer,
            ..ib_poiseuille::PipeSetup::womersley_quick()
        })?;
        out.push(
            Check::new(
                format!("tawss_mean_boundary_layer_alpha{alpha}_r{r}h_pa"),
                "Pa",
                res.tawss_mean_pa,
                res.tawss_analytic_pa,
                Tolerance::Relative { rel: 0.03 },
            )
            .with_note(format!(
                "wss model boundary_layer, alpha {alpha}, R = {r} h (Stokes layer {:.2} h, probe at 2.5 h), {} steps; \
                 the two-probe extrapolation of the exact field gives {:.0} % of it",
                2f64.sqrt() * r / alpha,
                res.steps,
                100.0 * res.tawss_probed_analytic_pa / res.tawss_analytic_pa
            )),
        );
        out.push(Check::new(
            format!("tawss_worst_vertex_error_boundary_layer_alpha{alpha}_r{r}h"),
            "1",
            res.tawss_worst_vertex_error,
            0.0,
            Tolerance::AtMost { max: 0.03 },
        ));
    }
    Ok(out)
}

fn moving_wall_mass_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let mut setups = vec![
        moving_wall_mass::ContractionSetup::quick(),
        moving_wall_mass::ContractionSetup::quick_warm_started(),
    ];
    if level == Level::Full {
        setups.push(moving_wall_mass::ContractionSetup {
            radius_cells: 18.0,
            contraction_steps: 900,
            ..moving_wall_mass::ContractionSetup::quick()
        });
    }
    let mut out = Vec::new();
    for s in setups {
        let r = moving_wall_mass::run(s)?;
        out.push(
            Check::new(
                format!(
                    "ejected_volume_a{}h{}_ml",
                    s.radius_cells,
                    if s.warm_start { "_warm_started" } else { "" }
                ),
                "mL",
                r.ejected_volume_m3 * 1e6,
                r.displaced_volume_m3 * 1e6,
                Tolerance::Relative { rel: 0.01 },
            )
            .with_note(format!(
                "a = {} h, {} forcing iteration(s){}, {} steps, {} markers, EDV {:.2} mL, peak outflow speed {:.4} (lattice)",
                s.radius_cells,
                s.forcing_iterations,
                if s.warm_start { " warm-started" } else { "" },
                r.steps,
                r.markers,
                r.initial_volume_m3 * 1e6,
                r.peak_outflow_lattice_speed
            )),
        );
    }
    Ok(out)
}

/// Resolution, cost and coupling effort of a Turek-Hron run, for the notes.
fn turek_hron_note(r: &TurekHronRun) -> String {
    format!(
        "D = {} h (h = {:.2} mm), grid {:?}, dt {:.3e} s, tau {:.3}, {} steps, {} markers, FE {} hex8, {:.1} FE sub-steps per step; \
         coupling iterations mean {:.2}, max {}; wall {:.0} s (fluid passes {:.0} s, FE {:.0} s, checkpoints {:.0} s)",
        r.setup.diameter_cells,
        r.dx_m * 1e3,
        r.dims,
        r.dt_s,
        r.tau,
        r.steps,
        r.markers,
        r.fe_elements,
        r.fe_substeps_per_step,
        r.mean_iterations,
        r.max_iterations,
        r.wall_s,
        r.fluid_pass_s,
        r.structure_s,
        r.checkpoint_s
    )
}

/// FSI1 relative tolerances (drag, lift, uy(A)) at a resolution.
///
/// D = 20 h (`--full`): the "within a few per cent", 5 %.
/// D = 10 h (quick, the CI size: the flag is 2 lattice spacings thick and
/// the cylinder 10 across): 15 / 10 / 5 %, wide for the resolution error
/// (measured +8.9 / +3.6 / -3.8 %; D = 20 h: +4.0 / +1.1 / -2.8 %). ux(A) (2.3e-5 m, a quarter of a lattice spacing at
/// D = 10 h) is only checked for its sign and magnitude: within (0, 2]
/// times the reference.
fn fsi1_tolerances(diameter_cells: usize) -> [f64; 3] {
    if diameter_cells >= FSI1_DIAMETER_CELLS[1] {
        [0.05, 0.05, 0.05]
    } else {
        [0.15, 0.10, 0.05]
    }
}

/// The steady values of FSI1 at `d` cells per diameter: (drag, lift,
/// uy(A), ux(A)) and the checks of that resolution.
fn fsi1_at(d: usize) -> anyhow::Result<([f64; 4], Vec<Check>)> {
    let setup = TurekHronSetup::fsi1(d);
    let window = setup.steady.map_or(1.0, |s| s.window_s);
    let r = turek_hron::run(setup)?;
    let m = r.mean_over_last(window);
    let note = format!(
        "{}; steady {} (mean over the last {window} s); neo-Hookean flag with SVK's E, nu",
        turek_hron_note(&r),
        r.settled_at_s
            .map_or("not reached by the end time".to_string(), |t| format!(
                "at t = {t:.2} s"
            ))
    );
    let [drag, lift, uy] = fsi1_tolerances(d);
    let checks = vec![
        // NaN (never passes) when the run did not settle: the values below
        // are then the last window's, not a steady state's
        Check::new(
            format!("settled_d{d}h_s"),
            "s",
            r.settled_at_s.unwrap_or(f64::NAN),
            setup.end_time_s,
            Tolerance::AtMost {
                max: setup.end_time_s,
            },
        )
        .with_note(note),
        Check::new(
            format!("drag_d{d}h_n_m"),
            "N/m",
            m.drag_n_m,
            reference::FSI1_DRAG_N_M,
            Tolerance::Relative { rel: drag },
        ),
        Check::new(
            format!("lift_d{d}h_n_m"),
            "N/m",
            m.lift_n_m,
            reference::FSI1_LIFT_N_M,
            Tolerance::Relative { rel: lift },
        ),
        Check::new(
            format!("uy_a_d{d}h_m"),
            "m",
            m.uy_a_m,
            reference::FSI1_UY_A_M,
            Tolerance::Relative { rel: uy },
        ),
        Check::new(
            format!("ux_a_d{d}h_m"),
            "m",
            m.ux_a_m,
            reference::FSI1_UX_A_M,
            Tolerance::Range {
                lo: 0.0,
                hi: 2.0 * reference::FSI1_UX_A_M,
            },
        )
        .with_note(format!(
            "{:.4} lattice spacings: only its sign and magnitude are checked",
            m.ux_a_m / r.dx_m
        )),
    ];
    Ok(([m.drag_n_m, m.lift_n_m, m.uy_a_m, m.ux_a_m], checks))
}

/// Quick: D = 10 h. `--full`: D = 10 h and 20 h, and the first-order
/// Richardson extrapolation $2 v_{20} - v_{10}$ of each value (the
/// immersed boundary is first-order in $h$; the
/// order is assumed, two grids cannot measure it), within 3 % for drag,
/// lift and uy(A) and 10 % for ux(A).
fn turek_hron_fsi1_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let (coarse, mut out) = fsi1_at(FSI1_DIAMETER_CELLS[0])?;
    if level == Level::Quick {
        return Ok(out);
    }
    let (fine, checks) = fsi1_at(FSI1_DIAMETER_CELLS[1])?;
    out.extend(checks);
    let refs = [
        (
            "drag_extrapolated_n_m",
            "N/m",
            reference::FSI1_DRAG_N_M,
            0.03,
        ),
        (
            "lift_extrapolated_n_m",
            "N/m",
            reference::FSI1_LIFT_N_M,
            0.03,
        ),
        ("uy_a_extrapolated_m", "m", reference::FSI1_UY_A_M, 0.03),
        ("ux_a_extrapolated_m", "m", reference::FSI1_UX_A_M, 0.10),
    ];
    for (k, (name, unit, reference, rel)) in refs.into_iter().enumerate() {
        out.push(
            Check::new(
                name,
                unit,
                2.0 * fine[k] - coarse[k],
                reference,
                Tolerance::Relative { rel },
            )
            .with_note(format!(
                "2 v(D = {} h) - v(D = {} h): first order assumed",
                FSI1_DIAMETER_CELLS[1], FSI1_DIAMETER_CELLS[0]
            )),
        );
    }
    Ok(out)
}

fn turek_hron_fsi3_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    anyhow::ensure!(
        level == Level::Full,
        "turek-hron-fsi3 runs only with --full"
    );
    let setup = TurekHronSetup::fsi3(FSI3_DIAMETER_CELLS);
    let r = turek_hron::run(setup)?;
    anyhow::ensure!(
        r.fe_added_mass_kg == 0.0,
        "FSI3 is dynamic: the flag must keep its mass, but mass scaling added {} kg",
        r.fe_added_mass_kg
    );
    // the periodic state: the last 2 s (10 periods of uy)
    let from = setup.end_time_s - 2.0;
    let note = turek_hron_note(&r);
    let mut out = Vec::new();
    let quantities: [(
        &str,
        &str,
        turek_hron::SampleQuantity,
        turek_hron::Oscillation,
    ); 3] = [
        ("uy_a", "m", |s| s.uy_a_m, reference::FSI3_UY_A),
        ("drag", "N/m", |s| s.drag_n_m, reference::FSI3_DRAG),
        ("lift", "N/m", |s| s.lift_n_m, reference::FSI3_LIFT),
    ];
    for (name, unit, quantity, reference) in quantities {
        let o = r.oscillation(from, quantity).ok_or_else(|| {
            anyhow::anyhow!("FSI3 {name}: fewer than two full periods after t = {from} s")
        })?;
        // a mean much smaller than the amplitude (uy, lift) is checked
        // against 10 % of the amplitude, not of itself
        let mean_tolerance = if reference.mean.abs() < reference.amplitude {
            Tolerance::Absolute {
                abs: 0.1 * reference.amplitude,
            }
        } else {
            Tolerance::Relative { rel: 0.1 }
        };
        out.push(
            Check::new(
                format!("{name}_mean"),
                unit,
                o.mean,
                reference.mean,
                mean_tolerance,
            )
            .with_note(if out.is_empty() {
                note.clone()
            } else {
                String::new()
            }),
        );
        out.push(Check::new(
            format!("{name}_amplitude"),
            unit,
            o.amplitude,
            reference.amplitude,
            Tolerance::Relative { rel: 0.1 },
        ));
        out.push(Check::new(
            format!("{name}_frequency"),
            "Hz",
            o.frequency_hz,
            reference.frequency_hz,
            Tolerance::Relative { rel: 0.1 },
        ));
    }
    if let Some(o) = r.oscillation(from, |s| s.ux_a_m) {
        out.push(
            Check::new(
                "ux_a_amplitude",
                "m",
                o.amplitude,
                reference::FSI3_UX_A.amplitude,
                Tolerance::Relative { rel: 0.1 },
            )
            .with_note(format!(
                "ux(A) mean {:.3e} m (reference {:.3e}), frequency {:.2} Hz (reference {:.1})",
                o.mean,
                reference::FSI3_UX_A.mean,
                o.frequency_hz,
                reference::FSI3_UX_A.frequency_hz
            )),
        );
    }
    Ok(out)
}

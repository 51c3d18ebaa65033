//! Verification problems of the `coupling` crate. The set-ups live in
//! `coupling::problems`; this file picks the resolutions and compares.

use super::{Check, Level, Problem, Tolerance};
use coupling::problems::{ib_poiseuille, moving_wall_mass};

pub fn problems() -> Vec<Problem> {
    vec![
        Problem {
            name: "ib-poiseuille",
            description: "pipe flow with an immersed-boundary wall off the grid: WSS (two-probe) within 3 % of R/2 |dp/dz| (R = 8 h; 16 h with --full)",
            run: ib_poiseuille_problem,
        },
        Problem {
            name: "ib-womersley",
            description: "oscillating pipe flow (alpha 4) with an immersed wall: TAWSS over a period within 3 % of (2/pi)|tau_hat| (R = 8 h; 12 h with --full), OSI 1/2",
            run: ib_womersley_problem,
        },
        Problem {
            name: "moving-wall-mass",
            description: "prescribed contracting half-ellipsoid (IB, one way): ejected volume = displaced volume within 1 % (a = 12 h; 18 h with --full)",
            run: moving_wall_mass_problem,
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
            "R = {r} h, h = {:.3} mm, {} steps, {} markers, Peskin 4, 5 forcing iterations, probes 2.5 h / 3.5 h; \
             marker traction {:.4e} Pa vs G A/(2 pi R) {:.4e} Pa (fictitious outer counter-flow); Q / Q_analytic = {:.3}",
            res.dx_m * 1e3,
            res.steps,
            res.markers,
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
    let radii: &[f64] = if level == Level::Full {
        &[8.0, 12.0]
    } else {
        &[8.0]
    };
    let mut out = Vec::new();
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
                "alpha 4, R = {r} h, 4 periods ({} steps), TAWSS over the last; analytic (2/pi) G R |J1(L)/(L J0(L))|",
                res.steps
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
    Ok(out)
}

fn moving_wall_mass_problem(level: Level) -> anyhow::Result<Vec<Check>> {
    let setups: Vec<moving_wall_mass::ContractionSetup> = if level == Level::Full {
        vec![
            moving_wall_mass::ContractionSetup::quick(),
            moving_wall_mass::ContractionSetup {
                radius_cells: 18.0,
                contraction_steps: 900,
                ..moving_wall_mass::ContractionSetup::quick()
            },
        ]
    } else {
        vec![moving_wall_mass::ContractionSetup::quick()]
    };
    let mut out = Vec::new();
    for s in setups {
        let r = moving_wall_mass::run(s)?;
        out.push(
            Check::new(
                format!("ejected_volume_a{}h_ml", s.radius_cells),
                "mL",
                r.ejected_volume_m3 * 1e6,
                r.displaced_volume_m3 * 1e6,
                Tolerance::Relative { rel: 0.01 },
            )
            .with_note(format!(
                "a = {} h, {} steps, {} markers, EDV {:.2} mL, peak outflow speed {:.4} (lattice)",
                s.radius_cells,
                r.steps,
                r.markers,
                r.initial_volume_m3 * 1e6,
                r.peak_outflow_lattice_speed
            )),
        );
    }
    Ok(out)
}

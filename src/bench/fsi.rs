//! `systole bench fsi` and `systole bench fsi-full`: wall time, stage
//! shares and peak memory of the systolic FSI case at the coarse (1.6 mm)
//! and the paper's (0.8 mm) resolution.
//!
//! A whole run is 15,000 (coarse) or 30,000 (paper) steps. `fsi` runs the
//! coarse case whole (about 3 minutes) and measures its wall time; of the
//! paper-size case it takes 100 steps unmeasured, then measures 500 and
//! projects the whole run from their time per step; the figures say which
//! is which. That projection runs low (2026-12-25: 18.65 min projected,
//! 23.30 min measured): over steps 100-600 the coupling takes 1.08 passes
//! per step and the FE one step per pass, over the whole run 1.165 and
//! 1.26 (the wall's stable step shrinks as it contracts), and every stage,
//! the lattice's too, took longer per step, so this VM's speed is part of
//! it. `fsi-full` runs the paper-size case whole (22-23 minutes) and
//! measures it: the figure the 15-minute goal is checked against.

use std::time::Instant;

use super::{Bench, Figure};
use crate::case::Case;
use coupling::systole::{Systole, SystoleTimes};

pub fn benches() -> Vec<Bench> {
    vec![
        Bench {
            name: "fsi",
            description: "systolic FSI, seed 1 optimized design: ms per coupling step, stage shares (LBM, IB, FE, coupling), wall time of the whole run (measured at 1.6 mm, cases/systolic_optimized.toml, about 3 min; projected from 500 steps after 100 at 0.8 mm, cases/systolic_optimized_fine.toml, which runs low: see fsi-full) and peak memory",
            run,
        },
        Bench {
            name: "fsi-full",
            description: "systolic FSI at the paper's resolution (0.8 mm, cases/systolic_optimized_fine.toml) run whole and measured, 22-23 min on 2 cores: ms per coupling step, stage shares, wall time, peak memory",
            run: run_full,
        },
    ]
}

/// Peak resident memory of this process [bytes] (Linux VmHWM).
fn peak_memory_bytes() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

fn run() -> anyhow::Result<Vec<Figure>> {
    let mut figs = measure("coarse", "systolic_optimized.toml", 0, None)?;
    figs.extend(measure(
        "paper",
        "systolic_optimized_fine.toml",
        100,
        Some(500),
    )?);
    Ok(figs)
}

fn run_full() -> anyhow::Result<Vec<Figure>> {
    measure("paper", "systolic_optimized_fine.toml", 0, None)
}

/// The figures of one case (`file` in `cases/`) under `label`: `warm_up`
/// steps unmeasured, then `steps` measured (`None`: the rest of the run;
/// a whole run from step 0 is reported as measured, anything else as a
/// projection).
fn measure(
    label: &str,
    file: &str,
    warm_up: u64,
    steps: Option<u64>,
) -> anyhow::Result<Vec<Figure>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let mut figs = Vec::new();
    let case = Case::load(&root.join(file)).map_err(|e| anyhow::anyhow!("{file}: {e}"))?;
    let setup = crate::run::fsi::setup(&case).map_err(|e| anyhow::anyhow!("{e}"))?;
    let t0 = Instant::now();
    let mut sys: Systole<f32> = Systole::new(setup)?;
    let build_s = t0.elapsed().as_secs_f64();
    let total = sys.total_steps();
    let warm_up = warm_up.min(total);
    let steps = steps.unwrap_or(total).min(total - warm_up);
    for _ in 0..warm_up {
        sys.step()?;
    }
    let (t0, iterations0, fe_steps0) = (sys.times, sys.iterations_total, sys.structure.steps);
    let t1 = Instant::now();
    for _ in 0..steps {
        sys.step()?;
    }
    let wall = t1.elapsed().as_secs_f64();
    let per_step = wall / steps as f64;
    let t = sys.times;
    let t = SystoleTimes {
        fluid_pass_s: t.fluid_pass_s - t0.fluid_pass_s,
        ib_s: t.ib_s - t0.ib_s,
        structure_s: t.structure_s - t0.structure_s,
        coupling_s: t.coupling_s - t0.coupling_s,
        post_s: t.post_s - t0.post_s,
        checkpoint_s: t.checkpoint_s - t0.checkpoint_s,
    };
    let lbm = t.fluid_pass_s - t.ib_s;
    let share = |x: f64| x / wall;
    let d = sys.grid().dims;
    let note = format!(
        "{} x {} x {} lattice, {} markers, {} surface nodes, {steps} of {total} steps measured after {warm_up}",
        d[0],
        d[1],
        d[2],
        sys.wall.markers.len(),
        sys.surface_nodes.len()
    );
    figs.push(Figure::new(format!("{label}_ms_per_step"), 1e3 * per_step, "ms").with_note(note));
    figs.push(Figure::new(
        format!("{label}_coupling_iterations_per_step"),
        (sys.iterations_total - iterations0) as f64 / steps as f64,
        "1",
    ));
    figs.push(
        Figure::new(
            format!("{label}_fe_steps_per_pass"),
            (sys.structure.steps - fe_steps0) as f64 / steps.max(1) as f64,
            "1",
        )
        .with_note(format!(
            "{} hexahedra; explicit steps per structure pass",
            sys.structure.model.mesh.elements.len()
        )),
    );
    figs.push(
        Figure::new(
            format!("{label}_fe_stable_dt_ratio"),
            sys.structure.dt_s / sys.dt_s(),
            "1",
        )
        .with_note(
            "the FE's stable step over the coupling step, at the end (below 1: two steps per pass)",
        ),
    );
    if steps == total && warm_up == 0 {
        figs.push(
            Figure::new(format!("{label}_run_min"), (wall + build_s) / 60.0, "min")
                .with_note("measured: the whole run, set-up included (no output files)"),
        );
    } else {
        figs.push(
            Figure::new(
                format!("{label}_projected_run_min"),
                per_step * total as f64 / 60.0 + build_s / 60.0,
                "min",
            )
            .with_note("projected: time per measured step x steps of the whole run, plus set-up"),
        );
    }
    figs.push(Figure::new(format!("{label}_setup_s"), build_s, "s"));
    figs.push(Figure::new(format!("{label}_share_lbm"), share(lbm), "1"));
    figs.push(Figure::new(format!("{label}_share_ib"), share(t.ib_s), "1"));
    figs.push(Figure::new(
        format!("{label}_share_fe"),
        share(t.structure_s),
        "1",
    ));
    figs.push(
        Figure::new(
            format!("{label}_share_coupling"),
            share(t.coupling_s + t.checkpoint_s),
            "1",
        )
        .with_note("acceleration, residuals, checkpoint saves and restores"),
    );
    figs.push(
        Figure::new(format!("{label}_share_post"), share(t.post_s), "1")
            .with_note("sensors, particles, WSS"),
    );
    if let Some(m) = peak_memory_bytes() {
        figs.push(
            Figure::new(
                format!("{label}_peak_memory_gib"),
                m / (1u64 << 30) as f64,
                "GiB",
            )
            .with_note("process peak (VmHWM) after this case"),
        );
    }
    Ok(figs)
}

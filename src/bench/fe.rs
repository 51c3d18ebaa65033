//! Benchmarks of the `fe` crate: the seeds' LV at about 100,000 elements,
//! quasi-static Newton solve and explicit step cost, on 1 and 2 threads.
//!
//! The static solve is the one of every implicit run ([`fe::StaticSolver`]
//! with default settings but a single load increment): nested-dissection
//! ordering, symbolic Cholesky once, numeric Cholesky of the first tangent,
//! then Newton steps by conjugate gradients preconditioned with that factor
//! (see [`fe::solver::linear::FactorReuse`]). Wall and CPU times are both
//! reported: on a shared machine the CPU time is the steadier figure.
//!
//! Then seed 1's optimized design as shipped (`cases/seed1_optimized.toml`:
//! the case mesh, 27 actuator sub-points per Gauss octant): its no-load
//! solve (dLVV, rotation) and its blocked solve (dLVP), wall and CPU time on
//! 1 and 2 threads, with the figures the solves give.

use std::time::Instant;

use super::{Bench, Figure, cpu_seconds};
use fe::solver::explicit::{ExplicitDynamics, ExplicitSettings};
use fe::{StaticSettings, StaticSolver};

pub fn benches() -> Vec<Bench> {
    vec![Bench {
        name: "fe",
        description: "LV (Ecoflex, 99,840 Q1/P0 hexahedra, 2 kPa endocardial pressure, base fixed): assembly, Cholesky factorization, Newton iterations, total static solve (wall and CPU); explicit step cost per element; 1 vs 2 threads. Seed 1's optimized design as shipped (cases/seed1_optimized.toml): no-load and blocked solves, wall and CPU, 1 vs 2 threads",
        run,
    }]
}

/// Divisions (circumferential, longitudinal, transmural) of the benchmark LV.
const DIVISIONS: [usize; 3] = [120, 104, 8];

fn run() -> anyhow::Result<Vec<Figure>> {
    let mut figs = Vec::new();
    let model = fe::verification::seed_lv_model(DIVISIONS, 2000.0)?;
    let ne = model.mesh.elements.len();
    figs.push(Figure::new("elements", ne as f64, "1"));
    figs.push(Figure::new("dofs", model.dofs() as f64, "1"));
    for threads in [2usize, 1] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let t = format!("{threads}threads");
        let cpu0 = cpu_seconds();
        let (stats, setup_s) = pool.install(|| -> anyhow::Result<_> {
            let t0 = Instant::now();
            let settings = StaticSettings {
                initial_increment: 1.0,
                ..Default::default()
            };
            let mut solver = StaticSolver::new(&model, settings)?;
            let setup = t0.elapsed().as_secs_f64();
            let sol = solver.solve(&model)?;
            Ok((sol.stats, setup))
        })?;
        let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| b - a);
        if threads == 2 {
            figs.push(
                Figure::new("cholesky_factor_entries", stats.factor_entries as f64, "1")
                    .with_note("nested dissection (METIS) of the node graph"),
            );
            figs.push(Figure::new(
                "cholesky_factor_gflop",
                stats.factor_flops * 1e-9,
                "GFlop",
            ));
        }
        figs.push(
            Figure::new(format!("static_setup_{t}_s"), setup_s, "s")
                .with_note("pattern, coloring, scatter tables"),
        );
        figs.push(
            Figure::new(
                format!("assembly_{t}_s"),
                stats.assembly_seconds / stats.assemblies.max(1) as f64,
                "s",
            )
            .with_note(format!(
                "per tangent assembly; {} tangents, line-search residuals included in the average",
                stats.assemblies
            )),
        );
        figs.push(
            Figure::new(
                format!("ordering_symbolic_{t}_s"),
                stats.symbolic_seconds,
                "s",
            )
            .with_note("METIS NodeND + symbolic Cholesky, once per pattern"),
        );
        let nf = (stats.cholesky_factorizations + stats.lu_factorizations).max(1);
        figs.push(
            Figure::new(
                format!("factorization_{t}_s"),
                stats.numeric_factor_seconds / nf as f64,
                "s",
            )
            .with_note(format!(
                "per numeric factorization + solve; {} Cholesky, {} LU",
                stats.cholesky_factorizations, stats.lu_factorizations
            )),
        );
        figs.push(
            Figure::new(format!("cg_solves_{t}_s"), stats.cg_seconds, "s").with_note(format!(
                "{} Newton steps by CG with the first factor, {} CG iterations",
                stats.reused_factor_solves, stats.cg_iterations
            )),
        );
        figs.push(
            Figure::new(
                format!("newton_iterations_{t}"),
                stats.newton_iterations as f64,
                "1",
            )
            .with_note(format!(
                "{} load steps, {} cut-backs",
                stats.load_steps, stats.cutbacks
            )),
        );
        figs.push(
            Figure::new(
                format!("static_solve_{t}_s"),
                stats.total_seconds + setup_s,
                "s",
            )
            .with_note("wall; goal < 60 s on 2 cores"),
        );
        if let Some(c) = cpu {
            figs.push(
                Figure::new(format!("static_solve_{t}_cpu_s"), c, "s")
                    .with_note("user + system CPU of the static solve, all threads"),
            );
        }
        let per_el = pool.install(|| -> anyhow::Result<f64> {
            let mut ex = ExplicitDynamics::new(model.clone(), ExplicitSettings::default())?;
            ex.set_load_factor(1.0);
            let dt = ex.dt_s;
            ex.advance(5.0 * dt, &[])?;
            let s0 = ex.steps;
            let t0 = Instant::now();
            ex.advance(40.0 * dt, &[])?;
            let el = t0.elapsed().as_secs_f64();
            Ok(el / ((ex.steps - s0) as f64 * ne as f64))
        })?;
        figs.push(
            Figure::new(
                format!("explicit_step_per_element_{t}_ns"),
                per_el * 1e9,
                "ns",
            )
            .with_note("central difference, internal force with bulk viscosity, lumped mass"),
        );
    }
    figs.extend(optimized_design()?);
    Ok(figs)
}

/// The shipped optimized design: no-load and blocked solves on 2 and 1
/// threads.
fn optimized_design() -> anyhow::Result<Vec<Figure>> {
    use fe::myocardium::{CavityMode, Myocardium};
    let (design, k) = crate::run::myocardium::shipped_design(
        include_str!("../../cases/seed1_optimized.toml"),
        "cases/seed1_optimized.toml",
    )?;
    let mut figs = Vec::new();
    for threads in [2usize, 1] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let t = format!("{threads}threads");
        for (mode, cavity) in [
            ("noload", CavityMode::NoLoad),
            ("blocked", CavityMode::Blocked { bulk_modulus_pa: k }),
        ] {
            let d = Myocardium {
                cavity,
                ..design.clone()
            };
            let cpu0 = cpu_seconds();
            let t0 = Instant::now();
            let (built, r) = pool.install(|| d.run(&StaticSettings::default()))?;
            let wall = t0.elapsed().as_secs_f64();
            let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| b - a);
            let st = &r.solution.stats;
            if threads == 2 {
                let result = match mode {
                    "noload" => {
                        Figure::new("optimized_dlvv_pct", r.dlvv_percent, "%").with_note(format!(
                            "sub-apical rotation {:.2} +- {:.2} deg; {} hexahedra, {} actuators",
                            r.rotations[0].mean_deg,
                            r.rotations[0].sd_deg,
                            built.model.mesh.elements.len(),
                            built.actuators.len()
                        ))
                    }
                    _ => {
                        let f = Figure::new("optimized_dlvp_mmhg", r.dlvp_mmhg, "mmHg");
                        match r.blocked_pressure_passed_maximum() {
                            Some((lambda, peak)) => f.with_note(format!(
                                "past the blocked pressure's maximum, {peak:.1} mmHg at activation {lambda:.3}"
                            )),
                            None => f,
                        }
                    }
                };
                figs.push(result);
            }
            figs.push(
                Figure::new(format!("optimized_{mode}_solve_{t}_s"), wall, "s").with_note(format!(
                    "wall, set-up included; {} load steps, {} cut-backs, {} Newton iterations{}",
                    st.load_steps,
                    st.cutbacks,
                    st.newton_iterations,
                    match st.stabilized_from {
                        Some(l) => format!(", stabilized from load factor {l:.3}"),
                        None => String::new(),
                    }
                )),
            );
            if let Some(c) = cpu {
                figs.push(Figure::new(
                    format!("optimized_{mode}_solve_{t}_cpu_s"),
                    c,
                    "s",
                ));
            }
        }
    }
    Ok(figs)
}

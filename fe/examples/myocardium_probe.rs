//! Diagnosis aid: solves seed 1's optimized or endo + mid design (no load)
//! at a given activation on a given mesh and prints the solver history and
//! the state's worst spots: the smallest element dilatation, the smallest
//! principal stretch, and the sharpest fold of the endocardium (the largest
//! angle between the normals of two endocardial facets sharing an edge).
//! Usage: myocardium_probe optimized|endo_mid NC NL NT ACTIVATION [STRAIN]
//! (blocked cavity, K = 2.4 MPa, with PROBE_BLOCKED set; a prescribed cavity
//! pressure with PROBE_PRESSURE_MMHG; else no load;
//! PROBE_NO_CONTACT switches the endocardial self-contact off;
//! PROBE_MAX_INCREMENT caps the load increment, a fraction of the ramp;
//! PROBE_WORST sets how many of the most compressed elements are listed, 6
//! by default)
use fe::StaticSettings;
use fe::myocardium::{CavityMode, LvMesh, presets};
use std::collections::HashMap;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let n = |i: usize, d: usize| a.get(i).map_or(d, |v| v.parse().expect("integer"));
    let mesh = LvMesh {
        circumferential: n(1, 24),
        longitudinal: n(2, 10),
        transmural: n(3, 3),
        apex: if std::env::var("APEX").as_deref() == Ok("square") {
            fe::mesh::ApexCap::Square
        } else {
            fe::mesh::ApexCap::Pole
        },
    };
    let act: f64 = a.get(4).map_or(1.0, |v| v.parse().expect("number"));
    let s: f64 = a.get(5).map_or(0.3116, |v| v.parse().expect("number"));
    let cavity = if let Ok(p) = std::env::var("PROBE_PRESSURE_MMHG") {
        CavityMode::Prescribed {
            pressure_pa: p.parse::<f64>().expect("PROBE_PRESSURE_MMHG: a number")
                * fe::cavity::PA_PER_MMHG,
        }
    } else if std::env::var("PROBE_BLOCKED").is_ok() {
        CavityMode::Blocked {
            bulk_modulus_pa: 2.4e6,
        }
    } else {
        CavityMode::NoLoad
    };
    let mut design = match a.first().map(String::as_str) {
        Some("endo_mid") => presets::seed1_endo_mid(mesh, s, cavity),
        _ => presets::seed1_optimized(mesh, s, cavity),
    };
    design.activation = act;
    if std::env::var("PROBE_NO_CONTACT").is_ok() {
        design.self_contact = None;
    }
    let built = design.build().expect("build");
    let mut settings = StaticSettings::default();
    if let Ok(v) = std::env::var("PROBE_MAX_INCREMENT") {
        settings.max_increment = v.parse().expect("PROBE_MAX_INCREMENT: a load fraction");
        settings.initial_increment = settings.initial_increment.min(settings.max_increment);
    }
    if std::env::var("PROBE_LU").is_ok() {
        settings.linear_solver = fe::solver::linear::LinearSolverKind::Lu;
    }
    let mut solver = fe::StaticSolver::new(&built.model, settings).unwrap();
    let sol = match solver.solve(&built.model) {
        Ok(s) => s,
        Err(e) => {
            println!("failed: {e}");
            std::process::exit(1);
        }
    };
    let st = sol.stats.clone();
    println!(
        "steps {} cutbacks {} newton {} wall {:.1} s",
        st.load_steps, st.cutbacks, st.newton_iterations, st.total_seconds
    );
    println!("history {:?}", st.history);
    let pressures: Vec<String> = st
        .cavity_pressure_history_pa
        .iter()
        .map(|(lambda, p)| format!("({:.4}, {:.2})", lambda * act, p / fe::cavity::PA_PER_MMHG))
        .collect();
    println!(
        "cavity pressure (activation, mmHg): {}",
        pressures.join(" ")
    );
    if let Some((lambda, p)) = fe::myocardium::largest_sample(&st.cavity_pressure_history_pa)
        .map(|i| st.cavity_pressure_history_pa[i])
    {
        println!(
            "blocked pressure peak {:.2} mmHg at activation {:.4}",
            p / fe::cavity::PA_PER_MMHG,
            lambda * act
        );
    }
    println!(
        "self-contact: {} pattern rebuilds, {} repeated solves, {} nodes in contact at the end, largest overlap {:.3} mm (matrix entries {})",
        st.contact_pattern_rebuilds,
        st.contact_rounds,
        st.contact_active_pairs,
        1e3 * st.contact_max_overlap_m,
        st.matrix_entries
    );
    println!(
        "factorizations: {} Cholesky, {} LU, {} LBLt ({:.2} s numeric); {} CG solves with an earlier factor, {} CG iterations ({:.2} s); assembly {:.2} s over {} tangents",
        st.cholesky_factorizations,
        st.lu_factorizations,
        st.indefinite_factorizations,
        st.numeric_factor_seconds,
        st.reused_factor_solves,
        st.cg_iterations,
        st.cg_seconds,
        st.assembly_seconds,
        st.assemblies
    );
    println!(
        "stabilized from {:?}, c {:.3e} Pa, dissipated {:.3e} J of strain energy {:.3e} J ({:.2} %), relaxation steps {}",
        st.stabilized_from,
        st.stabilization_coefficient,
        st.stabilization_dissipation,
        st.strain_energy,
        100.0 * st.stabilization_dissipation / st.strain_energy.max(1e-300),
        st.relaxation_steps
    );
    let (je, jmin) = sol
        .mean_dilatation
        .iter()
        .enumerate()
        .fold((0, f64::MAX), |b, (e, &j)| if j < b.1 { (e, j) } else { b });
    let (se, smin) = sol
        .principal_stretches
        .iter()
        .enumerate()
        .fold(
            (0, f64::MAX),
            |b, (e, p)| if p[2] < b.1 { (e, p[2]) } else { b },
        );
    println!("min Jbar {jmin:.4} (element {je}); min stretch {smin:.4} (element {se})");
    let mut by_stretch: Vec<(f64, usize)> = sol
        .principal_stretches
        .iter()
        .enumerate()
        .map(|(e, p)| (p[2], e))
        .collect();
    by_stretch.sort_by(|a, b| a.0.total_cmp(&b.0));
    let m = &built.model.mesh;
    let crushed = by_stretch.iter().filter(|(l, _)| *l < 0.2).count();
    println!("elements with a principal stretch below 0.2: {crushed}");
    let worst =
        std::env::var("PROBE_WORST").map_or(6, |v| v.parse().expect("PROBE_WORST: a count"));
    for (l, e) in by_stretch.iter().take(worst) {
        let el = &m.elements[*e];
        let c: [f64; 3] = std::array::from_fn(|i| {
            el.iter().map(|&p| m.nodes[p][i]).sum::<f64>() / el.len() as f64
        });
        let sets: Vec<&String> = sol
            .element_sets
            .iter()
            .filter(|(_, v)| v.contains(e))
            .map(|(k, _)| k)
            .collect();
        println!(
            "stretch {l:.3} J {:.3} at element {e}: ref z {:.1} mm, r {:.1} mm, azimuth {:.0} deg, sets {sets:?}",
            sol.mean_dilatation[*e],
            1e3 * c[2],
            1e3 * (c[0] * c[0] + c[1] * c[1]).sqrt(),
            c[1].atan2(c[0]).to_degrees()
        );
    }
    let faces = built.model.mesh.surface_set("endo").unwrap();
    let x = &sol.position;
    let normal = |f: &[usize; 4]| {
        let d1: [f64; 3] = std::array::from_fn(|i| x[f[2]][i] - x[f[0]][i]);
        let d2: [f64; 3] = std::array::from_fn(|i| x[f[3]][i] - x[f[1]][i]);
        let c = [
            d1[1] * d2[2] - d1[2] * d2[1],
            d1[2] * d2[0] - d1[0] * d2[2],
            d1[0] * d2[1] - d1[1] * d2[0],
        ];
        let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt().max(1e-300);
        [c[0] / l, c[1] / l, c[2] / l]
    };
    let mut edges: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (k, f) in faces.iter().enumerate() {
        for e in 0..4 {
            let (p, q) = (f[e], f[(e + 1) % 4]);
            if p != q {
                edges.entry((p.min(q), p.max(q))).or_default().push(k);
            }
        }
    }
    let mut folds: Vec<(f64, usize)> = edges
        .values()
        .filter(|v| v.len() == 2)
        .map(|v| {
            let (a, b) = (normal(&faces[v[0]]), normal(&faces[v[1]]));
            let c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0);
            (c.acos().to_degrees(), v[0])
        })
        .collect();
    folds.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (ang, k) in folds.iter().take(5) {
        let f = &faces[*k];
        let c: [f64; 3] = std::array::from_fn(|i| f.iter().map(|&p| x[p][i]).sum::<f64>() / 4.0);
        let r0: [f64; 3] = std::array::from_fn(|i| {
            f.iter().map(|&p| built.model.mesh.nodes[p][i]).sum::<f64>() / 4.0
        });
        println!(
            "fold {ang:.1} deg at facet {k}: now ({:.1}, {:.1}, {:.1}) mm, ref z {:.1} mm, azimuth {:.0} deg",
            1e3 * c[0],
            1e3 * c[1],
            1e3 * c[2],
            1e3 * r0[2],
            r0[1].atan2(r0[0]).to_degrees()
        );
    }
    let res = built.evaluate(sol);
    println!(
        "endocardial self-penetration: {:?}",
        res.endocardial_penetration
    );
    println!(
        "dLVV {:.3} %, dLVP {:.2} mmHg, rotation {:.3} +- {:.3} deg",
        res.dlvv_percent, res.dlvp_mmhg, res.rotations[0].mean_deg, res.rotations[0].sd_deg
    );
}

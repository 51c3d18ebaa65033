//! Fill and factorization time of the seed LV tangent (at the reference
//! configuration) per ordering:
//! cargo run --release -p fe --example factor_probe -- 60 52 4 [threads] [solves]
//! (solves = 0: orderings and symbolic analysis only)
use fe::FillOrdering;
use fe::assembly::global::{self, Pattern};
use fe::solver::linear::{LinearSolver, LinearSolverKind};
use std::time::Instant;

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer"))
        .collect();
    let threads = a.get(3).copied().unwrap_or(2);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let model = fe::verification::seed_lv_model([a[0], a[1], a[2]], 2000.0).unwrap();
        let t = Instant::now();
        let pat = Pattern::new(&model);
        println!(
            "{} elements, {} dofs, pattern {:.3} s, {} entries",
            model.mesh.elements.len(),
            pat.n,
            t.elapsed().as_secs_f64(),
            pat.nnz()
        );
        let mut values = vec![0.0; pat.nnz()];
        let mut res = vec![0.0; pat.n];
        let t = Instant::now();
        global::assemble::<true>(&model, &pat, &model.mesh.nodes, 1.0, &mut values, &mut res)
            .unwrap();
        println!("tangent assembly {:.3} s", t.elapsed().as_secs_f64());
        for ord in [FillOrdering::NestedDissection, FillOrdering::Amd] {
            let mut lin =
                LinearSolver::new(&pat, LinearSolverKind::Cholesky, true, ord, None).unwrap();
            let solves = a.get(4).copied().unwrap_or(2);
            lin.analyze(&pat).unwrap();
            println!(
                "{ord:?}: symbolic {:.3} s, L entries {}, {:.2} GFlop",
                lin.symbolic_seconds,
                lin.factor_entries,
                lin.factor_flops * 1e-9
            );
            for k in 0..solves {
                let mut rhs = res.clone();
                let t = Instant::now();
                lin.solve(&pat, &values, &mut rhs).unwrap();
                println!(
                    "{ord:?} solve {k}: {:.3} s (symbolic {:.3} s), L entries {}, {:.2} GFlop",
                    t.elapsed().as_secs_f64(),
                    lin.symbolic_seconds,
                    lin.factor_entries,
                    lin.factor_flops * 1e-9
                );
            }
        }
    });
}

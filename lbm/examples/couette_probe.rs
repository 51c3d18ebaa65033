//! Plane Couette flow probe: still wall at the bottom, moving wall at the top
//! (moving-wall bounce-back), periodic in x and z; prints u(y) / U and the
//! deviation from the linear profile.
//! `cargo run --release -p lbm --example couette_probe -- GAP NU LID OPERATOR STEPS EVERY [NX]`.
use lbm::collision::Operator;
use lbm::problems::couette::{couette_fluid, couette_profile};

/// Argument `k`, or `default` when absent; exits with a message when it does
/// not parse.
fn arg<T: std::str::FromStr>(a: &[String], k: usize, default: T) -> T {
    match a.get(k) {
        None => default,
        Some(s) => s.parse().unwrap_or_else(|_| {
            eprintln!(
                "argument {k} ({s:?}) does not parse; usage: GAP NU LID OPERATOR STEPS EVERY [NX]"
            );
            std::process::exit(2)
        }),
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let gap: usize = arg(&a, 1, 16);
    let nu: f64 = arg(&a, 2, 0.0064);
    let lid: f64 = arg(&a, 3, 0.1);
    let name = a.get(4).map_or("rr", |s| s.as_str());
    let Some(op) = Operator::from_name(name) else {
        eprintln!("unknown operator {name:?} (bgk, trt, rr)");
        std::process::exit(2)
    };
    let steps: u64 = arg(&a, 5, 100_000);
    let every: u64 = arg(&a, 6, 10_000);
    let nx: usize = arg(&a, 7, 2);
    let n = gap + 2;
    let mut f = couette_fluid(op, gap, nx, nu, lid).unwrap();
    while f.time_step() < steps {
        f.run(every).unwrap();
        let (profile, worst) = couette_profile(&f, gap, lid);
        let prof: Vec<String> = profile.iter().map(|u| format!("{u:.4}")).collect();
        let sxy = f.viscous_stress_pa(f.cell_index([0, n / 2, 0]))[3];
        println!(
            "{} step {}: max |u - linear| {worst:.2e}, sigma_xy mid {sxy:.4e} (rho nu U/H = {:.4e}); u {}",
            op.name(),
            f.time_step(),
            nu * lid / gap as f64,
            prof.join(" ")
        );
    }
}

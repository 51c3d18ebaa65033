//! Lid-driven cavity probe (the set-up of `lbm::problems::cavity`): every
//! `EVERY` steps it prints the largest speed and where, the density range,
//! the largest second difference of u along the vertical centreline (a
//! grid-scale oscillation shows as a value near 1), and u / U at every
//! sixteenth node of that centreline, bottom to top.
//! `cargo run --release -p lbm --example cavity_probe -- RE NODES LID OPERATOR STEPS EVERY`.
//! With `TOP=1` also (u, v, rho) in the 13 rows under the lid at mid-x, with
//! `CORNER=1` (u, v) in the 6x6 cells at both lid corners, with `DUMP=1` a
//! few rows across the cavity; `RAMP=T` raises the lid speed as
//! U sin^2(pi t / 2T) over the first T steps instead of starting it at once.
use lbm::collision::Operator;
use lbm::problems::cavity::cavity_fluid;

/// Argument `k`, or `default` when absent; exits with a message when it does
/// not parse.
fn arg<T: std::str::FromStr>(a: &[String], k: usize, default: T) -> T {
    match a.get(k) {
        None => default,
        Some(s) => s.parse().unwrap_or_else(|_| {
            eprintln!(
                "argument {k} ({s:?}) does not parse; usage: RE NODES LID OPERATOR STEPS EVERY"
            );
            std::process::exit(2)
        }),
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let re: f64 = arg(&a, 1, 1000.0);
    let nodes: usize = arg(&a, 2, 64);
    let lid: f64 = arg(&a, 3, 0.1);
    let name = a.get(4).map_or("rr", |s| s.as_str());
    let Some(op) = Operator::from_name(name) else {
        eprintln!("unknown operator {name:?} (bgk, trt, rr)");
        std::process::exit(2)
    };
    let steps: u64 = arg(&a, 5, 100_000);
    let every: u64 = arg(&a, 6, 10_000);
    let nu = lid * nodes as f64 / re;
    let n = nodes + 2;
    let ramp: u64 = std::env::var("RAMP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let (mut f, lid_id) = cavity_fluid(nodes, nu, lid, op).unwrap();
    if ramp > 0 {
        f.set_wall_velocity(lid_id, [0.0; 3]).unwrap();
    }
    let mid = n / 2;
    let dump = std::env::var("DUMP").is_ok();
    while f.time_step() < steps {
        if f.time_step() < ramp {
            // lid speed U sin^2(pi t / 2 T) over the first T = RAMP steps
            for _ in 0..every {
                let t = (f.time_step() as f64 / ramp as f64).min(1.0);
                let s = (0.5 * std::f64::consts::PI * t).sin();
                f.set_wall_velocity(lid_id, [lid * s * s, 0.0, 0.0])
                    .unwrap();
                f.step().unwrap();
            }
        } else {
            f.run(every).unwrap();
        }
        let (mut rmin, mut rmax) = (f64::MAX, f64::MIN);
        for j in 1..n - 1 {
            for i in 1..n - 1 {
                let r = f.density_velocity_lattice(f.cell_index([i, j, 0])).0;
                rmin = rmin.min(r);
                rmax = rmax.max(r);
            }
        }
        let prof: Vec<String> = (1..n - 1)
            .step_by((nodes / 16).max(1))
            .map(|j| {
                let u = f.density_velocity_lattice(f.cell_index([mid, j, 0])).1[0] / lid;
                format!("{u:.3}")
            })
            .collect();
        // odd/even check along the centreline
        let u = |j: usize| f.density_velocity_lattice(f.cell_index([mid, j, 0])).1[0] / lid;
        let zig: f64 = (2..n - 2)
            .map(|j| (u(j + 1) - 2.0 * u(j) + u(j - 1)).abs())
            .fold(0.0, f64::max);
        if dump {
            for j in [n - 2, n - 3, n - 4, mid] {
                let row: Vec<String> = [1, 2, 3, 4, 5, mid, n - 6, n - 5, n - 4, n - 3, n - 2]
                    .iter()
                    .map(|&i| {
                        let (r, u) = f.density_velocity_lattice(f.cell_index([i, j, 0]));
                        format!("{:+.3}/{:+.3}/{:.3}", u[0] / lid, u[1] / lid, r)
                    })
                    .collect();
                println!("  j {j}: {}", row.join(" "));
            }
        }
        let mut umax: f64 = 0.0;
        let mut at = [0, 0];
        for j in 1..n - 1 {
            for i in 1..n - 1 {
                let u = f.density_velocity_lattice(f.cell_index([i, j, 0])).1;
                let s = (u[0] * u[0] + u[1] * u[1]).sqrt() / lid;
                if s > umax {
                    umax = s;
                    at = [i, j];
                }
            }
        }
        if std::env::var("TOP").is_ok() {
            let col: Vec<String> = (n - 14..n - 1)
                .map(|j| {
                    let (r, u) = f.density_velocity_lattice(f.cell_index([mid, j, 0]));
                    format!("{:+.3}/{:+.3}/{:.4}", u[0] / lid, u[1] / lid, r)
                })
                .collect();
            println!("  x=mid, j {}..{}: {}", n - 14, n - 2, col.join(" "));
        }
        if std::env::var("CORNER").is_ok() {
            for j in (n - 7..n - 1).rev() {
                let row: Vec<String> = (1..7)
                    .chain(n - 7..n - 1)
                    .map(|i| {
                        let u = f.density_velocity_lattice(f.cell_index([i, j, 0])).1;
                        format!("{:+.2},{:+.2}", u[0] / lid, u[1] / lid)
                    })
                    .collect();
                println!("  j {j}: {}", row.join(" "));
            }
        }
        print!("|u|max {umax:.3} at {at:?} ");
        println!(
            "{} {}: step {} rho [{rmin:.5}, {rmax:.5}] zigzag {zig:.3} u(y) {}",
            op.name(),
            re,
            f.time_step(),
            prof.join(" ")
        );
    }
}

//! Grid-scale mode next to bounce-back walls (lbm/README.md, "rr in the cavity,
//! fifth session"). Settings from the environment:
//!
//! - `MODE=couette`: a channel periodic in x (`NX` nodes), `GAP` fluid nodes
//!   between half-way walls, the top wall at `WALL` x `LID`, the bottom at
//!   `BOTTOM` x `LID`, body force `FORCE` along x (lattice), no walls with
//!   `PERIODIC=1`; started from its exact profile (`U0` added) plus a
//!   checkerboard of `AMP` x `LID` in u and v. Prints, per row, the largest
//!   second difference of u along x over `LID` (a checkerboard of amplitude a
//!   gives 4a).
//! - otherwise the lid-driven cavity of `lbm::problems::cavity` at `RE`
//!   (errors against Ghia's Re 1000 tables), `N` nodes per side, the lid
//!   held still over `STILL` cells at each end; prints the errors, u_min,
//!   u/U in the row under the lid at mid-x, that row's second difference,
//!   and the largest nu_t / nu.
//!
//! Both: `OP` (bgk, trt, rr), `LID`, `NU` (channel), `WALE` = C_w (0: off),
//! `STEPS`, `EVERY`.
//! `MODE=couette OP=rr cargo run --release -p lbm --example wall_mode_probe`.
use lbm::collision::Operator;
use lbm::fluid::{Fluid, FluidConfig};
use lbm::geometry::Shape;
use lbm::problems::cavity::{GHIA_U_1000, GHIA_V_1000, GHIA_X, GHIA_Y};

fn env<T: std::str::FromStr>(k: &str, d: T) -> T {
    std::env::var(k)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(d)
}

fn sample(f: &Fluid<f64>, l: f64, lid: f64, along_y: bool, s: f64) -> f64 {
    let p = 0.5 + s * l;
    let c = 0.5 + 0.5 * l;
    let (i0, t) = (p.floor() as usize, p - p.floor());
    let (j0, r) = (c.floor() as usize, c - c.floor());
    let val = |a: usize, b: usize| {
        let ijk = if along_y { [b, a, 0] } else { [a, b, 0] };
        let u = f.density_velocity_lattice(f.cell_index(ijk)).1;
        if along_y { u[0] } else { u[1] }
    };
    let lerp = |a: usize| (1.0 - r) * val(a, j0) + r * val(a, j0 + 1);
    ((1.0 - t) * lerp(i0) + t * lerp(i0 + 1)) / lid
}

/// largest |u(i+1) - 2u(i) + u(i-1)|/U along x in row j
fn zig_row(f: &Fluid<f64>, n: usize, j: usize, lid: f64) -> f64 {
    let u = |i: usize| f.density_velocity_lattice(f.cell_index([i, j, 0])).1[0] / lid;
    (2..n - 2)
        .map(|i| (u(i + 1) - 2.0 * u(i) + u(i - 1)).abs())
        .fold(0.0, f64::max)
}

fn main() {
    let mode: String = env("MODE", "cavity".to_string());
    let name: String = env("OP", "rr".to_string());
    let Some(op) = Operator::from_name(&name) else {
        eprintln!("unknown operator {name:?} (bgk, trt, rr)");
        std::process::exit(2)
    };
    let lid: f64 = env("LID", 0.1);
    let steps: u64 = env("STEPS", 60_000);
    let every: u64 = env("EVERY", 5_000);
    let wale: f64 = env("WALE", 0.0);
    if mode == "couette" {
        let gap: usize = env("GAP", 4);
        let nx: usize = env("NX", 64);
        let nu: f64 = env("NU", 0.0064);
        let amp: f64 = env("AMP", 0.01);
        let wall: f64 = env("WALL", 1.0);
        let u0: f64 = env("U0", 0.0);
        let periodic = env("PERIODIC", 0) == 1;
        let n = gap + 2;
        let mut cfg = FluidConfig::lattice([nx, n, 1], nu, op);
        cfg.periodic = [true, periodic, true];
        cfg.wale_cw = (wale > 0.0).then_some(wale);
        let mut f = Fluid::<f64>::new(&cfg).expect("channel set-up");
        f.close_non_periodic_faces();
        let top = (n - 1) as f64;
        let bottom: f64 = env("BOTTOM", 0.0);
        let force: f64 = env("FORCE", 0.0);
        if force != 0.0 {
            f.set_uniform_force_density([force, 0.0, 0.0]);
        }
        if bottom != 0.0 {
            f.add_obstacle(
                &Shape::Cuboid {
                    min: [-1.0, -0.5, -1.0],
                    max: [nx as f64 + 1.0, 0.5, 1.0],
                },
                [bottom * lid, 0.0, 0.0],
            )
            .unwrap();
        }
        if !periodic {
            f.add_obstacle(
                &Shape::Cuboid {
                    min: [-1.0, top - 0.5, -1.0],
                    max: [nx as f64 + 1.0, top + 0.5, 1.0],
                },
                [wall * lid, 0.0, 0.0],
            )
            .unwrap();
        }
        f.initialise(|p| {
            let (i, j) = (p[0].round() as i64, p[1].round() as i64);
            let y = (j as f64 - 0.5) / gap as f64;
            let s = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            let yy = j as f64 - 0.5;
            let poiseuille = force * yy * (gap as f64 - yy) / (2.0 * nu);
            let shear = if periodic {
                0.0
            } else {
                bottom * lid + (wall - bottom) * lid * y
            } + poiseuille;
            (1.0, [u0 + shear + amp * lid * s, amp * lid * s, 0.0])
        });
        while f.time_step() < steps {
            if let Err(e) = f.run(every) {
                println!("fault at {}: {e}", f.time_step());
                return;
            }
            let z: Vec<String> = (1..=gap)
                .map(|j| format!("{:.2e}", zig_row(&f, nx + 1, j, lid)))
                .collect();
            println!(
                "couette {} gap {gap} nu {nu} step {} zig rows {}",
                op.name(),
                f.time_step(),
                z.join(" ")
            );
        }
        return;
    }
    let re: f64 = env("RE", 1000.0);
    let nodes: usize = env("N", 64);
    let still: usize = env("STILL", 0);
    let l = nodes as f64;
    let nu = lid * l / re;
    let n = nodes + 2;
    let mut cfg = FluidConfig::lattice([n, n, 1], nu, op);
    cfg.periodic = [false, false, true];
    cfg.fault_check_interval = 1000;
    cfg.wale_cw = (wale > 0.0).then_some(wale);
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    f.close_non_periodic_faces();
    let top = (n - 1) as f64;
    f.add_obstacle(
        &Shape::Cuboid {
            min: [0.5 + still as f64, top - 0.5, -1.0],
            max: [top - 0.5 - still as f64, top + 0.5, 1.0],
        },
        [lid, 0.0, 0.0],
    )
    .unwrap();
    f.initialise(|_| (1.0, [0.0; 3]));
    while f.time_step() < steps {
        if let Err(e) = f.run(every) {
            println!("fault at {}: {e}", f.time_step());
            return;
        }
        let eu = (1..16)
            .map(|k| (sample(&f, l, lid, true, GHIA_Y[k]) - GHIA_U_1000[k]).abs())
            .fold(0.0, f64::max);
        let ev = (1..16)
            .map(|k| (sample(&f, l, lid, false, GHIA_X[k]) - GHIA_V_1000[k]).abs())
            .fold(0.0, f64::max);
        let umin = (1..=nodes)
            .map(|j| sample(&f, l, lid, true, (j as f64 - 0.5) / l))
            .fold(f64::INFINITY, f64::min);
        let u1 = f
            .density_velocity_lattice(f.cell_index([n / 2, n - 2, 0]))
            .1[0]
            / lid;
        let mut nut: f64 = 0.0;
        if wale > 0.0 {
            for j in 1..n - 1 {
                for i in 1..n - 1 {
                    nut = nut.max(f.eddy_viscosity_lattice(f.cell_index([i, j, 0])));
                }
            }
        }
        println!(
            "{} re {re} n {nodes} still {still} wale {wale} step {}: eu {eu:.4} ev {ev:.4} umin {umin:.4} u_top {u1:.3} zig top {:.3} top-1 {:.3} nut_max/nu {:.2}",
            op.name(),
            f.time_step(),
            zig_row(&f, n, n - 2, lid),
            zig_row(&f, n, n - 3, lid),
            nut / nu
        );
    }
}

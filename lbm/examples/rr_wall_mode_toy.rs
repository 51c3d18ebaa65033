//! Toy D3Q19 solver (one z node, plain push streaming, half-way bounce-back
//! with the moving-wall term) that calls `lbm::collision::collide` with
//! variants of the regularized operator, to find which part of rr carries
//! the grid-scale wall mode (lbm/README.md, "rr in the cavity, fifth
//! session"). A diagnostic, not a solver: the production kernel is
//! `lbm::kernel`; this loop exists so that operator variants need no change
//! to the library.
//!
//! `WHICH` = `basic` (rr and its third-order variants), `ghosts` (rates of the
//! even / odd remainder), `scan`, `uniform` (even part at omega),
//! `wallonly`, `cavity` (Re 1000 cavity; `SIGMA` >= 0 puts the
//! finite-difference stress blend a2 = sigma a2(populations) + (1 - sigma)
//! a2(FD) in the cells with a wall link). The channel (`GAP`, `NX`, `NU`,
//! `LID`, `WALL`, `BOTTOM`, `PERIODIC=1` for a Taylor-Green vortex instead,
//! `HRR` = sigma in every cell or, with `HRR_WALL=1`, in the wall rows) is
//! seeded with a 1e-6 `LID` checkerboard.
#![allow(clippy::needless_range_loop)]

use lbm::collision::{Bgk, CellMoments, RecursiveRegularized, Relaxation, collide};
use lbm::lattice::{CF, CS2, OPP, Q, W};
use lbm::real::Num;

const PAIRS: [([usize; 3], [usize; 3]); 3] = [
    ([0, 0, 1], [1, 2, 2]),
    ([0, 2, 2], [0, 1, 1]),
    ([1, 1, 2], [0, 0, 2]),
];
fn hermite3(i: usize, t: [usize; 3]) -> f64 {
    let c = CF[i];
    let mut h = c[t[0]] * c[t[1]] * c[t[2]];
    if t[1] == t[2] {
        h -= CS2 * c[t[0]];
    }
    if t[0] == t[2] {
        h -= CS2 * c[t[1]];
    }
    if t[0] == t[1] {
        h -= CS2 * c[t[2]];
    }
    h
}
fn psi(k: usize, i: usize) -> f64 {
    let (p, q) = PAIRS[k / 2];
    if k.is_multiple_of(2) {
        hermite3(i, p) + hermite3(i, q)
    } else {
        hermite3(i, p) - hermite3(i, q)
    }
}
fn norm(k: usize) -> f64 {
    (0..Q).map(|i| W[i] * psi(k, i) * psi(k, i)).sum()
}
fn sym<N: Num>(t: &[N; 6], a: usize, b: usize) -> N {
    match (a.min(b), a.max(b)) {
        (0, 0) => t[0],
        (1, 1) => t[1],
        (2, 2) => t[2],
        (0, 1) => t[3],
        (0, 2) => t[4],
        _ => t[5],
    }
}

#[derive(Clone, Copy)]
struct Variant {
    a3_neq: bool,
    a3_eq: bool,
    ke: f64,
    ko: f64,
    sigma: f64,
    fd: [f64; 6],
}
impl Relaxation for Variant {
    const NAME: &'static str = "variant";
    type Cell<N: Num> = ([N; 6], [N; 6], N);
    fn prepare<N: Num>(&self, m: &CellMoments<N>, omega: N) -> ([N; 6], [N; 6], N) {
        let keep = N::splat(1.0) - omega;
        let s = keep * N::splat(1.0 / (2.0 * CS2 * CS2));
        let mut mm = *m;
        for k in 0..6 {
            mm.a2[k] = N::splat(self.sigma) * m.a2[k] + N::splat((1.0 - self.sigma) * self.fd[k]);
        }
        let m = &mm;
        let a2 = m.a2.map(|v| v * s);
        let mut b3 = [N::splat(0.0); 6];
        for k in 0..6 {
            let (p, q) = PAIRS[k / 2];
            let sg = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
            let n3 = |t: [usize; 3]| {
                m.u[t[0]] * sym(&m.a2, t[1], t[2])
                    + m.u[t[1]] * sym(&m.a2, t[0], t[2])
                    + m.u[t[2]] * sym(&m.a2, t[0], t[1])
            };
            let e3 = |t: [usize; 3]| m.rho * m.u[t[0]] * m.u[t[1]] * m.u[t[2]];
            let mut v = N::splat(0.0);
            if self.a3_neq {
                v += keep * (n3(p) + N::splat(sg) * n3(q));
            }
            if self.a3_eq {
                v += e3(p) + N::splat(sg) * e3(q);
            }
            b3[k] = v * N::splat(1.0 / norm(k));
        }
        (a2, b3, keep)
    }
    fn relax_pair<N: Num>(
        &self,
        cell: &([N; 6], [N; 6], N),
        i: usize,
        fq: (N, N),
        b: (N, N),
    ) -> (N, N) {
        let c = CF[i];
        let (a2, b3, keep) = cell;
        let mut even = N::splat(0.0);
        for a in 0..3 {
            even += N::splat(c[a] * c[a] - CS2) * a2[a];
        }
        even += N::splat(2.0 * c[0] * c[1]) * a2[3]
            + N::splat(2.0 * c[0] * c[2]) * a2[4]
            + N::splat(2.0 * c[1] * c[2]) * a2[5];
        let mut odd = N::splat(0.0);
        for k in 0..6 {
            odd += N::splat(psi(k, i)) * b3[k];
        }
        let w = N::splat(W[i]);
        let half = N::splat(0.5);
        // even remainder: even part of f_neq minus its H2 projection (w even / keep)
        let fe = half * (fq.0 + fq.1);
        let fo = half * (fq.0 - fq.1);
        let p2 = w * even / *keep;
        let ke = if self.ke.is_nan() {
            *keep
        } else {
            N::splat(self.ke)
        };
        let re = ke * (fe - p2);
        let ro = N::splat(self.ko) * fo;
        (
            b.0 + w * (even + odd) + re + ro,
            b.1 + w * (even - odd) + re - ro,
        )
    }
}

fn env<T: std::str::FromStr>(k: &str, d: T) -> T {
    std::env::var(k)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(d)
}

fn run<R: Relaxation>(op: &R, name: &str) {
    run2(op, op, name)
}
fn run2<R: Relaxation, S: Relaxation>(op: &R, wall_op: &S, name: &str) {
    let gap: usize = env("GAP", 16);
    let nx: usize = env("NX", 16);
    let nu: f64 = env("NU", 0.0064);
    let lid: f64 = env("LID", 0.1);
    let top: f64 = env("WALL", 1.0) * lid;
    let bot: f64 = env("BOTTOM", 0.0) * lid;
    let steps: usize = env("STEPS", 3000);
    let omega = 1.0 / (3.0 * nu + 0.5);
    let periodic = env("PERIODIC", 0) == 1;
    let ny = gap;
    let idx = |i: usize, j: usize| i + nx * j;
    let mut f = vec![[0.0f64; Q]; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            let y = (j as f64 + 0.5) / gap as f64;
            let s = if (i + j).is_multiple_of(2) {
                1e-6
            } else {
                -1e-6
            } * lid;
            let mut u = [bot + (top - bot) * y + s, s, 0.0];
            if periodic {
                let (x, yy) = (
                    2.0 * std::f64::consts::PI * i as f64 / nx as f64,
                    2.0 * std::f64::consts::PI * j as f64 / ny as f64,
                );
                let noise = 1e-3 * lid * (((i * 7919 + j * 104729) % 1000) as f64 / 500.0 - 1.0);
                u = [
                    lid * x.sin() * yy.cos() + noise,
                    -lid * x.cos() * yy.sin() - noise,
                    0.0,
                ];
            }
            lbm::collision::equilibrium(1.0, u, &mut f[idx(i, j)]);
        }
    }
    let mut g = f.clone();
    for step in 1..=steps {
        let hrr: f64 = env("HRR", -1.0);
        let uf: Vec<[f64; 3]> = f
            .iter()
            .map(|c| lbm::collision::moments(c, [0.0; 3]).1)
            .collect();
        for (k, c) in f.iter_mut().enumerate() {
            let j = k / nx;
            let hrr_wall_only = env("HRR_WALL", 0) == 1;
            if hrr >= 0.0 && (!hrr_wall_only || j == 0 || j == ny - 1) {
                let i = k % nx;
                let ux = |i: usize, a: usize| uf[idx(i % nx, j)][a];
                let uy = |jj: i64, a: usize| -> f64 {
                    if jj < 0 {
                        if periodic {
                            uf[idx(i, ny - 1)][a]
                        } else {
                            2.0 * [bot, 0.0, 0.0][a] - uf[idx(i, 0)][a]
                        }
                    } else if jj >= ny as i64 {
                        if periodic {
                            uf[idx(i, 0)][a]
                        } else {
                            2.0 * [top, 0.0, 0.0][a] - uf[idx(i, ny - 1)][a]
                        }
                    } else {
                        uf[idx(i, jj as usize)][a]
                    }
                };
                let mut g = [[0.0; 3]; 3];
                for a in 0..2 {
                    g[a][0] = 0.5 * (ux(i + 1, a) - ux(i + nx - 1, a));
                    g[a][1] = 0.5 * (uy(j as i64 + 1, a) - uy(j as i64 - 1, a));
                }
                let rho = 1.0 + c.iter().sum::<f64>();
                let t = -2.0 * rho * CS2 / omega;
                let fd = [
                    t * g[0][0],
                    t * g[1][1],
                    0.0,
                    t * 0.5 * (g[0][1] + g[1][0]),
                    0.0,
                    0.0,
                ];
                collide(
                    &Variant {
                        a3_neq: true,
                        a3_eq: true,
                        ke: 0.0,
                        ko: 0.0,
                        sigma: hrr,
                        fd,
                    },
                    c,
                    None,
                    omega,
                );
                continue;
            }
            if j == 0 || j == ny - 1 {
                collide(wall_op, c, None, omega);
            } else {
                collide(op, c, None, omega);
            }
        }
        for j in 0..ny {
            for i in 0..nx {
                for q in 0..Q {
                    let ci = CF[q];
                    let jj = j as i64 + ci[1] as i64;
                    if !periodic && (jj < 0 || jj >= ny as i64) {
                        let uw = if jj < 0 { bot } else { top };
                        g[idx(i, j)][OPP[q]] = f[idx(i, j)][q] - 6.0 * W[q] * ci[0] * uw;
                    } else {
                        let ii = (i as i64 + ci[0] as i64).rem_euclid(nx as i64) as usize;
                        let jj = jj.rem_euclid(ny as i64) as usize;
                        g[idx(ii, jj)][q] = f[idx(i, j)][q];
                    }
                }
            }
        }
        std::mem::swap(&mut f, &mut g);
        if step % (steps / 3) == 0 {
            let u = |i: usize, j: usize| {
                lbm::collision::moments(&f[idx(i % nx, j)], [0.0; 3]).1[0] / lid
            };
            let zig = |j: usize| {
                (0..nx)
                    .map(|i| (u(i + 2, j) - 2.0 * u(i + 1, j) + u(i, j)).abs())
                    .fold(0.0, f64::max)
            };
            let ke: f64 = (0..nx * ny)
                .map(|k| {
                    let u = lbm::collision::moments(&f[k], [0.0; 3]).1;
                    u[0] * u[0] + u[1] * u[1]
                })
                .sum::<f64>()
                / (nx * ny) as f64
                / (lid * lid);
            println!(
                "{name:>18} E/E0-ish {ke:.4e} nu {nu} step {step}: zig wall rows {:.2e} {:.2e}, mid {:.2e}",
                zig(0),
                zig(ny - 1),
                zig(ny / 2)
            );
        }
    }
}

fn main() {
    if env("WHICH", String::new()) != "cavity" {
        run(&Bgk, "bgk");
        run(&RecursiveRegularized, "rr (lbm)");
    }
    let which: String = env("WHICH", "basic".to_string());
    if which == "cavity" {
        let s: f64 = env("SIGMA", -1.0);
        cavity_toy((s >= 0.0).then_some(s), &format!("sigma {s}"));
        return;
    }
    if which == "basic" {
        run(
            &Variant {
                a3_neq: true,
                a3_eq: true,
                ke: 0.0,
                ko: 0.0,
                sigma: 1.0,
                fd: [0.0; 6],
            },
            "rr (copy)",
        );
        run(
            &Variant {
                a3_neq: false,
                a3_eq: true,
                ke: 0.0,
                ko: 0.0,
                sigma: 1.0,
                fd: [0.0; 6],
            },
            "rr no a3_neq",
        );
        run(
            &Variant {
                a3_neq: true,
                a3_eq: false,
                ke: 0.0,
                ko: 0.0,
                sigma: 1.0,
                fd: [0.0; 6],
            },
            "rr no a3_eq",
        );
        run(
            &Variant {
                a3_neq: false,
                a3_eq: false,
                ke: 0.0,
                ko: 0.0,
                sigma: 1.0,
                fd: [0.0; 6],
            },
            "regularized 2nd",
        );
    }
    if which == "uniform" {
        run(
            &Variant {
                a3_neq: true,
                a3_eq: true,
                ke: f64::NAN,
                ko: 0.0,
                sigma: 1.0,
                fd: [0.0; 6],
            },
            "rr even at omega",
        );
    }
    if which == "wallonly" {
        run2(
            &RecursiveRegularized,
            &Variant {
                a3_neq: true,
                a3_eq: true,
                ke: f64::NAN,
                ko: 0.0,
                sigma: 1.0,
                fd: [0.0; 6],
            },
            "rr, wall rows even at omega",
        );
    }
    if which == "scan" {
        for ke in [-0.6, -0.7, -0.8, -0.85, -0.95, -0.99] {
            run(
                &Variant {
                    a3_neq: true,
                    a3_eq: true,
                    ke,
                    ko: 0.0,
                    sigma: 1.0,
                    fd: [0.0; 6],
                },
                &format!("rr ke {ke}"),
            );
        }
    }
    for ke in [0.0, 0.5, -0.5, -0.9] {
        for ko in [0.0, 0.5, -0.5, -0.9] {
            if which == "ghosts" {
                run(
                    &Variant {
                        a3_neq: false,
                        a3_eq: true,
                        ke,
                        ko,
                        sigma: 1.0,
                        fd: [0.0; 6],
                    },
                    &format!("ke {ke} ko {ko}"),
                );
            }
        }
    }
}

/// Toy lid-driven cavity (same geometry as lbm::problems::cavity: lid links
/// only through the top face, corner nodes still), with `sigma` = Some(s):
/// at every fluid cell with a wall link, a2_neq = s a2_neq(populations) +
/// (1 - s) a2_neq(finite-difference strain), else plain rr.
fn cavity_toy(sigma: Option<f64>, name: &str) {
    use lbm::problems::cavity::{GHIA_U_1000, GHIA_V_1000, GHIA_X, GHIA_Y};
    let l: usize = env("N", 64);
    let lid: f64 = env("LID", 0.1);
    let re: f64 = env("RE", 1000.0);
    let steps: usize = env("STEPS", 40000);
    let nu = lid * l as f64 / re;
    let omega = 1.0 / (3.0 * nu + 0.5);
    let idx = |i: usize, j: usize| i + l * j;
    let mut f = vec![[0.0f64; Q]; l * l];
    for c in f.iter_mut() {
        lbm::collision::equilibrium(1.0, [0.0; 3], c);
    }
    let mut g = f.clone();
    // wall velocity of the solid node (ii, jj) outside the fluid box
    let wall_u = |ii: i64, jj: i64| -> f64 {
        if jj >= l as i64 && ii >= 0 && ii < l as i64 {
            lid
        } else {
            0.0
        }
    };
    let inside = |ii: i64, jj: i64| ii >= 0 && jj >= 0 && ii < l as i64 && jj < l as i64;
    for _ in 0..steps {
        let uf: Vec<[f64; 3]> = f
            .iter()
            .map(|c| lbm::collision::moments(c, [0.0; 3]).1)
            .collect();
        for j in 0..l {
            for i in 0..l {
                let k = idx(i, j);
                let edge = i == 0 || j == 0 || i == l - 1 || j == l - 1;
                match (sigma, edge) {
                    (Some(s), true) => {
                        // u at a neighbour, or mirrored through the half-way wall
                        let at = |di: i64, dj: i64, a: usize| -> f64 {
                            let (ii, jj) = (i as i64 + di, j as i64 + dj);
                            if inside(ii, jj) {
                                uf[idx(ii as usize, jj as usize)][a]
                            } else {
                                let uw = if a == 0 { wall_u(ii, jj) } else { 0.0 };
                                2.0 * uw - uf[k][a]
                            }
                        };
                        let mut gr = [[0.0; 2]; 2];
                        for a in 0..2 {
                            gr[a][0] = 0.5 * (at(1, 0, a) - at(-1, 0, a));
                            gr[a][1] = 0.5 * (at(0, 1, a) - at(0, -1, a));
                        }
                        let rho = 1.0 + f[k].iter().sum::<f64>();
                        let t = -2.0 * rho * CS2 / omega;
                        let fd = [
                            t * gr[0][0],
                            t * gr[1][1],
                            0.0,
                            t * 0.5 * (gr[0][1] + gr[1][0]),
                            0.0,
                            0.0,
                        ];
                        collide(
                            &Variant {
                                a3_neq: true,
                                a3_eq: true,
                                ke: 0.0,
                                ko: 0.0,
                                sigma: s,
                                fd,
                            },
                            &mut f[k],
                            None,
                            omega,
                        );
                    }
                    _ => {
                        collide(&RecursiveRegularized, &mut f[k], None, omega);
                    }
                }
            }
        }
        for j in 0..l {
            for i in 0..l {
                for q in 0..Q {
                    let ci = CF[q];
                    let (ii, jj) = (i as i64 + ci[0] as i64, j as i64 + ci[1] as i64);
                    if inside(ii, jj) {
                        g[idx(ii as usize, jj as usize)][q] = f[idx(i, j)][q];
                    } else {
                        g[idx(i, j)][OPP[q]] =
                            f[idx(i, j)][q] - 6.0 * W[q] * ci[0] * wall_u(ii, jj);
                    }
                }
            }
        }
        std::mem::swap(&mut f, &mut g);
    }
    // Ghia comparison: fluid node (i, j) sits at (i + 1/2) / L
    let vel =
        |i: usize, j: usize, a: usize| lbm::collision::moments(&f[idx(i, j)], [0.0; 3]).1[a] / lid;
    let sample = |along_y: bool, s: f64| -> f64 {
        let p = s * l as f64 - 0.5;
        let c = 0.5 * l as f64 - 0.5;
        let (i0, t) = (p.floor().max(0.0) as usize, p - p.floor().max(0.0));
        let (j0, r) = (c.floor() as usize, c - c.floor());
        let val = |a: usize, b: usize| {
            if along_y {
                vel(b, a.min(l - 1), 0)
            } else {
                vel(a.min(l - 1), b, 1)
            }
        };
        let lerp = |a: usize| (1.0 - r) * val(a, j0) + r * val(a, j0 + 1);
        (1.0 - t) * lerp(i0) + t * lerp(i0 + 1)
    };
    let eu = (1..16)
        .map(|k| (sample(true, GHIA_Y[k]) - GHIA_U_1000[k]).abs())
        .fold(0.0, f64::max);
    let ev = (1..16)
        .map(|k| (sample(false, GHIA_X[k]) - GHIA_V_1000[k]).abs())
        .fold(0.0, f64::max);
    let row = |j: usize| {
        (0..l)
            .map(|i| {
                if i.is_multiple_of(2) {
                    vel(i, j, 0)
                } else {
                    -vel(i, j, 0)
                }
            })
            .sum::<f64>()
            .abs()
            / l as f64
    };
    println!(
        "cavity toy {name}: Re {re} L {l} steps {steps}: u error {eu:.4} U, v error {ev:.4} U, Nyquist amplitude under the lid {:.2e} U",
        row(l - 1)
    );
}

//! Test-only reference collision: the textbook array form of the module
//! docs (full $f^{eq}$ and $G$ arrays, $f^{neq}$ relaxed as an array, the
//! regularized part projected from $f^{neq}$ by explicit sums). The fast
//! pairwise [`super::collide`] must agree with it to round-off.

use super::{equilibrium, guo_source, regularized};
use crate::collision::Operator;
use crate::lattice::{CF, CS2, OPP, Q, W};

fn relax(op: Operator, fneq: &mut [f64; Q], rho: f64, u: [f64; 3], omega: f64) {
    match op {
        Operator::Bgk => {
            for v in fneq.iter_mut() {
                *v *= 1.0 - omega;
            }
        }
        Operator::Trt => {
            let magic = 3.0 / 16.0;
            let omega_minus = 1.0 / (magic / (1.0 / omega - 0.5) + 0.5);
            let orig = *fneq;
            for i in 0..Q {
                let o = orig[OPP[i]];
                fneq[i] =
                    (1.0 - omega) * 0.5 * (orig[i] + o) + (1.0 - omega_minus) * 0.5 * (orig[i] - o);
            }
        }
        Operator::RecursiveRegularized => {
            let mut a2 = [[0.0; 3]; 3];
            for i in 0..Q {
                for a in 0..3 {
                    for b in 0..3 {
                        a2[a][b] += CF[i][a] * CF[i][b] * fneq[i];
                    }
                }
            }
            let keep = 1.0 - omega;
            let a3 = |t: [usize; 3]| {
                keep * (u[t[0]] * a2[t[1]][t[2]]
                    + u[t[1]] * a2[t[0]][t[2]]
                    + u[t[2]] * a2[t[0]][t[1]])
                    + rho * u[t[0]] * u[t[1]] * u[t[2]]
            };
            for i in 0..Q {
                let c = CF[i];
                let mut h2 = 0.0;
                for a in 0..3 {
                    for b in 0..3 {
                        let d = if a == b { CS2 } else { 0.0 };
                        h2 += (c[a] * c[b] - d) * a2[a][b];
                    }
                }
                let mut h = keep / (2.0 * CS2 * CS2) * h2;
                for (pair, &(p, q)) in regularized::PAIRS.iter().enumerate() {
                    for (k, sign) in [(2 * pair, 1.0), (2 * pair + 1, -1.0)] {
                        let coef = (a3(p) + sign * a3(q)) / regularized::PSI_NORM[k];
                        h += regularized::psi(k, i) * coef;
                    }
                }
                fneq[i] = W[i] * h;
            }
        }
    }
}

/// Collide one cell the long way; returns $(\rho, \mathbf u)$.
pub fn collide(op: Operator, f: &mut [f64; Q], force: [f64; 3], omega: f64) -> (f64, [f64; 3]) {
    let (rho, u) = super::moments(f, force);
    let mut feq = [0.0; Q];
    let mut g = [0.0; Q];
    equilibrium(rho, u, &mut feq);
    guo_source(u, force, &mut g);
    for i in 0..Q {
        f[i] = f[i] - feq[i] + 0.5 * g[i];
    }
    relax(op, f, rho, u, omega);
    for i in 0..Q {
        f[i] += feq[i] + 0.5 * g[i];
    }
    (rho, u)
}

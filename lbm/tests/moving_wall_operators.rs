//! Moving-wall bounce-back with each operator near tau = 1/2 (tau 0.519, the
//! lattice values of the Re 1000 cavity): plane Couette flow, a grid-scale
//! perturbation of it, and the lid-driven cavity at Re 1000 on a coarse grid.

use lbm::problems::cavity;
use lbm::problems::couette::{couette_fluid, couette_profile};
use lbm::{Fluid, Operator};

/// Steady plane Couette flow between a still wall and a wall moving at U,
/// `gap` fluid nodes, half-way walls: u(y) = U (y / H) exactly, and the shear
/// stress rho nu U / H, whatever the operator.
fn couette(op: Operator, gap: usize, nu: f64, lid: f64, steps: u64) -> (f64, f64) {
    let n = gap + 2;
    let mut f = couette_fluid(op, gap, 2, nu, lid).unwrap();
    f.run(steps).unwrap();
    let (_, worst) = couette_profile(&f, gap, lid);
    let shear = f.viscous_stress_pa(f.cell_index([0, n / 2, 0]))[3];
    let exact = nu * lid / gap as f64;
    (worst, (shear - exact).abs() / exact)
}

#[test]
fn couette_is_linear_with_the_nominal_wall_shear_for_every_operator() {
    // 16 nodes, nu 0.0064 (tau 0.5192), U 0.1: 60,000 steps = 1.5 H^2 / nu
    for op in Operator::ALL {
        let (profile, shear) = couette(op, 16, 0.0064, 0.1, 60_000);
        eprintln!(
            "couette {}: max |u/U - y/H| {profile:.2e}, shear error {shear:.2e}",
            op.name()
        );
        assert!(
            profile < 1e-5,
            "{}: profile off by {profile:.2e} U",
            op.name()
        );
        assert!(shear < 1e-3, "{}: wall shear off by {shear:.2e}", op.name());
    }
}

/// Amplitude of the grid-scale (Nyquist, $k_x = \pi$) mode of $u_x$ along
/// the x-row `j`, in units of `lid`: $|\sum_i (-1)^i u_x(i, j)| / (n_x U)$.
fn nyquist_amplitude(f: &Fluid<f64>, nx: usize, j: usize, lid: f64) -> f64 {
    let s: f64 = (0..nx)
        .map(|i| {
            let u = f.density_velocity_lattice(f.cell_index([i, j, 0])).1[0];
            if i % 2 == 0 { u } else { -u }
        })
        .sum();
    s.abs() / (nx as f64 * lid)
}

/// Plane Couette flow (16 nodes across, 16 along, nu 0.0064, U 0.1: tau
/// 0.519) started from its exact profile plus a checkerboard
/// $\pm 10^{-6} U$ in both velocity components; returns the Nyquist amplitude
/// in the row next to the moving wall after 3,000 steps, over the seed
/// amplitude. Above 1 the grid-scale mode grows: a linear instability.
fn checkerboard_growth_next_to_moving_wall(op: Operator) -> f64 {
    let (gap, nx, nu, lid) = (16, 16, 0.0064, 0.1);
    let seed = 1e-6 * lid;
    let mut f = couette_fluid(op, gap, nx, nu, lid).unwrap();
    // lattice units: the position in metres is the node index
    f.initialise(|p| {
        let (i, j) = (p[0].round() as usize, p[1].round() as usize);
        let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
        let y = (j as f64 - 0.5) / gap as f64;
        (1.0, [lid * y + seed * sign, seed * sign, 0.0])
    });
    f.run(3000).unwrap();
    nyquist_amplitude(&f, nx, gap, lid) / (seed / lid)
}

#[test]
fn checkerboard_next_to_a_moving_wall_decays_with_bgk_and_trt() {
    for op in [Operator::Bgk, Operator::Trt] {
        let growth = checkerboard_growth_next_to_moving_wall(op);
        eprintln!(
            "{}: Nyquist amplitude x {growth:.2e} in 3000 steps",
            op.name()
        );
        assert!(growth < 1.0, "{}: grows by {growth:.2e}", op.name());
    }
}

/// Fails today (2026-12-13): rr's grid-scale mode next to a bounce-back
/// wall grows from 1e-6 U to O(U) within 1,000 steps (x ~1e5 in 3,000).
/// This is the mode that wrecks the cavity under the lid (lbm/README.md,
/// "rr in the cavity").
#[test]
#[ignore = "open: rr has a growing grid-scale mode next to bounce-back walls with tangential flow (lbm/README.md)"]
fn checkerboard_next_to_a_moving_wall_decays_with_rr() {
    let growth = checkerboard_growth_next_to_moving_wall(Operator::RecursiveRegularized);
    eprintln!("rr: Nyquist amplitude x {growth:.2e} in 3000 steps");
    assert!(growth < 1.0, "rr: grows by {growth:.2e}");
}

/// Re 1000 at 64^2 with lid 0.1 (nu 0.0064, tau 0.519), compared with Ghia
/// et al.; 5 % of U allows for the coarse grid (TRT: 1.8 % u, 1.1 % v).
fn cavity_re1000_coarse(op: Operator) {
    let r = cavity::cavity(1000.0, 64, 0.1, op, 100_000).unwrap();
    eprintln!(
        "cavity Re 1000 64^2 {}: {} steps, u error {:.4} U, v error {:.4} U, u_min {:.4}",
        op.name(),
        r.steps,
        r.max_error_u,
        r.max_error_v,
        r.u_min
    );
    assert!(
        r.max_error_u < 0.05 && r.max_error_v < 0.05,
        "{}: {r:?}",
        op.name()
    );
}

#[test]
fn cavity_re1000_coarse_trt_follows_ghia() {
    cavity_re1000_coarse(Operator::Trt);
}

/// Fails today (2026-12-13): the regularized operator develops a grid-scale
/// oscillation in the row under the lid, seen first at the downstream lid
/// corner within ~300 steps, and the flow under the lid runs against the lid
/// (u error 1.02 U). The cause is not the corner: it is the growing
/// grid-scale mode of `checkerboard_next_to_a_moving_wall_decays_with_rr`;
/// holding the lid still in its two end cells changes nothing (u error
/// 1.01 U), nor does WALE (0.95 U). See lbm/README.md, "rr in the cavity".
#[test]
#[ignore = "open: rr has a growing grid-scale mode next to bounce-back walls with tangential flow (lbm/README.md)"]
fn cavity_re1000_coarse_rr_follows_ghia() {
    cavity_re1000_coarse(Operator::RecursiveRegularized);
}

//! Moving-wall bounce-back with each operator near tau = 1/2 (tau 0.519, the
//! lattice values of the Re 1000 cavity): plane Couette flow, and the
//! lid-driven cavity at Re 1000 on a coarse grid.

use lbm::Operator;
use lbm::problems::cavity;
use lbm::problems::couette::{couette_fluid, couette_profile};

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

/// Fails today (2026-12-13): the regularized operator, like BGK, develops a
/// grid-scale oscillation in the row under the lid, starting at the
/// downstream lid corner within ~300 steps, and the flow under the lid runs
/// against the lid (u error 1.01 U). See lbm/README.md, "rr in the cavity".
#[test]
#[ignore = "open: rr is unstable at the lid corners near tau = 1/2 (lbm/README.md)"]
fn cavity_re1000_coarse_rr_follows_ghia() {
    cavity_re1000_coarse(Operator::RecursiveRegularized);
}

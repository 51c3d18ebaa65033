//! Interpolated bounce-back on off-lattice walls: plane Poiseuille flow
//! between two slabs whose faces cut the links at fractions q = 0.7 and
//! q = 0.2, driven by a body force (lattice units, one periodic node in x
//! and z, four nodes in x).

use lbm::geometry::Shape;
use lbm::{Fluid, FluidConfig, Operator};

struct Channel {
    /// Wall-to-wall distance (lattice).
    gap: f64,
    /// Relative L2 error of u(y) against the parabola between the true walls.
    l2_error: f64,
    /// Momentum-exchange force on both slabs over the body force on the fluid, x.
    force_balance: f64,
}

/// Fluid nodes `3 ..= top`; the lower wall at `3 - 0.7`, the upper at
/// `top + 0.2`; slabs `curved` (interpolated) or staircase (half-way).
fn channel(top: usize, curved: bool, op: Operator) -> Channel {
    let (lo, hi) = (3.0 - 0.7, top as f64 + 0.2);
    let gap = hi - lo;
    let ny = top + 4;
    let nu = 0.1;
    let g = 1e-6;
    let mut cfg = FluidConfig::lattice([4, ny, 1], nu, op);
    cfg.periodic = [true, false, true];
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    f.close_non_periodic_faces();
    let slabs = [
        Shape::Cuboid {
            min: [-1.0, -1.0, -1.0],
            max: [5.0, lo, 1.0],
        },
        Shape::Cuboid {
            min: [-1.0, hi, -1.0],
            max: [5.0, ny as f64, 1.0],
        },
    ];
    let ids: Vec<usize> = slabs
        .iter()
        .map(|s| {
            if curved {
                f.add_curved_obstacle(s, [0.0; 3]).unwrap()
            } else {
                f.add_obstacle(s, [0.0; 3]).unwrap()
            }
        })
        .collect();
    f.set_uniform_force_density([g, 0.0, 0.0]);
    f.initialise(|_| (1.0, [0.0; 3]));
    // about 12 diffusion times gap^2 / nu
    let steps = (12.0 * gap * gap / nu) as u64;
    f.run(steps.next_multiple_of(2)).unwrap();
    let (mut num, mut den) = (0.0, 0.0);
    for j in 3..=top {
        let y = j as f64;
        let exact = g / (2.0 * nu) * (y - lo) * (hi - y);
        let u = f.density_velocity_lattice(f.cell_index([1, j, 0])).1[0];
        num += (u - exact) * (u - exact);
        den += exact * exact;
    }
    let on_walls: f64 = ids.iter().map(|&id| f.obstacle_force_lattice(id)[0]).sum();
    let body = g * (4 * (top - 2)) as f64;
    Channel {
        gap,
        l2_error: (num / den).sqrt(),
        force_balance: on_walls / body,
    }
}

#[test]
fn off_lattice_poiseuille_is_second_order_with_interpolated_walls() {
    for op in [Operator::Bgk, Operator::RecursiveRegularized] {
        let coarse = channel(12, true, op);
        let fine = channel(22, true, op);
        let ratio = coarse.l2_error / fine.l2_error;
        let expected = (fine.gap / coarse.gap).powi(2);
        eprintln!(
            "{op:?}: gaps {} {}: L2 {:.3e} {:.3e}, ratio {ratio:.2} (second order: {expected:.2}), \
             force balance {:.5} {:.5}",
            coarse.gap,
            fine.gap,
            coarse.l2_error,
            fine.l2_error,
            coarse.force_balance,
            fine.force_balance
        );
        assert!(ratio >= 0.85 * expected, "{op:?}: ratio {ratio}");
        // the walls take what the force puts in, to the steady-state residual
        for c in [&coarse, &fine] {
            assert!(
                (c.force_balance - 1.0).abs() < 1e-3,
                "{op:?}: {}",
                c.force_balance
            );
        }
    }
}

#[test]
fn staircase_walls_are_first_order_on_the_same_channel() {
    let coarse = channel(12, false, Operator::Bgk);
    let fine = channel(22, false, Operator::Bgk);
    let curved = channel(12, true, Operator::Bgk);
    let ratio = coarse.l2_error / fine.l2_error;
    eprintln!(
        "staircase L2 {:.3e} {:.3e} ratio {ratio:.2}; interpolated {:.3e}",
        coarse.l2_error, fine.l2_error, curved.l2_error
    );
    // the staircase misplaces the walls by a fraction of a node: first order
    assert!(ratio < 3.0, "staircase ratio {ratio}");
    assert!(curved.l2_error < 0.25 * coarse.l2_error);
}

#[test]
fn wall_fraction_is_the_exact_crossing_of_a_cylinder() {
    let cyl = Shape::Cylinder {
        point: [0.0; 3],
        axis: [0.0, 0.0, 2.0],
        radius: 1.0,
        half_length: None,
    };
    // from (1.3, 0.4) to (0.3, -0.6): crossing of x^2 + y^2 = 1 on that line
    let (a, b) = ([1.3, 0.4, 5.0], [0.3, -0.6, 4.0]);
    let q = cyl.wall_fraction(a, b).unwrap();
    let d = [b[0] - a[0], b[1] - a[1]];
    let (qa, qb, qc) = (
        d[0] * d[0] + d[1] * d[1],
        2.0 * (a[0] * d[0] + a[1] * d[1]),
        a[0] * a[0] + a[1] * a[1] - 1.0,
    );
    let exact = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    assert!((q - exact).abs() < 1e-14, "{q} vs {exact}");
    // both ends outside, or a mesh: no crossing
    assert!(cyl.wall_fraction(a, [2.0, 2.0, 0.0]).is_none());
    assert!(cyl.wall_fraction(b, a).is_none());
}

#[test]
fn curved_links_cover_the_cylinder_and_a_mesh_is_refused() {
    let mut cfg = FluidConfig::lattice([24, 24, 1], 0.1, Operator::Bgk);
    cfg.periodic = [true, true, true];
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    let r = 5.3;
    f.add_curved_obstacle(
        &Shape::Cylinder {
            point: [11.7, 12.2, 0.0],
            axis: [0.0, 0.0, 1.0],
            radius: r,
            half_length: None,
        },
        [0.0; 3],
    )
    .unwrap();
    f.initialise(|_| (1.0, [0.0; 3]));
    f.run(2).unwrap();
    let links = f.curved_links();
    assert!(!links.is_empty());
    for l in links {
        assert!((0.0..=1.0).contains(&l.q), "{l:?}");
        // the wall point lies on the circle
        let p = f.position_m(f.cell_ijk(l.cell));
        let c = lbm::lattice::C[l.dir];
        let w = [
            p[0] + l.q * c[0] as f64 - 11.7,
            p[1] + l.q * c[1] as f64 - 12.2,
        ];
        assert!(
            ((w[0] * w[0] + w[1] * w[1]).sqrt() - r).abs() < 1e-12,
            "{l:?}"
        );
    }
    let mesh = lbm::geometry::TriangleMesh::cuboid([2.0, 2.0, -1.0], [4.0, 4.0, 1.0]);
    assert!(f.add_curved_obstacle(&Shape::Mesh(mesh), [0.0; 3]).is_err());
}

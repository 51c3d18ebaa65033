//! Checkpoints (the FSI sub-iteration restarts the fluid from one) and
//! solid/fluid changes between steps (a valve).

use lbm::boundary::Face;
use lbm::wale::DEFAULT_CW;
use lbm::{Fluid, FluidConfig, Operator};

/// A channel with an inlet, an outlet, WALE and a force field, run `steps`.
fn channel(op: Operator) -> Fluid<f64> {
    let mut cfg = FluidConfig::lattice([30, 12, 10], 0.02, op);
    cfg.periodic = [false, false, true];
    cfg.wale_cw = Some(DEFAULT_CW);
    cfg.force_field = true;
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    f.close_non_periodic_faces();
    // pressure-driven: index 0 the inlet, 1 the outlet
    f.add_pressure_boundary(Face::XMin, 0.002).unwrap();
    f.add_pressure_boundary(Face::XMax, 0.0).unwrap();
    f.initialise(|_| (1.0, [0.0; 3]));
    f
}

fn velocity(f: &Fluid<f64>) -> Vec<f64> {
    let mut out = vec![0.0; 3 * f.cells()];
    f.velocity_field_m_s(&mut out);
    out
}

#[test]
fn a_restored_checkpoint_replays_the_same_steps_bitwise() {
    for op in Operator::ALL {
        let mut f = channel(op);
        f.run(7).unwrap(); // odd: the checkpoint must carry the AA parity
        let cp = f.checkpoint();
        for (k, v) in f.force_field_lattice_mut().unwrap().iter_mut().enumerate() {
            *v = 1e-6 * ((k % 5) as f64 - 2.0);
        }
        f.set_open_boundary_pressure(1, 0.001).unwrap();
        f.run(9).unwrap();
        let first = velocity(&f);
        // a different pass in between: other forces, other steps
        f.restore_checkpoint(&cp).unwrap();
        f.force_field_lattice_mut()
            .unwrap()
            .iter_mut()
            .for_each(|v| *v = 3e-5);
        f.run(4).unwrap();
        assert_ne!(velocity(&f), first, "{op:?}: the middle pass must differ");
        f.restore_checkpoint(&cp).unwrap();
        assert_eq!(f.time_step(), 7);
        for (k, v) in f.force_field_lattice_mut().unwrap().iter_mut().enumerate() {
            *v = 1e-6 * ((k % 5) as f64 - 2.0);
        }
        f.set_open_boundary_pressure(1, 0.001).unwrap();
        f.run(9).unwrap();
        assert_eq!(velocity(&f), first, "{op:?}: replay differs");
    }
}

#[test]
fn checkpoint_of_another_grid_is_refused() {
    let f = channel(Operator::Trt);
    let cp = f.checkpoint();
    let mut g = Fluid::<f64>::new(&FluidConfig::lattice([8, 8, 8], 0.02, Operator::Trt)).unwrap();
    let e = g.restore_checkpoint(&cp).unwrap_err().to_string();
    assert!(e.contains("3600 cells"), "{e}");
}

/// Closing a plane across the channel stops the flow through it; opening
/// it again lets the flow restart, and the reopened cells start without a
/// density jump.
#[test]
fn a_valve_plane_closes_and_reopens_between_even_steps() {
    let mut f = channel(Operator::RecursiveRegularized);
    f.run(400).unwrap();
    let plane: Vec<usize> = (1..11)
        .flat_map(|y| (0..10).map(move |z| [15usize, y, z]))
        .map(|p| f.cell_index(p))
        .collect();
    let flux = |f: &Fluid<f64>, x: usize| -> f64 {
        (1..11)
            .flat_map(|y| (0..10).map(move |z| [x, y, z]))
            .map(|p| f.density_velocity_lattice(f.cell_index(p)))
            .map(|(r, u)| r * u[0])
            .sum()
    };
    let open_flux = flux(&f, 20);
    assert!(open_flux > 1e-3, "flow before closing: {open_flux}");
    f.step().unwrap();
    let e = f.set_cells_solid(&plane, true, 0).unwrap_err().to_string();
    assert!(e.contains("even step"), "{e}");
    f.step().unwrap();
    f.set_cells_solid(&plane, true, 0).unwrap();
    // the downstream fluid coasts out and stops on the viscous time H^2/nu
    f.run(1200).unwrap();
    let closed_flux = flux(&f, 20);
    assert!(
        closed_flux.abs() < 0.02 * open_flux,
        "closed {closed_flux} vs open {open_flux}"
    );
    f.set_cells_solid(&plane, false, 0).unwrap();
    let c = plane[plane.len() / 2];
    let (r, u) = f.density_velocity_lattice(c);
    let (r_up, _) = f.density_velocity_lattice(c - 1);
    let (r_dn, _) = f.density_velocity_lattice(c + 1);
    assert!(u.iter().all(|v| *v == 0.0));
    assert!(
        r > r_up.min(r_dn) - 1e-12 && r < r_up.max(r_dn) + 1e-12,
        "reopened density {r} between {r_up} and {r_dn}"
    );
    f.run(1500).unwrap();
    let reopened = flux(&f, 20);
    assert!(
        reopened > 0.5 * open_flux && reopened.is_finite(),
        "reopened {reopened} vs {open_flux}"
    );
}

/// The geometry label changes with every change of cell kinds (a solid
/// node, a valve plane closing or opening, a restore to other kinds), and
/// only then: steps, forces and a restore to the same kinds keep it.
#[test]
fn the_geometry_label_follows_the_solid_cells() {
    let mut f = channel(Operator::Trt);
    let other = channel(Operator::Trt);
    assert_ne!(
        f.geometry_label(),
        other.geometry_label(),
        "labels are unique"
    );
    let start = f.geometry_label();
    f.run(2).unwrap();
    f.force_field_lattice_mut().unwrap()[0] = 1e-6;
    assert_eq!(
        f.geometry_label(),
        start,
        "a step or a force is no geometry change"
    );
    let cp = f.checkpoint();
    let valve: Vec<usize> = (1..11).map(|j| f.cell_index([15, j, 4])).collect();
    f.set_cells_solid(&valve, true, 0).unwrap();
    let closed = f.geometry_label();
    assert_ne!(closed, start);
    f.run(2).unwrap();
    assert_eq!(f.geometry_label(), closed);
    f.set_cells_solid(&valve, false, 0).unwrap();
    assert_ne!(f.geometry_label(), closed);
    let reopened = f.geometry_label();
    // finalized again, the kinds equal the checkpoint's: a restore keeps them
    f.run(2).unwrap();
    f.restore_checkpoint(&cp).unwrap();
    assert_eq!(f.geometry_label(), reopened);
    f.set_solid([3, 3, 3], 0).unwrap();
    let with_node = f.geometry_label();
    assert_ne!(with_node, reopened);
    // back to kinds without that node
    f.restore_checkpoint(&cp).unwrap();
    assert_ne!(f.geometry_label(), with_node);
}

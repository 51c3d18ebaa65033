//! The read of one cell's populations and moments given its grid position,
//! [`Fluid::populations_at`] and [`Fluid::density_velocity_lattice_at`],
//! gives the bits of [`Fluid::populations`] and
//! [`Fluid::density_velocity_lattice`] on every cell at both parities of
//! the AA pattern: interior and face cells, next to moving solid walls, with
//! a force field, on periodic and closed axes; and so does the whole
//! velocity field, [`Fluid::velocity_field_m_s`], and the read of runs of
//! consecutive cells, [`Fluid::velocity_lattice_run`].

use lbm::{Fluid, FluidConfig, Operator};

/// The lattice velocity a field read gives at cell `c`: the cell read, zero
/// at a solid cell.
fn field_velocity<T: lbm::real::Storage>(fluid: &Fluid<T>, c: usize) -> [f64; 3] {
    if fluid.is_solid(c) {
        [0.0; 3]
    } else {
        fluid.density_velocity_lattice(c).1
    }
}

fn check<T: lbm::real::Storage>(periodic: [bool; 3], dims: [usize; 3]) {
    let mut cfg = FluidConfig::lattice(dims, 0.05, Operator::Trt);
    cfg.periodic = periodic;
    cfg.force_field = true;
    let mut fluid: Fluid<T> = Fluid::new(&cfg).unwrap();
    fluid.close_non_periodic_faces();
    for ijk in [[3, 3, 2], [2, 1, 1], [5, 4, 3]] {
        fluid.set_solid(ijk, 0).unwrap();
    }
    fluid.set_wall_velocity(0, [0.01, -0.02, 0.005]).unwrap();
    fluid.initialise(|x| {
        (
            1.0 + 0.01 * x[0],
            [0.02 * x[1].sin(), -0.01, 0.03 * x[2].cos()],
        )
    });
    let n = fluid.cells();
    for (k, f) in fluid
        .force_field_lattice_mut()
        .unwrap()
        .iter_mut()
        .enumerate()
    {
        *f = 1e-4 * ((k * 7919) % 13) as f64 - 6e-4;
    }
    let mut odd_reads = 0;
    for step in 0..3 {
        for c in 0..n {
            let ijk = fluid.cell_ijk(c);
            let (r0, u0) = fluid.density_velocity_lattice(c);
            let (r1, u1) = fluid.density_velocity_lattice_at(c, ijk);
            let (p0, p1) = (fluid.populations(c), fluid.populations_at(c, ijk));
            assert_eq!(
                p0.map(f64::to_bits),
                p1.map(f64::to_bits),
                "{} step {step} cell {ijk:?}",
                T::NAME
            );
            assert_eq!(
                r0.to_bits(),
                r1.to_bits(),
                "{} step {step} cell {ijk:?}",
                T::NAME
            );
            assert_eq!(
                u0.map(f64::to_bits),
                u1.map(f64::to_bits),
                "{} step {step} cell {ijk:?}",
                T::NAME
            );
        }
        // the whole velocity field (read in parallel over planes): the
        // cell reads, scaled, zero at solid cells
        let mut field = vec![f64::NAN; 3 * n];
        fluid.velocity_field_m_s(&mut field);
        let scale = fluid.units().velocity_m_s();
        for c in 0..n {
            let u = field_velocity(&fluid, c);
            for a in 0..3 {
                assert_eq!(
                    field[a * n + c].to_bits(),
                    (u[a] * scale).to_bits(),
                    "{} step {step}",
                    T::NAME
                );
            }
        }
        // runs of consecutive cells from every start, of every length a
        // row allows: in one row off the faces, against the faces, across
        // rows, next to the solid cells
        let [nx, _, _] = fluid.dims();
        let mut run = vec![[f64::NAN; 3]; lbm::fluid::VELOCITY_RUN];
        for c0 in 0..n {
            let ijk0 = fluid.cell_ijk(c0);
            for len in 1..=(nx + 2).min(lbm::fluid::VELOCITY_RUN).min(n - c0) {
                fluid.velocity_lattice_run(c0, ijk0, &mut run[..len]);
                for (k, u) in run[..len].iter().enumerate() {
                    assert_eq!(
                        u.map(f64::to_bits),
                        field_velocity(&fluid, c0 + k).map(f64::to_bits),
                        "{} step {step} run {ijk0:?}+{len} cell {k}",
                        T::NAME
                    );
                }
            }
        }
        if fluid.time_step() % 2 == 1 {
            odd_reads += 1;
        }
        fluid.step().unwrap();
    }
    assert_eq!(odd_reads, 1);
}

#[test]
fn cell_read_at_a_position_is_the_cell_read() {
    for periodic in [[false; 3], [true, false, true], [true; 3]] {
        check::<f32>(periodic, [7, 6, 5]);
        check::<f64>(periodic, [7, 6, 5]);
    }
    // planes of 161 cells: the velocity field's runs of 64 cells, and a
    // shorter last one
    check::<f32>([false; 3], [23, 7, 6]);
    check::<f64>([true, false, true], [23, 7, 6]);
}

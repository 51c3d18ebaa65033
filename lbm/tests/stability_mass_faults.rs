//! High-Re stability, mass conservation, kernel paths, WALE on the grid,
//! faults and refusals.

use lbm::boundary::Face;
use lbm::geometry::Shape;
use lbm::kernel::Simd;
use lbm::problems::taylor_green;
use lbm::wale::{DEFAULT_CW, eddy_viscosity};
use lbm::{Fluid, FluidConfig, InputError, LbmError, Operator};

#[test]
fn taylor_green_re_1e4_with_wale_runs_ten_turnovers() {
    let r = taylor_green::vortex_3d::<f64>(
        64,
        1e4,
        0.05,
        Operator::RecursiveRegularized,
        Some(DEFAULT_CW),
        10.0,
        20,
    )
    .unwrap();
    eprintln!(
        "steps {} of {}, energy {:?}",
        r.steps_run, r.steps_requested, r.energy
    );
    assert!(r.survived, "{:?}", r.failure);
    assert_eq!(r.steps_run, r.steps_requested);
    assert!(r.monotone, "energy {:?}", r.energy);
    // a non-triviality check: the vortex breaks down and loses energy
    // (E(10)/E0 is about 0.6 here)
    assert!(
        *r.energy.last().unwrap() < 0.9 * r.energy[0],
        "energy {:?}",
        r.energy
    );
}

#[test]
fn mass_is_conserved_in_a_closed_periodic_box() {
    for op in Operator::ALL {
        let r =
            taylor_green::vortex_3d::<f64>(24, 400.0, 0.05, op, Some(DEFAULT_CW), 2.0, 4).unwrap();
        let rel = (r.mass.1 - r.mass.0).abs() / r.mass.0;
        eprintln!("{}: mass {:?} rel {rel:.2e}", op.name(), r.mass);
        assert!(rel < 1e-12, "{op:?}: {rel}");
    }
}

/// A small problem with every feature on: obstacle, moving wall, force field,
/// WALE, open boundaries. The SIMD bulk path and the portable path must agree.
fn featureful(simd: Simd, op: Operator) -> (Vec<f64>, [f64; 3]) {
    let mut cfg = FluidConfig::lattice([40, 14, 12], 0.01, op);
    cfg.periodic = [false, false, true];
    cfg.wale_cw = Some(DEFAULT_CW);
    cfg.force_field = true;
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    f.set_simd(simd);
    f.close_non_periodic_faces();
    f.add_obstacle(
        &Shape::Sphere {
            centre: [15.0, 7.0, 6.0],
            radius: 3.2,
        },
        [0.0, 0.01, 0.0],
    )
    .unwrap();
    f.add_velocity_boundary(Face::XMin, |p| {
        [0.03 * (p[1] - 0.5) * (12.5 - p[1]) / 36.0, 0.0, 0.0]
    })
    .unwrap();
    f.add_pressure_boundary(Face::XMax, 0.0).unwrap();
    f.initialise(|p| (1.0, [0.02, 0.005 * (p[2] * 0.5).sin(), 0.0]));
    for (k, v) in f.force_field_lattice_mut().unwrap().iter_mut().enumerate() {
        *v = 1e-6 * ((k % 7) as f64 - 3.0);
    }
    f.run(40).unwrap();
    let mut out = vec![0.0; 3 * f.cells()];
    f.velocity_field_m_s(&mut out);
    (out, f.obstacle_force_lattice(1))
}

#[test]
fn simd_and_portable_paths_agree() {
    let sets: Vec<Simd> = match Simd::detect() {
        Simd::Avx512 => vec![Simd::Avx512, Simd::Avx2],
        Simd::Avx2 => vec![Simd::Avx2],
        Simd::Portable => {
            eprintln!("no SIMD on this CPU: nothing to compare");
            return;
        }
    };
    for op in Operator::ALL {
        let (b, fb) = featureful(Simd::Portable, op);
        assert!(b.iter().all(|v| v.is_finite()));
        assert!(fb[1].abs() > 0.0, "the moving sphere must feel a force");
        for &simd in &sets {
            let (a, fa) = featureful(simd, op);
            // per-cell arithmetic is the same code: bitwise equal velocities
            let worst = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(worst == 0.0, "{op:?} {simd:?}: paths differ by {worst}");
            // the obstacle force is a parallel sum: equal up to summation order
            for k in 0..3 {
                assert!(
                    (fa[k] - fb[k]).abs() <= 1e-12 * fa[k].abs().max(1e-12),
                    "{op:?} {simd:?}: force {fa:?} vs {fb:?}"
                );
            }
        }
    }
}

#[test]
fn f32_storage_tracks_f64() {
    let a = taylor_green::vortex_3d::<f64>(
        24,
        400.0,
        0.05,
        Operator::RecursiveRegularized,
        None,
        1.0,
        2,
    )
    .unwrap();
    let b = taylor_green::vortex_3d::<f32>(
        24,
        400.0,
        0.05,
        Operator::RecursiveRegularized,
        None,
        1.0,
        2,
    )
    .unwrap();
    let (ea, eb) = (a.energy.last().unwrap(), b.energy.last().unwrap());
    eprintln!("energy f64 {ea} f32 {eb}");
    assert!(((ea - eb) / ea).abs() < 1e-4);
}

/// WALE through the solver: a linear field u = G x in a walled box, where
/// central and one-sided differences are both exact.
#[test]
fn wale_on_the_grid_matches_the_formula_for_a_linear_field() {
    let g = [
        [0.0011, -0.0023, 0.0007],
        [0.0031, -0.0004, 0.0012],
        [-0.0009, 0.0025, -0.0007],
    ];
    let mut cfg = FluidConfig::lattice([8, 7, 6], 0.01, Operator::RecursiveRegularized);
    cfg.periodic = [false; 3];
    cfg.wale_cw = Some(DEFAULT_CW);
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    f.close_non_periodic_faces();
    f.initialise(|p| {
        (
            1.0,
            [0, 1, 2].map(|i| g[i][0] * p[0] + g[i][1] * p[1] + g[i][2] * p[2]),
        )
    });
    let want = eddy_viscosity(&g, DEFAULT_CW * DEFAULT_CW);
    let mut checked = 0;
    for c in 0..f.cells() {
        if f.is_solid(c) {
            continue;
        }
        let got = f.eddy_viscosity_lattice(c);
        assert!(
            ((got - want) / want).abs() < 1e-10,
            "cell {:?}: {got} vs {want}",
            f.cell_ijk(c)
        );
        checked += 1;
    }
    assert_eq!(checked, 6 * 5 * 4);
    // pure shear on the grid: exactly zero
    f.initialise(|p| (1.0, [0.003 * p[1], 0.0, 0.0]));
    for c in 0..f.cells() {
        assert_eq!(f.eddy_viscosity_lattice(c), 0.0);
    }
}

#[test]
fn nan_is_caught_and_reported_with_its_place() {
    let mut cfg = FluidConfig::lattice([16, 16, 16], 0.02, Operator::Bgk);
    cfg.force_field = true;
    cfg.fault_check_interval = 1;
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    f.initialise(|_| (1.0, [0.01, 0.0, 0.0]));
    f.run(20).unwrap();
    let bad = f.cell_index([9, 4, 11]);
    f.force_field_lattice_mut().unwrap()[bad] = f64::NAN;
    let e = f.step().unwrap_err();
    let LbmError::Fault(fault) = e else {
        panic!("expected a fault, got {e:?}")
    };
    assert_eq!(fault.step, 21);
    assert_eq!(fault.reason, "NaN or infinite value");
    let d: Vec<i64> = (0..3)
        .map(|a| fault.ijk[a] as i64 - [9, 4, 11][a])
        .collect();
    assert!(d.iter().all(|v| v.abs() <= 1), "reported {:?}", fault.ijk);
    let snap = f.last_good_snapshot();
    assert_eq!(snap.step, 20);
    assert!(snap.velocity.iter().all(|v| v.is_finite()));
    assert!((snap.velocity[0] - 0.01).abs() < 1e-9);
}

#[test]
fn runaway_velocity_is_caught() {
    let mut cfg = FluidConfig::lattice([8, 8, 8], 0.02, Operator::RecursiveRegularized);
    cfg.fault_check_interval = 5;
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    f.initialise(|_| (1.0, [0.0; 3]));
    f.set_uniform_force_density([0.05, 0.0, 0.0]);
    let e = f.run(100).unwrap_err();
    let LbmError::Fault(fault) = e else {
        panic!("{e:?}")
    };
    assert_eq!(fault.reason, "runaway velocity");
    assert!(fault.velocity_lattice[0] > 0.5);
    assert_eq!(fault.step % 5, 0);
}

#[test]
fn bad_inputs_are_refused_with_the_parameter_named() {
    // tau below the BGK limit is refused by the case check, accepted for rr
    let units = lbm::LatticeUnits::lattice(1e-5, 0.01);
    let e = lbm::units::check_case(&units, Operator::Bgk, [8, 8, 8], 8, true, false, 1 << 30)
        .unwrap_err();
    assert!(
        matches!(
            e,
            InputError::TauBelowLimit {
                operator: "bgk",
                ..
            }
        ),
        "{e:?}"
    );
    let rr = lbm::units::check_case(
        &units,
        Operator::RecursiveRegularized,
        [8, 8, 8],
        8,
        true,
        false,
        1 << 30,
    );
    assert!(rr.is_ok());
    // no viscosity at all is refused by the solver itself
    let cfg = FluidConfig::lattice([8, 8, 8], 0.0, Operator::RecursiveRegularized);
    let e = Fluid::<f64>::new(&cfg).err().unwrap();
    assert!(
        matches!(
            e,
            InputError::OutOfRange {
                name: "nu_lattice",
                ..
            }
        ),
        "{e:?}"
    );
    // WALE constant
    let mut cfg = FluidConfig::lattice([8, 8, 8], 0.01, Operator::RecursiveRegularized);
    cfg.wale_cw = Some(-0.3);
    assert!(matches!(
        Fluid::<f64>::new(&cfg),
        Err(InputError::OutOfRange {
            name: "wale_cw",
            ..
        })
    ));
    // zero-size grid
    let cfg = FluidConfig::lattice([8, 0, 8], 0.01, Operator::RecursiveRegularized);
    assert!(matches!(
        Fluid::<f64>::new(&cfg),
        Err(InputError::OutOfRange { name: "dims.y", .. })
    ));
    // open boundary on a periodic axis
    let cfg = FluidConfig::lattice([8, 8, 8], 0.01, Operator::RecursiveRegularized);
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    assert!(matches!(
        f.add_pressure_boundary(Face::XMin, 0.0),
        Err(InputError::Geometry { .. })
    ));
    // an open face left without walls or boundary
    let mut cfg = FluidConfig::lattice([8, 8, 8], 0.01, Operator::RecursiveRegularized);
    cfg.periodic = [false, true, true];
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    assert!(matches!(
        f.step(),
        Err(LbmError::Input(InputError::Geometry { .. }))
    ));
    // a bad shape
    let mut f = Fluid::<f64>::new(&FluidConfig::lattice([8, 8, 8], 0.01, Operator::Trt)).unwrap();
    let e = f
        .add_obstacle(
            &Shape::Sphere {
                centre: [1.0; 3],
                radius: -1.0,
            },
            [0.0; 3],
        )
        .unwrap_err();
    assert!(matches!(
        e,
        InputError::OutOfRange {
            name: "sphere.radius_m",
            ..
        }
    ));
    // pressure beyond the weakly compressible range
    let mut cfg = FluidConfig::lattice([8, 8, 8], 0.01, Operator::Trt);
    cfg.periodic = [false, true, true];
    let mut f = Fluid::<f64>::new(&cfg).unwrap();
    assert!(matches!(
        f.add_pressure_boundary(Face::XMax, 5.0),
        Err(InputError::OutOfRange {
            name: "pressure_pa",
            ..
        })
    ));
}

//! Faults produce typed errors that name the place, never a panic or a NaN.

use fe::verification::ECOFLEX;
use fe::*;

fn cube() -> Mesh {
    BoxSpec::new([1e-2, 1e-2, 1e-2], [2, 2, 2]).build().unwrap()
}

/// The 1 cm cube, bottom fixed, top face moved down by 1.5 heights: at load
/// factor 2/3 the top face reaches the bottom, beyond it every state inverts.
fn crushed_cube() -> Model {
    Model::new(
        cube(),
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![],
        vec![
            Constraint::fixed("z_min"),
            Constraint {
                node_set: "z_max".into(),
                components: [true, true, true],
                displacement_m: [0.0, 0.0, -1.5e-2],
            },
        ],
    )
    .unwrap()
}

#[test]
fn crushing_a_block_through_itself_stops_before_the_faces_meet() {
    let err = solve_static(&crushed_cube(), &StaticSettings::default()).unwrap_err();
    println!("{err}");
    match err {
        FeError::StaticSolveFailed {
            load_step,
            load_factor,
            cause,
            ..
        } => {
            assert!(
                load_step > 1 && load_factor > 0.3 && load_factor < 2.0 / 3.0,
                "step {load_step} lambda {load_factor}"
            );
            // squeezed towards zero thickness the solve either inverts an
            // element or stalls; both are reported with their numbers, and
            // the stabilization that takes over finds no equilibrium either
            let cause = match cause {
                StepFailure::NoEquilibriumAfterStabilization {
                    stalled_at,
                    first_cause,
                    reached,
                    ..
                } => {
                    assert_eq!(stalled_at, load_factor);
                    assert!(reached >= stalled_at && reached < 2.0 / 3.0, "{reached}");
                    *first_cause
                }
                other => other,
            };
            match cause {
                StepFailure::InvertedElement {
                    element, jacobian, ..
                } => assert!(element < 8 && jacobian <= 0.0),
                StepFailure::NotConverged {
                    residual,
                    tolerance,
                    ..
                } => assert!(residual > tolerance),
                other => panic!("unexpected cause {other:?}"),
            }
        }
        other => panic!("expected a failed static solve, got {other:?}"),
    }
}

#[test]
fn a_step_that_carries_the_top_face_through_the_bottom_names_the_inverted_element() {
    // one increment, no cut-back: the prescribed step itself inverts the cube
    let settings = StaticSettings {
        initial_increment: 1.0,
        min_increment: 1.0,
        ..Default::default()
    };
    let err = solve_static(&crushed_cube(), &settings).unwrap_err();
    println!("{err}");
    match err {
        FeError::StaticSolveFailed {
            load_step: 1,
            cause:
                StepFailure::InvertedElement {
                    element,
                    jacobian,
                    z,
                    ..
                },
            ..
        } => {
            assert!(element < 8);
            assert!(jacobian <= 0.0);
            // the position is the trial state's: the bottom layer folded below z = 0
            assert!(z < 0.0, "centroid z {z}");
        }
        other => panic!("expected an inverted element in step 1, got {other:?}"),
    }
}

#[test]
fn pressure_beyond_the_limit_point_fails_with_a_clear_cause() {
    // a thin neo-Hookean sphere has a pressure maximum (about 1.24 mu t/R for
    // t << R); 50 times that pressure has no equilibrium
    let mut mesh = EllipsoidSpec {
        endo_short_radius_m: 10e-3,
        endo_long_radius_m: 10e-3,
        epi_short_radius_m: 11e-3,
        epi_long_radius_m: 11e-3,
        base_z_m: 0.0,
        circumferential_divisions: 12,
        longitudinal_divisions: 6,
        transmural_divisions: 1,
        helix_endo_rad: 0.0,
        helix_epi_rad: 0.0,
        apex: fe::mesh::ApexCap::Pole,
    }
    .build()
    .unwrap();
    let pin: Vec<usize> = mesh.node_sets["base"]
        .iter()
        .copied()
        .filter(|&n| mesh.nodes[n][1].abs() < 1e-15 && mesh.nodes[n][0] > 0.0)
        .collect();
    mesh.node_sets.insert("pin".into(), pin);
    let mut axis = mesh.node_sets["apex_endo"].clone();
    axis.extend_from_slice(&mesh.node_sets["apex_epi"]);
    mesh.node_sets.insert("axis".into(), axis);
    let mu = 2.0 * 11_333.3;
    let model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![Load::Pressure {
            surface: "endo".into(),
            pressure_pa: 50.0 * 1.24 * mu * 0.1,
        }],
        vec![
            Constraint {
                node_set: "base".into(),
                components: [false, false, true],
                displacement_m: [0.0; 3],
            },
            Constraint {
                node_set: "axis".into(),
                components: [true, true, false],
                displacement_m: [0.0; 3],
            },
            Constraint {
                node_set: "pin".into(),
                components: [false, true, false],
                displacement_m: [0.0; 3],
            },
        ],
    )
    .unwrap();
    let err = solve_static(
        &model,
        &StaticSettings {
            min_increment: 1e-3,
            ..Default::default()
        },
    )
    .unwrap_err();
    println!("{err}");
    match err {
        FeError::StaticSolveFailed { load_factor, .. } => {
            assert!(load_factor < 0.1, "lambda {load_factor}")
        }
        other => panic!("expected a failed static solve, got {other:?}"),
    }
}

#[test]
fn bad_input_names_the_parameter() {
    let e = Model::new(
        cube(),
        vec![Part {
            element_set: "nope".into(),
            material: ECOFLEX,
        }],
        vec![],
        vec![],
    )
    .unwrap_err();
    assert_eq!(
        e,
        FeError::UnknownSet {
            kind: "element",
            name: "nope".into()
        }
    );
    let e = Model::new(
        cube(),
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![Load::Pressure {
            surface: "z_max".into(),
            pressure_pa: f64::NAN,
        }],
        vec![],
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            FeError::InvalidParameter {
                name: "pressure_pa",
                ..
            }
        ),
        "{e}"
    );
    let e = EllipsoidSpec {
        epi_short_radius_m: 5e-3,
        ..EllipsoidSpec::land2015(8, 4, 1)
    }
    .build()
    .unwrap_err();
    assert!(e.to_string().contains("epi_short_radius_m"), "{e}");
    let e = StaticSettings {
        initial_increment: 0.0,
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert!(matches!(
        e,
        FeError::InvalidParameter {
            name: "initial_increment",
            ..
        }
    ));
    // a mesh with an element turned inside out is rejected before solving
    let mut m = cube();
    m.elements[3].swap(0, 4);
    m.elements[3].swap(1, 5);
    m.elements[3].swap(2, 6);
    m.elements[3].swap(3, 7);
    assert!(matches!(
        m.check(),
        Err(FeError::BadReferenceElement { element: 3, .. })
    ));
}

#[test]
fn solver_reuse_with_new_material_is_consistent() {
    // the fitting use case: same mesh, new parameters, same solver object
    let mesh = BoxSpec::new([1e-2, 2e-3, 2e-3], [10, 2, 2])
        .build()
        .unwrap();
    let mut model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![Load::BodyForce {
            element_set: "all".into(),
            force_per_volume_n_m3: [0.0, 0.0, -2e4],
        }],
        vec![Constraint::fixed("x_min")],
    )
    .unwrap();
    let mut solver = StaticSolver::new(&model, StaticSettings::default()).unwrap();
    let a = solver.solve(&model).unwrap();
    model
        .set_part_material(
            0,
            MaterialSpec::NeoHookeanAbaqus {
                c10_pa: 2.0 * 11_333.3,
                d1_per_pa: 1.96e-6 / 2.0,
                density_kg_m3: 1070.0,
            },
        )
        .unwrap();
    let b = solver.solve(&model).unwrap();
    let fresh = solve_static(&model, &StaticSettings::default()).unwrap();
    let tip = model.mesh.node_sets["x_max"][0];
    assert!(b.displacement[tip][2].abs() < a.displacement[tip][2].abs());
    assert_eq!(b.displacement, fresh.displacement);
    assert!(a.displacement.iter().flatten().all(|v| v.is_finite()));
}

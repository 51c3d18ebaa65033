//! Fault stops of the systolic run: a wall that crosses the outlet plane
//! stops the run with its cause; bad set-up values are refused by name.

mod support;

use coupling::CouplingError;
use coupling::systole::{Systole, SystoleSetup};
use support::setup;

#[test]
fn a_wall_above_the_cap_plane_stops_the_run_with_the_node_and_distance() {
    // the cap 5 mm below the base rim: the rim lies beyond the outlet
    let mut s: Systole<f32> = Systole::new(setup(-5e-3)).unwrap();
    match s.step() {
        Err(CouplingError::WallCrossedOutlet { distance_m, .. }) => {
            assert!((distance_m - 5e-3).abs() < 1e-6, "{distance_m}");
        }
        other => panic!("expected WallCrossedOutlet, got {other:?}"),
    }
}

#[test]
fn a_wall_below_the_cap_plane_steps_and_bad_values_are_refused() {
    let mut s: Systole<f32> = Systole::new(setup(0.0)).unwrap();
    let r = s.step().unwrap();
    assert!(r.coupling.iterations >= 1);
    assert!(r.lv_volume_m3 > 0.0);
    let bad = SystoleSetup {
        activation: 1.5,
        ..setup(0.0)
    };
    let e = Systole::<f32>::new(bad).err().unwrap().to_string();
    assert!(e.contains("activation") && e.contains("(0, 1]"), "{e}");
}

#[test]
fn a_wall_within_the_kernels_reach_of_a_grid_face_stops_with_the_place() {
    // one spacing of margin: the base rim (widest, fixed; 28.6 mm) sits
    // 5.0 mm = 1.56 spacings from the side faces (10 spacings for the
    // radius and its 10 % room, one of margin, half a spacing for the axis
    // between nodes), closer than the kernel's 2 plus 1
    let tight = SystoleSetup {
        margin_cells: 1,
        ..setup(0.0)
    };
    match Systole::<f32>::new(tight).err() {
        Some(e @ CouplingError::WallNearGridEdge { .. }) => {
            let CouplingError::WallNearGridEdge {
                face,
                clearance_m,
                needed_m,
                ..
            } = e.clone()
            else {
                unreachable!()
            };
            assert!(face.ends_with("min") || face.ends_with("max"), "{face}");
            assert!(face.starts_with('x') || face.starts_with('y'), "{face}");
            assert!(clearance_m < needed_m && needed_m == 3.0 * 3.2e-3, "{e}");
            let msg = e.to_string();
            assert!(
                msg.contains("step 0") && msg.contains("margin_cells"),
                "{msg}"
            );
        }
        other => panic!("expected WallNearGridEdge, got {other:?}"),
    }
    // the default margin keeps the start clear, with a spacing to spare
    let s: Systole<f32> = Systole::new(setup(0.0)).unwrap();
    assert!(
        s.grid_clearance_min_m >= 3.0 * 3.2e-3,
        "{}",
        s.grid_clearance_min_m
    );
}

use fe::solver::explicit::{ExplicitDynamics, ExplicitSettings};
use fe::*;
fn main() {
    let mesh = BoxSpec::new([4e-3, 4e-3, 4e-3], [2, 2, 2]).build().unwrap();
    let model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: fe::verification::ECOFLEX,
        }],
        vec![],
        vec![Constraint::fixed("z_min")],
    )
    .unwrap();
    let damp: f64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let bv: f64 = std::env::args().nth(2).unwrap().parse().unwrap();
    let settings = ExplicitSettings {
        coupling_surface: Some("z_max".into()),
        mass_damping_per_s: damp,
        bulk_viscosity: [0.06 * bv, 1.2 * bv],
        ..Default::default()
    };
    let mut ex = ExplicitDynamics::new(model, settings).unwrap();
    println!("dt {}", ex.dt_s);
    let n = ex.coupling_nodes().len();
    let t = vec![[0.0, 0.0, -1000.0]; n];
    for _ in 0..20 {
        match ex.advance(ex.dt_s, &t) {
            Ok(s) => {
                let z = s.positions[4][2];
                println!("z {z:.6e} E {:?}", ex.energy);
            }
            Err(e) => {
                println!("{e}");
                break;
            }
        }
    }
}

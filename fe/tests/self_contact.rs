//! The penalty self-contact in the static solver (`fe::contact`): two
//! blocks whose facing faces form one surface are pressed together, against
//! the series-spring solution, and kept from passing through each other.

use fe::contact::SelfContactSpec;
use fe::penetration::surface_self_penetration;
use fe::{BoxSpec, Constraint, MaterialSpec, Mesh, Model, Part, StaticSettings, StaticSolver};

/// Block edge, gap between the blocks [m]; Young's modulus [Pa].
const L: f64 = 10e-3;
const GAP: f64 = 1e-3;
const E: f64 = 100e3;
/// Facet size of the 2 x 2 x 2 blocks' faces [m].
const H: f64 = L / 2.0;

/// Two L-cubes of 2 x 2 x 2 hexahedra, one above the other with a gap:
/// node sets `bottom` (the lower cube's base) and `top` (the upper cube's
/// top), the surface `gap` (the two faces across the gap, normals facing).
fn two_blocks() -> Mesh {
    let lower = BoxSpec::new([L, L, L], [2, 2, 2]).build().unwrap();
    let mut spec = BoxSpec::new([L, L, L], [2, 2, 2]);
    spec.origin_m = [0.0, 0.0, L + GAP];
    let upper = spec.build().unwrap();
    let off = lower.nodes.len();
    let shift = |v: &[usize]| v.iter().map(|n| n + off).collect::<Vec<_>>();
    let mut m = lower.clone();
    m.nodes.extend(&upper.nodes);
    m.elements
        .extend(upper.elements.iter().map(|e| e.map(|n| n + off)));
    m.frames.extend(&upper.frames);
    m.node_sets.clear();
    m.node_sets
        .insert("bottom".into(), lower.node_sets["z_min"].clone());
    m.node_sets
        .insert("top".into(), shift(&upper.node_sets["z_max"]));
    m.surface_sets.clear();
    let mut gap = lower.surface_sets["z_max"].clone();
    gap.extend(
        upper.surface_sets["z_min"]
            .iter()
            .map(|f| f.map(|n| n + off)),
    );
    m.surface_sets.insert("gap".into(), gap);
    m.element_sets.clear();
    m.element_sets
        .insert("all".into(), (0..m.elements.len()).collect());
    m.check().unwrap();
    m
}

/// The upper block's top moved down by `press` [m]; with the contact of
/// penalty factor `beta` (none if `None`). Returns (mean sigma_zz [Pa],
/// penetrating pairs of the gap surface, the solve's statistics).
fn press(press: f64, beta: Option<f64>) -> (f64, usize, fe::SolveStats) {
    let mut model = Model::new(
        two_blocks(),
        vec![Part {
            element_set: "all".into(),
            material: MaterialSpec::NeoHookeanFromYoungs {
                youngs_modulus_pa: E,
                poisson_ratio: 0.0,
                density_kg_m3: 1000.0,
            },
        }],
        vec![],
        vec![
            Constraint::fixed("bottom"),
            Constraint {
                node_set: "top".into(),
                components: [true; 3],
                displacement_m: [0.0, 0.0, -press],
            },
        ],
    )
    .unwrap();
    if let Some(b) = beta {
        let spec = SelfContactSpec {
            penalty_factor: b,
            ..Default::default()
        };
        model.set_self_contact("gap", E, &spec).unwrap();
    }
    let sol = StaticSolver::new(&model, StaticSettings::default())
        .unwrap()
        .solve(&model)
        .unwrap();
    let szz = sol.cauchy_stress.iter().map(|s| s[2]).sum::<f64>() / sol.cauchy_stress.len() as f64;
    let pen = surface_self_penetration(model.mesh.surface_set("gap").unwrap(), &sol.position);
    (szz, pen.pairs, sol.stats)
}

/// Past the clearance delta = gamma h the two faces' penalties act in
/// parallel, each with the stiffness beta E / h per unit area over the
/// smoothed penalty (`fe::contact`): the contact pressure is
/// p = (beta E / h) o^2 / delta for an overlap o = delta - g below delta. The
/// blocks in series add 2 L p / E to the gap g = GAP - u + 2 L p / E; the
/// stress |sigma| = p solves the two together (by bisection here). At beta = 1
/// the penalty takes a good part of the closure, so the figure checks its
/// stiffness (a node counted once per facet it touches would double it at
/// the shared edges) and its smoothing as well as the clearance. The strain
/// is about 0.1 %, so the neo-Hookean's departure from Hooke's law is of
/// that order; the tolerance is 1 %.
fn series_spring_stress(u: f64, beta: f64, delta: f64) -> f64 {
    let kn = beta * E / H;
    let pressure = |g: f64| {
        let o = (delta - g).max(0.0);
        if o < delta {
            kn * o * o / delta
        } else {
            kn * (o - 0.5 * delta)
        }
    };
    // p = pressure(GAP - u + 2 L p / E): the left side rises, the right falls
    let (mut lo, mut hi) = (0.0, E);
    for _ in 0..200 {
        let p = 0.5 * (lo + hi);
        if p > pressure(GAP - u + 2.0 * L * p / E) {
            hi = p;
        } else {
            lo = p;
        }
    }
    -0.5 * (lo + hi)
}

#[test]
fn pressed_blocks_carry_the_series_spring_stress() {
    let (beta, u) = (1.0, 0.8e-3);
    let delta = SelfContactSpec::default().clearance_factor * H;
    let expected = series_spring_stress(u, beta, delta);
    let (szz, pen, stats) = press(u, Some(beta));
    println!(
        "sigma_zz {szz:.3} Pa, expected {expected:.3} Pa; {} nodes in contact, {} pattern rebuilds, {} contact rounds",
        stats.contact_active_pairs, stats.contact_pattern_rebuilds, stats.contact_rounds
    );
    assert!((szz / expected - 1.0).abs() < 0.01, "{szz} vs {expected}");
    // all 18 nodes of the two faces touch, and none sinks through
    assert_eq!(stats.contact_active_pairs, 18);
    assert_eq!(pen, 0);
    // short of the clearance the blocks do not touch
    let (szz, _, stats) = press(0.7e-3, Some(beta));
    assert_eq!(stats.contact_active_pairs, 0);
    assert!(szz.abs() < 1e-6 * E, "{szz}");
}

/// Pressed by half a gap past touching, the blocks without contact overlap
/// (every node of each face behind the other); with the default contact they
/// stay apart and carry the load.
#[test]
fn contact_keeps_pressed_blocks_from_passing_through_each_other() {
    let u = GAP + 0.5e-3;
    let (szz, pen, _) = press(u, None);
    // (pairs: a node over a shared edge or vertex counts once per facet)
    assert!(pen >= 18, "without contact: {pen}");
    assert!(szz.abs() < 1e-6 * E, "{szz}");
    let beta = SelfContactSpec::default().penalty_factor;
    let (szz, pen, stats) = press(u, Some(beta));
    println!(
        "with contact: sigma_zz {szz:.1} Pa, {} nodes in contact, overlap {:.3e} m",
        stats.contact_active_pairs, stats.contact_max_overlap_m
    );
    assert_eq!(pen, 0, "with contact");
    assert!(szz < -0.01 * E, "{szz}");
}

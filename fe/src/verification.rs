//! Verification problems with known answers, shared by the crate's tests
//! and by `systole validate`. Each function builds its model from the
//! problem statement, solves it and returns the measured and reference
//! quantities; the callers decide tolerances.

use crate::error::FeError;
use crate::material::MaterialSpec;
use crate::mesh::{BoxSpec, DogboneSpec, EllipsoidSpec, TubeCaps, TubeSpec};
use crate::model::{Constraint, Load, Model, Part};
use crate::solver::statics::{AugmentedLagrangian, StaticSettings, solve_static};

/// Ecoflex 00-30, Abaqus neo-Hookean (REFERENCE.md).
pub const ECOFLEX: MaterialSpec = MaterialSpec::NeoHookeanAbaqus {
    c10_pa: 11_333.3,
    d1_per_pa: 1.96e-6,
    density_kg_m3: 1070.0,
};

/// Analytic Cauchy stress of the Abaqus neo-Hookean law for a diagonal
/// deformation gradient diag(l1, l2, l3):
/// $\sigma_i = \frac{2C_{10}}{J}\left(\bar\lambda_i^2 - \tfrac13\sum_k\bar\lambda_k^2\right) + \frac{2}{D_1}(J-1)$.
pub fn neo_hookean_principal_cauchy(c10: f64, d1: f64, l: [f64; 3]) -> [f64; 3] {
    let j = l[0] * l[1] * l[2];
    let j23 = j.powf(-2.0 / 3.0);
    let b: [f64; 3] = std::array::from_fn(|i| j23 * l[i] * l[i]);
    let tr = (b[0] + b[1] + b[2]) / 3.0;
    std::array::from_fn(|i| 2.0 * c10 / j * (b[i] - tr) + 2.0 / d1 * (j - 1.0))
}

/// Bisection for the root of a continuous `f` on [a, b] with a sign change.
pub fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let mut fa = f(a);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let fm = f(m);
        if (fm > 0.0) == (fa > 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

fn tight() -> StaticSettings {
    StaticSettings {
        residual_tolerance: 1e-12,
        ..Default::default()
    }
}

/// Result of the large-deformation patch test.
#[derive(Debug, Clone, Copy)]
pub struct PatchResult {
    /// Max |x - F X| over interior (free) nodes [m].
    pub max_position_error_m: f64,
    /// Max relative deviation of element Cauchy stress from the analytic one.
    pub max_stress_error_rel: f64,
    pub elements: usize,
}

/// Patch test: a distorted 3x3x3 mesh of the unit cube, Ecoflex, every
/// boundary node moved by a homogeneous large deformation $\mathbf x = \mathbf F\mathbf X$
/// (stretches up to 30 %, shear 20 %); the free interior nodes must land at
/// $\mathbf F\mathbf X$ and every element must carry the analytic stress.
pub fn patch_test() -> Result<PatchResult, FeError> {
    let mut spec = BoxSpec::new([1.0, 1.0, 1.0], [3, 3, 3]);
    spec.distortion = 0.2;
    spec.seed = 7;
    let mesh = spec.build()?;
    let f = [[1.3, 0.2, 0.1], [-0.1, 0.8, 0.15], [0.05, -0.2, 1.1]];
    let map =
        |x: [f64; 3]| -> [f64; 3] { std::array::from_fn(|i| (0..3).map(|k| f[i][k] * x[k]).sum()) };
    let boundary = mesh.node_sets["boundary"].clone();
    let disp: Vec<[f64; 3]> = boundary
        .iter()
        .map(|&n| {
            let y = map(mesh.nodes[n]);
            [
                y[0] - mesh.nodes[n][0],
                y[1] - mesh.nodes[n][1],
                y[2] - mesh.nodes[n][2],
            ]
        })
        .collect();
    let mut model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![],
        vec![],
    )?;
    model.prescribe_nodes(&boundary, &disp)?;
    let sol = solve_static(&model, &tight())?;
    let mut err = 0.0f64;
    for &n in &model.mesh.node_sets["interior"] {
        let y = map(model.mesh.nodes[n]);
        for i in 0..3 {
            err = err.max((sol.position[n][i] - y[i]).abs());
        }
    }
    // analytic Cauchy stress: sigma = 2 C10/J dev(Bbar) + 2/D1 (J-1) I
    let (c10, d1) = (11_333.3, 1.96e-6);
    let j = crate::element::hex8::det3(&f);
    let mut b = [[0.0; 3]; 3];
    for i in 0..3 {
        for k in 0..3 {
            b[i][k] = (0..3).map(|m| f[i][m] * f[k][m]).sum::<f64>() * j.powf(-2.0 / 3.0);
        }
    }
    let tr = (b[0][0] + b[1][1] + b[2][2]) / 3.0;
    let p = 2.0 / d1 * (j - 1.0);
    let exact: [f64; 6] = std::array::from_fn(|k| {
        let (i, l) = crate::material::VOIGT[k];
        2.0 * c10 / j * (b[i][l] - if i == l { tr } else { 0.0 }) + if i == l { p } else { 0.0 }
    });
    let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut serr = 0.0f64;
    for s in &sol.cauchy_stress {
        for k in 0..6 {
            serr = serr.max((s[k] - exact[k]).abs() / scale);
        }
    }
    Ok(PatchResult {
        max_position_error_m: err,
        max_stress_error_rel: serr,
        elements: model.mesh.elements.len(),
    })
}

/// Homogeneous stress-stretch test result.
#[derive(Debug, Clone, Copy)]
pub struct StretchResult {
    pub stretch: f64,
    /// FE Cauchy stress in the loaded direction [Pa].
    pub stress_fe_pa: f64,
    pub stress_analytic_pa: f64,
    /// FE transverse (free) stretch.
    pub free_stretch_fe: f64,
    pub free_stretch_analytic: f64,
}

/// Uniaxial (`biaxial = false`) or equibiaxial stretch `stretch` of an
/// Ecoflex cube (2x2x2 elements, symmetry planes, loaded faces displaced,
/// other faces traction free), against the analytic neo-Hookean response.
pub fn neo_hookean_stretch(stretch: f64, biaxial: bool) -> Result<StretchResult, FeError> {
    let mesh = BoxSpec::new([1e-2, 1e-2, 1e-2], [2, 2, 2]).build()?;
    let d = (stretch - 1.0) * 1e-2;
    let mut cons = vec![
        Constraint {
            node_set: "x_min".into(),
            components: [true, false, false],
            displacement_m: [0.0; 3],
        },
        Constraint {
            node_set: "y_min".into(),
            components: [false, true, false],
            displacement_m: [0.0; 3],
        },
        Constraint {
            node_set: "z_min".into(),
            components: [false, false, true],
            displacement_m: [0.0; 3],
        },
        Constraint {
            node_set: "x_max".into(),
            components: [true, false, false],
            displacement_m: [d, 0.0, 0.0],
        },
    ];
    if biaxial {
        cons.push(Constraint {
            node_set: "y_max".into(),
            components: [false, true, false],
            displacement_m: [0.0, d, 0.0],
        });
    }
    let model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![],
        cons,
    )?;
    let sol = solve_static(&model, &tight())?;
    let nz = model.mesh.node_sets["z_max"][0];
    let free_fe = 1.0 + sol.displacement[nz][2] / 1e-2;
    let (c10, d1) = (11_333.3, 1.96e-6);
    let lat = |m: f64| {
        if biaxial {
            [stretch, stretch, m]
        } else {
            [stretch, m, m]
        }
    };
    let free = bisect(
        |m| neo_hookean_principal_cauchy(c10, d1, lat(m))[2],
        0.2,
        3.0,
    );
    let s_exact = neo_hookean_principal_cauchy(c10, d1, lat(free))[0];
    let s_fe = sol.cauchy_stress.iter().map(|s| s[0]).sum::<f64>() / sol.cauchy_stress.len() as f64;
    Ok(StretchResult {
        stretch,
        stress_fe_pa: s_fe,
        stress_analytic_pa: s_exact,
        free_stretch_fe: free_fe,
        free_stretch_analytic: free,
    })
}

/// Bulk modulus used for the incompressible Land problems, as a multiple
/// of the Guccione C.
pub const LAND_BULK_RATIO: f64 = 1000.0;

fn guccione(c: f64, bf: f64, bt: f64, bfs: f64, k_ratio: f64) -> MaterialSpec {
    MaterialSpec::Guccione {
        c_pa: c,
        b_f: bf,
        b_t: bt,
        b_fs: bfs,
        bulk_modulus_pa: k_ratio * c,
        density_kg_m3: 1000.0,
    }
}

/// Land 2015 problem 1: deformed z [m] of the point (10, 0.5, 1) mm of the
/// beam, on a mesh of `divisions` elements (ny, nz even).
pub fn land_p1(
    divisions: [usize; 3],
    k_ratio: f64,
    al: Option<AugmentedLagrangian>,
) -> Result<(f64, crate::results::SolveStats), FeError> {
    let mesh = BoxSpec::new([10e-3, 1e-3, 1e-3], divisions).build()?;
    let model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: guccione(2000.0, 8.0, 2.0, 4.0, k_ratio),
        }],
        vec![Load::Pressure {
            surface: "z_min".into(),
            pressure_pa: 4.0,
        }],
        vec![Constraint::fixed("x_min")],
    )?;
    let sol = solve_static(
        &model,
        &StaticSettings {
            initial_increment: 0.1,
            augmented_lagrangian: al,
            ..Default::default()
        },
    )?;
    let tip = model
        .mesh
        .nodes
        .iter()
        .position(|p| {
            (p[0] - 10e-3).abs() < 1e-12
                && (p[1] - 0.5e-3).abs() < 1e-12
                && (p[2] - 1e-3).abs() < 1e-12
        })
        .ok_or(FeError::InvalidParameter {
            name: "divisions",
            value: divisions[1] as f64,
            allowed: "even in y and z so that (10, 0.5, 1) mm is a node",
        })?;
    Ok((sol.position[tip][2], sol.stats))
}

/// Land 2015 problems 2 (`active = false`) and 3: deformed apex z [m] at
/// the endocardium and epicardium, on an LV mesh with the given divisions
/// (circumferential, longitudinal, transmural).
pub fn land_lv(
    active: bool,
    divisions: [usize; 3],
    k_ratio: f64,
    al: Option<AugmentedLagrangian>,
) -> Result<(f64, f64, crate::results::SolveStats), FeError> {
    let mesh = EllipsoidSpec::land2015(divisions[0], divisions[1], divisions[2]).build()?;
    let (mat, p, ta) = if active {
        (guccione(2000.0, 8.0, 2.0, 4.0, k_ratio), 15e3, 60e3)
    } else {
        (guccione(10e3, 1.0, 1.0, 1.0, k_ratio), 10e3, 0.0)
    };
    let mut loads = vec![Load::Pressure {
        surface: "endo".into(),
        pressure_pa: p,
    }];
    if active {
        loads.push(Load::ActiveTension {
            element_set: "all".into(),
            tension_pa: ta,
        });
    }
    let model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: mat,
        }],
        loads,
        vec![Constraint::fixed("base")],
    )?;
    let sol = solve_static(
        &model,
        &StaticSettings {
            initial_increment: 0.1,
            augmented_lagrangian: al,
            ..Default::default()
        },
    )?;
    let e = model.mesh.node_sets["apex_endo"][0];
    let o = model.mesh.node_sets["apex_epi"][0];
    Ok((sol.position[e][2], sol.position[o][2], sol.stats))
}

/// Thick-sphere inflation result.
#[derive(Debug, Clone, Copy)]
pub struct SphereResult {
    pub pressure_pa: f64,
    /// FE inner radius [m] (mean over the equator ring and the pole).
    pub inner_radius_fe_m: f64,
    pub inner_radius_analytic_m: f64,
    /// Analytic pressure at the FE inner radius [Pa].
    pub pressure_analytic_at_fe_radius_pa: f64,
    pub elements: usize,
}

/// Incompressible neo-Hookean thick sphere: internal pressure as a function
/// of the inner stretch $\lambda_a = a/A$,
/// $p = \int_A^B 2\mu\,(\lambda^2 - \lambda^{-4})\,\frac{R^2}{r^3}\,dR$ with
/// $r^3 = R^3 + a^3 - A^3$, $\lambda = r/R$ (64-point Gauss-Legendre on [A, B]).
pub fn sphere_pressure(mu: f64, a0: f64, b0: f64, a: f64) -> f64 {
    let (x, w) = gauss_legendre_64();
    let mut p = 0.0;
    for k in 0..64 {
        let r0 = 0.5 * (a0 + b0) + 0.5 * (b0 - a0) * x[k];
        let r = (r0.powi(3) + a.powi(3) - a0.powi(3)).cbrt();
        let l = r / r0;
        p += 0.5 * (b0 - a0) * w[k] * 2.0 * mu * (l * l - l.powi(-4)) * r0 * r0 / r.powi(3);
    }
    p
}

fn gauss_legendre_64() -> ([f64; 64], [f64; 64]) {
    let n = 64;
    let mut x = [0.0; 64];
    let mut w = [0.0; 64];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                let dp2 = {
                    let (mut p0, mut p1) = (1.0, z);
                    for k in 2..=n {
                        let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                        p0 = p1;
                        p1 = p2;
                    }
                    n as f64 * (z * p1 - p0) / (z * z - 1.0)
                };
                x[i] = z;
                w[i] = 2.0 / ((1.0 - z * z) * dp2 * dp2);
                break;
            }
        }
    }
    (x, w)
}

/// Inflation of a thick neo-Hookean hemisphere (A = 10 mm, B = 15 mm,
/// symmetry plane z = 0) to inner stretch about `target_stretch`, with
/// K/mu = `k_ratio` (the analytic solution is incompressible).
pub fn sphere_inflation(
    divisions: [usize; 3],
    target_stretch: f64,
    k_ratio: f64,
) -> Result<SphereResult, FeError> {
    let (a0, b0) = (10e-3, 15e-3);
    let mut mesh = EllipsoidSpec {
        endo_short_radius_m: a0,
        endo_long_radius_m: a0,
        epi_short_radius_m: b0,
        epi_long_radius_m: b0,
        base_z_m: 0.0,
        circumferential_divisions: divisions[0],
        longitudinal_divisions: divisions[1],
        transmural_divisions: divisions[2],
        helix_endo_rad: 0.0,
        helix_epi_rad: 0.0,
        apex: crate::mesh::ApexCap::Pole,
    }
    .build()?;
    let mu = 2.0 * 11_333.3;
    let p = sphere_pressure(mu, a0, b0, target_stretch * a0);
    // base nodes on the +x axis (v = 0): pin y to remove the rotation about z
    let pin: Vec<usize> = mesh.node_sets["base"]
        .iter()
        .copied()
        .filter(|&n| mesh.nodes[n][1].abs() < 1e-15 && mesh.nodes[n][0] > 0.0)
        .collect();
    mesh.node_sets.insert("pin".into(), pin);
    let mut axis = mesh.node_sets["apex_endo"].clone();
    axis.extend_from_slice(&mesh.node_sets["apex_epi"]);
    mesh.node_sets.insert("axis".into(), axis);
    let spec = MaterialSpec::NeoHookeanAbaqus {
        c10_pa: 11_333.3,
        d1_per_pa: 2.0 / (k_ratio * mu),
        density_kg_m3: 1070.0,
    };
    let model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: spec,
        }],
        vec![Load::Pressure {
            surface: "endo".into(),
            pressure_pa: p,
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
    )?;
    let sol = solve_static(
        &model,
        &StaticSettings {
            initial_increment: 0.1,
            ..Default::default()
        },
    )?;
    let ring: Vec<usize> = model.mesh.node_sets["base"]
        .iter()
        .copied()
        .filter(|n| model.mesh.node_sets["endo"].contains(n))
        .collect();
    let mut r = 0.0;
    for &n in &ring {
        let q = sol.position[n];
        r += (q[0] * q[0] + q[1] * q[1]).sqrt();
    }
    let r_ring = r / ring.len() as f64;
    let pole = -sol.position[model.mesh.node_sets["apex_endo"][0]][2];
    let r_fe = 0.5 * (r_ring + pole);
    let a_exact = bisect(
        |a| sphere_pressure(mu, a0, b0, a) - p,
        a0,
        2.0 * a0 * target_stretch,
    );
    Ok(SphereResult {
        pressure_pa: p,
        inner_radius_fe_m: r_fe,
        inner_radius_analytic_m: a_exact,
        pressure_analytic_at_fe_radius_pa: sphere_pressure(mu, a0, b0, r_fe),
        elements: model.mesh.elements.len(),
    })
}

/// Explicit-versus-implicit comparison result.
#[derive(Debug, Clone, Copy)]
pub struct ExplicitImplicitResult {
    /// Tip deflection (z displacement) of the static solution [m].
    pub tip_static_m: f64,
    /// Same, explicit dynamics at the end of the slow ramp and hold [m].
    pub tip_explicit_m: f64,
    /// Kinetic / internal energy at the end.
    pub kinetic_over_internal: f64,
    /// |E_kin + E_int + E_damp - W_ext| / W_ext at the end.
    pub energy_balance_error: f64,
    /// Max over the run of kinetic / internal energy during the ramp's second half.
    pub max_kinetic_over_internal: f64,
    pub steps: usize,
    pub time_step_s: f64,
}

/// Ecoflex cantilever (20 x 4 x 4 mm, 8x2x2 elements, clamped at x = 0)
/// under a dead body force of 1e4 N/m^3 along -z (about gravity): the static
/// tip deflection against explicit dynamics with the load ramped smoothly,
/// $\lambda = \tfrac12(1-\cos(\pi t/T))$, over T = `ramp_s` (several first-mode
/// periods, about 0.08 s), then held for `hold_s`, with mass damping 20 1/s.
pub fn explicit_vs_implicit(ramp_s: f64, hold_s: f64) -> Result<ExplicitImplicitResult, FeError> {
    use crate::solver::explicit::{ExplicitDynamics, ExplicitSettings};
    let mesh = BoxSpec::new([20e-3, 4e-3, 4e-3], [8, 2, 2]).build()?;
    let model = Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![Load::BodyForce {
            element_set: "all".into(),
            force_per_volume_n_m3: [0.0, 0.0, -1e4],
        }],
        vec![Constraint::fixed("x_min")],
    )?;
    let tip = model
        .mesh
        .nodes
        .iter()
        .position(|p| {
            (p[0] - 20e-3).abs() < 1e-12
                && (p[1] - 2e-3).abs() < 1e-12
                && (p[2] - 2e-3).abs() < 1e-12
        })
        .expect("tip node exists on this mesh");
    let st = solve_static(&model, &StaticSettings::default())?;
    let settings = ExplicitSettings {
        mass_damping_per_s: 20.0,
        ..Default::default()
    };
    let mut dyn_ = ExplicitDynamics::new(model, settings)?;
    let dt = dyn_.dt_s;
    let total = ramp_s + hold_s;
    let chunk: f64 = 1e-3;
    let mut t = 0.0;
    let mut max_ratio = 0.0f64;
    while t < total - 1e-12 {
        let lam = if t >= ramp_s {
            1.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * t / ramp_s).cos())
        };
        dyn_.set_load_factor(lam);
        dyn_.advance(chunk.min(total - t), &[])?;
        t = dyn_.time_s;
        if t > 0.5 * ramp_s && dyn_.energy.internal_j > 0.0 {
            max_ratio = max_ratio.max(dyn_.energy.kinetic_j / dyn_.energy.internal_j);
        }
    }
    let e = dyn_.energy;
    Ok(ExplicitImplicitResult {
        tip_static_m: st.displacement[tip][2],
        tip_explicit_m: dyn_.positions()[tip][2] - dyn_.model.mesh.nodes[tip][2],
        kinetic_over_internal: e.kinetic_j / e.internal_j,
        energy_balance_error: e.balance_error_j().abs() / e.external_work_j.abs(),
        max_kinetic_over_internal: max_ratio,
        steps: dyn_.steps,
        time_step_s: dt,
    })
}

/// The seeds' idealized LV (Park et al.): epicardium 42 mm radius, 71 mm base
/// to apex (base plane z = 0), wall 13.4 mm, Ecoflex matrix, base fixed,
/// endocardial pressure `pressure_pa`. `divisions` = (circumferential,
/// longitudinal, transmural); (120, 104, 8) gives 99,840 elements.
pub fn seed_lv_model(divisions: [usize; 3], pressure_pa: f64) -> Result<Model, FeError> {
    let w = 13.4e-3;
    let mesh = EllipsoidSpec {
        endo_short_radius_m: 42e-3 - w,
        endo_long_radius_m: 71e-3 - w,
        epi_short_radius_m: 42e-3,
        epi_long_radius_m: 71e-3,
        base_z_m: 0.0,
        circumferential_divisions: divisions[0],
        longitudinal_divisions: divisions[1],
        transmural_divisions: divisions[2],
        helix_endo_rad: 60f64.to_radians(),
        helix_epi_rad: -60f64.to_radians(),
        apex: crate::mesh::ApexCap::Pole,
    }
    .build()?;
    Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![Load::Pressure {
            surface: "endo".into(),
            pressure_pa,
        }],
        vec![Constraint::fixed("base")],
    )
}

/// Result of the dog-bone pull.
#[derive(Debug, Clone, Copy)]
pub struct DogboneResult {
    pub elements: usize,
    /// Stretch of the middle half of the gauge section (FE).
    pub gauge_stretch: f64,
    /// Grip force from the FE reaction [N].
    pub force_fe_n: f64,
    /// $P_1(\lambda)\,W_g\,t$ with the analytic uniaxial nominal stress at the
    /// FE gauge stretch [N].
    pub force_analytic_n: f64,
    /// FE nominal stress $F/(W_g t)$ and the analytic one [Pa].
    pub nominal_stress_fe_pa: f64,
    pub nominal_stress_analytic_pa: f64,
}

/// Analytic uniaxial nominal stress [Pa] of the compressible Abaqus
/// neo-Hookean law at stretch `l`: the lateral stretch $l_t$ solves
/// $\sigma_2(l, l_t, l_t) = 0$, and $P_1 = l_t^2\,\sigma_1$.
pub fn neo_hookean_uniaxial_nominal(c10: f64, d1: f64, l: f64) -> f64 {
    let lt = bisect(
        |m| neo_hookean_principal_cauchy(c10, d1, [l, m, m])[1],
        0.2,
        3.0,
    );
    lt * lt * neo_hookean_principal_cauchy(c10, d1, [l, lt, lt])[0]
}

/// The Ecoflex D412 C-like dog-bone ([`DogboneSpec::d412_c`]) with end
/// x = 0 clamped and end x = L clamped and moved by `end_displacement_m`
/// along x (node sets `x_min`, `x_max`).
pub fn dogbone_pull_model(
    divisions: [usize; 3],
    end_displacement_m: f64,
) -> Result<(DogboneSpec, Model), FeError> {
    let spec = DogboneSpec::d412_c(divisions);
    let model = Model::new(
        spec.build()?,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![],
        vec![
            Constraint::fixed("x_min"),
            Constraint {
                node_set: "x_max".into(),
                components: [true; 3],
                displacement_m: [end_displacement_m, 0.0, 0.0],
            },
        ],
    )?;
    Ok((spec, model))
}

/// Uniaxial pull of an Ecoflex ASTM D412 C-like dog-bone
/// ([`DogboneSpec::d412_c`]): end x = 0 clamped, end x = L clamped and moved
/// by `end_displacement_m` along x. In the gauge section far from the
/// fillets the state is uniaxial stress, so the grip force equals the
/// analytic nominal stress at the measured gauge stretch times the gauge
/// cross-section $W_g t$.
pub fn dogbone_uniaxial(
    divisions: [usize; 3],
    end_displacement_m: f64,
) -> Result<DogboneResult, FeError> {
    let (spec, model) = dogbone_pull_model(divisions, end_displacement_m)?;
    let sol = solve_static(
        &model,
        &StaticSettings {
            initial_increment: 0.25,
            ..tight()
        },
    )?;
    // stretch between the grid lines nearest x_c -+ L_g/4
    let xc = 0.5 * spec.length_m;
    let gauge = model.mesh.node_set("gauge")?;
    let line_near = |x: f64| {
        gauge
            .iter()
            .map(|&n| model.mesh.nodes[n][0])
            .min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs()))
            .expect("gauge nodes")
    };
    let (xa, xb) = (
        line_near(xc - 0.25 * spec.gauge_length_m),
        line_near(xc + 0.25 * spec.gauge_length_m),
    );
    let mean_x = |x0: f64| {
        let on: Vec<usize> = gauge
            .iter()
            .copied()
            .filter(|&n| (model.mesh.nodes[n][0] - x0).abs() < 1e-12)
            .collect();
        on.iter().map(|&n| sol.position[n][0]).sum::<f64>() / on.len() as f64
    };
    let stretch = (mean_x(xb) - mean_x(xa)) / (xb - xa);
    let force = crate::results::reaction_force(&model, &sol.position, "x_max")?[0];
    let area = spec.gauge_width_m * spec.thickness_m;
    let p1 = neo_hookean_uniaxial_nominal(11_333.3, 1.96e-6, stretch);
    Ok(DogboneResult {
        elements: model.mesh.elements.len(),
        gauge_stretch: stretch,
        force_fe_n: force,
        force_analytic_n: p1 * area,
        nominal_stress_fe_pa: force / area,
        nominal_stress_analytic_pa: p1,
    })
}

/// Result of the capped-tube inflation.
#[derive(Debug, Clone, Copy)]
pub struct CappedTubeResult {
    pub elements: usize,
    /// Radial displacement at mid-length on the inner and outer surface,
    /// FE (mean over the ring) and Lame [m].
    pub inner_fe_m: f64,
    pub inner_lame_m: f64,
    pub outer_fe_m: f64,
    pub outer_lame_m: f64,
    /// Axial strain of the middle half of the cylinder, FE and Lame.
    pub axial_strain_fe: f64,
    pub axial_strain_lame: f64,
}

/// Thick-walled cylinder with closed ends (Lame): radial displacement at
/// radius r and axial strain, for internal pressure p, radii a < b and
/// Young's modulus E, Poisson ratio nu. With
/// $A = p a^2/(b^2-a^2)$ and $B = p a^2 b^2/(b^2-a^2)$: $\sigma_z = A$,
/// $\sigma_{r,\theta} = A \mp B/r^2$, $u = r[\sigma_\theta - \nu(\sigma_r+\sigma_z)]/E$,
/// $\varepsilon_z = [\sigma_z - \nu(\sigma_r+\sigma_\theta)]/E = A(1-2\nu)/E$.
pub fn lame_closed_cylinder(p: f64, a: f64, b: f64, e: f64, nu: f64, r: f64) -> (f64, f64) {
    let d = b * b - a * a;
    let (aa, bb) = (p * a * a / d, p * a * a * b * b / d);
    let (sr, st, sz) = (aa - bb / (r * r), aa + bb / (r * r), aa);
    (r * (st - nu * (sr + sz)) / e, (sz - nu * (sr + st)) / e)
}

/// A closed Ecoflex vessel (tube with end caps, [`TubeSpec`] with
/// [`TubeCaps`]): inner radius 10 mm, wall 3 mm, cavity length 60 mm, caps
/// 3 mm thick, internal follower pressure `pressure_pa` (small: the linear
/// Lame solution is the reference). The pressure on the closed cavity is
/// self-equilibrated; the supports only remove rigid motions: the axis
/// nodes of the bottom cap fixed, those of the top cap held in x and y, the
/// seam (angle 0) held in y, all zero in the exact axisymmetric solution.
/// Mesh: `divisions` = (circumferential, axial, radial); 4 cells from the
/// axis to the wall per cap.
pub fn capped_tube_inflation(
    divisions: [usize; 3],
    pressure_pa: f64,
) -> Result<CappedTubeResult, FeError> {
    let (ri, ro, l) = (10e-3, 13e-3, 60e-3);
    let spec = TubeSpec {
        inner_radius_m: ri,
        outer_radius_m: ro,
        length_m: l,
        circumferential_divisions: divisions[0],
        axial_divisions: divisions[1],
        radial_divisions: divisions[2],
        caps: Some(TubeCaps {
            thickness_m: ro - ri,
            radial_divisions: 4,
        }),
    };
    let model = Model::new(
        spec.build()?,
        vec![Part {
            element_set: "all".into(),
            material: ECOFLEX,
        }],
        vec![Load::Pressure {
            surface: "inner".into(),
            pressure_pa,
        }],
        capped_tube_supports(),
    )?;
    let sol = solve_static(&model, &tight())?;
    let nodes = &model.mesh.nodes;
    // mean radial displacement of the ring nearest z = l/2 on a surface
    let ring = |set: &str, z0: f64| -> Result<f64, FeError> {
        let on: Vec<usize> = model
            .mesh
            .node_set(set)?
            .iter()
            .copied()
            .filter(|&n| (nodes[n][2] - z0).abs() < 1e-9)
            .collect();
        Ok(on
            .iter()
            .map(|&n| {
                let (x, u) = (nodes[n], sol.displacement[n]);
                (x[0] * u[0] + x[1] * u[1]) / (x[0] * x[0] + x[1] * x[1]).sqrt()
            })
            .sum::<f64>()
            / on.len().max(1) as f64)
    };
    let mid = nearest_ring_z(&model.mesh.nodes, model.mesh.node_set("inner")?, 0.5 * l);
    let (za, zb) = (
        nearest_ring_z(nodes, model.mesh.node_set("inner")?, 0.25 * l),
        nearest_ring_z(nodes, model.mesh.node_set("inner")?, 0.75 * l),
    );
    let mean_uz = |z0: f64| -> Result<f64, FeError> {
        let on: Vec<usize> = model
            .mesh
            .node_set("outer")?
            .iter()
            .copied()
            .filter(|&n| (nodes[n][2] - z0).abs() < 1e-9)
            .collect();
        Ok(on.iter().map(|&n| sol.displacement[n][2]).sum::<f64>() / on.len().max(1) as f64)
    };
    let axial = (mean_uz(zb)? - mean_uz(za)?) / (zb - za);
    let mat = ECOFLEX.validate()?;
    let (mu, k) = (mat.shear_modulus(), mat.bulk_modulus);
    let e = 9.0 * k * mu / (3.0 * k + mu);
    let nu = (3.0 * k - 2.0 * mu) / (2.0 * (3.0 * k + mu));
    let (ui, ez) = lame_closed_cylinder(pressure_pa, ri, ro, e, nu, ri);
    let (uo, _) = lame_closed_cylinder(pressure_pa, ri, ro, e, nu, ro);
    Ok(CappedTubeResult {
        elements: model.mesh.elements.len(),
        inner_fe_m: ring("inner", mid)?,
        inner_lame_m: ui,
        outer_fe_m: ring("outer", mid)?,
        outer_lame_m: uo,
        axial_strain_fe: axial,
        axial_strain_lame: ez,
    })
}

/// Supports of a closed vessel that remove the rigid motions only (see
/// [`capped_tube_inflation`]).
pub fn capped_tube_supports() -> Vec<Constraint> {
    vec![
        Constraint {
            node_set: "seam".into(),
            components: [false, true, false],
            displacement_m: [0.0; 3],
        },
        Constraint {
            node_set: "axis_top".into(),
            components: [true, true, false],
            displacement_m: [0.0; 3],
        },
        Constraint::fixed("axis_bottom"),
    ]
}

/// z of the node of `set` nearest to height `z` (a grid ring).
fn nearest_ring_z(nodes: &[[f64; 3]], set: &[usize], z: f64) -> f64 {
    set.iter()
        .map(|&n| nodes[n][2])
        .min_by(|a, b| (a - z).abs().total_cmp(&(b - z).abs()))
        .unwrap_or(z)
}

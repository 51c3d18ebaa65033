//! Solution data as plain vectors (SI units), ready for the HDF5 writer.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, SymmetricEigen};

use crate::assembly::global::{self, Pattern};
use crate::assembly::local::{self, ElementInput, PointState};
use crate::element::hex8::NQP;
use crate::error::FeError;
use crate::model::Model;

/// Counters and timings of a static solve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolveStats {
    pub load_steps: usize,
    pub cutbacks: usize,
    /// Linear solves (Newton iterations) over all increments.
    pub newton_iterations: usize,
    /// Tangent assemblies.
    pub assemblies: usize,
    /// Wall time in assembly (tangent and line-search residuals) [s].
    pub assembly_seconds: f64,
    /// Wall time in sparse factorization and triangular solves [s].
    pub factorization_seconds: f64,
    pub total_seconds: f64,
    /// Augmented-Lagrangian multiplier updates done.
    pub augmented_updates: usize,
    /// Final max over elements of |Jbar - 1|.
    pub max_volume_change: f64,
    /// Numeric factorizations by kind (a failed Cholesky falls back to LU).
    pub cholesky_factorizations: usize,
    pub lu_factorizations: usize,
    /// Symmetric indefinite (Bunch-Kaufman LBL^T) factorizations, used
    /// where Cholesky found the tangent not positive definite.
    pub indefinite_factorizations: usize,
    /// Wall time of the fill-reducing ordering and symbolic factorization,
    /// done once per solver [s] (included in `factorization_seconds`).
    pub symbolic_seconds: f64,
    /// Stored entries of the Cholesky factor L (0 if only LU was used).
    pub factor_entries: usize,
    /// Floating-point operations of one numeric Cholesky factorization.
    pub factor_flops: f64,
    /// Newton solves done by conjugate gradients with an earlier factor, and
    /// their iterations (see [`crate::solver::linear::FactorReuse`]).
    pub reused_factor_solves: usize,
    pub cg_iterations: usize,
    /// Wall time of numeric factorizations (with their direct solves) and
    /// of CG solves [s]; with `symbolic_seconds` they make `factorization_seconds`.
    pub numeric_factor_seconds: f64,
    pub cg_seconds: f64,
    /// Unknowns (3 per node, constrained included) and stored matrix entries.
    pub dofs: usize,
    pub matrix_entries: usize,
    /// Strain energy at the final state [J].
    pub strain_energy: f64,
    /// Residual norms [N] of the Newton iterations of the last converged increment.
    pub last_increment_residuals: Vec<f64>,
    /// (load factor, Newton iterations) per converged increment.
    pub history: Vec<(f64, usize)>,
    /// (load factor, blocked cavity pressure [Pa]) per converged increment
    /// of the load ramp (a quasi-static explicit run: per history sample of
    /// the ramp and the hold); empty without a blocked cavity
    /// ([`crate::Model::set_blocked_cavity`]). Its maximum above the final
    /// value marks a wall that gave way on the way (a limit point).
    pub cavity_pressure_history_pa: Vec<(f64, f64)>,
    /// Load factor where plain Newton stopped and viscous stabilization
    /// took over (see [`crate::solver::statics::Stabilization`]); `None` if
    /// it was not needed.
    pub stabilized_from: Option<f64>,
    /// Final damping coefficient c [Pa] (0 if not stabilized).
    pub stabilization_coefficient: f64,
    /// Energy dissipated by the damping [J]; compare with `strain_energy`.
    pub stabilization_dissipation: f64,
    /// Pseudo-time steps at full load before plain Newton converged.
    pub relaxation_steps: usize,
    /// Self-contact ([`crate::contact`]): pattern rebuilds for new candidate
    /// pairs.
    pub contact_pattern_rebuilds: usize,
    /// Newton solves repeated because the converged state had pairs in
    /// contact that were not candidates.
    pub contact_rounds: usize,
    /// Nodes in contact (one pair each) and the largest overlap
    /// $\delta_p - g$ [m] at the last tangent assembly.
    pub contact_active_pairs: usize,
    pub contact_max_overlap_m: f64,
}

/// Nodal and element results.
#[derive(Debug, Clone, Default)]
pub struct Solution {
    /// Nodal displacement [m].
    pub displacement: Vec<[f64; 3]>,
    /// Current nodal positions [m].
    pub position: Vec<[f64; 3]>,
    /// Nodal velocity [m/s] (zero for a static solution).
    pub velocity: Vec<[f64; 3]>,
    /// Element-average Cauchy stress [Pa], Voigt order xx, yy, zz, xy, yz, xz.
    pub cauchy_stress: Vec<[f64; 6]>,
    /// Element-average von Mises stress of the Cauchy stress [Pa].
    pub von_mises: Vec<f64>,
    /// Element-average principal stretches, descending.
    pub principal_stretches: Vec<[f64; 3]>,
    /// Mean dilatation $\bar J_e$ per element.
    pub mean_dilatation: Vec<f64>,
    pub element_sets: BTreeMap<String, Vec<usize>>,
    pub node_sets: BTreeMap<String, Vec<usize>>,
    pub stats: SolveStats,
}

/// von Mises equivalent of a Cauchy stress (Voigt).
pub fn von_mises(s: &[f64; 6]) -> f64 {
    let d = (s[0] - s[1]).powi(2) + (s[1] - s[2]).powi(2) + (s[2] - s[0]).powi(2);
    (0.5 * d + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5])).sqrt()
}

/// Element results at positions `x` and load factor `lambda` (which scales
/// active tension and active strain, as in the solvers). Elements that are inverted at `x`
/// get NaN-free zero stress and zero stretches (the solvers never return
/// such a state).
pub fn postprocess(model: &Model, x: &[[f64; 3]], lambda: f64) -> Solution {
    let mesh = &model.mesh;
    let ne = mesh.elements.len();
    let mut sol = Solution {
        displacement: x
            .iter()
            .zip(&mesh.nodes)
            .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
            .collect(),
        position: x.to_vec(),
        velocity: vec![[0.0; 3]; x.len()],
        cauchy_stress: vec![[0.0; 6]; ne],
        von_mises: vec![0.0; ne],
        principal_stretches: vec![[0.0; 3]; ne],
        mean_dilatation: vec![0.0; ne],
        element_sets: mesh.element_sets.clone(),
        node_sets: mesh.node_sets.clone(),
        stats: SolveStats::default(),
    };
    for e in 0..ne {
        let x0 = mesh.element_coords(e, &mesh.nodes);
        let xc = mesh.element_coords(e, x);
        let active = model.active_at(e, lambda);
        let inp = ElementInput {
            reference: &x0,
            current: &xc,
            frames: &mesh.frames[e],
            material: model.material_of(e),
            active_tension: lambda * model.active_tension[e],
            active: active.as_ref(),
            pressure_multiplier: 0.0,
            velocity: None,
            active_strain: None,
            reference_points: None,
        };
        let fa_scaled: [[[f64; 3]; 3]; NQP];
        let inp = if let Some(all) = &model.active_strain {
            fa_scaled = std::array::from_fn(|q| {
                std::array::from_fn(|i| {
                    std::array::from_fn(|j| {
                        let id = if i == j { 1.0 } else { 0.0 };
                        id + lambda * (all[e][q][i][j] - id)
                    })
                })
            });
            ElementInput {
                active_strain: Some(&fa_scaled),
                ..inp
            }
        } else {
            inp
        };
        let mut f = [0.0; 24];
        let mut k = [[0.0; 24]; 24];
        let mut pts = [PointState::default(); NQP];
        let out = local::evaluate::<false>(&inp, &mut f, &mut k, Some(&mut pts));
        if out.min_j.is_nan() || out.min_j <= 0.0 {
            continue;
        }
        let mut sig = [0.0; 6];
        let mut lam = [0.0; 3];
        for p in &pts {
            for i in 0..6 {
                sig[i] += p.cauchy[i] / NQP as f64;
            }
            let fm = Matrix3::from_fn(|i, j| p.f[i][j]);
            let c = fm.transpose() * fm;
            let mut ev: Vec<f64> = SymmetricEigen::new(c)
                .eigenvalues
                .iter()
                .map(|v| v.max(0.0).sqrt())
                .collect();
            ev.sort_by(|a, b| b.total_cmp(a));
            for i in 0..3 {
                lam[i] += ev[i] / NQP as f64;
            }
        }
        sol.cauchy_stress[e] = sig;
        sol.von_mises[e] = von_mises(&sig);
        sol.principal_stretches[e] = lam;
        sol.mean_dilatation[e] = out.mean_dilatation;
    }
    sol
}

/// Reaction force [N]: the resultant the constraints apply to the solid at
/// the nodes of `node_set`, at positions `x` and the full load,
/// $\mathbf F = \sum_{a\in set} (\mathbf f^{int}_a - \mathbf f^{ext}_a)$ (zero at free nodes in
/// equilibrium). For a specimen pulled by a prescribed end displacement it
/// is the machine force, positive along the pull.
pub fn reaction_force(model: &Model, x: &[[f64; 3]], node_set: &str) -> Result<[f64; 3], FeError> {
    let nodes = model.mesh.node_set(node_set)?;
    let mut free = model.clone();
    free.prescribed.clear();
    let pat = Pattern::new(&free);
    let mut residual = vec![0.0; pat.n];
    global::assemble::<false>(&free, &pat, x, 1.0, &mut [], &mut residual).map_err(|cause| {
        FeError::StaticSolveFailed {
            load_step: 0,
            load_factor: 1.0,
            increment: 0.0,
            cause,
        }
    })?;
    let mut f = [0.0; 3];
    for &n in nodes {
        for i in 0..3 {
            f[i] += residual[3 * n + i];
        }
    }
    Ok(f)
}

//! Large-deformation finite elements for soft, nearly incompressible solids
//! with embedded actuators. Knows nothing of fluids: the coupling passes
//! surface tractions in and reads surface positions and velocities out.
//!
//! Everything is SI (m, kg, s, Pa, N) and plain data.
//!
//! # Building a model
//!
//! 1. A mesh from a generator: [`BoxSpec`] (box, beam, optional interior
//!    distortion), [`EllipsoidSpec`] (idealized LV: truncated ellipsoidal shell
//!    with per-Gauss-point circumferential / longitudinal / transmural frame
//!    and helix fibres), [`TubeSpec`] (thick cylinder). Each names its node
//!    sets, surface sets (outward facets) and element sets; see the generator's
//!    docs. Custom meshes: fill a [`Mesh`] and call [`Mesh::check`].
//! 2. Materials as [`MaterialSpec`] (Abaqus neo-Hookean C10/D1, neo-Hookean
//!    from E and nu, Guccione), assigned to element sets by [`Part`]s.
//!    [`MaterialSpec::validate`] returns [`FeError::InvalidParameter`] naming
//!    the parameter, its value and the allowed range.
//! 3. [`Load`]s (follower pressure on a surface, dead body force, springs to
//!    ground, active fibre tension) and [`Constraint`]s (fixed or prescribed
//!    displacement components of a node set; [`Model::prescribe_nodes`] for
//!    per-node values). All scale with the load factor.
//! 4. [`Model::new`] validates everything and resolves the set names.
//!
//! # Solving
//!
//! - Quasi-static: [`solve_static`]`(&model, &settings)`, or a reusable
//!   [`StaticSolver`] (pattern, coloring and symbolic factorization built once;
//!   change materials with [`Model::set_part_material`] and solve again: the
//!   parameter-fitting use). Newton-Raphson with the consistent tangent
//!   (including the follower-pressure load stiffness), energy line search,
//!   adaptive load stepping with cut-back, faer sparse Cholesky (symmetric
//!   tangents) or LU, optional augmented-Lagrangian incompressibility
//!   ([`AugmentedLagrangian`]), viscous stabilization past a buckle or crease
//!   ([`Stabilization`]), and the frictionless penalty self-contact of a
//!   surface ([`Model::set_self_contact`], [`contact`]: the endocardium meeting
//!   itself in the folds of a collapsing cavity; [`penetration`] checks the
//!   result).
//! - Explicit dynamics: [`solver::explicit::ExplicitDynamics`], central
//!   differences with lumped mass, stable step from element size and
//!   dilatational wave speed, mass scaling, bulk viscosity, mass damping,
//!   energy history. Its `advance(interval, tractions)` is the FSI entry
//!   point: tractions [Pa] on the coupling surface nodes in, borrowed surface
//!   positions and velocities out, no allocation.
//!
//! # Results
//!
//! [`Solution`]: nodal displacement, position and velocity; per element the
//! Cauchy stress (Voigt xx, yy, zz, xy, yz, xz), von Mises stress, principal
//! stretches and mean dilatation; the mesh's node and element sets; solver
//! statistics ([`SolveStats`]: load steps, cut-backs, Newton iterations,
//! assembly and factorization times).
//!
//! # Element
//!
//! The 8-node hexahedron with the Q1/P0 mean-dilatation volumetric term:
//! free of volumetric locking at any K/mu, exact for homogeneous
//! deformations, symmetric exact tangent. Why this one is in
//! [`element::hex8`].
//!
//! # Faults
//!
//! Failures are [`FeError`] values, never panics or NaN results: an inverted
//! element or a diverged Newton iteration ends in
//! [`FeError::StaticSolveFailed`] after the cut-backs, naming the load step,
//! the load factor and the [`StepFailure`] (with the element id and its
//! centroid for an inversion).
//!
//! # Example
//!
//! ```
//! use fe::*;
//! let mesh = BoxSpec::new([10e-3, 2e-3, 2e-3], [10, 2, 2]).build()?;
//! let matrix = MaterialSpec::NeoHookeanAbaqus { c10_pa: 11_333.3, d1_per_pa: 1.96e-6, density_kg_m3: 1070.0 };
//! let model = Model::new(
//!     mesh,
//!     vec![Part { element_set: "all".into(), material: matrix }],
//!     vec![Load::Pressure { surface: "z_max".into(), pressure_pa: 50.0 }],
//!     vec![Constraint::fixed("x_min")],
//! )?;
//! let sol = solve_static(&model, &StaticSettings::default())?;
//! let tip = model.mesh.node_sets["x_max"][0];
//! assert!(sol.displacement[tip][2] < 0.0);
//! # Ok::<(), FeError>(())
//! ```

// Index loops mirror the index notation of the formulas in the docs.
#![allow(clippy::needless_range_loop)]

pub mod actuator;
pub mod assembly;
pub mod cavity;
pub mod contact;
pub mod convergence;
pub mod element;
pub mod error;
pub mod markers;
pub mod material;
pub mod mesh;
pub mod model;
pub mod myocardium;
pub mod penetration;
pub mod quasi_static;
pub mod restraint;
pub mod results;
pub mod solver;
pub mod verification;

pub use error::{FeError, StepFailure};
pub use material::{Material, MaterialSpec};
pub use mesh::{BoxSpec, DogboneSpec, EllipsoidSpec, Mesh, TubeCaps, TubeSpec};
pub use model::{Constraint, Load, Model, Part};
pub use results::{Solution, SolveStats};
pub use solver::linear::LinearSolverKind;
pub use solver::ordering::FillOrdering;
pub use solver::statics::{
    AugmentedLagrangian, Stabilization, StaticSettings, StaticSolver, solve_static,
};

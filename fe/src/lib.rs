//! Large-deformation finite elements for soft, nearly incompressible solids
//! with embedded actuators. Knows nothing of fluids: the coupling passes
//! surface tractions in and reads surface positions and velocities out.

pub mod actuator;
pub mod assembly;
pub mod cavity;
pub mod element;
pub mod error;
pub mod markers;
pub mod material;
pub mod mesh;
pub mod model;
pub mod myocardium;
pub mod results;
pub mod solver;

pub use error::{FeError, StepFailure};
pub use material::{Material, MaterialSpec};
pub use mesh::{BoxSpec, EllipsoidSpec, Mesh, TubeSpec};
pub use model::{Constraint, Load, Model, Part};
pub use results::{Solution, SolveStats};
pub use solver::linear::LinearSolverKind;
pub use solver::statics::{AugmentedLagrangian, StaticSettings, StaticSolver, solve_static};
pub mod verification;

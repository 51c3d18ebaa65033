//! The case-file schema: what a TOML case may contain.
//!
//! Convention: **every physical quantity carries its unit in its key name**
//! (`wall_thickness_mm`, `c10_mpa`, `viscosity_pa_s`, `helix_angle_deg`,
//! `end_time_s`). Values are plain numbers; a string such as `"13.4 mm"` is
//! refused with a message saying so. Dimensionless keys have no suffix
//! (`poisson_ratio`, `wale_cw`). Values are converted to SI once, by the
//! accessors in `resolve`, never in the solvers.
//!
//! Every section is optional at the parser level (later issues add
//! sections and keys with defaults, so older files stay valid); which
//! sections are *required* depends on `case.physics` and is checked in
//! validation. Unknown keys are always refused.

use serde::{Deserialize, Serialize};

/// The whole case file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    pub case: CaseMeta,
    pub geometry: Option<Geometry>,
    pub mesh: Option<Mesh>,
    #[serde(default)]
    pub materials: Vec<Material>,
    #[serde(default)]
    pub actuators: Vec<Actuator>,
    pub restraint: Option<Restraint>,
    pub support: Option<Support>,
    pub loads: Option<Loads>,
    pub cavity: Option<Cavity>,
    pub solver: Option<StructuralSolver>,
    pub fluid: Option<Fluid>,
    pub coupling: Option<Coupling>,
    pub outlet: Option<Outlet>,
    pub aortic: Option<Aortic>,
    pub particles: Option<Particles>,
    pub time: Option<Time>,
    pub output: Option<Output>,
    pub metrics: Option<Metrics>,
}

/// What the case is and which solvers it runs.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseMeta {
    /// Short identifier, used for the default output folder.
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub physics: Physics,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Physics {
    /// Finite-element structure only (quasi-static or explicit).
    Structure,
    /// Lattice Boltzmann fluid only.
    Fluid,
    /// Two-way coupled fluid-structure interaction.
    Fsi,
}

impl Physics {
    pub fn as_str(self) -> &'static str {
        match self {
            Physics::Structure => "structure",
            Physics::Fluid => "fluid",
            Physics::Fsi => "fsi",
        }
    }
}

/// Solid geometry. `kind` selects which keys apply; keys of other kinds are
/// refused.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub kind: GeometryKind,
    /// Material name of the solid (the passive matrix); one of `materials`.
    pub material: String,
    // idealized_lv (the seeds' ellipsoid): outer radius, base-to-apex, wall.
    pub outer_radius_mm: Option<f64>,
    pub base_to_apex_mm: Option<f64>,
    pub wall_thickness_mm: Option<f64>,
    // truncated_ellipsoid (Land 2015): semi-axes and base plane height.
    pub endo_short_radius_mm: Option<f64>,
    pub endo_long_radius_mm: Option<f64>,
    pub epi_short_radius_mm: Option<f64>,
    pub epi_long_radius_mm: Option<f64>,
    pub base_z_mm: Option<f64>,
    // box, dogbone, tube
    pub length_mm: Option<f64>,
    pub width_mm: Option<f64>,
    pub height_mm: Option<f64>,
    pub gauge_length_mm: Option<f64>,
    pub gauge_width_mm: Option<f64>,
    /// Dog-bone fillet radius, at least (width - gauge_width) / 2.
    pub fillet_radius_mm: Option<f64>,
    /// Tube: close both ends with flat caps as thick as the wall.
    pub capped: Option<bool>,
    /// LV fibre helix angle at the endocardium and the epicardium, linear
    /// through the wall (Land P3: +90 and -90). Default 0 (circumferential).
    pub fiber_helix_endo_deg: Option<f64>,
    pub fiber_helix_epi_deg: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GeometryKind {
    /// Truncated ellipsoidal shell from outer radius, base-to-apex height and
    /// wall thickness (seeds 000 and 001).
    IdealizedLv,
    /// Truncated ellipsoidal shell from endo/epi semi-axes and the base
    /// plane height (Land et al. 2015).
    TruncatedEllipsoid,
    /// Rectangular box or beam (length x width x height).
    Box,
    /// Dog-bone tensile specimen (seed 000's 2D specimens): overall
    /// `length_mm`, grip `width_mm`, thickness `height_mm`, narrow section
    /// `gauge_length_mm` x `gauge_width_mm`, `fillet_radius_mm`.
    Dogbone,
    /// Cylindrical tube, optionally with end caps (seed 002's laminae): the
    /// caps are flat discs as thick as the wall, meshed with about
    /// circumferential / (2 pi) cells (at least 2) from the axis to the wall.
    Tube,
}

/// Mesh resolution. For an LV or a tube: circumferential, longitudinal
/// (axial), transmural (radial) element counts; for a box or dog-bone:
/// along length, width, height.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Mesh {
    pub circumferential: Option<i64>,
    pub longitudinal: Option<i64>,
    pub transmural: Option<i64>,
    pub along_length: Option<i64>,
    pub along_width: Option<i64>,
    pub along_height: Option<i64>,
    /// LV cases with actuators: membership sub-points per direction per
    /// Gauss-point octant (m; m^3 per point), 3 by default.
    pub actuator_subpoints: Option<i64>,
    /// LV cases with actuators: the actuator volume the Gauss points carry,
    /// `"sampled"` (default) or `"nominal"` (see `fe::actuator::ActuatorVolume`).
    #[serde(default)]
    pub actuator_volume: ActuatorVolumeKey,
    /// LV (ellipsoid) geometries: how the mesh closes the apex, `"pole"`
    /// (default: collapsed hexahedra around the axis) or `"square"` (a
    /// square core, no collapsed element; circumferential a multiple of 8).
    #[serde(default)]
    pub apex: ApexKey,
}

/// `mesh.apex`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ApexKey {
    #[default]
    Pole,
    Square,
}

impl ApexKey {
    pub fn cap(self) -> fe::mesh::ApexCap {
        match self {
            ApexKey::Pole => fe::mesh::ApexCap::Pole,
            ApexKey::Square => fe::mesh::ApexCap::Square,
        }
    }
}

/// `mesh.actuator_volume`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorVolumeKey {
    #[default]
    Sampled,
    Nominal,
}

/// A material law with its parameters.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub name: String,
    pub model: MaterialModel,
    pub density_kg_m3: f64,
    // neo_hookean (Abaqus form) and hgo
    pub c10_mpa: Option<f64>,
    pub d1_per_mpa: Option<f64>,
    // linear_elastic (large-strain frame-invariant form)
    pub youngs_modulus_mpa: Option<f64>,
    pub poisson_ratio: Option<f64>,
    // guccione (Land 2015)
    pub c_kpa: Option<f64>,
    pub bf: Option<f64>,
    pub bt: Option<f64>,
    pub bfs: Option<f64>,
    /// Guccione penalty bulk modulus (the law is incompressible); default
    /// 1000 C, which keeps |J - 1| below about 1e-3.
    pub bulk_modulus_kpa: Option<f64>,
    // hgo (fiber-reinforced lamina)
    pub k1_mpa: Option<f64>,
    pub k2: Option<f64>,
    pub fiber_angle_deg: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MaterialModel {
    NeoHookean,
    LinearElastic,
    Guccione,
    Hgo,
}

/// One actuator family: `count` actuators equally spaced around the LV at a
/// transmural layer, each along a helix at `helix_angle_deg` from the basal
/// plane (0 = circumferential).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    pub name: String,
    pub kind: ActuatorKind,
    /// Material name (one of `materials`), usually linear elastic.
    pub material: String,
    pub layer: Layer,
    pub helix_angle_deg: f64,
    #[serde(default = "one")]
    pub count: i64,
    /// Cross-section: diameter (cylindrical) or width x thickness (flat).
    pub diameter_mm: Option<f64>,
    pub width_mm: Option<f64>,
    pub thickness_mm: Option<f64>,
    /// Free active strain at full activation: axial (negative = contraction)
    /// and transverse (positive = expansion; `transverse_2` for the thin
    /// direction of flat actuators).
    pub axial_strain: f64,
    pub transverse_strain: f64,
    pub transverse_strain_2: Option<f64>,
    /// Activation multiplier, 0 = switched off (pathology), 1 = nominal.
    #[serde(default = "one_f")]
    pub activation_scale: f64,
    /// Per-actuator multipliers (length `count`) on top of
    /// `activation_scale`, for switching single actuators off (seed 0's
    /// pathology). Default: all 1.
    #[serde(default)]
    pub scales: Option<Vec<f64>>,
    /// Transmural depth of the centreline as a fraction of the wall (0 endo,
    /// 1 epi). Default by layer: endo 1/6, mid 1/2, epi 5/6.
    #[serde(default)]
    pub depth: Option<f64>,
    /// Longitudinal extent along the meridian, as fractions from the apex (0)
    /// to the base (1): helices run between them, rings are stacked between
    /// them. Defaults 0.3 and 0.95.
    #[serde(default)]
    pub span_apex_fraction: Option<f64>,
    #[serde(default)]
    pub span_base_fraction: Option<f64>,
    /// Azimuth of the first actuator's basal end.
    #[serde(default)]
    pub phase_deg: Option<f64>,
}

fn one() -> i64 {
    1
}
fn one_f() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorKind {
    /// Cylindrical (3D) McKibben.
    Mckibben,
    /// Flattened (2D) McKibben.
    FlatMckibben,
    /// Flat pleated pneumatic artificial muscle.
    Fppam,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Layer {
    Endo,
    Mid,
    Epi,
}

/// Epicardial restraint layer.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Restraint {
    pub kind: RestraintKind,
    pub thickness_mm: f64,
    pub youngs_modulus_mpa: f64,
    #[serde(default = "restraint_nu")]
    pub poisson_ratio: f64,
    /// How the layer acts (default `contact`).
    #[serde(default)]
    pub model: RestraintModelKind,
}

/// `restraint.model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RestraintModelKind {
    /// Frictionless, outward-only contact with an elastic shell fitting the
    /// undeformed epicardium (its membrane's normal stiffness).
    #[default]
    Contact,
    /// A resolved hexahedral layer bonded to the epicardium.
    BondedSolid,
}

fn restraint_nu() -> f64 {
    0.45
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RestraintKind {
    /// Thin TPU sheet (seed 001: 0.3 mm, 18.8 MPa).
    Sheet,
    /// Rigid shell (seed 001: 2 mm, 2.5 GPa).
    Shell,
}

/// How the solid is held.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Support {
    pub kind: SupportKind,
    /// Flexible band: spring stiffness per unit area and the band's extent
    /// measured from the base towards the apex.
    pub stiffness_kpa_per_mm: Option<f64>,
    pub band_start_mm: Option<f64>,
    pub band_end_mm: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SupportKind {
    FixedBase,
    FlexibleBand,
    /// The end at the origin clamped: the x = 0 face of a box (beams, Land
    /// P1) or dog-bone, the z = 0 end of an open tube (their default).
    ClampedEnd,
    /// A closed vessel (capped tube): only the rigid motions are removed,
    /// at the cap centres (axis) and along the seam at angle 0.
    PinnedAxis,
}

/// Structural loads.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Loads {
    /// Follower pressure on the endocardium (LV) or on the bottom face
    /// (beam), reached at the end of the load ramp.
    pub pressure_kpa: Option<f64>,
    /// Surface the pressure acts on: default `endo` for an LV, `z_min` for a
    /// box (Land P1's bottom face).
    pub pressure_surface: Option<String>,
    /// Active tension along fibres (Land P3).
    pub active_tension_kpa: Option<f64>,
    /// Body force density (gravity: density x g).
    pub body_force_n_m3: Option<[f64; 3]>,
    /// Box or dog-bone: displacement of the x = L end along x, reached at
    /// the end of the ramp (that end is clamped: y and z held), with
    /// support `clamped_end` at x = 0 (a tensile test).
    pub end_displacement_mm: Option<f64>,
}

/// Fluid cavity in structural runs.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Cavity {
    pub mode: CavityMode,
    /// Blocked mode: bulk modulus of the enclosed hydrostatic fluid.
    pub bulk_modulus_mpa: Option<f64>,
    /// Prescribed mode: cavity pressure at the end of the ramp.
    pub pressure_mmhg: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CavityMode {
    /// p = 0; report the volume change dLVV in % of the initial volume.
    NoLoad,
    /// Enclosed hydrostatic fluid; report the blocked pressure dLVP.
    Blocked,
    /// Given pressure (PV curves, FSI).
    Prescribed,
    /// Two runs of the same design: no-load (dLVV, rotation) and blocked
    /// (dLVP), as seed 1 reports every design.
    NoLoadAndBlocked,
}

/// Structural solver choice.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StructuralSolver {
    pub kind: SolverKind,
    /// Static: initial number of load steps (cut back adaptively).
    #[serde(default = "default_load_steps")]
    pub load_steps: i64,
    /// Static: the largest load increment, a fraction of the load (default
    /// 1: converged increments grow freely). A cap samples the load path,
    /// and a blocked pressure's maximum on it, at that spacing.
    pub max_load_increment: Option<f64>,
    #[serde(default = "default_newton_iterations")]
    pub max_newton_iterations: i64,
    /// Static: relative residual tolerance.
    #[serde(default = "default_residual_tolerance")]
    pub residual_tolerance: f64,
    /// Explicit: mass-scaling factor (1 = none).
    #[serde(default = "one_f")]
    pub mass_scaling: f64,
    /// Explicit LV runs (quasi-static): mass-proportional damping alpha
    /// [1/s] of the ramp and the hold (`fe::quasi_static`); default 60.
    pub damping_per_s: Option<f64>,
    /// Static: viscous stabilization where Newton stalls at an instability
    /// (a buckling or creasing wall), as the energy an increment dissipates
    /// over the strain energy; 0 turns it off (the solve then stops there).
    /// The returned state is always a verified static equilibrium.
    #[serde(default = "default_stabilization_energy_fraction")]
    pub stabilization_energy_fraction: f64,
    /// Static LV runs: penalty factor beta of the endocardium's frictionless
    /// self-contact (normal stiffness beta E / h per unit area, E = 3 mu of
    /// the matrix, h the facet size); 0 turns the contact off.
    #[serde(default = "default_self_contact_penalty")]
    pub self_contact_penalty: f64,
}

fn default_self_contact_penalty() -> f64 {
    fe::contact::SelfContactSpec::default().penalty_factor
}

fn default_stabilization_energy_fraction() -> f64 {
    2e-4
}

fn default_load_steps() -> i64 {
    10
}
fn default_newton_iterations() -> i64 {
    25
}
fn default_residual_tolerance() -> f64 {
    1e-8
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    Static,
    Explicit,
}

/// Lattice Boltzmann fluid.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    #[serde(default = "blood_density")]
    pub density_kg_m3: f64,
    #[serde(default = "blood_viscosity")]
    pub viscosity_pa_s: f64,
    /// Lattice spacing.
    pub dx_mm: f64,
    /// Lattice time step.
    pub dt_s: f64,
    /// Velocity scale of the flow, for the Mach-number check.
    pub velocity_scale_m_s: f64,
    /// Domain size in cells (fluid-only cases); FSI cases size the box
    /// around the solid with `margin_cells`.
    pub cells: Option<[i64; 3]>,
    #[serde(default = "default_margin")]
    pub margin_cells: i64,
    #[serde(default)]
    pub collision: Collision,
    #[serde(default)]
    pub precision: Precision,
    /// Arithmetic of the bulk cells: `f64` (default), or `f32`, which needs
    /// `precision = "f32"` (16 cells per AVX-512 register instead of 8).
    #[serde(default)]
    pub arithmetic: Arithmetic,
    /// WALE constant; 0 switches the subgrid model off.
    #[serde(default = "default_wale_cw")]
    pub wale_cw: f64,
    /// Uniform body force density (e.g. a pressure gradient).
    pub body_force_n_m3: Option<[f64; 3]>,
    /// Fluid-only: axes that wrap around (x, y, z). A face of a
    /// non-periodic axis is a no-slip wall unless `boundaries` opens it.
    pub periodic: Option<[bool; 3]>,
    /// Fluid-only: position of lattice node (0, 0, 0).
    pub origin_mm: Option<[f64; 3]>,
    /// Fluid-only: initial state (`rest` or `taylor_green`, the latter with
    /// amplitude `velocity_scale_m_s` over the periodic box).
    #[serde(default)]
    pub initial: InitialFlow,
    /// Steps between NaN / runaway checks.
    #[serde(default = "default_fault_interval")]
    pub fault_check_interval: i64,
    /// Fluid-only: open or moving boundaries on the box faces.
    #[serde(default)]
    pub boundaries: Vec<FluidBoundary>,
    /// Fluid-only: solid obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
}

fn default_fault_interval() -> i64 {
    100
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialFlow {
    #[default]
    Rest,
    TaylorGreen,
}

/// A boundary condition on one face of the fluid box.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FluidBoundary {
    pub face: BoxFace,
    pub kind: FluidBoundaryKind,
    /// Velocity inlet (peak value for a parabolic profile) or moving-wall
    /// velocity.
    pub velocity_m_s: Option<[f64; 3]>,
    /// Velocity inlet profile.
    pub profile: Option<InletProfile>,
    /// Pressure outlet: pressure relative to the reference.
    pub pressure_pa: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoxFace {
    XMin,
    XMax,
    YMin,
    YMax,
    ZMin,
    ZMax,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FluidBoundaryKind {
    VelocityInlet,
    PressureOutlet,
    MovingWall,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InletProfile {
    Uniform,
    /// Parabolic over the non-periodic transverse axes (channel or duct).
    Parabolic,
}

/// A solid obstacle in a fluid-only case (lengths in mm).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    pub name: String,
    pub shape: ObstacleShape,
    pub centre_mm: Option<[f64; 3]>,
    pub radius_mm: Option<f64>,
    /// Cylinder axis (need not be unit); infinite unless `length_mm`.
    pub axis: Option<[f64; 3]>,
    pub length_mm: Option<f64>,
    /// Box corners.
    pub min_mm: Option<[f64; 3]>,
    pub max_mm: Option<[f64; 3]>,
    /// Closed triangulated surface (ASCII STL, mm), relative to the case file.
    pub stl_file: Option<String>,
    /// Rigid wall velocity.
    pub velocity_m_s: Option<[f64; 3]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleShape {
    Sphere,
    Cylinder,
    Box,
    Stl,
}

fn blood_density() -> f64 {
    1050.0
}
fn blood_viscosity() -> f64 {
    0.0035
}
fn default_margin() -> i64 {
    4
}
/// Nicoud & Ducros (1999) give Cw^2 = 10.6 Cs^2, Cw = 0.5-0.6 for Cs 0.18;
/// OpenFOAM uses Cw = 0.325 (REFERENCE.md), our default.
fn default_wale_cw() -> f64 {
    0.325
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Collision {
    Bgk,
    Trt,
    /// Recursive regularized BGK: stable as tau -> 1/2 (default).
    #[default]
    RecursiveRegularized,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    F32,
    #[default]
    F64,
}

/// Arithmetic of the fluid's bulk cells (`lbm::Arithmetic`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Arithmetic {
    F32,
    #[default]
    F64,
}

/// Fluid-structure coupling.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Coupling {
    #[serde(default)]
    pub kernel: DeltaKernel,
    #[serde(default = "default_multi_direct")]
    pub multi_direct_iterations: i64,
    /// Retraction of the immersed-boundary markers into the wall, in
    /// lattice spacings (0-1). Absent: the kernel's measured effective
    /// wall offset (Peskin 4-point 0.46, Roma 3-point 0.36), which puts
    /// the fluid's effective wall on the endocardium; 0: markers on it.
    #[serde(default)]
    pub marker_retraction_cells: Option<f64>,
    /// Start each step's multi-direct forcing from the last step's marker
    /// forces (projected on the surface mesh) instead of zero: one
    /// iteration then leaves the slip of three from zero (default true).
    #[serde(default = "default_true")]
    pub forcing_warm_start: bool,
    #[serde(default)]
    pub acceleration: Acceleration,
    #[serde(default = "default_coupling_tol")]
    pub interface_tolerance: f64,
    #[serde(default = "default_coupling_iters")]
    pub max_sub_iterations: i64,
    /// Pressure of the fictitious fluid outside the endocardium: `lv`
    /// (follows the LV pressure, the default: less leakage) or `zero`.
    #[serde(default)]
    pub exterior_pressure: ExteriorPressure,
    /// Dynamic mass scaling of the wall: the elements that shorten get the
    /// mass that keeps one explicit structural step per coupling pass
    /// (default false: the mass scaling of the initial mesh only; the
    /// coarse systolic cases set it true). On the coarse optimized case it
    /// halves the structure's steps, raises the coupling passes per step
    /// from 1.42 to 1.63, and the whole run takes 4.6 % less time
    /// (cases/README.md, "Dynamic mass scaling").
    #[serde(default)]
    pub wall_mass_rescaling: bool,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExteriorPressure {
    #[default]
    Lv,
    Zero,
}

/// The case file's `metrics.wss_model`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WssModelChoice {
    #[default]
    BoundaryLayer,
    Extrapolated,
}

fn default_multi_direct() -> i64 {
    1
}
fn default_true() -> bool {
    true
}
fn default_coupling_tol() -> f64 {
    1e-4
}
fn default_coupling_iters() -> i64 {
    20
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DeltaKernel {
    #[default]
    Peskin4,
    Roma3,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Acceleration {
    #[default]
    Aitken,
    IqnIls,
}

/// The outflow boundary on the basal cap.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Outlet {
    pub kind: OutletKind,
    pub orifice_diameter_mm: Option<f64>,
    /// Orifice centre offset from the cap centre, in the basal plane.
    pub orifice_offset_mm: Option<[f64; 2]>,
    /// Time the valve takes to open fully [ms]: its open area grows
    /// linearly, from the centre of the opening outwards (0: at once).
    pub valve_opening_time_ms: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OutletKind {
    WholeCap,
    Orifice,
}

/// Aortic pressure seen by the valve.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Aortic {
    pub kind: AorticKind,
    /// Waveform from a CSV file with columns `time_s,pressure_mmhg`
    /// (path relative to the case file).
    pub waveform_csv: Option<String>,
    /// 3-element Windkessel (REFERENCE.md: 0.058, 1.54, 0.889).
    pub proximal_resistance_mmhg_s_per_ml: Option<f64>,
    pub compliance_ml_per_mmhg: Option<f64>,
    pub distal_resistance_mmhg_s_per_ml: Option<f64>,
    pub initial_pressure_mmhg: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AorticKind {
    /// Built-in systolic waveform, about 80 -> 120 -> 100 mmHg.
    Builtin,
    Waveform,
    Windkessel,
}

/// Tracer particles.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Particles {
    #[serde(default = "default_particles")]
    pub count: i64,
    #[serde(default = "default_low_velocity")]
    pub low_velocity_threshold_m_s: f64,
}

fn default_particles() -> i64 {
    100_000
}
fn default_low_velocity() -> f64 {
    0.2
}

/// Time stepping and the actuation ramp.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    pub end_time_s: f64,
    /// Actuation ramp duration (linear ramp from 0 to full activation).
    pub ramp_time_s: Option<f64>,
    /// Structural time step (explicit); defaults to the stable estimate.
    pub dt_s: Option<f64>,
}

/// What is written, where and how often.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Output folder, relative to the working directory; must not leave it.
    pub directory: Option<String>,
    /// Snapshot interval in simulated time.
    pub interval_s: f64,
    /// Field names to write; empty = all fields of the run.
    #[serde(default)]
    pub fields: Vec<String>,
    /// Wall-clock minutes between restart files (`restart.bin`, FSI runs;
    /// 0 = none). `systole run --resume` continues from the last one.
    #[serde(default = "default_restart_interval_min")]
    pub restart_interval_min: f64,
}

fn default_restart_interval_min() -> f64 {
    15.0
}

/// Metric thresholds.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Metrics {
    #[serde(default = "default_tawss")]
    pub tawss_threshold_pa: f64,
    /// How the endocardial WSS is read from the fluid: `"boundary_layer"`
    /// (the default: a laminar layer solved from the wall out to a probe
    /// 2.5 lattice spacings into the fluid, `coupling::wall_layer`) or
    /// `"extrapolated"` (the stress at 2.5 and 3.5 spacings extrapolated
    /// linearly, right only where the boundary layer is 6 spacings thick
    /// or more).
    #[serde(default)]
    pub wss_model: WssModelChoice,
    /// Sub-apical marker plane height as a fraction of base-to-apex,
    /// measured from the apex.
    #[serde(default = "default_marker_plane")]
    pub marker_plane_fraction: f64,
    /// Rotation marker planes (4 epicardial markers each); when given they
    /// replace the single sub-apical plane at `marker_plane_fraction`.
    #[serde(default)]
    pub marker_planes: Vec<MarkerPlane>,
    /// Azimuth of marker 1 on every plane.
    #[serde(default = "default_marker_phase")]
    pub marker_phase_deg: f64,
}

/// A named marker plane at a height fraction of base-to-apex, from the apex.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerPlane {
    pub name: String,
    pub height_fraction: f64,
}

fn default_marker_phase() -> f64 {
    45.0
}

fn default_tawss() -> f64 {
    0.2
}
fn default_marker_plane() -> f64 {
    0.25
}

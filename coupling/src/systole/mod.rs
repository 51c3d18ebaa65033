//! The systolic FSI run: the FE myocardium and the LBM blood, two-way
//! coupled through the endocardium, with the valve and aortic load on the
//! basal cap, tracer particles and wall shear stress.
//!
//! # Layout ([`layout`])
//!
//! The LV axis is the grid's $z$ axis, the base (cap) plane is $z = z_{cap}$
//! and the apex points to $-z$. The lattice covers the undeformed
//! endocardium with a margin, plus an outflow chamber above the cap:
//! - the **endocardium** is the immersed wall; the region outside it
//!   (the wall's own volume and beyond) is fictitious fluid, which refills
//!   from a pressure boundary on the bottom face as the wall moves in
//!   ([`crate::ib::wall`] argues this choice; `moving-wall-mass` measures
//!   it);
//! - **the exterior is held at the LV pressure**: the bottom boundary's
//!   pressure follows the LV sensor (filtered, [`EXTERIOR_LAG_S`]: two
//!   first-order stages, the second estimating the first's lag, so a
//!   ramp is followed without lag), so the immersed
//!   wall carries only the dynamic part of the pressure jump, and the
//!   static part $p_{ext}$ goes to the FE as a follower pressure on the
//!   endocardium: traction $= \mathbf F_{IB}/A - p_{ext}\,\mathbf n_c$
//!   ($\mathbf n_c$ into the cavity). A diffuse interface leaks under a
//!   pressure jump: with the exterior at $p = 0$ the isovolumetric phase
//!   lost about two thirds of its volume change to leakage (an effective
//!   bulk modulus of 0.7 MPa against the lattice's 2.2 MPa at 1.6 mm);
//! - a one-node **plate** of solid cells in the cap plane separates the
//!   fictitious region from the chamber, except over the opening;
//! - the **valve** is the set of cap-plane nodes over the opening: solid
//!   while closed (zero leakage), fluid while open;
//! - the **chamber**'s top face is a pressure boundary at the aortic
//!   pressure $p_{Ao}(t)$.
//!
//! # One coupling step ([`Systole::step`])
//!
//! 1. Between even fluid steps, the valve may change state
//!    ([`crate::valve::Valve`]: opens when $p_{LV} > p_{Ao}$, closes on
//!    reverse flow), held at least [`SystoleSetup::valve_dwell_s`] in a state
//!    so acoustic noise in $Q$ cannot make it chatter; open, its area grows
//!    over [`SystoleSetup::valve_opening_time_s`], the opening's nodes
//!    turning fluid ring by ring from its centre
//!    ([`Systole::valve_open_area_fraction`]); it closes at once.
//! 2. The actuation ramps: load factor $\lambda(t) = \min(t/T_{ramp}, 1)$ on
//!    the actuators' free strains.
//! 3. The strongly coupled step ([`crate::fsi::CouplingStep`]) over one
//!    fluid step: the fluid pass moves the immersed wall at the iterate
//!    velocity $\mathbf v_k$, forces it with multi-direct forcing and
//!    returns the hydrodynamic traction per surface node (the lattice
//!    streams and collides once, with the converged iterate's forcing).
//!    The markers sit at the mid-step position of the first iterate,
//!    $\mathbf x^n + \tfrac12\Delta t\,\mathbf v_0$; with one forcing
//!    iteration the later iterates keep that position and only re-force
//!    for their velocity ([`crate::ib::ImmersedWall::reforce`]: their
//!    positions would differ by $(\mathbf v_k - \mathbf v_0)\,\Delta t/2$,
//!    of the order of $10^{-9}$ m, estimated); the structure pass advances
//!    the explicit FE model under that traction (sub-cycled at its own
//!    stable step) and returns $\tilde{\mathbf v}_k = (\mathbf x^{n+1} - \mathbf x^n)/\Delta t$.
//!    Aitken or IQN-ILS relaxes until
//!    $|\tilde{\mathbf v}_k - \mathbf v_k| < \epsilon\,|\tilde{\mathbf v}_k|$.
//! 4. Measurements: the outflow $Q$ through a chamber plane, the LV
//!    pressure at the virtual sensor, the cavity volume from the FE
//!    endocardium, the rotation of the FE markers; the wall-crossing check.
//! 5. Every `sample_interval_steps`: the time series, the particles (RK2
//!    over the interval), the low-velocity fraction, the wall shear stress
//!    (from the endocardium's boundary layers, advanced at every sample
//!    from the start, [`crate::wall_layer`]; or extrapolated from two
//!    probes, [`crate::wss`]), and while the valve is open the WSS into the
//!    TAWSS integrals.

pub mod layout;
mod restart;
mod sides;

pub use restart::SystoleRestart;

use crate::aortic::AorticLoad;
use crate::delta::Kernel;
use crate::error::{CouplingError, fluid_error, positive, structure_error};
use crate::explicit_structure::ExplicitStructure;
use crate::fsi::{CouplingSettings, CouplingStep, StageTimes, StepReport};
use crate::grid::Grid;
use crate::ib::ImmersedWall;
use crate::metrics::{Sample, TimeSeries};
use crate::particles::{GridVelocity, Tracers};
use crate::surface::{VertexNeighbours, principal_curvatures};
use crate::surface::{vertex_areas, vertex_normals};
use crate::valve::{Outlet, OutletShape, Valve, ValveState};
use crate::wall_layer::{
    DEFAULT_INTERIOR_NODES, LayerInputs, WallLayer, WallLayerSettings, probe_points,
    sample_outer_flow,
};
use crate::wss::{Probes, ShearAccumulator, WssModel, area_fraction_below, wall_shear_stress};
use fe::markers::MarkerSet as FeMarkers;
use fe::solver::explicit::{ExplicitCheckpoint, ExplicitDynamics, ExplicitSettings};
use layout::Layout;
use lbm::real::Storage;
use lbm::{Fluid, Operator};
use sides::{FluidSide, FluidStress, SampledFlow};
use std::time::Instant;

/// Physical inputs of the fluid (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidParameters {
    pub dx_m: f64,
    pub dt_s: f64,
    pub density_kg_m3: f64,
    pub viscosity_pa_s: f64,
    /// Velocity scale for the Mach-number check [m/s].
    pub velocity_scale_m_s: f64,
    pub operator: Operator,
    /// Arithmetic of the bulk fluid cells (`F32` needs `f32` storage).
    pub arithmetic: lbm::Arithmetic,
    /// WALE constant, `None` without the subgrid model.
    pub wale_cw: Option<f64>,
}

/// Everything a systolic run needs (SI units).
#[derive(Debug, Clone)]
pub struct SystoleSetup {
    /// The built myocardium: mesh, materials, support, active strains at
    /// full activation (load factor 1).
    pub structure: fe::Model,
    /// Rotation markers of the myocardium (the first plane is reported).
    pub markers: FeMarkers,
    /// Surface set of the endocardium (facets oriented into the cavity).
    pub endocardium: String,
    /// Cap (base) plane height [m].
    pub z_cap_m: f64,
    /// Undeformed endocardial radius at the base and depth below the cap [m].
    pub cavity_radius_m: f64,
    pub cavity_depth_m: f64,
    pub fluid: FluidParameters,
    pub kernel: Kernel,
    /// Retraction of the immersed-boundary markers into the wall [m]
    /// ([`ImmersedWall::set_marker_retraction_m`]); the kernel's
    /// [`Kernel::effective_wall_offset_cells`] times $h$ puts the
    /// effective wall on the endocardium.
    pub marker_retraction_m: f64,
    pub forcing_iterations: usize,
    /// Start each step's forcing from the last step's marker forces
    /// ([`crate::ib::DirectForcing::warm_start`]).
    pub forcing_warm_start: bool,
    pub coupling: CouplingSettings,
    /// Mass-proportional damping of the structure [1/s].
    pub structural_damping_per_s: f64,
    /// Dynamic mass scaling of the wall
    /// ([`fe::solver::explicit::ExplicitSettings::rescale_mass`]): the
    /// elements that shorten get the mass that keeps one explicit step per
    /// coupling pass, instead of two or three (the case's
    /// `coupling.wall_mass_rescaling`, default off).
    pub wall_mass_rescaling: bool,
    pub outlet: OutletShape,
    pub aortic: AorticLoad,
    /// Pre-filled tracer count and the low-velocity threshold [m/s].
    pub particles: usize,
    pub low_velocity_threshold_m_s: f64,
    pub end_time_s: f64,
    /// Actuation ramp duration [s].
    pub ramp_time_s: f64,
    /// Target activation (load factor at the end of the ramp), in (0, 1].
    pub activation: f64,
    pub tawss_threshold_pa: f64,
    /// How the endocardial WSS is read from the fluid ([`WssModel`]).
    pub wss_model: WssModel,
    /// Fluid steps between samples (time series, particles, WSS).
    pub sample_interval_steps: u64,
    /// Minimum time the valve stays in a state [s].
    pub valve_dwell_s: f64,
    /// Time the valve takes to open fully [s] (0: at once). Its open area
    /// grows linearly over this time, innermost rings of the opening first
    /// ([`layout::Layout::set_valve_opening`]); it closes at once.
    pub valve_opening_time_s: f64,
    /// Hold the fictitious exterior at the (low-passed) LV pressure
    /// (`true`, see the module doc) or at zero.
    pub exterior_follows_lv: bool,
    /// Lattice spacings between the wall's expected extreme positions and
    /// the box faces ([`layout::MARGIN_CELLS`] by default); the run stops
    /// if the wall comes within the kernel's half width plus one spacing.
    pub margin_cells: usize,
}

impl SystoleSetup {
    /// The wall's smallest allowed distance from a grid face [m]: the
    /// kernel's half width plus one spacing (closer, the kernel reaches the
    /// boundary nodes).
    pub fn clearance_needed_m(&self) -> f64 {
        (self.kernel.half_width() + 1.0) * self.fluid.dx_m
    }

    fn validate(&self) -> Result<(), CouplingError> {
        positive("time.end_time_s", self.end_time_s)?;
        positive("time.ramp_time_s", self.ramp_time_s)?;
        positive(
            "particles.low_velocity_threshold_m_s",
            self.low_velocity_threshold_m_s,
        )?;
        positive("metrics.tawss_threshold_pa", self.tawss_threshold_pa)?;
        positive("geometry cavity radius (m)", self.cavity_radius_m)?;
        positive("geometry cavity depth (m)", self.cavity_depth_m)?;
        if !(self.activation > 0.0 && self.activation <= 1.0) {
            return Err(CouplingError::OutOfRange {
                name: "activation",
                value: self.activation,
                allowed: "(0, 1]",
            });
        }
        if !(1..=100_000).contains(&self.sample_interval_steps) {
            return Err(CouplingError::OutOfRange {
                name: "sample_interval_steps",
                value: self.sample_interval_steps as f64,
                allowed: "1..=100000",
            });
        }
        if !(self.structural_damping_per_s >= 0.0 && self.structural_damping_per_s.is_finite()) {
            return Err(CouplingError::OutOfRange {
                name: "structure.damping_per_s",
                value: self.structural_damping_per_s,
                allowed: "finite and >= 0",
            });
        }
        if !(self.valve_dwell_s >= 0.0 && self.valve_dwell_s.is_finite()) {
            return Err(CouplingError::OutOfRange {
                name: "valve dwell time (s)",
                value: self.valve_dwell_s,
                allowed: "finite and >= 0",
            });
        }
        if !(self.valve_opening_time_s >= 0.0 && self.valve_opening_time_s <= self.end_time_s) {
            return Err(CouplingError::OutOfRange {
                name: "outlet.valve_opening_time_ms (s)",
                value: self.valve_opening_time_s,
                allowed: "0 ..= the end time",
            });
        }
        Ok(())
    }

    /// Load factor of the actuation at `t_s`: a linear ramp to `activation`.
    pub fn load_factor(&self, t_s: f64) -> f64 {
        self.activation * (t_s / self.ramp_time_s).clamp(0.0, 1.0)
    }
}

/// What happened in one coupling step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SystoleStep {
    pub step: u64,
    pub time_s: f64,
    pub coupling: StepReport,
    pub valve: ValveState,
    pub lv_pressure_pa: f64,
    pub aortic_pressure_pa: f64,
    pub outflow_m3_s: f64,
    pub lv_volume_m3: f64,
}

/// Wall-clock seconds per stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SystoleTimes {
    /// Fluid passes: immersed-boundary forcing plus the LBM step.
    pub fluid_pass_s: f64,
    /// Of that, the immersed-boundary forcing stage.
    pub ib_s: f64,
    pub structure_s: f64,
    /// Acceleration and residuals.
    pub coupling_s: f64,
    /// Measurements, particles, WSS.
    pub post_s: f64,
    /// Checkpoint saves and restores.
    pub checkpoint_s: f64,
}

/// Per-vertex inputs of the wall layer, refilled at every sample.
#[derive(Debug, Clone, Default)]
struct LayerScratch {
    probes_m: Vec<[f64; 3]>,
    curvatures_1_m: Vec<[f64; 2]>,
    wall_velocity_m_s: Vec<[f64; 3]>,
    outer_velocity_m_s: Vec<[f64; 3]>,
    drive_m_s2: Vec<[f64; 3]>,
}

/// The state of a systolic run.
pub struct Systole<T: Storage> {
    pub setup: SystoleSetup,
    pub layout: Layout,
    pub fluid: Fluid<T>,
    pub wall: ImmersedWall,
    pub structure: ExplicitDynamics,
    coupling: CouplingStep,
    structure_checkpoint: ExplicitCheckpoint,
    /// Coupling-surface node ids (FE numbering), in surface-vertex order.
    pub surface_nodes: Vec<usize>,
    /// Triangles of the endocardium over the surface vertices.
    pub triangles: Vec<[usize; 3]>,
    /// Surface vertex positions at the start of the step [m].
    surface_x: Vec<[f64; 3]>,
    surface_x_mid: Vec<[f64; 3]>,
    surface_loads: Vec<[f64; 3]>,
    surface_areas: Vec<f64>,
    endo_faces: Vec<[usize; 4]>,
    pub valve: Valve,
    valve_changed_s: f64,
    pub outlet: Outlet,
    pub aortic: AorticLoad,
    pub tracers: Tracers,
    velocity_now: Vec<f64>,
    velocity_then: Vec<f64>,
    pub shear: ShearAccumulator,
    pub wss_pa: Vec<[f64; 3]>,
    normals: Vec<[f64; 3]>,
    probes: Probes,
    /// The boundary layers of the endocardium (`wss_model =
    /// boundary_layer`), with their inputs' scratch: one-ring neighbours,
    /// principal curvatures, the wall's and the probes' velocities and the
    /// drive at the probes.
    pub wall_layer: Option<WallLayer>,
    neighbours: VertexNeighbours,
    layer_scratch: LayerScratch,
    /// Pressure of the fictitious exterior [Pa] (the last LV pressure).
    pub exterior_pressure_pa: f64,
    /// First stage of the exterior filter, $y_1$ [Pa], and the estimate of
    /// its lag, $y_2$ [Pa].
    exterior_stage_pa: [f64; 2],
    pub series: TimeSeries,
    /// (time, low-velocity fraction) at every sample.
    pub low_velocity_series: Vec<(f64, f64)>,
    /// The particles at peak ejection: the last sample with the valve open,
    /// where the ejected volume is largest (seed 1's "peak-ejection phase",
    /// which its figure 11B and conclusion call the end of systole).
    pub peak_ejection: ParticleSnapshot,
    /// The particles at the sample of the largest outflow rate.
    pub peak_outflow: ParticleSnapshot,
    /// The largest outflow rate sampled so far [m^3/s].
    pub peak_outflow_m3_s: f64,
    pub time_s: f64,
    pub steps: u64,
    pub last: Option<SystoleStep>,
    pub times: SystoleTimes,
    /// Cavity volume at t = 0 [m^3].
    pub initial_volume_m3: f64,
    /// Cavity volume when the valve first opened [m^3].
    pub volume_at_opening_m3: Option<f64>,
    pub iterations_total: u64,
    pub max_iterations_seen: usize,
    pub max_residual_seen: f64,
    /// Largest descent of the endocardium's lowest point below its start [m].
    pub apex_descent_max_m: f64,
    /// Largest endocardial radius reached [m] (its start: `layout`'s `r_max`).
    pub wall_radius_max_m: f64,
    /// Smallest distance of the wall from a grid face over the run [m].
    pub grid_clearance_min_m: f64,
    z_apex_start_m: f64,
    /// $\int Q\,dt$ [m^3] summed over every fluid step (the series'
    /// trapezoidal EF_Q uses the samples only).
    pub outflow_integral_m3: f64,
}

/// Time constant [s] of each stage of the exterior pressure's pursuit of
/// the LV pressure: $\dot y_1 = (p_{LV} - y_1)/\tau$ lags a ramp by
/// $\tau\,\dot p$; $\dot y_2 = (p_{LV} - y_1 - y_2)/\tau$ converges to that
/// lag; $p_{ext} = y_1 + y_2$, transfer function
/// $(1 + 2s\tau)/(1 + s\tau)^2$: exact on ramps, fast content damped as by
/// one stage of $\tau/2$ (the single 5 ms stage used before lagged the
/// isovolumetric rise by about 7 mmHg, which drove fluid out through the
/// diffuse wall; a step overshoots by 13.5 %).
pub const EXTERIOR_LAG_S: f64 = 1e-2;

/// Bin width of the particle speed histogram [m/s].
pub const HISTOGRAM_BIN_M_S: f64 = 0.05;
const HISTOGRAM_BINS: usize = 40;

/// The tracers' state at one sample of the ejection: the low-velocity
/// fraction (particles in the cavity below the threshold, over all
/// pre-filled particles) and the speed histogram of the particles still in
/// the cavity ([`HISTOGRAM_BIN_M_S`] bins, the last bin open-ended).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ParticleSnapshot {
    /// Time of the sample [s] (NaN until taken).
    pub time_s: f64,
    /// Low-velocity fraction [1] (NaN until taken).
    pub low_velocity_fraction: f64,
    /// Particle counts per speed bin.
    pub speed_histogram: Vec<usize>,
}

impl ParticleSnapshot {
    fn new() -> Self {
        Self {
            time_s: f64::NAN,
            low_velocity_fraction: f64::NAN,
            speed_histogram: vec![0; HISTOGRAM_BINS],
        }
    }

    fn take<S: crate::particles::VelocitySampler>(
        &mut self,
        time_s: f64,
        low_velocity_fraction: f64,
        tracers: &Tracers,
        velocity: &S,
    ) {
        self.time_s = time_s;
        self.low_velocity_fraction = low_velocity_fraction;
        tracers.speed_histogram(velocity, HISTOGRAM_BIN_M_S, &mut self.speed_histogram);
    }
}

impl<T: Storage> Systole<T> {
    /// Build the fluid, the wall, the structure and the tracers.
    pub fn new(setup: SystoleSetup) -> Result<Self, CouplingError> {
        setup.validate()?;
        // Mass scaling to the fluid step: one structural sub-step per fluid
        // step, kept as the elements shorten with `wall_mass_rescaling`. The
        // wall's inertia is negligible on the systole's time scale (the
        // added mass is reported in `structure.added_mass_kg`).
        let settings = ExplicitSettings {
            coupling_surface: Some(setup.endocardium.clone()),
            mass_damping_per_s: setup.structural_damping_per_s,
            target_time_step: Some(setup.fluid.dt_s),
            rescale_mass: setup.wall_mass_rescaling,
            ..Default::default()
        };
        let structure =
            ExplicitDynamics::new(setup.structure.clone(), settings).map_err(structure_error)?;
        let surface_nodes = structure.coupling_nodes().to_vec();
        let endo_faces = structure.coupling_faces().to_vec();
        let local = |id: usize| surface_nodes.binary_search(&id).expect("face node");
        let mut triangles = Vec::with_capacity(2 * endo_faces.len());
        for f in &endo_faces {
            let q = f.map(local);
            // degenerate quads at the apex repeat a node: keep real triangles
            for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
                if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                    triangles.push(t);
                }
            }
        }
        let surface_x: Vec<[f64; 3]> = surface_nodes
            .iter()
            .map(|&n| structure.positions()[n])
            .collect();
        let layout = Layout::new(&setup, &surface_x)?;
        let clearance = layout::grid_clearance(
            &layout.grid,
            &surface_x,
            &surface_nodes,
            &structure.model.mesh.nodes,
            setup.clearance_needed_m(),
            0,
            0.0,
        )?;
        let mut fluid: Fluid<T> = layout.build_fluid(&setup)?;
        // the chamber starts at the aortic pressure, the rest at rest at p = 0
        let p0_ao = setup.aortic.trial_pressure_pa(0.0, setup.fluid.dt_s, 0.0);
        let rho_ao = 1.0 + p0_ao / (lbm::lattice::CS2 * layout.units.pressure_pa());
        let z_cap = setup.z_cap_m;
        fluid.initialise(|x| (if x[2] > z_cap { rho_ao } else { 1.0 }, [0.0; 3]));
        let grid = layout.grid;
        let mut wall = ImmersedWall::new(
            grid,
            &surface_x,
            &triangles,
            setup.fluid.dx_m,
            setup.kernel,
            setup.forcing_iterations,
        )?;
        // the run does not report the slip left after the forcing: one
        // interpolation and one spreading less per stage, the same forces
        wall.forcing.measure_final_slip = false;
        wall.forcing.warm_start = setup.forcing_warm_start;
        // the fluid steps only through FluidSide::complete_step, which
        // writes the force field: a step of several passes spreads once
        wall.defer_force_field(true);
        wall.set_marker_retraction_m(setup.marker_retraction_m)?;
        let coupling = CouplingStep::new(surface_nodes.len(), setup.coupling)?;
        let outlet = Outlet::new([0.0, 0.0, setup.z_cap_m], [0.0, 0.0, 1.0], setup.outlet)?;
        let (ri, hi, zc) = (setup.cavity_radius_m, setup.cavity_depth_m, setup.z_cap_m);
        let tracers = Tracers::prefill([-ri, -ri, zc - hi], [ri, ri, zc], setup.particles, |x| {
            let z = x[2] - zc;
            z < 0.0 && (x[0] * x[0] + x[1] * x[1]) / (ri * ri) + z * z / (hi * hi) < 1.0
        })?;
        let nv = surface_nodes.len();
        let n = fluid.cells();
        let initial_volume = fe::cavity::volume(&endo_faces, structure.positions(), zc);
        let probes = Probes::outside_kernel(setup.fluid.dx_m, setup.kernel.half_width());
        let wall_layer = match setup.wss_model {
            WssModel::Extrapolated => None,
            WssModel::BoundaryLayer => Some(WallLayer::new(
                nv,
                WallLayerSettings {
                    depth_m: probes.near_m,
                    interior_nodes: DEFAULT_INTERIOR_NODES,
                    viscosity_pa_s: setup.fluid.viscosity_pa_s,
                    density_kg_m3: setup.fluid.density_kg_m3,
                },
            )?),
        };
        let neighbours = VertexNeighbours::of(nv, &triangles);
        let layer_scratch = LayerScratch {
            probes_m: vec![[0.0; 3]; nv],
            curvatures_1_m: vec![[0.0; 2]; nv],
            wall_velocity_m_s: vec![[0.0; 3]; nv],
            outer_velocity_m_s: vec![[0.0; 3]; nv],
            drive_m_s2: vec![[0.0; 3]; nv],
        };
        let mut s = Systole {
            layout,
            fluid,
            wall,
            coupling,
            structure_checkpoint: ExplicitCheckpoint::default(),
            triangles,
            surface_x_mid: surface_x.clone(),
            surface_x,
            surface_loads: vec![[0.0; 3]; nv],
            surface_areas: vec![0.0; nv],
            endo_faces,
            valve: Valve::default(),
            valve_changed_s: f64::NEG_INFINITY,
            outlet,
            aortic: setup.aortic.clone(),
            tracers,
            velocity_now: vec![0.0; 3 * n],
            velocity_then: vec![0.0; 3 * n],
            shear: ShearAccumulator::new(nv),
            wss_pa: vec![[0.0; 3]; nv],
            normals: vec![[0.0; 3]; nv],
            probes,
            wall_layer,
            neighbours,
            layer_scratch,
            exterior_pressure_pa: 0.0,
            exterior_stage_pa: [0.0; 2],
            series: TimeSeries::default(),
            low_velocity_series: Vec::new(),
            peak_ejection: ParticleSnapshot::new(),
            peak_outflow: ParticleSnapshot::new(),
            peak_outflow_m3_s: 0.0,
            time_s: 0.0,
            steps: 0,
            last: None,
            times: SystoleTimes::default(),
            initial_volume_m3: initial_volume,
            volume_at_opening_m3: None,
            iterations_total: 0,
            max_iterations_seen: 0,
            max_residual_seen: 0.0,
            apex_descent_max_m: 0.0,
            wall_radius_max_m: 0.0,
            grid_clearance_min_m: f64::INFINITY,
            z_apex_start_m: 0.0,
            outflow_integral_m3: 0.0,
            surface_nodes,
            structure,
            setup,
        };
        s.orient_normals_into_cavity();
        s.z_apex_start_m = s
            .surface_x
            .iter()
            .map(|x| x[2])
            .fold(f64::INFINITY, f64::min);
        s.grid_clearance_min_m = clearance;
        let p_ao = s.aortic.trial_pressure_pa(0.0, s.setup.fluid.dt_s, 0.0);
        s.layout
            .set_aortic_pressure(&mut s.fluid, p_ao)
            .map_err(fluid_error)?;
        s.record_sample(p_ao, 0.0, 0.0);
        Ok(s)
    }

    /// Fluid time step [s].
    pub fn dt_s(&self) -> f64 {
        self.setup.fluid.dt_s
    }

    /// Total number of steps of the run.
    pub fn total_steps(&self) -> u64 {
        (self.setup.end_time_s / self.dt_s()).round() as u64
    }

    pub fn grid(&self) -> &Grid {
        &self.layout.grid
    }

    /// Current surface vertex positions [m].
    pub fn surface_positions(&self) -> &[[f64; 3]] {
        &self.surface_x
    }

    /// Per-vertex area [m^2] in the current configuration.
    pub fn surface_vertex_areas(&self) -> Vec<f64> {
        let mut a = vec![0.0; self.surface_x.len()];
        vertex_areas(&self.surface_x, &self.triangles, &mut a);
        a
    }

    /// Stage timers of the coupling iteration.
    pub fn coupling_times(&self) -> StageTimes {
        self.coupling.times
    }

    /// Per-step coupling iterations and residuals.
    pub fn coupling_history(&self) -> &[StepReport] {
        &self.coupling.history
    }

    /// Cavity volume [m^3] of the current FE configuration.
    pub fn cavity_volume_m3(&self) -> f64 {
        fe::cavity::volume(
            &self.endo_faces,
            self.structure.positions(),
            self.setup.z_cap_m,
        )
    }

    /// Sub-apical rotation [deg] (mean, SD) of the first marker plane.
    pub fn rotation_deg(&self) -> (f64, f64) {
        self.setup
            .markers
            .plane_rotations(&self.structure.model.mesh, self.structure.positions())
            .first()
            .map_or((0.0, 0.0), |r| (r.mean_deg, r.sd_deg))
    }

    fn orient_normals_into_cavity(&mut self) {
        vertex_normals(&self.surface_x, &self.triangles, &mut self.normals);
        // into the cavity = towards the axis on average
        let inward: f64 = self
            .surface_x
            .iter()
            .zip(&self.normals)
            .map(|(x, n)| -(x[0] * n[0] + x[1] * n[1]))
            .sum();
        if inward < 0.0 {
            for t in &mut self.triangles {
                t.swap(1, 2);
            }
            vertex_normals(&self.surface_x, &self.triangles, &mut self.normals);
        }
    }

    /// One coupling step of one fluid step.
    pub fn step(&mut self) -> Result<SystoleStep, CouplingError> {
        let dt = self.dt_s();
        let t1 = self.time_s + dt;
        let q_last = self.last.map_or(0.0, |l| l.outflow_m3_s);
        // 1. valve and aortic pressure
        if self.fluid.time_step().is_multiple_of(2) {
            if self.time_s - self.valve_changed_s >= self.setup.valve_dwell_s {
                let (p_lv, p_ao) = self
                    .last
                    .map_or((0.0, 0.0), |l| (l.lv_pressure_pa, l.aortic_pressure_pa));
                let before = self.valve.state;
                let after = self.valve.update(p_lv, p_ao, q_last);
                if after != before {
                    self.valve_changed_s = self.time_s;
                    if after == ValveState::Open && self.volume_at_opening_m3.is_none() {
                        self.volume_at_opening_m3 = Some(self.cavity_volume_m3());
                    }
                }
            }
            // the area the opening reaches by the end of this step
            let fraction = self.open_area_fraction_at(t1);
            self.layout
                .set_valve_opening(&mut self.fluid, fraction)
                .map_err(fluid_error)?;
        }
        let p_ao = self.aortic.trial_pressure_pa(t1, dt, q_last);
        self.layout
            .set_aortic_pressure(&mut self.fluid, p_ao)
            .map_err(fluid_error)?;
        // low-pass (time constant EXTERIOR_LAG_S, longer than an acoustic
        // transit of the box): following the sensor step by step feeds its
        // acoustic noise back through the leaky wall and diverges
        let p_lv = if self.setup.exterior_follows_lv {
            self.last.map_or(0.0, |l| l.lv_pressure_pa)
        } else {
            0.0
        };
        let a = (dt / EXTERIOR_LAG_S).min(1.0);
        let [y1, y2] = self.exterior_stage_pa;
        let y1 = y1 + a * (p_lv - y1);
        let y2 = y2 + a * (p_lv - y1 - y2);
        self.exterior_stage_pa = [y1, y2];
        self.exterior_pressure_pa = y1 + y2;
        self.layout
            .set_exterior_pressure(&mut self.fluid, self.exterior_pressure_pa)
            .map_err(fluid_error)?;
        // 2. actuation
        self.structure.set_load_factor(self.setup.load_factor(t1));
        // 3. the coupled step
        self.structure
            .coupling_node_areas_m2(&mut self.surface_areas);
        vertex_normals(&self.surface_x, &self.triangles, &mut self.normals);
        let ib0 = self.wall.ib_time_s;
        let rep = {
            let mut fluid = FluidSide {
                fluid: &mut self.fluid,
                wall: &mut self.wall,
                x_start: &self.surface_x,
                x_mid: &mut self.surface_x_mid,
                loads: &mut self.surface_loads,
                areas: &self.surface_areas,
                normals: &self.normals,
                exterior_pressure_pa: self.exterior_pressure_pa,
                passes: 0,
            };
            let mut structure = ExplicitStructure {
                structure: &mut self.structure,
                checkpoint: &mut self.structure_checkpoint,
                x_start: &self.surface_x,
                checkpoint_s: 0.0,
            };
            let r = self.coupling.advance(dt, &mut fluid, &mut structure);
            self.times.checkpoint_s += structure.checkpoint_s;
            r?
        };
        let ct = self.coupling.times;
        self.times.fluid_pass_s = ct.fluid_s;
        self.times.structure_s = ct.structure_s;
        self.times.coupling_s = ct.coupling_s;
        self.times.ib_s += self.wall.ib_time_s - ib0;
        self.iterations_total += rep.iterations as u64;
        self.max_iterations_seen = self.max_iterations_seen.max(rep.iterations);
        self.max_residual_seen = self.max_residual_seen.max(rep.residual);
        // 4. measurements
        let tp = Instant::now();
        self.time_s = t1;
        self.steps += 1;
        for (x, &n) in self.surface_x.iter_mut().zip(&self.surface_nodes) {
            *x = self.structure.positions()[n];
        }
        self.check_outlet_crossing()?;
        self.check_grid_clearance()?;
        let q = self.layout.outflow_m3_s(&self.fluid);
        self.outflow_integral_m3 += q * dt;
        let p_ao = self.aortic.advance(t1, dt, q);
        let p_lv = self.layout.lv_pressure_pa(&self.fluid, &self.surface_x);
        let v = self.cavity_volume_m3();
        let report = SystoleStep {
            step: self.steps,
            time_s: t1,
            coupling: rep,
            valve: self.valve.state,
            lv_pressure_pa: p_lv,
            aortic_pressure_pa: p_ao,
            outflow_m3_s: q,
            lv_volume_m3: v,
        };
        self.last = Some(report);
        if self.steps.is_multiple_of(self.setup.sample_interval_steps) {
            self.sample(report)?;
        }
        self.times.post_s += tp.elapsed().as_secs_f64();
        Ok(report)
    }

    /// The valve's open-area fraction the state asks for now: 0 closed;
    /// open, $\min((t - t_{open})/T_{open}, 1)$ with $T_{open}$ =
    /// [`SystoleSetup::valve_opening_time_s`] (1 at once if it is 0).
    pub fn valve_open_area_fraction(&self) -> f64 {
        self.open_area_fraction_at(self.time_s)
    }

    /// [`Systole::valve_open_area_fraction`] at time `t_s` of the valve's
    /// current state.
    fn open_area_fraction_at(&self, t_s: f64) -> f64 {
        if !self.valve.is_open() {
            return 0.0;
        }
        let t_open = self.setup.valve_opening_time_s;
        if t_open > 0.0 {
            ((t_s - self.valve_changed_s) / t_open).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    fn check_outlet_crossing(&self) -> Result<(), CouplingError> {
        let tol = 0.25 * self.setup.fluid.dx_m;
        for (k, x) in self.surface_x.iter().enumerate() {
            let d = x[2] - self.setup.z_cap_m;
            if d > tol {
                return Err(CouplingError::WallCrossedOutlet {
                    step: self.steps,
                    time_s: self.time_s,
                    node: self.surface_nodes[k],
                    position_m: *x,
                    distance_m: d,
                });
            }
        }
        Ok(())
    }

    /// Track the wall's motion and stop as soon as a surface node comes
    /// within the kernel's half width plus one spacing of a grid face (the
    /// kernel would then reach the boundary nodes: the side walls or the
    /// bottom reservoir).
    fn check_grid_clearance(&mut self) -> Result<(), CouplingError> {
        let z_low = self
            .surface_x
            .iter()
            .map(|x| x[2])
            .fold(f64::INFINITY, f64::min);
        let r_max = self
            .surface_x
            .iter()
            .map(|x| (x[0] * x[0] + x[1] * x[1]).sqrt())
            .fold(0.0, f64::max);
        self.apex_descent_max_m = self.apex_descent_max_m.max(self.z_apex_start_m - z_low);
        self.wall_radius_max_m = self.wall_radius_max_m.max(r_max);
        let clearance = layout::grid_clearance(
            &self.layout.grid,
            &self.surface_x,
            &self.surface_nodes,
            &self.structure.model.mesh.nodes,
            self.setup.clearance_needed_m(),
            self.steps,
            self.time_s,
        )?;
        self.grid_clearance_min_m = self.grid_clearance_min_m.min(clearance);
        Ok(())
    }

    fn record_sample(&mut self, p_ao: f64, p_lv: f64, q: f64) {
        let (rot, _) = self.rotation_deg();
        self.series.ejected_every_step_m3 = Some(self.outflow_integral_m3);
        self.series.push(Sample {
            time_s: self.time_s,
            lv_pressure_pa: p_lv,
            aortic_pressure_pa: p_ao,
            lv_volume_m3: self.cavity_volume_m3(),
            outflow_m3_s: q,
            valve_open: self.valve.is_open(),
            valve_open_area: self.layout.valve_cells_open(&self.fluid) as f64
                / self.layout.valve_cells.len() as f64,
            rotation_rad: rot.to_radians(),
        });
    }

    /// Time series, particles, low-velocity fraction, WSS.
    fn sample(&mut self, r: SystoleStep) -> Result<(), CouplingError> {
        self.record_sample(r.aortic_pressure_pa, r.lv_pressure_pa, r.outflow_m3_s);
        // particles: RK2 between the last sampled field and this one
        std::mem::swap(&mut self.velocity_now, &mut self.velocity_then);
        self.fluid.velocity_field_m_s(&mut self.velocity_now);
        let grid = self.layout.grid;
        let interval = self.setup.sample_interval_steps as f64 * self.dt_s();
        let outlet = self.outlet;
        {
            let then = GridVelocity {
                grid: &grid,
                velocity_m_s: &self.velocity_then,
            };
            let now = GridVelocity {
                grid: &grid,
                velocity_m_s: &self.velocity_now,
            };
            self.tracers
                .advect(interval, &then, &now, |x| outlet.has_left(x))?;
        }
        let now = GridVelocity {
            grid: &grid,
            velocity_m_s: &self.velocity_now,
        };
        let lvf = self
            .tracers
            .low_velocity_fraction(&now, self.setup.low_velocity_threshold_m_s);
        self.low_velocity_series.push((r.time_s, lvf));
        if self.valve.is_open() {
            self.peak_ejection.take(r.time_s, lvf, &self.tracers, &now);
        }
        if r.outflow_m3_s > self.peak_outflow_m3_s {
            self.peak_outflow_m3_s = r.outflow_m3_s;
            self.peak_outflow.take(r.time_s, lvf, &self.tracers, &now);
        }
        // WSS on the endocardium, integrated while the valve is open
        vertex_normals(&self.surface_x, &self.triangles, &mut self.normals);
        match self.wall_layer.as_mut() {
            None => {
                let sampler = FluidStress {
                    fluid: &self.fluid,
                    grid: &grid,
                };
                wall_shear_stress(
                    &sampler,
                    self.probes,
                    &self.surface_x,
                    &self.normals,
                    &mut self.wss_pa,
                )?;
            }
            Some(layer) => {
                let l = &mut self.layer_scratch;
                principal_curvatures(
                    &self.surface_x,
                    &self.normals,
                    &self.neighbours,
                    &mut l.curvatures_1_m,
                );
                let v = self.structure.velocities();
                for (w, &node) in l.wall_velocity_m_s.iter_mut().zip(&self.surface_nodes) {
                    *w = v[node];
                }
                let flow = SampledFlow {
                    fluid: &self.fluid,
                    velocity: GridVelocity {
                        grid: &grid,
                        velocity_m_s: &self.velocity_now,
                    },
                    z_cap_m: self.setup.z_cap_m,
                };
                // the plate in the cap plane is a wall too: probes stay the
                // layer's depth below it (near the basal rim, where the
                // endocardium meets the plate, the probe then moves along
                // the wall, not away from it)
                let depth = layer.depth_m();
                probe_points(&self.surface_x, &self.normals, depth, &mut l.probes_m);
                let z_max = self.setup.z_cap_m - depth;
                for p in l.probes_m.iter_mut() {
                    p[2] = p[2].min(z_max);
                }
                // a probe outside the lattice (none in these layouts) takes
                // the wall's velocity: no shear from it
                sample_outer_flow(
                    &flow,
                    self.setup.fluid.dx_m,
                    self.setup.fluid.density_kg_m3,
                    [0.0; 3],
                    &l.probes_m,
                    &self.normals,
                    &l.wall_velocity_m_s,
                    &mut l.outer_velocity_m_s,
                    &mut l.drive_m_s2,
                );
                layer.advance(
                    r.time_s,
                    &LayerInputs {
                        normals: &self.normals,
                        curvatures_1_m: &l.curvatures_1_m,
                        wall_velocity_m_s: &l.wall_velocity_m_s,
                        outer_velocity_m_s: &l.outer_velocity_m_s,
                        drive_m_s2: &l.drive_m_s2,
                    },
                    &mut self.wss_pa,
                )?;
            }
        }
        if self.valve.is_open() {
            self.shear.sample(r.time_s, &self.wss_pa)?;
        }
        Ok(())
    }

    /// Time-averaged WSS [Pa] per surface vertex over the ejection so far
    /// (zeros before the valve opened).
    pub fn tawss_pa(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.surface_x.len()];
        if self.shear.duration_s() > 0.0 {
            self.shear.tawss_pa(&mut out);
        }
        out
    }

    /// Oscillatory shear index per surface vertex.
    pub fn osi(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.surface_x.len()];
        if self.shear.duration_s() > 0.0 {
            self.shear.osi(&mut out);
        }
        out
    }

    /// Endocardial area fraction with TAWSS below the case's threshold.
    pub fn low_tawss_area_fraction(&self) -> f64 {
        let areas = self.surface_vertex_areas();
        area_fraction_below(&self.tawss_pa(), &areas, self.setup.tawss_threshold_pa)
    }

    /// Run to the end time, calling `each` after every step.
    pub fn run(
        &mut self,
        mut each: impl FnMut(&Self, &SystoleStep) -> Result<(), CouplingError>,
    ) -> Result<(), CouplingError> {
        let n = self.total_steps();
        while self.steps < n {
            let r = self.step()?;
            each(self, &r)?;
        }
        Ok(())
    }
}

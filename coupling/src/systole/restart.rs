//! The restart state of a systolic run: everything that changes from step
//! to step, so that a run stopped after step $n$ and resumed from its
//! restart state takes the same steps $n + 1, n + 2, \dots$ bit for bit as
//! the run that never stopped.
//!
//! [`Systole::restart_state`] takes it; [`Systole::resume`] puts it into a
//! run built anew from the same [`super::SystoleSetup`] (the geometry, the
//! lattice, the markers and the structure's mesh are rebuilt, not stored).
//! What is stored:
//! - the fluid: populations, the WALE velocity history, the step counter,
//!   cell kinds (the valve's state) and the open-boundary values
//!   ([`lbm::FluidCheckpoint`]);
//! - the structure: positions, velocities and the explicit integrator's
//!   history ([`fe::solver::explicit::ExplicitCheckpoint`]);
//! - the interface iteration: the last converged velocities, the
//!   predictor's history and the accelerator's state
//!   ([`crate::fsi::CouplingStep`]);
//! - the valve, the aortic load (a Windkessel's capacitor), the exterior
//!   pressure filter, the tracers, the two velocity fields the tracers are
//!   advected between, the TAWSS integrals, the time series and every
//!   running extreme the summary reports.
//!
//! - the markers' forces of the last forcing stage, from which a
//!   warm-started forcing starts the next step
//!   ([`crate::ib::DirectForcing::warm_start`]).
//!
//! The immersed boundary's force field is not stored: the forcing stage
//! rebuilds it at the next step, as it does every step.
//! Serialization (the file format) is the caller's.

use super::{ParticleSnapshot, Systole, SystoleStep, SystoleTimes};
use crate::aortic::AorticLoad;
use crate::error::{CouplingError, length, structure_error};
use crate::fsi::CouplingStep;
use crate::metrics::TimeSeries;
use crate::particles::Tracers;
use crate::valve::Valve;
use crate::wall_layer::WallLayer;
use crate::wss::ShearAccumulator;
use fe::solver::explicit::ExplicitCheckpoint;
use lbm::FluidCheckpoint;
use lbm::real::Storage;

/// Everything of a [`Systole`] that a step changes (see the module doc).
#[derive(Debug, serde::Serialize, serde::Deserialize)]
#[serde(bound = "T: Storage")]
pub struct SystoleRestart<T: Storage> {
    fluid: FluidCheckpoint<T>,
    structure: ExplicitCheckpoint,
    coupling: CouplingStep,
    valve: Valve,
    valve_changed_s: f64,
    aortic: AorticLoad,
    tracers: Tracers,
    velocity_now: Vec<f64>,
    velocity_then: Vec<f64>,
    shear: ShearAccumulator,
    wss_pa: Vec<[f64; 3]>,
    wall_layer: Option<WallLayer>,
    exterior_pressure_pa: f64,
    exterior_stage_pa: [f64; 2],
    series: TimeSeries,
    low_velocity_series: Vec<(f64, f64)>,
    peak_ejection: ParticleSnapshot,
    peak_outflow: ParticleSnapshot,
    peak_outflow_m3_s: f64,
    time_s: f64,
    steps: u64,
    last: Option<SystoleStep>,
    times: SystoleTimes,
    initial_volume_m3: f64,
    volume_at_opening_m3: Option<f64>,
    iterations_total: u64,
    max_iterations_seen: usize,
    max_residual_seen: f64,
    apex_descent_max_m: f64,
    wall_radius_max_m: f64,
    grid_clearance_min_m: f64,
    z_apex_start_m: f64,
    outflow_integral_m3: f64,
    marker_force_n: Vec<[f64; 3]>,
}

impl<T: Storage> SystoleRestart<T> {
    /// Simulated time of the state [s].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Coupling steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

impl<T: Storage> Systole<T> {
    /// A copy of the run's changing state (about the size of the
    /// population array plus two velocity fields).
    pub fn restart_state(&self) -> SystoleRestart<T> {
        let mut structure = ExplicitCheckpoint::default();
        self.structure.save_checkpoint(&mut structure);
        SystoleRestart {
            fluid: self.fluid.checkpoint(),
            structure,
            coupling: self.coupling.clone(),
            valve: self.valve,
            valve_changed_s: self.valve_changed_s,
            aortic: self.aortic.clone(),
            tracers: self.tracers.clone(),
            velocity_now: self.velocity_now.clone(),
            velocity_then: self.velocity_then.clone(),
            shear: self.shear.clone(),
            wss_pa: self.wss_pa.clone(),
            wall_layer: self.wall_layer.clone(),
            exterior_pressure_pa: self.exterior_pressure_pa,
            exterior_stage_pa: self.exterior_stage_pa,
            series: self.series.clone(),
            low_velocity_series: self.low_velocity_series.clone(),
            peak_ejection: self.peak_ejection.clone(),
            peak_outflow: self.peak_outflow.clone(),
            peak_outflow_m3_s: self.peak_outflow_m3_s,
            time_s: self.time_s,
            steps: self.steps,
            last: self.last,
            times: self.times,
            initial_volume_m3: self.initial_volume_m3,
            volume_at_opening_m3: self.volume_at_opening_m3,
            iterations_total: self.iterations_total,
            max_iterations_seen: self.max_iterations_seen,
            max_residual_seen: self.max_residual_seen,
            apex_descent_max_m: self.apex_descent_max_m,
            wall_radius_max_m: self.wall_radius_max_m,
            grid_clearance_min_m: self.grid_clearance_min_m,
            z_apex_start_m: self.z_apex_start_m,
            outflow_integral_m3: self.outflow_integral_m3,
            marker_force_n: self.wall.forcing.marker_force_n.clone(),
        }
    }

    /// Continue from `state`, taken from a run of the same setup. A state
    /// of another lattice, mesh, surface or field size is refused
    /// ([`CouplingError::Length`], or the solvers' own checks) and leaves
    /// this run unchanged.
    pub fn resume(&mut self, state: SystoleRestart<T>) -> Result<(), CouplingError> {
        let nv = self.surface_nodes.len();
        let field = self.velocity_now.len();
        length(
            "restart interface nodes",
            state.coupling.interface_nodes(),
            nv,
        )?;
        length("restart wall shear stress", state.wss_pa.len(), nv)?;
        length(
            "restart wall layers (0: the extrapolated WSS model)",
            state.wall_layer.as_ref().map_or(0, |l| l.vertices()),
            self.wall_layer.as_ref().map_or(0, |l| l.vertices()),
        )?;
        length(
            "restart TAWSS integrals",
            state.shear.integral_magnitude.len(),
            self.shear.integral_magnitude.len(),
        )?;
        length("restart velocity field", state.velocity_now.len(), field)?;
        length(
            "restart previous velocity field",
            state.velocity_then.len(),
            field,
        )?;
        length(
            "restart tracer states",
            state.tracers.state.len(),
            state.tracers.position_m.len(),
        )?;
        length(
            "restart marker forces",
            state.marker_force_n.len(),
            self.wall.markers.len(),
        )?;
        let mut structure_before = ExplicitCheckpoint::default();
        self.structure.save_checkpoint(&mut structure_before);
        self.structure
            .restore_checkpoint(&state.structure)
            .map_err(structure_error)?;
        if let Err(e) = self.fluid.restore_checkpoint(&state.fluid) {
            self.structure
                .restore_checkpoint(&structure_before)
                .map_err(structure_error)?;
            return Err(crate::error::fluid_error(e));
        }
        self.coupling = state.coupling;
        self.valve = state.valve;
        self.valve_changed_s = state.valve_changed_s;
        self.aortic = state.aortic;
        self.tracers = state.tracers;
        self.velocity_now = state.velocity_now;
        self.velocity_then = state.velocity_then;
        self.shear = state.shear;
        self.wss_pa = state.wss_pa;
        self.wall_layer = state.wall_layer;
        self.exterior_pressure_pa = state.exterior_pressure_pa;
        self.exterior_stage_pa = state.exterior_stage_pa;
        self.series = state.series;
        self.low_velocity_series = state.low_velocity_series;
        self.peak_ejection = state.peak_ejection;
        self.peak_outflow = state.peak_outflow;
        self.peak_outflow_m3_s = state.peak_outflow_m3_s;
        self.time_s = state.time_s;
        self.steps = state.steps;
        self.last = state.last;
        self.times = state.times;
        self.initial_volume_m3 = state.initial_volume_m3;
        self.volume_at_opening_m3 = state.volume_at_opening_m3;
        self.iterations_total = state.iterations_total;
        self.max_iterations_seen = state.max_iterations_seen;
        self.max_residual_seen = state.max_residual_seen;
        self.apex_descent_max_m = state.apex_descent_max_m;
        self.wall_radius_max_m = state.wall_radius_max_m;
        self.grid_clearance_min_m = state.grid_clearance_min_m;
        self.z_apex_start_m = state.z_apex_start_m;
        self.outflow_integral_m3 = state.outflow_integral_m3;
        self.wall.forcing.marker_force_n = state.marker_force_n;
        for (x, &n) in self.surface_x.iter_mut().zip(&self.surface_nodes) {
            *x = self.structure.positions()[n];
        }
        Ok(())
    }
}

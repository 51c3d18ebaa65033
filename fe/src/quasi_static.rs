//! Quasi-static explicit dynamics of a built myocardium: the seeds'
//! procedure (Abaqus/Explicit: a ramped activation, the kinetic energy kept
//! a small fraction of the internal energy, mass scaling).
//!
//! The activation follows the smooth step
//!
//! $$ \lambda(t) = 3\tau^2 - 2\tau^3, \qquad \tau = \min(t / T_{ramp}, 1), $$
//!
//! (zero rate at both ends, so the ramp excites less than a linear one), and
//! is then held while mass-proportional damping $\alpha$ [1/s] takes out
//! what motion is left, up to $T_{hold}$, until the state is at rest:
//! out-of-balance force below `equilibrium_tolerance` of $R_0$ and kinetic
//! energy below `kinetic_tolerance` of the internal energy, at two instants
//! $0.1\,T_{ramp}$ apart between which no node moved more than $10^{-3}$ of
//! the largest displacement (a heavily damped wall creeping into a crease
//! meets both tolerances at one instant and goes on moving). $R_0$ [N] is
//! the out-of-balance force of the full activation on the undeformed wall,
//! the force scale the static solver's first Newton residual would give.
//! The central-difference integration of [`crate::solver::explicit`] passes
//! through buckles and creases where Newton's load path ends, and the
//! self-contact keeps a fold from passing through itself. Mass scaling only
//! sets how fast the ramp may be: the end state does not depend on the mass
//! once it is at rest.
//!
//! What the run reports ([`QuasiStaticReport`]) is what says whether the end
//! state is an equilibrium: the out-of-balance ratio, the kinetic fraction
//! during the ramp and at the end, and the added mass.

use std::time::Instant;

use crate::error::{FeError, StepFailure, check_range};
use crate::myocardium::{BuiltMyocardium, MyocardiumResult};
use crate::solver::explicit::{EnergySample, ExplicitDynamics, ExplicitSettings};

/// Settings of [`BuiltMyocardium::solve_quasi_static`] (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStaticSettings {
    /// Activation ramp $T_{ramp}$ [s].
    pub ramp_time_s: f64,
    /// Longest hold at full activation [s], at least a tenth of the ramp
    /// (the rest test's confirmation window).
    pub hold_time_s: f64,
    /// Mass-proportional damping $\alpha$ [1/s].
    pub damping_per_s: f64,
    /// Mass scaling target step [s] (None: the wall's own stable step).
    pub target_time_step_s: Option<f64>,
    /// Fraction of the stable step used, in (0, 1].
    pub time_step_safety: f64,
    /// Steps between self-contact searches (>= 1).
    pub contact_search_interval: usize,
    /// At rest: out-of-balance force below this fraction of $R_0$ ...
    pub equilibrium_tolerance: f64,
    /// ... and kinetic energy below this fraction of the internal energy.
    pub kinetic_tolerance: f64,
    /// Steps between energy-history samples.
    pub history_interval: usize,
}

impl Default for QuasiStaticSettings {
    fn default() -> Self {
        Self {
            ramp_time_s: 0.4,
            hold_time_s: 0.4,
            damping_per_s: 60.0,
            target_time_step_s: Some(1.0e-5),
            time_step_safety: 0.8,
            contact_search_interval: 10,
            equilibrium_tolerance: 1.0e-3,
            kinetic_tolerance: 1.0e-4,
            history_interval: 100,
        }
    }
}

impl QuasiStaticSettings {
    fn validate(&self) -> Result<(), FeError> {
        let pos = |name, v: f64| check_range(name, v, 0.0, f64::INFINITY, false, false, "> 0");
        pos("quasi_static ramp_time_s", self.ramp_time_s)?;
        check_range(
            "quasi_static hold_time_s",
            self.hold_time_s,
            CONFIRMATION * self.ramp_time_s,
            f64::INFINITY,
            true,
            false,
            ">= a tenth of ramp_time_s (the rest test's confirmation window)",
        )?;
        check_range(
            "quasi_static damping_per_s",
            self.damping_per_s,
            0.0,
            f64::INFINITY,
            true,
            false,
            ">= 0",
        )?;
        if let Some(t) = self.target_time_step_s {
            pos("quasi_static target_time_step_s", t)?;
        }
        pos(
            "quasi_static equilibrium_tolerance",
            self.equilibrium_tolerance,
        )?;
        pos("quasi_static kinetic_tolerance", self.kinetic_tolerance)?;
        for (name, v) in [
            (
                "quasi_static contact_search_interval",
                self.contact_search_interval,
            ),
            ("quasi_static history_interval", self.history_interval),
        ] {
            check_range(name, v as f64, 1.0, 1e9, true, true, ">= 1")?;
        }
        Ok(())
    }
}

/// How a quasi-static run went.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiStaticReport {
    pub steps: usize,
    /// Time step at the end [s].
    pub time_step_s: f64,
    /// Simulated time [s].
    pub time_s: f64,
    /// Mass added by mass scaling over the physical mass.
    pub added_mass_fraction: f64,
    /// $R_0$ [N].
    pub reference_force_n: f64,
    /// Out-of-balance force at the end over $R_0$.
    pub out_of_balance_ratio: f64,
    /// Largest kinetic over internal energy in the second half of the ramp.
    pub ramp_kinetic_fraction: f64,
    /// Kinetic over internal energy at the end.
    pub final_kinetic_fraction: f64,
    /// Whether the end state met both tolerances.
    pub at_rest: bool,
    /// Self-contact pairs engaged at the end.
    pub contact_pairs: usize,
    pub wall_s: f64,
    /// Energies every `history_interval` steps.
    pub history: Vec<EnergySample>,
}

/// The confirmation window of the rest test, as a fraction of the ramp.
const CONFIRMATION: f64 = 0.1;
/// The largest nodal motion over the window, as a fraction of the largest
/// displacement, that still counts as rest.
const CREEP: f64 = 1e-3;

/// The error of a failed step, with the activation reached and its likely cause.
fn failed(ex: &ExplicitDynamics, e: FeError) -> FeError {
    let likely = match &e {
        FeError::ExplicitFailed {
            cause: StepFailure::InvertedElement { .. },
            ..
        } => {
            "the wall is crushed or creases there (under a large free strain at the apex pole; on fine \
             meshes at a fold of the compressed endocardium, cases/README.md 'Quasi-static explicit \
             dynamics'); these elements reach no equilibrium past this activation: a coarser mesh, a \
             lower activation or a smaller free strain"
        }
        FeError::ExplicitFailed {
            cause: StepFailure::NonFinite { .. },
            ..
        } => "an unstable step: a smaller mass-scaling target step (time.dt_s)",
        _ => "see the cause",
    };
    FeError::QuasiStaticFailed {
        activation: ex.load_factor(),
        cause: Box::new(e),
        likely,
    }
}

fn largest_distance(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

impl BuiltMyocardium {
    /// Solves the built model by quasi-static explicit dynamics (see
    /// [`crate::quasi_static`]) and evaluates volume, pressure and rotations.
    pub fn solve_quasi_static(
        &self,
        settings: &QuasiStaticSettings,
    ) -> Result<(MyocardiumResult, QuasiStaticReport), FeError> {
        settings.validate()?;
        let t0 = Instant::now();
        let mut ex = ExplicitDynamics::new(
            self.model.clone(),
            ExplicitSettings {
                time_step_safety: settings.time_step_safety,
                target_time_step: settings.target_time_step_s,
                mass_damping_per_s: settings.damping_per_s,
                self_contact_search_interval: settings.contact_search_interval,
                ..Default::default()
            },
        )?;
        // R0: the full activation's out-of-balance force on the undeformed wall
        ex.set_load_factor(1.0);
        ex.refresh_forces()?;
        let r0 = ex.out_of_balance_n();
        ex.set_load_factor(0.0);
        ex.refresh_forces()?;
        if r0.is_nan() || r0 <= 0.0 {
            return Err(FeError::InvalidParameter {
                name: "quasi-static reference force R0 [N] (no activation?)",
                value: r0,
                allowed: "> 0",
            });
        }
        let ramp = settings.ramp_time_s;
        let load = move |t: f64| {
            let tau = (t / ramp).min(1.0);
            tau * tau * (3.0 - 2.0 * tau)
        };
        let chunk = settings.history_interval;
        let mut history = vec![ex.energy];
        // the blocked cavity's pressure over the ramp, as the static solver
        // records it per load step (the peak of a wall that gives way)
        let cavity = self.model.blocked_cavity();
        let mut pressures = Vec::new();
        let mut record_pressure = |ex: &ExplicitDynamics| {
            if let Some(c) = cavity {
                let v = crate::cavity::volume(&c.faces, ex.positions(), c.z_cap_m);
                pressures.push((load(ex.time_s), c.pressure(v)));
            }
        };
        let mut ramp_kinetic = 0.0f64;
        let kinetic_fraction =
            |e: &EnergySample| e.kinetic_j / e.internal_j.abs().max(f64::MIN_POSITIVE);
        while ex.time_s < ramp {
            ex.run_steps(chunk, load).map_err(|e| failed(&ex, e))?;
            history.push(ex.energy);
            record_pressure(&ex);
            if ex.time_s > 0.5 * ramp {
                ramp_kinetic = ramp_kinetic.max(kinetic_fraction(&ex.energy));
            }
        }
        let end = ex.time_s + settings.hold_time_s;
        let rested = |ex: &ExplicitDynamics| {
            ex.out_of_balance_n() < settings.equilibrium_tolerance * r0
                && kinetic_fraction(&ex.energy) < settings.kinetic_tolerance
        };
        // at rest twice, a confirmation window apart, with no node moving
        // more than `CREEP` of the largest displacement in between: a
        // heavily damped wall creeping towards a crease meets both
        // tolerances at one instant and goes on moving
        let window = CONFIRMATION * ramp;
        let reference = &self.model.mesh.nodes;
        // the state where the tolerances were first met (time, positions)
        let mut marked: Vec<[f64; 3]> = ex.positions().to_vec();
        let mut marked_at: Option<f64> = None;
        let mut at_rest = false;
        while ex.time_s < end {
            if !rested(&ex) {
                marked_at = None;
            } else if marked_at.is_none_or(|t| ex.time_s >= t + window) {
                if marked_at.is_some() {
                    let moved = largest_distance(&marked, ex.positions());
                    if moved <= CREEP * largest_distance(reference, ex.positions()) {
                        at_rest = true;
                        break;
                    }
                }
                marked.copy_from_slice(ex.positions());
                marked_at = Some(ex.time_s);
            }
            ex.run_steps(chunk, load).map_err(|e| failed(&ex, e))?;
            history.push(ex.energy);
            record_pressure(&ex);
        }
        let report = QuasiStaticReport {
            steps: ex.steps,
            time_step_s: ex.dt_s,
            time_s: ex.time_s,
            added_mass_fraction: ex.added_mass_kg / ex.total_mass_kg,
            reference_force_n: r0,
            out_of_balance_ratio: ex.out_of_balance_n() / r0,
            ramp_kinetic_fraction: ramp_kinetic,
            final_kinetic_fraction: kinetic_fraction(&ex.energy),
            at_rest,
            contact_pairs: ex.contact.active_pairs,
            wall_s: t0.elapsed().as_secs_f64(),
            history,
        };
        let mut solution = ex.solution();
        solution.stats.contact_active_pairs = ex.contact.active_pairs;
        solution.stats.contact_max_overlap_m = ex.contact.max_overlap_m;
        solution.stats.cavity_pressure_history_pa = pressures;
        Ok((self.evaluate(solution), report))
    }
}

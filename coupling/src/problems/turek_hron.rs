//! The Turek-Hron FSI benchmark (Turek and Hron 2006, "Proposal for
//! numerical benchmarking of fluid-structure interaction between an elastic
//! object and laminar incompressible flow"), quasi-2D: the lattice is
//! periodic in $z$ and a few nodes thick.
//!
//! # Set-up
//!
//! - Channel $[0, 2.5] \times [0, 0.41]$ m, no-slip walls at $y = 0$ and
//!   $y = 0.41$ (half-way bounce-back), parabolic inflow
//!   $u(y) = 1.5\,\bar U\,\frac{4 y (H - y)}{H^2}$ on $x = 0$ (velocity NEE)
//!   with the benchmark's start ramp $\bar U(t) = \bar U\,\tfrac12(1 - \cos\frac{\pi t}{2})$
//!   for $t < 2$ s, zero pressure on $x = 2.5$ (pressure NEE).
//! - Rigid cylinder, centre (0.2, 0.2), radius 0.05: a curved solid
//!   obstacle (Bouzidi interpolated bounce-back at the exact wall distance,
//!   [`lbm::Fluid::add_curved_obstacle`]); its force by momentum exchange.
//!   The flag's kernels are restricted to fluid nodes where they reach into
//!   the cylinder ([`crate::ib::Stencils::restrict_to_fluid`]).
//! - Elastic flag $0.35 \times 0.02$ m: $x \in [x_r, 0.6]$, $y \in [0.19, 0.21]$,
//!   $x_r = 0.2 + \sqrt{r^2 - 0.01^2}$ (its corners on the cylinder), left
//!   end clamped. Point A is the tail midpoint (0.6, 0.2).
//! - Flag model: `fe` hex8 (Q1/P0) mesh of the flag extruded over the
//!   periodic depth, one element through $z$, the $z$ displacement of every
//!   node fixed (plane strain). **Material:** the benchmark's solid is
//!   St Venant-Kirchhoff; this uses `fe`'s compressible neo-Hookean with the
//!   same small-strain constants ($\mu_s$, $\nu_s$, so
//!   $E = 2\mu_s(1 + \nu_s)$). The two agree to first order in the strain;
//!   FSI1's largest strains are about $10^{-3}$ (differences of that
//!   relative order), FSI3's a few per cent.
//! - The wetted flag surface (the faces $y = 0.19$, $y = 0.21$ and
//!   $x = 0.6$; not the clamped end nor the $z$ faces) is the immersed
//!   wall ([`ImmersedWall`]: its quads split into triangles, markers about
//!   one lattice spacing apart, Peskin 4-point, multi-direct forcing). The
//!   flag's interior is fictitious fluid.
//!
//! # Coupling
//!
//! One [`CouplingStep`] per fluid step, as in the systolic run
//! (`coupling::systole`): the fluid pass places the markers at the
//! mid-step position $\mathbf x^n + \tfrac12\Delta t\,\mathbf w_k$, forces the
//! iterate velocity $\mathbf w_k$, streams and collides, and returns the
//! traction per surface node; the structure pass advances the explicit FE
//! flag over $\Delta t$ (sub-cycled at its own stable step, no mass scaling
//! unless asked) and returns $\tilde{\mathbf w}_k = (\mathbf x^{n+1} - \mathbf x^n)/\Delta t$;
//! IQN-ILS relaxes.
//!
//! **Internal mass.** The fictitious fluid inside the flag follows the
//! wall, so the marker load $-\mathbf F_{IB}$ is the outer traction minus the
//! rate of change of the inner fluid's momentum $\dot{\mathbf P}_{in}$: the
//! flag would carry the inner fluid's mass on top of its own (density
//! $\rho_s + \rho_f$, twice FSI3's). With `internal_mass_correction` each
//! fluid pass measures the inner momentum on the lattice,
//! $\mathbf P_{in} = \sum_c \phi_c\,\rho_c\mathbf u_c\,h^3$ with $\phi_c$ the exact
//! area fraction of the node's cell inside the deformed flag (one
//! quadrilateral per FE column, clipped against the cell square), per
//! column, at the start of the step and at the end of the pass, and adds
//! $(\mathbf P^{n+1}_{in} - \mathbf P^n_{in})/\Delta t$ back to the column's surface
//! nodes (Suzuki and Inamuro 2011 use the same volume integral). It
//! vanishes in a true steady state, but it is on in every set-up: at
//! $D = 20h$ without it the flag's measured lift drifted from 0.79 N/m
//! (t = 6 s) to 0.94 (8 s) and 1.47 (10 s) while uy(A) stayed at
//! 8.11e-4 m: a marker load that does not bend the flag, most likely the
//! inner fluid's momentum change; with the correction the same run
//! settled at t = 7.8 s with the lift at 0.783 N/m (whether it stays
//! there after 10 s was not run).
//! A first version that assumed the inner fluid moves with the FE nodes
//! ($\rho_f V_a \dot{\mathbf w}_a$ per node) was unstable (FSI1, $D = 20h$,
//! blow-up by t = 0.34 s): for modes the inner fluid cannot follow
//! (squeezing the thickness, zig-zags at the FE scale) it leaves the flag
//! with net mass $\rho_s - \rho_f = 0$.
//!
//! # Measured
//!
//! Drag and lift per unit depth: (cylinder momentum-exchange force + flag
//! hydrodynamic force) / depth, the flag's being the marker loads plus the
//! internal-mass term. The displacement of point A from the FE nodes at
//! the tail midpoint (mean over the two $z$ layers). FSI1: the values of a
//! steady state (mean over the last window once the run has settled);
//! FSI3: mean, amplitude and frequency of the periodic state
//! ([`Oscillation::of`]).
//!
//! # Results (FSI1, [`TurekHronSetup::fsi1`])
//!
//! With the curved cylinder (interpolated bounce-back):
//!
//! | D/h | grid | settled at | drag N/m | lift N/m | uy(A) m | ux(A) m | wall s (loaded) |
//! |---|---|---|---|---|---|---|---|
//! | 10 | 251 x 43 x 1 | 8.27 s | 15.563 (+8.9 %) | 0.7915 (+3.6 %) | 7.898e-4 (-3.8 %) | 3.441e-5 (+52 %) | 155 |
//! | 20 | 501 x 84 x 1 | 7.77 s | 14.868 (+4.0 %) | 0.7722 (+1.1 %) | 7.980e-4 (-2.8 %) | 2.902e-5 (+28 %) | 242 |
//! | $2v_{20} - v_{10}$ | | | 14.173 (-0.9 %) | 0.7529 (-1.4 %) | 8.061e-4 (-1.8 %) | 2.363e-5 (+4.1 %) | |
//! | reference | | | 14.295 | 0.7638 | 8.209e-4 | 2.27e-5 | |
//!
//! With the staircase cylinder the D = 10 h and 20 h drags were 15.778
//! (+10.4 %) and 15.036 (+5.2 %). The drag and lift errors about halve
//! from $D = 10h$ to $20h$ (first order, as the immersed boundary is; the
//! flag is 2 and 4 spacings thick); the last row assumes that order, which
//! uy(A) does not follow as clearly (-3.8 % to -2.8 %). At $D = 20h$ a step costs 1.96 coupling
//! iterations on average; the FE flag takes 40 % of the wall time, the
//! fluid passes 37 %, checkpoints 12 %.
//!
//! # Results (FSI3, [`TurekHronSetup::fsi3`])
//!
//! 10 s from rest (the 2 s ramp, then the free oscillation; 35 x 4 FE
//! elements, see [`TurekHronSetup::fsi3`] for why), the periodic state
//! over t = 8-10 s by [`Oscillation::of`]; mean +- amplitude [frequency],
//! the errors of a mean smaller than its amplitude (uy, lift) in per cent
//! of the amplitude, as `systole validate --full turek-hron-fsi3` checks
//! them (2026-12-24, one thread each, two runs side by side):
//!
//! | | D = 10 h (251 x 43, 60,000 steps) | D = 20 h (501 x 84, 120,000 steps) | reference |
//! |---|---|---|---|
//! | ux(A) m | -3.053e-3 (+13.5 %) +- 2.898e-3 (+14.5 %) [10.688 Hz, -1.9 %] | -2.666e-3 (-0.9 %) +- 2.456e-3 (-2.9 %) [10.685, -2.0 %] | -2.69e-3 +- 2.53e-3 [10.9] |
//! | uy(A) m | 1.558e-3 (+0.2 %) +- 3.620e-2 (+5.3 %) [5.346, +0.9 %] | 1.472e-3 (0.0 %) +- 3.354e-2 (-2.5 %) [5.344, +0.8 %] | 1.48e-3 +- 3.438e-2 [5.3] |
//! | drag N/m | 574.8 (+25.7 %) +- 31.25 (+37.9 %) [10.709, -1.8 %] | 481.0 (+5.2 %) +- 21.02 (-7.2 %) [10.689, -1.9 %] | 457.3 +- 22.66 [10.9] |
//! | lift N/m | -5.50 (-5.2 %) +- 174.3 (+16.4 %) [5.347, +0.9 %] | 0.60 (-1.1 %) +- 152.0 (+1.5 %) [5.344, +0.8 %] | 2.22 +- 149.78 [5.3] |
//! | coupling iterations per step, wall | 8.40, 1358 s | 6.09, 2629 s | |
//!
//! At $D = 20h$ every figure is within 10 % (the largest: the drag
//! amplitude -7.2 %, the drag mean +5.2 %); at $D = 10h$, a flag two
//! spacings thick, the drag is 26 % high and the lift's and ux(A)'s
//! amplitudes 15-16 %, while uy(A) is within 5.3 % and every frequency
//! within 2 %. The frequencies are 1-2 % off the reference's at both
//! resolutions and the flag is 4.7 % too stiff in bending (locking), about
//! +2.3 % on its frequency: part of the frequency error is not the fluid's.
//! The window's choice matters little: over t = 6-10 s the D = 20 h errors
//! move by at most half a percentage point (drag amplitude -6.7 %).
//!
//! **A transient at $D = 20h$.** Between t = 1 and 4.5 s the forces (not
//! the flag: over t = 3-4 s uy(A) has 2e-8 of its variance above 30 Hz) carried an
//! alternation from one step to the next, at the lattice's Nyquist
//! frequency 6 kHz: its rms grew from 1.4 N/m (1-1.5 s) to 310 N/m
//! (3.5-4 s) and fell back to 0.4 N/m by t = 5 s, where it stays (also
//! 0.4 N/m at $D = 10h$, which never showed the growth). Its cause is not
//! known; the measured window lies well after it.
//!
//! # Results (FSI2, [`TurekHronSetup::fsi2`], the stretch case)
//!
//! 15 s from rest, t = 13-15 s (the swing saturated by t = 13 s at
//! $D = 10h$ and 11 s at $20h$), one thread each beside other runs
//! (2026-12-24):
//!
//! | | D = 10 h (294 s) | D = 20 h (955 s) | reference |
//! |---|---|---|---|
//! | ux(A) m | -1.269e-2 (-13.0 %) +- 1.135e-2 (-8.8 %) [3.854 Hz, +1.4 %] | -1.298e-2 (-11.0 %) +- 1.137e-2 (-8.6 %) [3.890, +2.4 %] | -1.458e-2 +- 1.244e-2 [3.8] |
//! | uy(A) m | 1.23e-3 (0.0 % of amp.) +- 7.592e-2 (-5.8 %) [1.927, -3.7 %] | 1.25e-3 (0.0 %) +- 7.636e-2 (-5.3 %) [1.944, -2.8 %] | 1.23e-3 +- 8.06e-2 [2.0] |
//! | drag N/m | 244.6 (+17.1 %) +- 94.7 (+28.4 %) [3.859, +1.5 %] | 215.6 (+3.3 %) +- 82.0 (+11.2 %) [3.885, +2.2 %] | 208.83 +- 73.75 [3.8] |
//! | lift N/m | 2.16 (+0.5 %) +- 223.6 (-4.5 %) [1.927, -3.7 %] | 0.92 (0.0 %) +- 216.8 (-7.4 %) [1.944, -2.8 %] | 0.88 +- 234.2 [2.0] |
//! | coupling iterations per step | 2.33 | 1.58 | |
//!
//! At $D = 20h$ two figures are just outside 10 %: ux(A)'s mean (-11.0 %)
//! and the drag's amplitude (+11.2 %). The tail's shortening ux(A) goes
//! with the square of its swing, so the swing's -5.3 % accounts for about
//! -10.6 % of it. FSI2 is therefore not a `systole validate` problem; run
//! it with `cargo run --release -p coupling --example turek_hron -- fsi2 20
//! 15`.

use crate::delta::Kernel;
use crate::error::{CouplingError, fluid_error, positive, structure_error};
use crate::explicit_structure::{ExplicitStructure, advanced_positions, timed};
use crate::fsi::{Acceleration, CouplingSettings, CouplingStep, FluidSolver};
use crate::grid::Grid;
use crate::ib::ImmersedWall;
use fe::solver::explicit::{ExplicitCheckpoint, ExplicitDynamics, ExplicitSettings};
use fe::{BoxSpec, Constraint, MaterialSpec, Model, Part};
use lbm::boundary::Face;
use lbm::geometry::Shape;
use lbm::{Fluid, FluidCheckpoint, FluidConfig, LatticeUnits, Operator, PhysicalFluid, TimeStep};
use std::f64::consts::PI;
use std::time::Instant;

/// Channel length [m].
pub const CHANNEL_LENGTH_M: f64 = 2.5;
/// Channel height $H$ [m].
pub const CHANNEL_HEIGHT_M: f64 = 0.41;
/// Cylinder centre (x, y) [m].
pub const CYLINDER_CENTRE_M: [f64; 2] = [0.2, 0.2];
/// Cylinder radius [m].
pub const CYLINDER_RADIUS_M: f64 = 0.05;
/// Flag thickness [m]; its tail is at x = 0.6 m, its axis at y = 0.2 m.
pub const FLAG_THICKNESS_M: f64 = 0.02;
/// Point A, the tail midpoint (x, y) [m].
pub const POINT_A_M: [f64; 2] = [0.6, 0.2];

/// Physical parameters of a benchmark case (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlagCase {
    /// Mean inflow velocity $\bar U$ [m/s] (the peak is $1.5\bar U$).
    pub mean_inflow_m_s: f64,
    pub fluid_density_kg_m3: f64,
    pub fluid_kinematic_viscosity_m2_s: f64,
    pub solid_density_kg_m3: f64,
    /// Shear modulus $\mu_s$ [Pa].
    pub solid_shear_modulus_pa: f64,
    /// Poisson's ratio $\nu_s$.
    pub solid_poisson_ratio: f64,
}

impl FlagCase {
    /// FSI1: steady, Re 20.
    pub const FSI1: FlagCase = FlagCase {
        mean_inflow_m_s: 0.2,
        fluid_density_kg_m3: 1000.0,
        fluid_kinematic_viscosity_m2_s: 1e-3,
        solid_density_kg_m3: 1000.0,
        solid_shear_modulus_pa: 0.5e6,
        solid_poisson_ratio: 0.4,
    };
    /// FSI2: periodic with large deflections, Re 100, a flag ten times
    /// denser than the fluid.
    pub const FSI2: FlagCase = FlagCase {
        mean_inflow_m_s: 1.0,
        fluid_density_kg_m3: 1000.0,
        fluid_kinematic_viscosity_m2_s: 1e-3,
        solid_density_kg_m3: 10_000.0,
        solid_shear_modulus_pa: 0.5e6,
        solid_poisson_ratio: 0.4,
    };
    /// FSI3: periodic, Re 200.
    pub const FSI3: FlagCase = FlagCase {
        mean_inflow_m_s: 2.0,
        fluid_density_kg_m3: 1000.0,
        fluid_kinematic_viscosity_m2_s: 1e-3,
        solid_density_kg_m3: 1000.0,
        solid_shear_modulus_pa: 2.0e6,
        solid_poisson_ratio: 0.4,
    };

    /// $E = 2\mu_s(1 + \nu_s)$ [Pa].
    pub fn youngs_modulus_pa(&self) -> f64 {
        2.0 * self.solid_shear_modulus_pa * (1.0 + self.solid_poisson_ratio)
    }

    /// $Re = \bar U D/\nu$.
    pub fn reynolds(&self) -> f64 {
        self.mean_inflow_m_s * 2.0 * CYLINDER_RADIUS_M / self.fluid_kinematic_viscosity_m2_s
    }
}

/// Reference values (Turek and Hron 2006, as in `shared/REFERENCE.md`).
pub mod reference {
    use super::Oscillation;

    /// FSI1 steady state: ux(A) [m], uy(A) [m], drag [N/m], lift [N/m].
    pub const FSI1_UX_A_M: f64 = 2.27e-5;
    pub const FSI1_UY_A_M: f64 = 8.209e-4;
    pub const FSI1_DRAG_N_M: f64 = 14.295;
    pub const FSI1_LIFT_N_M: f64 = 0.7638;
    /// CFD1 (rigid flag, FSI1's fluid): drag and lift [N/m].
    pub const CFD1_DRAG_N_M: f64 = 14.29;
    pub const CFD1_LIFT_N_M: f64 = 1.119;

    /// FSI2 periodic state: mean, amplitude, frequency.
    pub const FSI2_UX_A: Oscillation = Oscillation {
        mean: -1.458e-2,
        amplitude: 1.244e-2,
        frequency_hz: 3.8,
    };
    pub const FSI2_UY_A: Oscillation = Oscillation {
        mean: 1.23e-3,
        amplitude: 8.06e-2,
        frequency_hz: 2.0,
    };
    pub const FSI2_DRAG: Oscillation = Oscillation {
        mean: 208.83,
        amplitude: 73.75,
        frequency_hz: 3.8,
    };
    pub const FSI2_LIFT: Oscillation = Oscillation {
        mean: 0.88,
        amplitude: 234.2,
        frequency_hz: 2.0,
    };

    /// FSI3 periodic state: mean, amplitude, frequency.
    pub const FSI3_UX_A: Oscillation = Oscillation {
        mean: -2.69e-3,
        amplitude: 2.53e-3,
        frequency_hz: 10.9,
    };
    pub const FSI3_UY_A: Oscillation = Oscillation {
        mean: 1.48e-3,
        amplitude: 3.438e-2,
        frequency_hz: 5.3,
    };
    pub const FSI3_DRAG: Oscillation = Oscillation {
        mean: 457.3,
        amplitude: 22.66,
        frequency_hz: 10.9,
    };
    pub const FSI3_LIFT: Oscillation = Oscillation {
        mean: 2.22,
        amplitude: 149.78,
        frequency_hz: 5.3,
    };
}

/// When a run counts as steady: over the last `window_s`, the range
/// (max - min) of uy(A), drag and lift is below `relative_range` times
/// the magnitude of each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyCriterion {
    pub window_s: f64,
    pub relative_range: f64,
}

/// An absorbing layer before the outlet: over $x \ge x_s$ the body force
/// $\mathbf f = -\sigma(x)\,\rho\,(\mathbf u - \mathbf u_P)$ relaxes the flow
/// towards the inflow's Poiseuille profile $\mathbf u_P$ (times the ramp),
/// $\sigma(x) = \sigma_{max}\,((x - x_s)/(L - x_s))^2$.
///
/// Why: the lattice fluid is weakly compressible, and the channel between
/// a velocity inlet and a pressure outlet (both fully reflecting) is an
/// acoustic resonator with the quarter-wave period $4L/c_s$, 5.8 s at FSI1's
/// Mach number 0.17 (peak lattice speed 0.1), which the 2 s start ramp
/// excites and nothing damps: measured at $D = 20h$ without the layer, the
/// inlet pressure swings between +480 and -70 Pa, the centreline speed at
/// x = 1.5 m overshoots to 0.46 m/s (Poiseuille peak 0.3) and the drag
/// between 10 and 23 N/m, still at t = 12 s. A fully developed wake is
/// Poiseuille flow, so the layer acts only on what differs from it:
/// acoustic waves and what is left of the wake 1.4 m behind the flag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sponge {
    pub start_x_m: f64,
    pub max_rate_per_s: f64,
}

/// Everything a run needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurekHronSetup {
    pub case: FlagCase,
    /// Cylinder diameter in lattice spacings, $D/h$ (a multiple of 10 makes
    /// the channel height a whole number of spacings).
    pub diameter_cells: usize,
    /// Lattice nodes across the periodic depth.
    pub depth_cells: usize,
    /// Lattice speed of the peak inflow $1.5\bar U$ (sets $\Delta t$).
    ///
    /// The lattice fluid's density follows its pressure,
    /// $\delta\rho/\rho = \delta p/(\rho c_s^2)$ with $\rho c_s^2 \propto 1/u_{lat}^2$, and
    /// the forces scale with the density near the body. At 0.1 (FSI1) the
    /// steady pressure is 111 Pa at the inlet and 155 Pa at the cylinder's
    /// front against $\rho c_s^2$ = 3000 Pa, so the fluid around the body is
    /// 2-5 % denser than the reference: CFD1's drag at $D = 20h$ falls from
    /// 15.45 to 15.0 N/m from 0.1 to 0.05, and at 0.1 it stalls near
    /// 15.1 N/m (+5.6 %) from $D = 30h$ to $40h$.
    pub peak_lattice_speed: f64,
    pub operator: Operator,
    pub kernel: Kernel,
    /// Marker retraction into the flag, in lattice spacings
    /// ([`ImmersedWall::set_marker_retraction_m`]); `None`: the kernel's
    /// [`Kernel::effective_wall_offset_cells`]. The benchmark set-ups keep
    /// the markers on the flag (`Some(0.0)`): with the kernel's 0.46 h
    /// (`cargo run --release -p coupling --example turek_hron -- fsi1 10 20
    /// retract=0.46`, 2026-12-23) FSI1 at $D = 10h$, a flag two spacings
    /// thick, settled with drag +3.4 %, lift +1.3 %, uy(A) +7.2 % and
    /// ux(A) +19 % (markers on the flag: +8.9, +3.6, -3.8 and +52 %): uy(A)
    /// leaves its 5 % band; at $D = 20h$ an element of the flag inverted
    /// at t = 0.139 s while the internal-mass correction still integrated
    /// over the flag's own surface, and at t = 12.75 s (near the root,
    /// not yet steady) once it integrates inside the markers' offset
    /// surface ([`InnerFluid`]). That is the 70 FE columns' instability
    /// (see [`TurekHronSetup::fsi3`]), not the retraction's: with 35
    /// columns (`along=35`, 2026-12-24) the retracted FSI1 at $D = 20h$
    /// settled at t = 8.15 s with drag +2.2 %, lift +1.4 %, uy(A) +1.2 %,
    /// ux(A) +17 % (35 columns on the flag: +4.0, +2.5, -5.5, +28 %, the
    /// 35-column flag being 4.7 % stiff in bending), and at $D = 10h$ with
    /// +3.3, +2.9, +6.1 and +19 %. FSI3 at $D = 20h$ retracted (`retract=0.46`,
    /// 3574 s on one thread) runs to a periodic state by t = 5 s, but its
    /// swing is too small: uy(A) amplitude 2.729e-2 (-20.6 %), lift
    /// 108.6 N/m (-27.5 %), drag 13.8 (-39 %), ux(A) -37.5 %, drag mean
    /// +3.4 %, frequencies within 1.6 %; on the flag every figure is within
    /// 10 %. On a body 4 spacings thick the two faces' retracted markers are
    /// 3.1 spacings apart, inside one kernel width: the retraction is made
    /// for a wall with fluid on one side (the endocardium; the pipe
    /// problems), not for a flag this thin.
    pub marker_retraction_cells: Option<f64>,
    pub forcing_iterations: usize,
    /// FE elements along the flag and through its thickness (even, so
    /// point A is a node).
    pub flag_divisions: [usize; 2],
    pub coupling: CouplingSettings,
    /// Duration of the 1 - cos inflow ramp [s] (2 s in the benchmark).
    pub ramp_time_s: f64,
    /// Time at which the run stops [s] (earlier if `steady` is met).
    pub end_time_s: f64,
    /// Add the inner fictitious fluid's momentum change back to the flag
    /// load (see the module doc).
    pub internal_mass_correction: bool,
    /// Mass scaling of the flag to this many FE sub-steps per fluid step
    /// (`None`: none, the FE runs at its own stable step).
    pub structure_substeps: Option<usize>,
    /// Mass-proportional damping of the flag [1/s] (0: none).
    pub structure_damping_per_s: f64,
    /// Stop once steady (FSI1); `None` runs to `end_time_s`.
    pub steady: Option<SteadyCriterion>,
    /// Absorbing layer before the outlet (`None`: none).
    pub sponge: Option<Sponge>,
    /// Hold the flag rigid (no structure, no coupling): the benchmark's
    /// CFD tests (CFD1 with the FSI1 fluid).
    pub rigid_flag: bool,
}

impl TurekHronSetup {
    /// FSI1 at $D = $ `diameter_cells` $h$: TRT, peak lattice speed 0.05
    /// (Mach 0.087; see [`TurekHronSetup::peak_lattice_speed`] for why not
    /// 0.1), depth 1 node, 70 x 4 square flag elements (5 mm; tip
    /// deflection under a uniform load 1.1 % above Timoshenko beam
    /// theory, where 35 x 4 is 4.7 % stiff from shear locking), the flag
    /// mass-scaled to 8 FE sub-steps per fluid step and damped with
    /// $\alpha$ = 2.8/s (the steady state depends on neither the flag's mass
    /// nor a velocity-proportional damping; the damping about halves the
    /// swing of the heavier flag's slow bending mode after the ramp), run
    /// until steady (uy(A), drag and lift within 0.5 % over 1 s) or 20 s,
    /// with the internal-mass correction (see the module doc).
    pub fn fsi1(diameter_cells: usize) -> Self {
        TurekHronSetup {
            case: FlagCase::FSI1,
            diameter_cells,
            depth_cells: 1,
            peak_lattice_speed: 0.05,
            operator: Operator::Trt,
            kernel: Kernel::Peskin4,
            marker_retraction_cells: Some(0.0),
            forcing_iterations: 5,
            flag_divisions: [70, 4],
            coupling: CouplingSettings {
                acceleration: Acceleration::IqnIls {
                    columns: 20,
                    omega0: 0.1,
                },
                tolerance: 1e-3,
                max_iterations: 100,
                velocity_scale_m_s: 1e-4,
                extrapolate: true,
            },
            ramp_time_s: 2.0,
            end_time_s: 20.0,
            internal_mass_correction: true,
            structure_substeps: Some(8),
            structure_damping_per_s: 2.8,
            steady: Some(SteadyCriterion {
                window_s: 1.0,
                relative_range: 5e-3,
            }),
            sponge: Some(Sponge {
                start_x_m: 2.0,
                max_rate_per_s: 10.0,
            }),
            rigid_flag: false,
        }
    }

    /// CFD1 (the FSI1 fluid past the rigid flag) at $D = $ `diameter_cells` $h$.
    pub fn cfd1(diameter_cells: usize) -> Self {
        TurekHronSetup {
            rigid_flag: true,
            ..TurekHronSetup::fsi1(diameter_cells)
        }
    }

    /// FSI2 at $D = $ `diameter_cells` $h$ (the benchmark's stretch case):
    /// as [`TurekHronSetup::fsi3`] with the FSI2 parameters (a flag ten
    /// times denser than the fluid and four times softer than FSI3's, Re
    /// 100), the FE at its own stable step (no mass scaling) and an end
    /// time of 15 s; the same 35 x 4 FE flag.
    pub fn fsi2(diameter_cells: usize) -> Self {
        TurekHronSetup {
            case: FlagCase::FSI2,
            structure_substeps: None,
            end_time_s: 15.0,
            ..TurekHronSetup::fsi3(diameter_cells)
        }
    }

    /// FSI3 at $D = $ `diameter_cells` $h$: as [`TurekHronSetup::fsi1`] with
    /// the FSI3 parameters, the recursive regularized operator
    /// ($\tau$ near 1/2 at Re 200), the flag's true mass and no damping
    /// (the FE's own stable step is below the fluid step / 8, so the
    /// sub-step target adds no mass), 35 x 4 FE elements (10 mm columns)
    /// and a fixed end time of 10 s.
    ///
    /// **Why 35 columns, not FSI1's 70.** With 70 columns (5 mm, half a
    /// lattice spacing at $D = 10h$) the symmetric start is unstable: the
    /// lift grew tenfold every 8 ms from t = 0.025 s and an element by the
    /// tail inverted at t = 0.062 s (at 0.075 s without the internal-mass
    /// correction; with the correction measured over pieces of two
    /// spacings instead of per column, at 0.059 s: not the correction's
    /// doing). Each FE surface quad carries at least two markers
    /// ([`crate::ib::MarkerSet`]), so there 5 mm quads put four markers per
    /// $h^2$ on the flag, twice the density elsewhere; but at $D = 20h$,
    /// where 70 columns are one spacing long (two markers per $h^2$), the
    /// lift had also risen to 0.13 N/m by t = 0.3 s (0.036 with 35
    /// columns), so the cause is not settled. With 35 and 18 columns the
    /// start at $D = 10h$ stays symmetric (lift 0.011 N/m at 0.3 s with 35,
    /// `fsi3_start_at_d10_is_stable_and_symmetric`).
    /// The price is shear locking: under a static load the 35 x 4 flag is
    /// 4.7 % stiffer than a Timoshenko cantilever (70 x 4: +1.1 %;
    /// `flag_bends_like_a_timoshenko_cantilever`), about 2.3 % on the
    /// bending frequency.
    ///
    /// Measured at $D = 10h$ and $20h$ (`cargo run --release -p coupling
    /// --example turek_hron -- fsi3 D 10 csv=FILE`, then `-- history
    /// FILE`): see the module doc; at $20h$ every figure within 10 %.
    pub fn fsi3(diameter_cells: usize) -> Self {
        TurekHronSetup {
            case: FlagCase::FSI3,
            operator: Operator::RecursiveRegularized,
            coupling: CouplingSettings {
                velocity_scale_m_s: 1e-3,
                ..TurekHronSetup::fsi1(diameter_cells).coupling
            },
            end_time_s: 10.0,
            structure_damping_per_s: 0.0,
            steady: None,
            flag_divisions: [35, 4],
            ..TurekHronSetup::fsi1(diameter_cells)
        }
    }

    fn validate(&self) -> Result<(), CouplingError> {
        if !(4..=400).contains(&self.diameter_cells) {
            return Err(CouplingError::OutOfRange {
                name: "turek_hron.diameter_cells",
                value: self.diameter_cells as f64,
                allowed: "4..=400",
            });
        }
        if !(1..=64).contains(&self.depth_cells) {
            return Err(CouplingError::OutOfRange {
                name: "turek_hron.depth_cells",
                value: self.depth_cells as f64,
                allowed: "1..=64",
            });
        }
        if !(self.peak_lattice_speed > 0.0 && self.peak_lattice_speed <= 0.2) {
            return Err(CouplingError::OutOfRange {
                name: "turek_hron.peak_lattice_speed",
                value: self.peak_lattice_speed,
                allowed: "(0, 0.2] (Mach number below 0.35)",
            });
        }
        let [along, through] = self.flag_divisions;
        if !(1..=10_000).contains(&along) {
            return Err(CouplingError::OutOfRange {
                name: "turek_hron.flag_divisions[0]",
                value: along as f64,
                allowed: "1..=10000",
            });
        }
        if !(2..=1000).contains(&through) || through % 2 == 1 {
            return Err(CouplingError::OutOfRange {
                name: "turek_hron.flag_divisions[1]",
                value: through as f64,
                allowed: "even, 2..=1000 (point A must be a node)",
            });
        }
        positive("turek_hron.ramp_time_s", self.ramp_time_s)?;
        positive("turek_hron.end_time_s", self.end_time_s)?;
        if let Some(k) = self.structure_substeps
            && !(1..=10_000).contains(&k)
        {
            return Err(CouplingError::OutOfRange {
                name: "turek_hron.structure_substeps",
                value: k as f64,
                allowed: "1..=10000",
            });
        }
        if !(self.structure_damping_per_s >= 0.0 && self.structure_damping_per_s.is_finite()) {
            return Err(CouplingError::OutOfRange {
                name: "turek_hron.structure_damping_per_s",
                value: self.structure_damping_per_s,
                allowed: "finite and >= 0",
            });
        }
        if let Some(sp) = self.sponge {
            if !(sp.start_x_m > POINT_A_M[0] && sp.start_x_m < CHANNEL_LENGTH_M) {
                return Err(CouplingError::OutOfRange {
                    name: "turek_hron.sponge.start_x_m",
                    value: sp.start_x_m,
                    allowed: "(0.6, 2.5) m: behind the flag, before the outlet",
                });
            }
            positive("turek_hron.sponge.max_rate_per_s", sp.max_rate_per_s)?;
        }
        if let Some(s) = self.steady {
            positive("turek_hron.steady.window_s", s.window_s)?;
            positive("turek_hron.steady.relative_range", s.relative_range)?;
        }
        let c = &self.case;
        positive("turek_hron.mean_inflow_m_s", c.mean_inflow_m_s)?;
        positive("turek_hron.fluid_density_kg_m3", c.fluid_density_kg_m3)?;
        positive(
            "turek_hron.fluid_kinematic_viscosity_m2_s",
            c.fluid_kinematic_viscosity_m2_s,
        )?;
        Ok(())
    }
}

/// x of the clamped end [m]: the flag's corners lie on the cylinder.
pub fn flag_root_x_m() -> f64 {
    let half = 0.5 * FLAG_THICKNESS_M;
    CYLINDER_CENTRE_M[0] + (CYLINDER_RADIUS_M * CYLINDER_RADIUS_M - half * half).sqrt()
}

/// The inflow ramp factor $\tfrac12(1 - \cos(\pi t/T))$ for $t < T$, else 1.
pub fn ramp(t_s: f64, ramp_time_s: f64) -> f64 {
    if t_s < ramp_time_s {
        0.5 * (1.0 - (PI * t_s / ramp_time_s).cos())
    } else {
        1.0
    }
}

/// The flag as an FE model: hex8 box over the periodic depth, neo-Hookean
/// from $E$ and $\nu$, clamped end `x_min`, $u_z = 0$ everywhere (plane
/// strain); the surface set `wet` (faces `y_min`, `y_max`, `x_max`) is the
/// coupling surface.
pub fn flag_model(
    case: &FlagCase,
    divisions: [usize; 2],
    depth_m: f64,
) -> Result<Model, fe::FeError> {
    let x_root = flag_root_x_m();
    let spec = BoxSpec {
        origin_m: [x_root, POINT_A_M[1] - 0.5 * FLAG_THICKNESS_M, 0.0],
        lengths_m: [POINT_A_M[0] - x_root, FLAG_THICKNESS_M, depth_m],
        divisions: [divisions[0], divisions[1], 1],
        distortion: 0.0,
        seed: 1,
    };
    let mut mesh = spec.build()?;
    let wet: Vec<[usize; 4]> = ["y_min", "y_max", "x_max"]
        .iter()
        .flat_map(|s| mesh.surface_sets[*s].clone())
        .collect();
    mesh.surface_sets.insert("wet".into(), wet);
    Model::new(
        mesh,
        vec![Part {
            element_set: "all".into(),
            material: MaterialSpec::NeoHookeanFromYoungs {
                youngs_modulus_pa: case.youngs_modulus_pa(),
                poisson_ratio: case.solid_poisson_ratio,
                density_kg_m3: case.solid_density_kg_m3,
            },
        }],
        vec![],
        vec![
            Constraint::fixed("x_min"),
            Constraint {
                node_set: "all".into(),
                components: [false, false, true],
                displacement_m: [0.0; 3],
            },
        ],
    )
}

/// One record of the run (per unit depth).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlagSample {
    pub time_s: f64,
    pub ux_a_m: f64,
    pub uy_a_m: f64,
    /// Total drag and lift [N/m]: cylinder + flag.
    pub drag_n_m: f64,
    pub lift_n_m: f64,
    /// The flag's share [N/m] (marker loads + internal-mass term).
    pub flag_drag_n_m: f64,
    pub flag_lift_n_m: f64,
    /// Coupling iterations of the step.
    pub iterations: usize,
}

/// One quantity of a sample (uy(A), drag, ...), for [`TurekHronRun::oscillation`].
pub type SampleQuantity = fn(&FlagSample) -> f64;

/// Mean, amplitude and frequency of a periodic signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation {
    pub mean: f64,
    pub amplitude: f64,
    pub frequency_hz: f64,
}

impl Oscillation {
    /// Harmonics of the fitted periodic part (the fundamental and seven
    /// more: 87 Hz for FSI3's drag at 10.9 Hz).
    pub const HARMONICS: usize = 8;

    /// Of the samples `(t, y)` after `from_s`, the benchmark's way on the
    /// signal's periodic part: mean and amplitude $(\max + \min)/2$ and
    /// $(\max - \min)/2$ over one period of the truncated Fourier series
    /// $c_0 + \sum_{k=1}^{8} a_k\cos(2\pi k t/T) + b_k\sin(2\pi k t/T)$
    /// fitted over the whole periods in the window (projections, each
    /// sample weighted by its time step), with the period $T$ from the
    /// spacing of the upward crossings of the window's average (linear
    /// interpolation; a crossing counts only after the signal has been
    /// half a standard deviation below the average, so that noise near
    /// the average is not taken for a period). `None` with fewer than two
    /// full periods.
    ///
    /// Why the fit and not the raw extremes: the FSI3 drag at $D = 10h$
    /// carries a component near 112 Hz (1.0 % of its variance between 100
    /// and 125 Hz, 2.3 % above 30 Hz; not a harmonic of 10.7 Hz) that
    /// crosses the average several times per period (the raw
    /// crossings gave 28 Hz and an amplitude of 1.2 N/m, against 10.7 Hz
    /// and 31 N/m fitted) and adds itself to the raw extremes (35.7 N/m
    /// over the last period).
    pub fn of(samples: &[(f64, f64)], from_s: f64) -> Option<Oscillation> {
        let w: Vec<(f64, f64)> = samples.iter().copied().filter(|s| s.0 >= from_s).collect();
        if w.len() < 8 {
            return None;
        }
        let n = w.len() as f64;
        let avg = w.iter().map(|s| s.1).sum::<f64>() / n;
        let sd = (w.iter().map(|s| (s.1 - avg).powi(2)).sum::<f64>() / n).sqrt();
        if sd.is_nan() || sd <= 0.0 {
            return None;
        }
        let mut armed = false;
        let mut crossings: Vec<f64> = Vec::new();
        for p in w.windows(2) {
            if p[0].1 < avg - 0.5 * sd {
                armed = true;
            }
            if armed && p[0].1 < avg && p[1].1 >= avg {
                let f = (avg - p[0].1) / (p[1].1 - p[0].1);
                crossings.push(p[0].0 + f * (p[1].0 - p[0].0));
                armed = false;
            }
        }
        if crossings.len() < 3 {
            return None;
        }
        let (first, last) = (crossings[0], crossings[crossings.len() - 1]);
        let period = (last - first) / (crossings.len() - 1) as f64;
        let omega = 2.0 * PI / period;
        // projections over [first, last): each sample stands for its step
        let mut c = [[0.0; 2]; Self::HARMONICS + 1];
        let mut duration = 0.0;
        for p in w.windows(2) {
            let (t, y) = p[0];
            if t < first || t >= last {
                continue;
            }
            let dt = p[1].0 - t;
            duration += dt;
            for (k, ck) in c.iter_mut().enumerate() {
                let phase = k as f64 * omega * (t - first);
                ck[0] += y * phase.cos() * dt;
                ck[1] += y * phase.sin() * dt;
            }
        }
        if duration.is_nan() || duration <= 0.0 {
            return None;
        }
        // the series' coefficients: c_0 = mean, (a_k, b_k) = 2 x projection
        let c0 = c[0][0] / duration;
        let ab = c.map(|ck| ck.map(|v| 2.0 * v / duration));
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        const POINTS: usize = 2000;
        for j in 0..POINTS {
            let phase = 2.0 * PI * j as f64 / POINTS as f64;
            let y = c0
                + (1..=Self::HARMONICS)
                    .map(|k| {
                        let kp = k as f64 * phase;
                        ab[k][0] * kp.cos() + ab[k][1] * kp.sin()
                    })
                    .sum::<f64>();
            lo = lo.min(y);
            hi = hi.max(y);
        }
        Some(Oscillation {
            mean: 0.5 * (hi + lo),
            amplitude: 0.5 * (hi - lo),
            frequency_hz: 1.0 / period,
        })
    }
}

/// What a run measured and what it cost.
#[derive(Debug, Clone)]
pub struct TurekHronRun {
    pub setup: TurekHronSetup,
    /// One sample per fluid step.
    pub samples: Vec<FlagSample>,
    pub dx_m: f64,
    pub dt_s: f64,
    pub tau: f64,
    pub dims: [usize; 3],
    pub markers: usize,
    pub surface_nodes: usize,
    pub fe_elements: usize,
    /// FE sub-steps per fluid step (at the start).
    pub fe_substeps_per_step: f64,
    /// Mass added by mass scaling [kg] (0 without).
    pub fe_added_mass_kg: f64,
    pub steps: u64,
    /// Time at which the steady criterion was met [s].
    pub settled_at_s: Option<f64>,
    pub mean_iterations: f64,
    pub max_iterations: usize,
    pub max_residual: f64,
    /// Wall-clock seconds: the whole run and its stages.
    pub wall_s: f64,
    pub fluid_pass_s: f64,
    pub ib_s: f64,
    pub structure_s: f64,
    pub coupling_s: f64,
    pub checkpoint_s: f64,
}

impl TurekHronRun {
    /// Mean of every sample field over the last `window_s` of the run.
    pub fn mean_over_last(&self, window_s: f64) -> FlagSample {
        let t_end = self.samples.last().map_or(0.0, |s| s.time_s);
        let w: Vec<&FlagSample> = self
            .samples
            .iter()
            .filter(|s| s.time_s >= t_end - window_s)
            .collect();
        let n = w.len().max(1) as f64;
        let mean = |f: fn(&FlagSample) -> f64| w.iter().map(|s| f(s)).sum::<f64>() / n;
        FlagSample {
            time_s: t_end,
            ux_a_m: mean(|s| s.ux_a_m),
            uy_a_m: mean(|s| s.uy_a_m),
            drag_n_m: mean(|s| s.drag_n_m),
            lift_n_m: mean(|s| s.lift_n_m),
            flag_drag_n_m: mean(|s| s.flag_drag_n_m),
            flag_lift_n_m: mean(|s| s.flag_lift_n_m),
            iterations: w.iter().map(|s| s.iterations).max().unwrap_or(0),
        }
    }

    /// [`Oscillation::of`] one quantity after `from_s`.
    pub fn oscillation(&self, from_s: f64, quantity: SampleQuantity) -> Option<Oscillation> {
        let series: Vec<(f64, f64)> = self
            .samples
            .iter()
            .map(|s| (s.time_s, quantity(s)))
            .collect();
        Oscillation::of(&series, from_s)
    }
}

/// The fluid side: the markers at the mid-step position moving at the
/// iterate velocity, the traction per surface node with the internal-mass
/// term. Without that term the traction is the forcing stage's alone and
/// the lattice steps once per coupling step ([`crate::fsi`]); the
/// internal-mass term reads the advanced fluid inside the flag, so with it
/// every sub-iteration steps the lattice from a checkpoint of the step's
/// start.
struct FluidSide<'a> {
    fluid: &'a mut Fluid<f64>,
    wall: &'a mut ImmersedWall,
    checkpoint: &'a mut FluidCheckpoint<f64>,
    /// Whether the lattice has been stepped since the step began.
    stepped: bool,
    x_start: &'a [[f64; 3]],
    x_mid: &'a mut [[f64; 3]],
    /// Hydrodynamic nodal loads [N] of the last pass (marker loads).
    loads: &'a mut [[f64; 3]],
    /// Internal-mass nodal forces [N] of the last pass.
    inertia: &'a mut [[f64; 3]],
    /// The inner fluid's momentum, if corrected for.
    inner: Option<&'a mut InnerFluid>,
    x_end: &'a mut [[f64; 3]],
    /// The absorbing layer's force field (lattice units), if any.
    background: Option<&'a [f64]>,
    areas: &'a [f64],
    checkpoint_s: &'a mut f64,
}

impl FluidSolver for FluidSide<'_> {
    fn interface_nodes(&self) -> usize {
        self.x_start.len()
    }

    fn begin_step(&mut self) {
        self.stepped = false;
        if self.inner.is_some() {
            timed(self.checkpoint_s, || {
                self.fluid.save_checkpoint(self.checkpoint)
            });
        }
    }

    fn wall_traction(
        &mut self,
        dt_s: f64,
        wall_velocity_m_s: &[[f64; 3]],
        traction_pa: &mut [[f64; 3]],
    ) -> Result<(), CouplingError> {
        if self.stepped {
            timed(self.checkpoint_s, || {
                self.fluid
                    .restore_checkpoint(self.checkpoint)
                    .expect("a checkpoint of this fluid")
            });
            self.stepped = false;
        }
        advanced_positions(self.x_mid, self.x_start, wall_velocity_m_s, 0.5 * dt_s);
        self.wall
            .apply(self.fluid, self.x_mid, wall_velocity_m_s, self.background)?;
        self.wall.vertex_loads_n(self.loads);
        match self.inner.as_deref_mut() {
            Some(inner) => {
                self.fluid.step().map_err(fluid_error)?;
                self.stepped = true;
                advanced_positions(self.x_end, self.x_start, wall_velocity_m_s, dt_s);
                inner.momentum_change_n(self.fluid, self.x_end, dt_s, self.inertia);
            }
            None => self.inertia.iter_mut().for_each(|f| *f = [0.0; 3]),
        }
        for (k, t) in traction_pa.iter_mut().enumerate() {
            let a = self.areas[k];
            *t = if a > 0.0 {
                [0, 1, 2].map(|i| (self.loads[k][i] + self.inertia[k][i]) / a)
            } else {
                [0.0; 3]
            };
        }
        Ok(())
    }

    fn complete_step(&mut self, _dt_s: f64) -> Result<(), CouplingError> {
        if !self.stepped {
            self.fluid.step().map_err(fluid_error)?;
            self.stepped = true;
        }
        Ok(())
    }
}

/// The fictitious fluid inside the flag, measured per FE column: the
/// column's quadrilateral spans the bottom and top surface nodes $i$ and
/// $i + 1$ of the $z = 0$ layer (every $z$ layer is the same in plane
/// strain).
pub struct InnerFluid {
    grid: Grid,
    /// Corners (surface-node indices) per column: bottom i, bottom i+1,
    /// top i+1, top i.
    quads: Vec<[usize; 4]>,
    /// Surface nodes that take each column's force: its corners on both
    /// z layers.
    receivers: Vec<[usize; 8]>,
    /// Momentum per column at the start of the step [kg m/s].
    start: Vec<[f64; 3]>,
    now: Vec<[f64; 3]>,
    density_kg_m3: f64,
    velocity_m_s: f64,
    /// The wall's triangles and marker retraction [m]: with a retraction
    /// the inner fluid is the fluid inside the markers' offset surface
    /// ([`crate::ib::MarkerSet`]), so the columns' corners are moved by
    /// $-r_d\,\hat{\mathbf n}$ too.
    triangles: Vec<[usize; 3]>,
    retraction_m: f64,
    /// Scratch: vertex normals and corner positions [m].
    normals: Vec<[f64; 3]>,
    corners: Vec<[f64; 3]>,
}

impl InnerFluid {
    /// For the surface nodes at reference positions `reference_m`.
    fn new(
        grid: Grid,
        reference_m: &[[f64; 3]],
        triangles: &[[usize; 3]],
        retraction_m: f64,
        density_kg_m3: f64,
        velocity_m_s: f64,
    ) -> Self {
        let tol = 1e-9;
        let side = |y: f64, z: f64| -> Vec<usize> {
            let mut v: Vec<usize> = (0..reference_m.len())
                .filter(|&k| {
                    (reference_m[k][1] - y).abs() < tol && (reference_m[k][2] - z).abs() < tol
                })
                .collect();
            v.sort_by(|&a, &b| reference_m[a][0].total_cmp(&reference_m[b][0]));
            v
        };
        let (y0, y1) = (
            POINT_A_M[1] - 0.5 * FLAG_THICKNESS_M,
            POINT_A_M[1] + 0.5 * FLAG_THICKNESS_M,
        );
        let depth = reference_m.iter().map(|x| x[2]).fold(0.0, f64::max);
        let (b0, t0, b1, t1) = (
            side(y0, 0.0),
            side(y1, 0.0),
            side(y0, depth),
            side(y1, depth),
        );
        let columns = b0.len().saturating_sub(1);
        let quads: Vec<[usize; 4]> = (0..columns)
            .map(|i| [b0[i], b0[i + 1], t0[i + 1], t0[i]])
            .collect();
        let receivers = (0..columns)
            .map(|i| {
                [
                    b0[i],
                    b0[i + 1],
                    t0[i + 1],
                    t0[i],
                    b1[i],
                    b1[i + 1],
                    t1[i + 1],
                    t1[i],
                ]
            })
            .collect();
        InnerFluid {
            grid,
            quads,
            receivers,
            start: vec![[0.0; 3]; columns],
            now: vec![[0.0; 3]; columns],
            density_kg_m3,
            velocity_m_s,
            triangles: triangles.to_vec(),
            retraction_m,
            normals: Vec::new(),
            corners: Vec::new(),
        }
    }

    /// The columns' corner positions [m] for surface nodes at
    /// `positions_m`: the markers' offset surface.
    fn place_corners(&mut self, positions_m: &[[f64; 3]]) {
        if self.retraction_m == 0.0 {
            self.corners.clear();
            self.corners.extend_from_slice(positions_m);
        } else {
            crate::surface::offset_along_normals(
                positions_m,
                &self.triangles,
                self.retraction_m,
                &mut self.normals,
                &mut self.corners,
            );
        }
    }

    /// Momentum [kg m/s] per column of the flag at `positions_m` (surface
    /// nodes) in the fluid's current state.
    fn momentum(&self, fluid: &Fluid<f64>, positions_m: &[[f64; 3]], out: &mut [[f64; 3]]) {
        let h = self.grid.dx_m;
        let o = self.grid.origin_m;
        let scale = self.density_kg_m3 * self.velocity_m_s * h * h * h;
        for (q, p) in self.quads.iter().zip(out.iter_mut()) {
            let corners = q.map(|k| [positions_m[k][0], positions_m[k][1]]);
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for c in &corners {
                for a in 0..2 {
                    lo[a] = lo[a].min(c[a]);
                    hi[a] = hi[a].max(c[a]);
                }
            }
            // nodes whose cell [x - h/2, x + h/2] meets the bounding box
            let first = |a: usize| ((lo[a] - o[a]) / h - 0.5).ceil().max(0.0) as usize;
            let last = |a: usize| {
                (((hi[a] - o[a]) / h + 0.5).floor().max(0.0) as usize).min(self.grid.dims[a] - 1)
            };
            *p = [0.0; 3];
            for j in first(1)..=last(1) {
                for i in first(0)..=last(0) {
                    let x = self.grid.position_m([i, j, 0]);
                    let cell_lo = [x[0] - 0.5 * h, x[1] - 0.5 * h];
                    let cell_hi = [x[0] + 0.5 * h, x[1] + 0.5 * h];
                    let phi = clipped_area(&corners, cell_lo, cell_hi) / (h * h);
                    if phi <= 0.0 {
                        continue;
                    }
                    for k in 0..self.grid.dims[2] {
                        let c = self.grid.index([i, j, k]);
                        if fluid.is_solid(c) {
                            continue;
                        }
                        let (rho, u) = fluid.density_velocity_lattice(c);
                        for a in 0..3 {
                            p[a] += phi * rho * u[a] * scale;
                        }
                    }
                }
            }
        }
    }

    /// Remember the momentum at the start of a step.
    fn save_start(&mut self, fluid: &Fluid<f64>, positions_m: &[[f64; 3]]) {
        self.place_corners(positions_m);
        let mut start = std::mem::take(&mut self.start);
        self.momentum(fluid, &self.corners, &mut start);
        self.start = start;
    }

    /// $(\mathbf P_{now} - \mathbf P_{start})/\Delta t$ per column, spread
    /// evenly over the column's surface nodes, into `out` [N] (overwritten).
    fn momentum_change_n(
        &mut self,
        fluid: &Fluid<f64>,
        positions_m: &[[f64; 3]],
        dt_s: f64,
        out: &mut [[f64; 3]],
    ) {
        self.place_corners(positions_m);
        let mut now = std::mem::take(&mut self.now);
        self.momentum(fluid, &self.corners, &mut now);
        out.iter_mut().for_each(|f| *f = [0.0; 3]);
        for ((r, p1), p0) in self.receivers.iter().zip(&now).zip(&self.start) {
            for &k in r {
                for a in 0..3 {
                    out[k][a] += (p1[a] - p0[a]) / (dt_s * r.len() as f64);
                }
            }
        }
        self.now = now;
    }
}

/// Area [m²] of a convex quadrilateral inside the axis-aligned rectangle
/// `[lo, hi]`: Sutherland-Hodgman clipping by the four edges, then the
/// shoelace formula.
pub fn clipped_area(quad: &[[f64; 2]; 4], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let mut poly = [[0.0; 2]; 12];
    let mut n = 4;
    poly[..4].copy_from_slice(quad);
    let mut next = [[0.0; 2]; 12];
    // (axis, bound, keep if coordinate >= bound when `lower`)
    for (axis, bound, lower) in [
        (0, lo[0], true),
        (0, hi[0], false),
        (1, lo[1], true),
        (1, hi[1], false),
    ] {
        let inside = |p: &[f64; 2]| {
            if lower {
                p[axis] >= bound
            } else {
                p[axis] <= bound
            }
        };
        let mut m = 0;
        for k in 0..n {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            let (ia, ib) = (inside(&a), inside(&b));
            if ia {
                next[m] = a;
                m += 1;
            }
            if ia != ib {
                let t = (bound - a[axis]) / (b[axis] - a[axis]);
                next[m] = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                m += 1;
            }
        }
        n = m;
        poly[..n].copy_from_slice(&next[..n]);
        if n == 0 {
            return 0.0;
        }
    }
    let twice: f64 = (0..n)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    0.5 * twice.abs()
}

/// Run the benchmark.
pub fn run(setup: TurekHronSetup) -> Result<TurekHronRun, CouplingError> {
    run_with(setup, |_| {})
}

/// Run the benchmark, calling `each` after every step.
pub fn run_with(
    setup: TurekHronSetup,
    mut each: impl FnMut(&FlagSample),
) -> Result<TurekHronRun, CouplingError> {
    setup.validate()?;
    let wall_clock = Instant::now();
    let case = setup.case;
    let d = 2.0 * CYLINDER_RADIUS_M;
    let h = d / setup.diameter_cells as f64;
    let u_peak = 1.5 * case.mean_inflow_m_s;
    let units = LatticeUnits::new(&PhysicalFluid {
        dx_m: h,
        time_step: TimeStep::LatticeSpeed(setup.peak_lattice_speed),
        density_kg_m3: case.fluid_density_kg_m3,
        viscosity_pa_s: case.fluid_kinematic_viscosity_m2_s * case.fluid_density_kg_m3,
        velocity_scale_m_s: u_peak,
    })
    .map_err(fluid_error)?;
    let dt = units.dt_s;
    // fluid nodes y = (j - 1/2) h, j = 1..=gap; walls half-way at 0 and gap h
    let gap = (CHANNEL_HEIGHT_M / h).round() as usize;
    let height = gap as f64 * h;
    let nx = (CHANNEL_LENGTH_M / h).round() as usize + 1;
    let dims = [nx, gap + 2, setup.depth_cells];
    let depth = setup.depth_cells as f64 * h;
    let cfg = FluidConfig {
        dims,
        periodic: [false, false, true],
        operator: setup.operator,
        arithmetic: lbm::Arithmetic::F64,
        wale_cw: None,
        units,
        origin_m: [0.0, -0.5 * h, 0.0],
        force_field: true,
        fault_check_interval: 500,
        runaway_speed_lattice: 0.5,
    };
    let grid = Grid::of_fluid(&cfg)?;
    let mut fluid: Fluid<f64> = Fluid::new(&cfg).map_err(fluid_error)?;
    fluid.close_non_periodic_faces();
    let cylinder = fluid
        .add_curved_obstacle(
            &Shape::Cylinder {
                point: [CYLINDER_CENTRE_M[0], CYLINDER_CENTRE_M[1], 0.0],
                axis: [0.0, 0.0, 1.0],
                radius: CYLINDER_RADIUS_M,
                half_length: None,
            },
            [0.0; 3],
        )
        .map_err(fluid_error)?;
    let inlet = fluid
        .add_velocity_boundary(Face::XMin, |p| {
            let y = p[1].clamp(0.0, height);
            [
                u_peak * 4.0 * y * (height - y) / (height * height),
                0.0,
                0.0,
            ]
        })
        .map_err(fluid_error)?;
    fluid
        .add_pressure_boundary(Face::XMax, 0.0)
        .map_err(fluid_error)?;
    fluid.initialise(|_| (1.0, [0.0; 3]));

    // the flag
    let model = flag_model(&case, setup.flag_divisions, depth).map_err(structure_error)?;
    let fe_elements = model.mesh.elements.len();
    let tail: Vec<usize> = model.mesh.node_sets["x_max"]
        .iter()
        .copied()
        .filter(|&n| (model.mesh.nodes[n][1] - POINT_A_M[1]).abs() < 1e-9)
        .collect();
    let settings = ExplicitSettings {
        coupling_surface: Some("wet".into()),
        target_time_step: setup.structure_substeps.map(|k| dt / k as f64),
        mass_damping_per_s: setup.structure_damping_per_s,
        ..Default::default()
    };
    let mut structure = ExplicitDynamics::new(model, settings).map_err(structure_error)?;
    let fe_substeps = dt / structure.dt_s;
    let surface_nodes = structure.coupling_nodes().to_vec();
    let local = |id: usize| surface_nodes.binary_search(&id).expect("face node");
    let triangles: Vec<[usize; 3]> = structure
        .coupling_faces()
        .iter()
        .flat_map(|f| {
            let q = f.map(local);
            [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
        })
        .collect();
    let retraction_cells = setup
        .marker_retraction_cells
        .unwrap_or(setup.kernel.effective_wall_offset_cells());
    let mut inner = setup.internal_mass_correction.then(|| {
        let reference: Vec<[f64; 3]> = surface_nodes
            .iter()
            .map(|&n| structure.model.mesh.nodes[n])
            .collect();
        InnerFluid::new(
            grid,
            &reference,
            &triangles,
            retraction_cells * h,
            case.fluid_density_kg_m3,
            units.velocity_m_s(),
        )
    });
    let mut surface_x: Vec<[f64; 3]> = surface_nodes
        .iter()
        .map(|&n| structure.positions()[n])
        .collect();
    let mut wall = ImmersedWall::new(
        grid,
        &surface_x,
        &triangles,
        h,
        setup.kernel,
        setup.forcing_iterations,
    )?;
    wall.set_marker_retraction_m(retraction_cells * h)?;
    let nv = surface_nodes.len();
    let mut coupling = CouplingStep::new(nv, setup.coupling)?;
    let mut fluid_checkpoint = FluidCheckpoint::default();
    let mut structure_checkpoint = ExplicitCheckpoint::default();
    let mut x_mid = surface_x.clone();
    let mut loads = vec![[0.0; 3]; nv];
    let mut inertia = vec![[0.0; 3]; nv];
    let mut x_end = surface_x.clone();
    let rigid_velocity = vec![[0.0; 3]; nv];
    let mut rigid_traction = vec![[0.0; 3]; nv];
    let mut areas = vec![0.0; nv];
    let mut checkpoint_s = 0.0;
    let reference_a: Vec<[f64; 3]> = tail.iter().map(|&n| structure.positions()[n]).collect();

    // the absorbing layer: (cell, sigma dt, target x velocity / ramp) [lattice]
    let layer: Vec<(usize, f64, f64)> = match setup.sponge {
        Some(sp) => {
            let mut cells = Vec::new();
            for k in 0..dims[2] {
                for j in 1..=gap {
                    for i in 0..nx {
                        let x = grid.position_m([i, j, k]);
                        let c = grid.index([i, j, k]);
                        if x[0] < sp.start_x_m || fluid.is_solid(c) {
                            continue;
                        }
                        let xi = (x[0] - sp.start_x_m) / (CHANNEL_LENGTH_M - sp.start_x_m);
                        let y = x[1];
                        let u = u_peak * 4.0 * y * (height - y) / (height * height);
                        cells.push((
                            c,
                            sp.max_rate_per_s * xi * xi * dt,
                            u / units.velocity_m_s(),
                        ));
                    }
                }
            }
            cells
        }
        None => Vec::new(),
    };
    let mut background = if layer.is_empty() {
        Vec::new()
    } else {
        vec![0.0; 3 * grid.nodes()]
    };
    let n_cells = grid.nodes();

    let total_steps = (setup.end_time_s / dt).ceil() as u64;
    let per_depth = 1.0 / depth;
    let mut samples: Vec<FlagSample> = Vec::with_capacity(total_steps as usize);
    let mut settled_at = None;
    let (mut iterations_total, mut max_iterations, mut max_residual) = (0usize, 0usize, 0.0f64);
    for step in 0..total_steps {
        let t1 = (step + 1) as f64 * dt;
        fluid
            .set_open_boundary_scale(inlet, ramp(t1, setup.ramp_time_s))
            .map_err(fluid_error)?;
        structure.coupling_node_areas_m2(&mut areas);
        let r1 = ramp(t1, setup.ramp_time_s);
        for &(c, sigma_dt, u_target) in &layer {
            let (rho, u) = fluid.density_velocity_lattice(c);
            let target = [u_target * r1, 0.0, 0.0];
            for a in 0..3 {
                background[a * n_cells + c] = -sigma_dt * rho * (u[a] - target[a]);
            }
        }
        if let Some(inner) = inner.as_mut() {
            inner.save_start(&fluid, &surface_x);
        }
        let rep = {
            let mut fluid_side = FluidSide {
                fluid: &mut fluid,
                wall: &mut wall,
                checkpoint: &mut fluid_checkpoint,
                stepped: false,
                x_start: &surface_x,
                x_mid: &mut x_mid,
                loads: &mut loads,
                inertia: &mut inertia,
                inner: inner.as_mut(),
                x_end: &mut x_end,
                background: (!background.is_empty()).then_some(background.as_slice()),
                areas: &areas,
                checkpoint_s: &mut checkpoint_s,
            };
            let mut structure_side = ExplicitStructure {
                structure: &mut structure,
                checkpoint: &mut structure_checkpoint,
                x_start: &surface_x,
                checkpoint_s: 0.0,
            };
            if setup.rigid_flag {
                fluid_side.begin_step();
                fluid_side.wall_traction(dt, &rigid_velocity, &mut rigid_traction)?;
                fluid_side.complete_step(dt)?;
                crate::fsi::StepReport {
                    step: step + 1,
                    iterations: 1,
                    residual: 0.0,
                }
            } else {
                let r = coupling.advance(dt, &mut fluid_side, &mut structure_side);
                checkpoint_s += structure_side.checkpoint_s;
                r?
            }
        };
        iterations_total += rep.iterations;
        max_iterations = max_iterations.max(rep.iterations);
        max_residual = max_residual.max(rep.residual);
        for (x, &n) in surface_x.iter_mut().zip(&surface_nodes) {
            *x = structure.positions()[n];
        }
        // measurements
        let cyl = fluid.obstacle_force_n(cylinder);
        let mut flag = [0.0; 3];
        for (l, i) in loads.iter().zip(&inertia) {
            for a in 0..3 {
                flag[a] += l[a] + i[a];
            }
        }
        let mut ua = [0.0; 2];
        for (&n, x0) in tail.iter().zip(&reference_a) {
            let x = structure.positions()[n];
            for a in 0..2 {
                ua[a] += (x[a] - x0[a]) / tail.len() as f64;
            }
        }
        let sample = FlagSample {
            time_s: t1,
            ux_a_m: ua[0],
            uy_a_m: ua[1],
            drag_n_m: (cyl[0] + flag[0]) * per_depth,
            lift_n_m: (cyl[1] + flag[1]) * per_depth,
            flag_drag_n_m: flag[0] * per_depth,
            flag_lift_n_m: flag[1] * per_depth,
            iterations: rep.iterations,
        };
        samples.push(sample);
        each(&sample);
        if let Some(c) = setup.steady
            && t1 > setup.ramp_time_s + c.window_s
            && is_steady(&samples, c)
        {
            settled_at = Some(t1);
            break;
        }
    }
    let steps = samples.len() as u64;
    let times = coupling.times;
    Ok(TurekHronRun {
        setup,
        samples,
        dx_m: h,
        dt_s: dt,
        tau: units.tau(),
        dims,
        markers: wall.markers.len(),
        surface_nodes: nv,
        fe_elements,
        fe_substeps_per_step: fe_substeps,
        fe_added_mass_kg: structure.added_mass_kg,
        steps,
        settled_at_s: settled_at,
        mean_iterations: iterations_total as f64 / steps.max(1) as f64,
        max_iterations,
        max_residual,
        wall_s: wall_clock.elapsed().as_secs_f64(),
        fluid_pass_s: times.fluid_s,
        ib_s: wall.ib_time_s,
        structure_s: times.structure_s,
        coupling_s: times.coupling_s,
        checkpoint_s,
    })
}

/// The steady criterion over the samples' last window.
fn is_steady(samples: &[FlagSample], c: SteadyCriterion) -> bool {
    let t_end = samples.last().map_or(0.0, |s| s.time_s);
    let w = samples
        .iter()
        .rev()
        .take_while(|s| s.time_s >= t_end - c.window_s);
    let mut range = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for s in w {
        for (r, v) in range.iter_mut().zip([s.uy_a_m, s.drag_n_m, s.lift_n_m]) {
            *r = (r.0.min(v), r.1.max(v));
        }
    }
    range.iter().all(|&(lo, hi)| {
        let mag = 0.5 * (lo.abs() + hi.abs());
        hi - lo <= c.relative_range * mag
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillation_of_a_sine_is_its_mean_amplitude_and_frequency() {
        let s: Vec<(f64, f64)> = (0..4000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                (t, 0.3 + 2.0 * (2.0 * PI * 5.3 * t + 0.4).sin())
            })
            .collect();
        let o = Oscillation::of(&s, 1.0).unwrap();
        assert!((o.mean - 0.3).abs() < 1e-3, "{o:?}");
        assert!((o.amplitude - 2.0).abs() < 1e-3, "{o:?}");
        assert!((o.frequency_hz - 5.3).abs() < 1e-3, "{o:?}");
        assert!(Oscillation::of(&s[..200], 0.0).is_none());
    }

    /// A periodic signal with harmonics (a flat-topped lift) and noise off
    /// its harmonics: the fit finds the periodic part's extremes and period
    /// where the raw signal's crossings and extremes do not.
    #[test]
    fn oscillation_of_a_noisy_periodic_signal_is_its_periodic_part() {
        let (f, f_noise) = (10.7, 112.3);
        let periodic = |t: f64| {
            let p = 2.0 * PI * f * t;
            500.0 + 30.0 * p.sin() + 6.0 * (3.0 * p).sin() + 3.0 * (2.0 * p + 1.0).cos()
        };
        let s: Vec<(f64, f64)> = (0..60_000)
            .map(|i| {
                let t = i as f64 * 1e-4;
                (t, periodic(t) + 4.0 * (2.0 * PI * f_noise * t).sin())
            })
            .collect();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..100_000 {
            let y = periodic(i as f64 / 100_000.0 / f);
            lo = lo.min(y);
            hi = hi.max(y);
        }
        let o = Oscillation::of(&s, 2.0).unwrap();
        assert!((o.frequency_hz / f - 1.0).abs() < 1e-3, "{o:?}");
        assert!((o.mean - 0.5 * (hi + lo)).abs() < 0.05, "{o:?} {lo} {hi}");
        assert!(
            (o.amplitude - 0.5 * (hi - lo)).abs() < 0.05,
            "{o:?} {lo} {hi}"
        );
        // the raw extremes carry the noise's amplitude
        let raw = s
            .iter()
            .filter(|p| p.0 >= 2.0)
            .fold(f64::NEG_INFINITY, |m, p| m.max(p.1));
        assert!(raw > hi + 3.0, "{raw} {hi}");
    }

    #[test]
    fn clipped_area_of_squares_and_a_diamond() {
        let unit = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!((clipped_area(&unit, [0.5, 0.25], [2.0, 0.75]) - 0.25).abs() < 1e-15);
        assert!((clipped_area(&unit, [-1.0, -1.0], [2.0, 2.0]) - 1.0).abs() < 1e-15);
        assert_eq!(clipped_area(&unit, [1.5, 0.0], [2.0, 1.0]), 0.0);
        // a diamond of half-diagonal 1 about the origin, clipped to x >= 0
        let diamond = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
        assert!((clipped_area(&diamond, [0.0, -5.0], [5.0, 5.0]) - 1.0).abs() < 1e-15);
        // and to the unit square: a triangle of area 1/2
        assert!((clipped_area(&diamond, [0.0, 0.0], [1.0, 1.0]) - 0.5).abs() < 1e-15);
    }

    /// A uniform flow through the flag at rest: the inner momentum is
    /// rho u times the flag's volume (area fractions sum to the area).
    #[test]
    fn inner_momentum_of_a_uniform_flow_is_rho_u_volume() {
        let h = 0.003;
        let dims = [200, 40, 2];
        let mut cfg = FluidConfig::lattice(dims, 0.1, Operator::Trt);
        cfg.units = LatticeUnits::new(&PhysicalFluid {
            dx_m: h,
            time_step: TimeStep::Seconds(1e-3),
            density_kg_m3: 1000.0,
            viscosity_pa_s: 1e-3,
            velocity_scale_m_s: 0.1,
        })
        .unwrap();
        cfg.origin_m = [0.2, 0.13, 0.0];
        let grid = Grid::of_fluid(&cfg).unwrap();
        let mut fluid: Fluid<f64> = Fluid::new(&cfg).unwrap();
        let u = [0.05, -0.02, 0.0];
        fluid.initialise(|_| (1.0, u));
        let depth = 2.0 * h;
        let model = flag_model(&FlagCase::FSI1, [37, 4], depth).unwrap();
        let settings = ExplicitSettings {
            coupling_surface: Some("wet".into()),
            ..Default::default()
        };
        let s = ExplicitDynamics::new(model, settings).unwrap();
        let nodes = s.coupling_nodes().to_vec();
        let x: Vec<[f64; 3]> = nodes.iter().map(|&n| s.positions()[n]).collect();
        let inner = InnerFluid::new(grid, &x, &[], 0.0, 1000.0, cfg.units.velocity_m_s());
        let mut p = vec![[0.0; 3]; inner.quads.len()];
        inner.momentum(&fluid, &x, &mut p);
        let volume = (POINT_A_M[0] - flag_root_x_m()) * FLAG_THICKNESS_M * depth;
        for a in 0..2 {
            let total: f64 = p.iter().map(|v| v[a]).sum();
            let expected = 1000.0 * u[a] * volume;
            assert!(
                (total / expected - 1.0).abs() < 1e-9,
                "{a}: {total} vs {expected}"
            );
        }
    }

    #[test]
    fn bad_setup_names_the_parameter() {
        let mut s = TurekHronSetup::fsi1(20);
        s.flag_divisions[1] = 3;
        let e = run(s).unwrap_err();
        assert!(e.to_string().contains("flag_divisions[1]"), "{e}");
        let mut s = TurekHronSetup::fsi1(20);
        s.peak_lattice_speed = 0.5;
        assert!(
            run(s)
                .unwrap_err()
                .to_string()
                .contains("peak_lattice_speed")
        );
    }

    /// The FE flag of the default mesh bends like a Timoshenko cantilever
    /// under a small uniform load (plane strain, $E' = E/(1 - \nu^2)$):
    /// measured +1.1 % at 70 x 4 (shear locking makes 35 x 4 4.7 % too
    /// stiff, the mean-dilatation term 35 x 2 6.9 % too soft).
    #[test]
    fn flag_bends_like_a_timoshenko_cantilever() {
        let case = FlagCase::FSI1;
        let depth = 0.005;
        let q = 1.0; // N/m^3: tip deflection ~3e-5 m, linear regime
        let mut m = flag_model(&case, [70, 4], depth).unwrap();
        m.loads.push(fe::Load::BodyForce {
            element_set: "all".into(),
            force_per_volume_n_m3: [0.0, q, 0.0],
        });
        let m = Model::new(m.mesh, m.parts, m.loads, m.constraints).unwrap();
        let sol = fe::solve_static(&m, &fe::StaticSettings::default()).unwrap();
        let tip: Vec<usize> = m.mesh.node_sets["x_max"]
            .iter()
            .copied()
            .filter(|&n| (m.mesh.nodes[n][1] - POINT_A_M[1]).abs() < 1e-9)
            .collect();
        let uy = tip.iter().map(|&n| sol.displacement[n][1]).sum::<f64>() / tip.len() as f64;
        let (l, t) = (POINT_A_M[0] - flag_root_x_m(), FLAG_THICKNESS_M);
        let nu = case.solid_poisson_ratio;
        let e_plane = case.youngs_modulus_pa() / (1.0 - nu * nu);
        let load = q * t * depth; // per length
        let bending = load * l.powi(4) / (8.0 * e_plane * t.powi(3) / 12.0 * depth);
        let shear = load * l * l / (2.0 * 5.0 / 6.0 * case.solid_shear_modulus_pa * t * depth);
        let ratio = uy / (bending + shear);
        assert!((ratio - 1.0).abs() < 0.02, "{ratio}");
    }

    #[test]
    fn flag_model_has_the_benchmark_geometry() {
        let m = flag_model(&FlagCase::FSI1, [36, 2], 0.005).unwrap();
        let vol = m.mesh.volume();
        let expected = (POINT_A_M[0] - flag_root_x_m()) * FLAG_THICKNESS_M * 0.005;
        assert!((vol / expected - 1.0).abs() < 1e-12);
        assert!((flag_root_x_m() - 0.248_99).abs() < 1e-5);
        assert_eq!(m.mesh.surface_sets["wet"].len(), 2 * 36 + 2);
        assert!((FlagCase::FSI1.youngs_modulus_pa() - 1.4e6).abs() < 1e-6);
        assert!((FlagCase::FSI1.reynolds() - 20.0).abs() < 1e-12);
        assert!((FlagCase::FSI3.reynolds() - 200.0).abs() < 1e-12);
        assert!((FlagCase::FSI2.reynolds() - 100.0).abs() < 1e-12);
        assert!((FlagCase::FSI2.youngs_modulus_pa() - 1.4e6).abs() < 1e-6);
    }
}

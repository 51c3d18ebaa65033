//! Multi-direct forcing (Wang, Fan and Luo 2008, J. Comput. Phys. 227;
//! Kang and Hassan 2011, Int. J. Numer. Meth. Fluids 66).
//!
//! Given the fluid velocity $\mathbf u^0$ predicted without the immersed
//! boundary and the wall velocity $\mathbf U^b_k$ at the markers, repeat for
//! $m = 1..M$:
//! $$\mathbf U_k = I[\mathbf u^{m-1}](\mathbf X_k),\qquad
//!   \Delta\mathbf F_k = \frac{\mathbf U^b_k - \mathbf U_k}{\beta}\,A_k h,$$
//! $$\Delta\mathbf f = S[\Delta\mathbf F],\qquad
//!   \mathbf u^m = \mathbf u^{m-1} + \beta\,\Delta\mathbf f,\qquad
//!   \mathbf f \mathrel{+}= \Delta\mathbf f,$$
//! with $I$, $S$ the interpolation and spreading of [`super::transfer`],
//! $A_k h$ the marker's volume [m³] and $\beta$ [m³ s/kg] the velocity
//! change per unit force density. For an LBM with Guo forcing, whose
//! reported velocity carries half the step's force, $\beta = \Delta t/(2\rho)$.
//! The spread force is then the force the wall exerts on the fluid; the
//! hydrodynamic load on the wall is $-\sum_m \Delta\mathbf F_k$ per marker.
//! One iteration is classical direct forcing; each further one removes part
//! of the slip left by the overlap of neighbouring kernels. Markers whose
//! kernel lies almost all in a solid are inactive (see
//! [`super::transfer`]): no force, and no part in the slip.
//!
//! **Warm start** ([`DirectForcing::warm_start`]). The iterations above are
//! a Jacobi-like solve of $\beta\,I S\,\mathbf F = \mathbf U^b - I\mathbf u^0$
//! that starts from $\mathbf F = 0$ each time. Started instead from
//! $\mathbf F^{(0)}$, the forces of the last stage on the previous fluid
//! state as the caller carries them ([`DirectForcing::next_fluid_state`];
//! [`super::ImmersedWall`] projects them on the surface mesh), with
//! $\mathbf u^0 \mathrel{+}= \beta S[\mathbf F^{(0)}]$ before the first iteration
//! and $\mathbf F^{(0)}$ in the summed force, the solve carries its progress
//! from step to step: a stage removes only the slip the step added plus
//! what the last stage left. Every stage on the same fluid state (the
//! sub-iterations of one coupled step) starts from the same $\mathbf F^{(0)}$,
//! so the traction is still a function of the wall velocity alone. A
//! warm-started stage of $M$ iterations costs one spreading more than a
//! cold one. Measured on the coarse systolic case (1,500 steps): one
//! warm-started iteration leaves an RMS slip of 5.8e-4 m/s, three cold
//! ones 6.0e-4 m/s, one cold one 2.0e-3 m/s.

use super::transfer::Stencils;
use crate::error::{CouplingError, length, positive};
use crate::grid::Grid;

/// Multi-direct forcing with its scratch buffers.
#[derive(Debug, Clone)]
pub struct DirectForcing {
    /// Number of forcing iterations $M$ (>= 1).
    iterations: usize,
    marker_velocity: Vec<[f64; 3]>,
    delta_force: Vec<[f64; 3]>,
    /// Force on the fluid per marker, summed over the iterations [N].
    pub marker_force_n: Vec<[f64; 3]>,
    /// Whether [`DirectForcing::apply`] interpolates once more after the
    /// last iteration to measure the slip left ([`ForcingReport::slip_after_m_s`]).
    /// That interpolation changes no force; a caller that does not read
    /// the slip (the systolic run) saves one of the $M + 1$.
    pub measure_final_slip: bool,
    /// Whether [`DirectForcing::apply`] spreads the summed marker forces
    /// into its force field (on by default). Off, the field is left as it
    /// was and the caller spreads [`DirectForcing::marker_force_n`] itself
    /// ([`super::ImmersedWall::defer_force_field`]).
    pub spread_into_field: bool,
    /// Start from the forces of the last stage on the previous fluid state
    /// instead of zero (see the module doc); off by default.
    pub warm_start: bool,
    /// $\mathbf F^{(0)}$ [N] per marker, set by [`DirectForcing::next_fluid_state`].
    initial_force_n: Vec<[f64; 3]>,
    /// The velocity interpolated at the markers before the first iteration
    /// of the last [`DirectForcing::apply`] [m/s], kept when that forcing had
    /// one iteration: [`DirectForcing::reforce`] starts from it.
    first_interpolation_m_s: Vec<[f64; 3]>,
    /// Whether the last call left what [`DirectForcing::reforce`] needs.
    reforce_ready: bool,
}

/// What a forcing pass achieved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcingReport {
    /// RMS slip $|\mathbf U^b - \mathbf U|$ [m/s] before the first iteration.
    pub slip_before_m_s: f64,
    /// RMS slip after the last iteration (`None` unless
    /// [`DirectForcing::measure_final_slip`]).
    pub slip_after_m_s: Option<f64>,
}

impl DirectForcing {
    /// `iterations` forcing passes on `markers` markers.
    pub fn new(iterations: usize, markers: usize) -> Result<Self, CouplingError> {
        if !(1..=50).contains(&iterations) {
            return Err(CouplingError::OutOfRange {
                name: "ib.forcing_iterations",
                value: iterations as f64,
                allowed: "1..=50 (3 to 5 is usual)",
            });
        }
        Ok(DirectForcing {
            iterations,
            marker_velocity: vec![[0.0; 3]; markers],
            delta_force: vec![[0.0; 3]; markers],
            marker_force_n: vec![[0.0; 3]; markers],
            measure_final_slip: true,
            spread_into_field: true,
            warm_start: false,
            initial_force_n: vec![[0.0; 3]; markers],
            first_interpolation_m_s: Vec::new(),
            reforce_ready: false,
        })
    }

    /// The fluid state the next stages force is a new one (the fluid
    /// stepped): with [`DirectForcing::warm_start`], `carry` maps the
    /// forces of the last stage (first argument) to the start of the next
    /// ones (second, one entry per marker); without, nothing happens.
    pub fn next_fluid_state(&mut self, carry: impl FnOnce(&[[f64; 3]], &mut [[f64; 3]])) {
        if self.warm_start {
            self.initial_force_n
                .resize(self.marker_force_n.len(), [0.0; 3]);
            carry(&self.marker_force_n, &mut self.initial_force_n);
        }
    }

    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Run the iterations. `velocity_m_s` (one `[x, y, z]` per node) is
    /// scratch: it enters as the unforced prediction and leaves corrected
    /// at stencil nodes (by all $M$ iterations if
    /// [`DirectForcing::measure_final_slip`], else by the first $M - 1$);
    /// the force density [N/m³] times `force_field_scale` (e.g. the
    /// conversion to lattice units) is added to `force_field` (3 blocks).
    /// `area_m2` are the marker areas, `wall_velocity_m_s` the target
    /// marker velocities.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        grid: &Grid,
        stencils: &Stencils,
        area_m2: &[f64],
        wall_velocity_m_s: &[[f64; 3]],
        beta_m3_s_kg: f64,
        force_field_scale: f64,
        velocity_m_s: &mut [[f64; 3]],
        force_field: &mut [f64],
    ) -> Result<ForcingReport, CouplingError> {
        self.reforce_ready = false;
        let nm = stencils.len();
        check_marker_inputs(nm, area_m2, wall_velocity_m_s, beta_m3_s_kg)?;
        length("velocity field", velocity_m_s.len(), grid.nodes())?;
        length("force field", force_field.len(), 3 * grid.nodes())?;
        self.marker_velocity.resize(nm, [0.0; 3]);
        let h = grid.dx_m;
        if self.start_forces(stencils) {
            stencils.spread_add_nodes(grid, &self.delta_force, beta_m3_s_kg, velocity_m_s);
        }
        // the iterations, then (if asked) one pass that only measures the
        // slip they left
        let passes = self.iterations + usize::from(self.measure_final_slip);
        let (mut slip_before, mut slip_after) = (0.0, None);
        for m in 0..passes {
            let forcing = m < self.iterations;
            stencils.interpolate(grid, velocity_m_s, &mut self.marker_velocity);
            if m == 0 && self.iterations == 1 {
                self.first_interpolation_m_s.clear();
                self.first_interpolation_m_s
                    .extend_from_slice(&self.marker_velocity);
            }
            let (forces, delta) = (&mut self.marker_force_n, &mut self.delta_force);
            let rms = slip_increments(
                stencils,
                area_m2,
                wall_velocity_m_s,
                &self.marker_velocity,
                beta_m3_s_kg,
                h,
                m,
                |k, d| {
                    if forcing {
                        for (f, dv) in forces[k].iter_mut().zip(d) {
                            *f += dv;
                        }
                        delta[k] = d;
                    }
                },
            )?;
            if m == 0 {
                slip_before = rms;
            }
            if !forcing {
                slip_after = Some(rms);
            } else if m + 1 < passes {
                // the velocity moved by this iteration's force, for the
                // next pass's interpolation
                stencils.spread_add_nodes(grid, &self.delta_force, beta_m3_s_kg, velocity_m_s);
            }
        }
        // the force density of all iterations at once: spread from the
        // summed marker forces
        if self.spread_into_field {
            stencils.spread_add(grid, &self.marker_force_n, force_field_scale, force_field);
        }
        self.reforce_ready = self.iterations == 1;
        Ok(ForcingReport {
            slip_before_m_s: slip_before,
            slip_after_m_s: slip_after,
        })
    }

    /// Set the summed marker forces (and the increment scratch) to their
    /// start: $\mathbf F^{(0)}$ at the active markers when warm-started and
    /// carried forces exist, else zero. Returns whether they are
    /// $\mathbf F^{(0)}$ (then the caller spreads them into the velocity).
    fn start_forces(&mut self, stencils: &Stencils) -> bool {
        let nm = stencils.len();
        self.delta_force.resize(nm, [0.0; 3]);
        self.marker_force_n.resize(nm, [0.0; 3]);
        let warm = self.warm_start && self.initial_force_n.len() == nm;
        for k in 0..nm {
            let f0 = if warm && stencils.is_active(k) {
                self.initial_force_n[k]
            } else {
                [0.0; 3]
            };
            self.marker_force_n[k] = f0;
            self.delta_force[k] = f0;
        }
        warm
    }

    /// Whether [`DirectForcing::reforce`] may follow: the last
    /// [`DirectForcing::apply`] succeeded with one iteration.
    pub fn can_reforce(&self) -> bool {
        self.reforce_ready
    }

    /// The marker forces of a one-iteration [`DirectForcing::apply`] on the
    /// same fluid state and the same `stencils` as the last one, for new
    /// target velocities `wall_velocity_m_s`: with the velocity that apply
    /// interpolated before its iteration, $\mathbf U^0_k$ (the prediction
    /// plus $\beta S[\mathbf F^{(0)}]$ when warm-started),
    /// $\mathbf F_k = \mathbf F^{(0)}_k + (\mathbf U^b_k - \mathbf U^0_k)\,A_k h/\beta$,
    /// the bits that apply would give. No transfer runs and no field is
    /// written ([`Stencils::spread_add`] the forces for that). The report's
    /// `slip_after_m_s` is `None`.
    pub fn reforce(
        &mut self,
        grid: &Grid,
        stencils: &Stencils,
        area_m2: &[f64],
        wall_velocity_m_s: &[[f64; 3]],
        beta_m3_s_kg: f64,
    ) -> Result<ForcingReport, CouplingError> {
        let nm = stencils.len();
        if !self.reforce_ready || self.first_interpolation_m_s.len() != nm {
            return Err(CouplingError::Solver {
                which: "immersed boundary",
                what: "reforce without a one-iteration forcing stage on these stencils before it"
                    .into(),
            });
        }
        check_marker_inputs(nm, area_m2, wall_velocity_m_s, beta_m3_s_kg)?;
        self.start_forces(stencils);
        let forces = &mut self.marker_force_n;
        let rms = slip_increments(
            stencils,
            area_m2,
            wall_velocity_m_s,
            &self.first_interpolation_m_s,
            beta_m3_s_kg,
            grid.dx_m,
            0,
            |k, d| {
                for (f, dv) in forces[k].iter_mut().zip(d) {
                    *f += dv;
                }
            },
        )?;
        Ok(ForcingReport {
            slip_before_m_s: rms,
            slip_after_m_s: None,
        })
    }
}

/// The checks [`DirectForcing::apply`] and [`DirectForcing::reforce`]
/// share: $\beta > 0$, one area and one target velocity per marker.
fn check_marker_inputs(
    markers: usize,
    area_m2: &[f64],
    wall_velocity_m_s: &[[f64; 3]],
    beta_m3_s_kg: f64,
) -> Result<(), CouplingError> {
    positive("ib.beta_m3_s_kg", beta_m3_s_kg)?;
    length("marker areas", area_m2.len(), markers)?;
    length("wall velocities", wall_velocity_m_s.len(), markers)
}

/// One forcing iteration's increments: for each marker `k`, `add(k, d)`
/// with $\Delta\mathbf F_k = (\mathbf U^b_k - \mathbf U_k)\,A_k h/\beta$
/// [N] at an active marker ($\mathbf U$ = `interpolated_m_s`) and zero at
/// an inactive one. Returns the RMS slip $|\mathbf U^b - \mathbf U|$ over
/// the active markers; not finite, the error names iteration `index`.
#[allow(clippy::too_many_arguments)]
fn slip_increments(
    stencils: &Stencils,
    area_m2: &[f64],
    wall_velocity_m_s: &[[f64; 3]],
    interpolated_m_s: &[[f64; 3]],
    beta_m3_s_kg: f64,
    h: f64,
    index: usize,
    mut add: impl FnMut(usize, [f64; 3]),
) -> Result<f64, CouplingError> {
    let mut slip2 = 0.0;
    let mut active = 0usize;
    for k in 0..stencils.len() {
        let mut d = [0.0; 3];
        if stencils.is_active(k) {
            active += 1;
            for a in 0..3 {
                let s = wall_velocity_m_s[k][a] - interpolated_m_s[k][a];
                slip2 += s * s;
                d[a] = s / beta_m3_s_kg * area_m2[k] * h;
            }
        }
        add(k, d);
    }
    let rms = (slip2 / active.max(1) as f64).sqrt();
    if !rms.is_finite() {
        return Err(CouplingError::NotFinite {
            name: "immersed-boundary slip",
            index,
            value: rms,
        });
    }
    Ok(rms)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delta::Kernel;
    use crate::ib::markers::MarkerSet;
    use crate::surface::uv_sphere;

    /// A sphere of markers moving at U in fluid at rest: the slip falls with
    /// the iterations, and the spread force is the sum of the marker forces.
    #[test]
    fn slip_falls_with_iterations_and_force_is_conserved() {
        let h = 1e-3;
        let g = Grid::new([0.0; 3], h, [24, 24, 24], [true; 3]).unwrap();
        let (v, t) = uv_sphere([0.0115, 0.0121, 0.0118], 0.006, 16, 32);
        let markers = MarkerSet::from_surface(&v, &t, h).unwrap();
        let mut st = Stencils::with_capacity(Kernel::Peskin4, markers.len());
        st.update(&g, &markers.position_m).unwrap();
        let wall = vec![[0.01, 0.0, -0.02]; markers.len()];
        let beta = 1e-5 / (2.0 * 1050.0);
        let mut previous = f64::INFINITY;
        for iterations in [1, 3, 6, 12] {
            let mut df = DirectForcing::new(iterations, markers.len()).unwrap();
            let mut u = vec![[0.0; 3]; g.nodes()];
            let mut f = vec![0.0; 3 * g.nodes()];
            let r = df
                .apply(&g, &st, &markers.area_m2, &wall, beta, 1.0, &mut u, &mut f)
                .unwrap();
            let after = r.slip_after_m_s.expect("measured by default");
            assert!(after < r.slip_before_m_s);
            assert!(after < previous, "{iterations}: {r:?}");
            previous = after;
            // without the final slip: the same force, bit for bit
            let mut quick = DirectForcing::new(iterations, markers.len()).unwrap();
            quick.measure_final_slip = false;
            let (mut u2, mut f2) = (vec![[0.0; 3]; g.nodes()], vec![0.0; 3 * g.nodes()]);
            let r2 = quick
                .apply(
                    &g,
                    &st,
                    &markers.area_m2,
                    &wall,
                    beta,
                    1.0,
                    &mut u2,
                    &mut f2,
                )
                .unwrap();
            assert_eq!(r2.slip_after_m_s, None);
            assert_eq!(r2.slip_before_m_s, r.slip_before_m_s);
            assert_eq!(f2, f);
            assert_eq!(quick.marker_force_n, df.marker_force_n);
            let n = g.nodes();
            for a in 0..3 {
                let grid_sum: f64 = f[a * n..(a + 1) * n].iter().sum::<f64>() * g.cell_volume_m3();
                let marker_sum: f64 = df.marker_force_n.iter().map(|x| x[a]).sum();
                assert!((grid_sum - marker_sum).abs() <= 1e-9 * marker_sum.abs().max(1e-12));
            }
        }
        // measured: the slip falls by about 0.62 per iteration on this
        // sphere (markers about h/2 to h apart); twelve leave under 1 %
        assert!(
            previous < 0.01 * (0.01f64.powi(2) + 0.02f64.powi(2)).sqrt(),
            "{previous}"
        );
    }

    #[test]
    fn bad_iteration_count_is_rejected() {
        assert!(DirectForcing::new(0, 10).is_err());
    }
}

//! One immersed wall in an `lbm` fluid: the per-step forcing stage.
//!
//! Each fluid step, for a wall whose vertex positions and velocities are
//! given (prescribed motion, or the FE endocardium inside a coupling
//! iteration):
//! 1. move the markers (retracted into the wall by $r_d$ if asked, with
//!    their normal velocity keeping the surface's volume flux: see
//!    [`MarkerSet`]) and rebuild their stencils;
//! 2. clear the immersed-boundary force field; read the predicted velocity
//!    $\mathbf u^*$ (Guo half-force corrected, carrying only the non-IB
//!    forces) at the stencil nodes;
//! 3. multi-direct forcing with $\beta = \Delta t/(2\rho)$ (Guo forcing puts
//!    half of the step's force in the reported velocity, so the velocity
//!    at the markers after the step's forcing is $\mathbf u^* + \beta\mathbf f$),
//!    from zero or, warm-started, from the last step's forces
//!    ([`ImmersedWall::carry_forces`]);
//! 4. write the force density into the fluid's force field (lattice units).
//!
//! The fluid step itself is the caller's ([`lbm::Fluid::step`]), so the
//! coupling loop stays visible in one place.
//!
//! **The region outside the cavity** is fictitious fluid: the lattice
//! covers both sides of the wall and the wall is a thin interface. The
//! fluid on the far side moves with the wall, so fluid is neither created
//! nor destroyed where the wall sweeps; the volume the wall displaces
//! inside must leave through the outlet, which the `moving-wall-mass`
//! problem measures. The hydrodynamic load on the wall is
//! $-\mathbf F_k$ per marker: the stress jump across the interface, i.e.
//! the inner fluid's traction minus the fictitious fluid's.

use super::{DirectForcing, ForcingReport, MarkerSet, Stencils};
use crate::delta::Kernel;
use crate::error::CouplingError;
use crate::grid::Grid;
use lbm::Fluid;
use lbm::fluid::VELOCITY_RUN;
use lbm::real::Storage;
use rayon::prelude::*;
use std::time::Instant;

/// How far ahead in the plane's support (in nodes) the predicted-velocity
/// read asks for the populations of the nodes it has not read yet, and
/// every how many nodes. Measured on the coarse systolic case's 20,712
/// support nodes with the caches flushed before each read (one thread,
/// medians of ten): 3.26 ms without, 2.03 ms with 32 nodes ahead every 2
/// after an even number of steps, 5.30 and 2.28 ms after an odd one; 48
/// ahead gave the same. The values read are the same bits.
const PREFETCH_AHEAD: usize = 40;
const PREFETCH_STRIDE: usize = 2;

/// The fluid's per-cell force field (3 blocks, lattice units), or the
/// error that it has none.
fn force_field_of<T: Storage>(fluid: &mut Fluid<T>) -> Result<&mut [f64], CouplingError> {
    fluid
        .force_field_lattice_mut()
        .ok_or(CouplingError::OutOfRange {
            name: "fluid.force_field",
            value: 0.0,
            allowed: "true (the immersed boundary needs a per-cell force field)",
        })
}

/// $\beta = \Delta t/(2\rho)$ [m³ s/kg]: the velocity change per unit force
/// density the forcing's reported velocity sees (Guo forcing puts half of
/// the step's force in it).
fn forcing_beta(units: &lbm::LatticeUnits) -> f64 {
    units.dt_s / (2.0 * units.density_kg_m3)
}

/// Zero the force field (3 blocks, lattice units) at the support of
/// `stencils`.
fn clear_support(grid: &Grid, stencils: &Stencils, field: &mut [f64]) {
    let pl = grid.plane_len();
    grid.planes_mut(field)
        .enumerate()
        .for_each(|(z, [fx, fy, fz])| {
            for &i in stencils.plane_support(z) {
                let i = i as usize;
                debug_assert!(i < pl);
                fx[i] = 0.0;
                fy[i] = 0.0;
                fz[i] = 0.0;
            }
        });
}

/// A triangulated immersed wall with its markers and scratch.
pub struct ImmersedWall {
    pub grid: Grid,
    pub triangles: Vec<[usize; 3]>,
    pub markers: MarkerSet,
    /// The stencils of the last forcing stage (only [`ImmersedWall::apply`]
    /// updates them: their support is where the wall wrote the force).
    stencils: Stencils,
    pub forcing: DirectForcing,
    /// Marker target velocities [m/s].
    marker_velocity: Vec<[f64; 3]>,
    /// Velocity scratch [m/s], valid only at stencil nodes.
    velocity: Vec<[f64; 3]>,
    /// The predicted velocity $\mathbf u^*$ [m/s] read at each node, valid
    /// where `predicted_stamp` equals `predicted_generation`: a node's
    /// value is read from the fluid once per fluid state, however many
    /// forcing stages run on that state (see [`ImmersedWall::fluid_unchanged`]).
    predicted: Vec<[f64; 3]>,
    predicted_stamp: Vec<u32>,
    predicted_generation: u32,
    /// Whether the next stage may reuse `predicted` (set by
    /// [`ImmersedWall::fluid_unchanged`], cleared by every stage).
    reuse_predicted: bool,
    /// Whether the fluid's force field is zero outside the stencils'
    /// support: the last forcing stage ran to its end without a
    /// background field. The next one then clears only that support.
    force_only_on_support: bool,
    /// Whether the marker forces changed (a [`ImmersedWall::reforce`], or
    /// a deferred [`ImmersedWall::apply`]) since the force field was
    /// written.
    force_field_stale: bool,
    /// Whether the force field is zero on the current stencils' support
    /// (a deferred [`ImmersedWall::apply`] cleared the last support and
    /// wrote nothing): [`ImmersedWall::write_force_field`] need not clear.
    support_clear: bool,
    /// Leave the force field to [`ImmersedWall::write_force_field`]: an
    /// [`ImmersedWall::apply`] without a background clears the last
    /// support and computes the marker forces, but does not spread them
    /// (see [`ImmersedWall::defer_force_field`]). Off by default.
    defer_field: bool,
    /// Per-vertex scratch of [`ImmersedWall::carry_forces`].
    vertex_load: Vec<[f64; 3]>,
    vertex_area: Vec<f64>,
    /// Seconds spent in the forcing stage since construction.
    pub ib_time_s: f64,
    /// Markers whose kernel lay almost all in solid cells at the last
    /// forcing stage (they do not force the fluid).
    pub inactive_markers: usize,
}

impl ImmersedWall {
    /// Markers at most `spacing_m` apart (about one lattice spacing) on the
    /// surface `vertices_m`, `triangles`; `forcing_iterations` >= 1.
    pub fn new(
        grid: Grid,
        vertices_m: &[[f64; 3]],
        triangles: &[[usize; 3]],
        spacing_m: f64,
        kernel: Kernel,
        forcing_iterations: usize,
    ) -> Result<Self, CouplingError> {
        let markers = MarkerSet::from_surface(vertices_m, triangles, spacing_m)?;
        let mut stencils = Stencils::with_capacity(kernel, markers.len());
        stencils.update(&grid, &markers.position_m)?;
        let forcing = DirectForcing::new(forcing_iterations, markers.len())?;
        Ok(ImmersedWall {
            grid,
            triangles: triangles.to_vec(),
            marker_velocity: vec![[0.0; 3]; markers.len()],
            velocity: vec![[0.0; 3]; grid.nodes()],
            predicted: vec![[0.0; 3]; grid.nodes()],
            predicted_stamp: vec![0; grid.nodes()],
            predicted_generation: 0,
            reuse_predicted: false,
            force_only_on_support: false,
            force_field_stale: false,
            support_clear: false,
            defer_field: false,
            vertex_load: Vec::new(),
            vertex_area: Vec::new(),
            markers,
            stencils,
            forcing,
            ib_time_s: 0.0,
            inactive_markers: 0,
        })
    }

    /// Retract the markers by `retraction_m` [m] along the surface normal,
    /// away from the fluid (see [`MarkerSet`]'s module documentation):
    /// at most one lattice spacing in size. It applies from the next
    /// [`ImmersedWall::apply`].
    pub fn set_marker_retraction_m(&mut self, retraction_m: f64) -> Result<(), CouplingError> {
        self.markers.set_retraction_m(retraction_m, self.grid.dx_m)
    }

    /// For a caller that steps the fluid only through
    /// [`ImmersedWall::write_force_field`] (the coupled step's
    /// [`crate::fsi::FluidSolver::complete_step`]): [`ImmersedWall::apply`]
    /// without a background then leaves the marker forces unspread, and
    /// `write_force_field` spreads the forces of the last stage, whichever
    /// it was. A coupled step of several sub-iterations spreads once
    /// instead of once in its first stage and again before the fluid steps;
    /// the field the fluid steps with is the same, bit for bit.
    pub fn defer_force_field(&mut self, defer: bool) {
        self.defer_field = defer;
    }

    /// The stencils of the last forcing stage.
    pub fn stencils(&self) -> &Stencils {
        &self.stencils
    }

    /// Declare that the fluid has not changed since the last forcing stage
    /// (no step, no change of its populations, cell kinds or background
    /// force): the next [`ImmersedWall::apply`] then reads the predicted
    /// velocity from the fluid only at support nodes the last stage did not
    /// read, and takes the others' from that stage. The values, and so the
    /// result, are the same bits as a fresh read: the force field at the
    /// support is cleared (or set to the background) before every read.
    /// The coupling iteration calls this before each sub-iteration after
    /// the first, whose walls differ but whose fluid state is the step's
    /// start.
    pub fn fluid_unchanged(&mut self) {
        self.reuse_predicted = true;
    }

    /// The forcing stage for a wall at `vertices_m` moving at
    /// `vertex_velocity_m_s`; leaves the force in `fluid`'s force field.
    /// `background` (3 blocks, lattice units), if given, is a non-IB force
    /// field the step also applies (it is in the field while the predicted
    /// velocity is read, so the forcing accounts for it).
    ///
    /// Without a background the field is zero but at the wall's support.
    /// Only the nodes the last stage wrote are cleared (the whole field
    /// after a background, an error, or at the first stage), so the field
    /// must be the one this wall forced last and nobody else may write it
    /// between two stages.
    pub fn apply<T: Storage>(
        &mut self,
        fluid: &mut Fluid<T>,
        vertices_m: &[[f64; 3]],
        vertex_velocity_m_s: &[[f64; 3]],
        background: Option<&[f64]>,
    ) -> Result<ForcingReport, CouplingError> {
        let t0 = Instant::now();
        // taken first: a stage that fails leaves no reuse behind
        let reuse_predicted = std::mem::take(&mut self.reuse_predicted);
        let units = *fluid.units();
        let n = self.grid.nodes();
        if fluid.cells() != n {
            return Err(CouplingError::Length {
                name: "fluid cells",
                found: fluid.cells(),
                expected: n,
            });
        }
        self.markers.update(vertices_m, &self.triangles);
        self.markers.velocities_from_vertices(
            &self.triangles,
            vertex_velocity_m_s,
            &mut self.marker_velocity,
        );
        {
            let field = force_field_of(fluid)?;
            match background {
                Some(b) if b.len() == field.len() => field.copy_from_slice(b),
                Some(b) => {
                    return Err(CouplingError::Length {
                        name: "background force field",
                        found: b.len(),
                        expected: field.len(),
                    });
                }
                None if self.force_only_on_support => {
                    clear_support(&self.grid, &self.stencils, field)
                }
                None => field.par_iter_mut().for_each(|f| *f = 0.0),
            }
        }
        self.force_only_on_support = false;
        self.force_field_stale = false;
        self.support_clear = false;
        self.stencils.update(&self.grid, &self.markers.position_m)?;
        let solid = &*fluid;
        self.inactive_markers =
            self.stencils
                .restrict_to_fluid_of(&self.grid, Some(solid.geometry_label()), |c| {
                    solid.is_solid(c)
                });
        // the predicted velocity at each distinct support node, in
        // parallel over z planes (each plane's nodes are its own); read
        // from the fluid once per fluid state. The read is the fluid's
        // half-force-corrected velocity, zero at a solid node: a solid
        // node's populations are not a fluid state (after an odd number of
        // steps the AA pattern reads there the populations streaming into
        // the wall). The kernels are restricted to fluid nodes, so a solid
        // node's value has weight zero; it is zero so that nothing
        // non-finite can enter.
        if !reuse_predicted {
            self.carry_forces(vertices_m.len());
            self.predicted_generation = self.predicted_generation.wrapping_add(1);
            if self.predicted_generation == 0 {
                self.predicted_stamp.iter_mut().for_each(|s| *s = 0);
                self.predicted_generation = 1;
            }
        }
        let generation = self.predicted_generation;
        let vs = units.velocity_m_s();
        let (stencils, pl, nx) = (&self.stencils, self.grid.plane_len(), self.grid.dims[0]);
        self.velocity
            .par_chunks_mut(pl)
            .zip(self.predicted.par_chunks_mut(pl))
            .zip(self.predicted_stamp.par_chunks_mut(pl))
            .enumerate()
            .for_each(|(z, ((velocity, known), stamp))| {
                // the unread nodes in runs of consecutive cells of one row
                // (the support is sorted), each run read at once
                // ([`Fluid::velocity_lattice_run`]: the bits of a read cell
                // by cell; the coarse systolic case's forcing stage 6.1 ->
                // 5.75 ms per step over its first 600 steps)
                let support = stencils.plane_support(z);
                let mut run = [[0.0; 3]; VELOCITY_RUN];
                // the unread runs ahead asked for while this one is summed:
                // the read waits on memory, not on its arithmetic
                let mut ahead = 0;
                let mut k = 0;
                while k < support.len() {
                    while ahead < (k + PREFETCH_AHEAD).min(support.len()) {
                        let i = support[ahead] as usize;
                        if stamp[i] != generation {
                            solid.prefetch_run(z * pl + i);
                        }
                        ahead += PREFETCH_STRIDE;
                    }
                    let i0 = support[k] as usize;
                    if stamp[i0] == generation {
                        velocity[i0] = known[i0];
                        k += 1;
                        continue;
                    }
                    let row_end = (i0 / nx + 1) * nx;
                    let mut len = 1;
                    while len < VELOCITY_RUN
                        && k + len < support.len()
                        && support[k + len] as usize == i0 + len
                        && i0 + len < row_end
                        && stamp[i0 + len] != generation
                    {
                        len += 1;
                    }
                    solid.velocity_lattice_run(z * pl + i0, [i0 % nx, i0 / nx, z], &mut run[..len]);
                    for (m, u) in run[..len].iter().enumerate() {
                        let i = i0 + m;
                        known[i] = u.map(|v| v * vs);
                        stamp[i] = generation;
                        velocity[i] = known[i];
                    }
                    k += len;
                }
            });
        let beta = forcing_beta(&units);
        let field = force_field_of(fluid)?;
        let defer = self.defer_field && background.is_none();
        self.forcing.spread_into_field = !defer;
        let report = self.forcing.apply(
            &self.grid,
            &self.stencils,
            &self.markers.area_m2,
            &self.marker_velocity,
            beta,
            1.0 / units.force_density_n_m3(),
            &mut self.velocity,
            field,
        )?;
        self.force_only_on_support = background.is_none();
        // deferred: the old support is cleared, the field is zero
        self.force_field_stale = defer;
        self.support_clear = defer;
        self.ib_time_s += t0.elapsed().as_secs_f64();
        Ok(report)
    }

    /// Whether [`ImmersedWall::reforce`] may follow: the last stage was an
    /// [`ImmersedWall::apply`] without a background, with one forcing
    /// iteration, and nothing has changed the wall since.
    pub fn can_reforce(&self) -> bool {
        self.force_only_on_support && self.forcing.can_reforce()
    }

    /// The forcing stage again on the same fluid state and the same marker
    /// positions as the last [`ImmersedWall::apply`], for new vertex
    /// velocities: [`DirectForcing::reforce`], no transfer and no stencil
    /// update. The fluid's force field keeps the last stage's force until
    /// [`ImmersedWall::write_force_field`].
    ///
    /// For the sub-iterations of a coupled step: their walls differ by
    /// $(\mathbf v_k - \mathbf v_0)\,\Delta t/2$ in position, of the order
    /// of $10^{-9}$ m on the coarse systolic case (estimated: a change of
    /// 1e-3 of a 0.2 m/s wall speed over half of its 2e-5 s step, 2e-9 m,
    /// about a millionth of a lattice spacing), so the geometry is taken from the first
    /// sub-iteration while the velocity, which carries the added-mass
    /// coupling, is each sub-iteration's own. Measured on the coarse default
    /// run: EF, peak LVP and rotation move by 1e-5 of their values or less,
    /// the particle and TAWSS figures not at all (in their printed digits),
    /// and the forcing stage takes 3.5-3.6 instead of 4.9-5.2 ms per step
    /// over the first 600 steps (two runs of each).
    pub fn reforce(
        &mut self,
        vertex_velocity_m_s: &[[f64; 3]],
        units: &lbm::LatticeUnits,
    ) -> Result<ForcingReport, CouplingError> {
        if !self.can_reforce() {
            return Err(CouplingError::Solver {
                which: "immersed boundary",
                what: "reforce without a one-iteration forcing stage before it".into(),
            });
        }
        let t0 = Instant::now();
        self.markers.velocities_from_vertices(
            &self.triangles,
            vertex_velocity_m_s,
            &mut self.marker_velocity,
        );
        let beta = forcing_beta(units);
        let report = self.forcing.reforce(
            &self.grid,
            &self.stencils,
            &self.markers.area_m2,
            &self.marker_velocity,
            beta,
        );
        self.force_field_stale |= report.is_ok();
        self.ib_time_s += t0.elapsed().as_secs_f64();
        report
    }

    /// Write the marker forces of the last stage into `fluid`'s force field
    /// (the support cleared, the forces spread): the field
    /// [`ImmersedWall::apply`] leaves when it is not deferred. Nothing to do
    /// if the field already holds them (no reforce and no deferred apply
    /// since it was written).
    pub fn write_force_field<T: Storage>(
        &mut self,
        fluid: &mut Fluid<T>,
    ) -> Result<(), CouplingError> {
        if !std::mem::take(&mut self.force_field_stale) {
            return Ok(());
        }
        let t0 = Instant::now();
        let units = *fluid.units();
        let field = force_field_of(fluid)?;
        if !std::mem::take(&mut self.support_clear) {
            clear_support(&self.grid, &self.stencils, field);
        }
        self.stencils.spread_add(
            &self.grid,
            &self.forcing.marker_force_n,
            1.0 / units.force_density_n_m3(),
            field,
        );
        self.ib_time_s += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// A new fluid state: a warm-started forcing ([`DirectForcing::warm_start`])
    /// starts its next stages from the last stage's marker forces projected
    /// on the surface mesh's piecewise-linear tractions
    /// ([`MarkerSet::project_on_vertex_tractions`]).
    ///
    /// Why projected: there are about two markers per $h^2$ and one grid
    /// node, so part of the marker forces (their variation between markers
    /// of one triangle) spreads to almost nothing on the grid. The slip
    /// cannot correct it, and carried from step to step unprojected it
    /// grows: measured on the coarse systolic case, the marker-force norm
    /// rose to 1.2, 3.1 and 5.6 N after 500, 1500 and 3000 steps (0.07,
    /// 0.05 and 0.03 N without the carry), and the vertex loads to 10 times
    /// theirs. The surface mesh resolves what the structure feels; the
    /// projection keeps that and the total force.
    fn carry_forces(&mut self, vertices: usize) {
        self.vertex_load.resize(vertices, [0.0; 3]);
        self.vertex_area.resize(vertices, 0.0);
        let (markers, triangles) = (&self.markers, &self.triangles);
        let (load, area) = (&mut self.vertex_load, &mut self.vertex_area);
        self.forcing.next_fluid_state(|forces, out| {
            markers.project_on_vertex_tractions(triangles, forces, load, area, out)
        });
    }

    /// Hydrodynamic nodal forces on the surface vertices [N]: the marker
    /// loads $-\mathbf F_k$ distributed with the markers' barycentric
    /// weights (the transpose of the velocity transfer, so the power the
    /// fluid does on the wall equals the power the wall receives). Divide by
    /// [`crate::surface::vertex_areas`] for a traction [Pa].
    pub fn vertex_loads_n(&self, out: &mut [[f64; 3]]) {
        self.markers
            .to_vertices(&self.triangles, &self.forcing.marker_force_n, out);
        for o in out.iter_mut() {
            *o = o.map(|v| -v);
        }
    }

    /// Hydrodynamic force on the wall [N], summed over markers.
    pub fn total_wall_force_n(&self) -> [f64; 3] {
        let mut s = [0.0; 3];
        for f in &self.forcing.marker_force_n {
            for a in 0..3 {
                s[a] -= f[a];
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::uv_sphere;
    use lbm::{FluidConfig, Operator};

    /// Lattice spacing of [`sphere_problem`] [m].
    const H: f64 = 1e-3;

    /// A periodic 24^3 lattice with a force field and a sphere of radius
    /// 6 mm inside it: the fluid's set-up, its grid and the sphere's
    /// vertices and triangles.
    fn sphere_problem() -> (FluidConfig, Grid, Vec<[f64; 3]>, Vec<[usize; 3]>) {
        let units = lbm::LatticeUnits::new(&lbm::PhysicalFluid {
            dx_m: H,
            time_step: lbm::TimeStep::Seconds(1e-5),
            density_kg_m3: 1050.0,
            viscosity_pa_s: 0.0035,
            velocity_scale_m_s: 0.05,
        })
        .unwrap();
        let cfg = FluidConfig {
            units,
            force_field: true,
            periodic: [true; 3],
            ..FluidConfig::lattice([24, 24, 24], 0.1, Operator::Trt)
        };
        let grid = Grid::of_fluid(&cfg).unwrap();
        let (v, t) = uv_sphere([0.0115, 0.0121, 0.0118], 0.006, 12, 24);
        (cfg, grid, v, t)
    }

    /// A sphere moving at a fixed velocity through a fluid at rest, forced
    /// stage after stage on the same populations, each stage declared a new
    /// fluid state up to stage `unchanged_from` and the same one after:
    /// returns the slip after each stage and the marker forces of each.
    fn sphere_stages(
        warm_start: bool,
        iterations: usize,
        stages: usize,
        unchanged_from: usize,
    ) -> (Vec<f64>, Vec<Vec<[f64; 3]>>) {
        let (cfg, grid, v, t) = sphere_problem();
        let mut fluid: Fluid<f64> = Fluid::new(&cfg).unwrap();
        fluid.initialise(|_| (1.0, [0.0; 3]));
        let mut wall = ImmersedWall::new(grid, &v, &t, H, Kernel::Peskin4, iterations).unwrap();
        wall.forcing.warm_start = warm_start;
        let velocity = vec![[0.01, 0.0, -0.02]; v.len()];
        let (mut slip, mut forces) = (Vec::new(), Vec::new());
        for stage in 0..stages {
            if stage >= unchanged_from {
                wall.fluid_unchanged();
            }
            let r = wall.apply(&mut fluid, &v, &velocity, None).unwrap();
            slip.push(r.slip_after_m_s.unwrap());
            forces.push(wall.forcing.marker_force_n.clone());
        }
        (slip, forces)
    }

    /// Warm-started, each stage on a new fluid state starts from the last
    /// one's forces: on an unchanged problem the slip falls stage after
    /// stage, one iteration per stage reaches the slip of three and then of
    /// twelve cold iterations, and the forces settle (the projection keeps
    /// the marker-scale part of the forces, which the grid cannot correct,
    /// from growing: without it they grow without bound). Stages on one
    /// fluid state all start from the same forces: the same bits.
    #[test]
    fn warm_started_forcing_carries_its_progress_and_settles() {
        let (cold3, _) = sphere_stages(false, 3, 1, 1);
        let (cold12, _) = sphere_stages(false, 12, 1, 1);
        let (warm, forces) = sphere_stages(true, 1, 60, 60);
        assert!(warm.windows(2).take(20).all(|w| w[1] < w[0]), "{warm:?}");
        assert!(warm[4] < cold3[0], "{warm:?} {cold3:?}");
        assert!(warm[40] < cold12[0], "{warm:?} {cold12:?}");
        let norm = |f: &[[f64; 3]]| f.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
        let change: Vec<[f64; 3]> = forces[59]
            .iter()
            .zip(&forces[49])
            .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
            .collect();
        // measured: 1e-10 of the norm (the unprojected carry: 1e-2)
        assert!(
            norm(&change) < 1e-6 * norm(&forces[59]),
            "forces still change: {} of {}",
            norm(&change),
            norm(&forces[59])
        );
        // the sub-iterations of one coupled step: one fluid state, started
        // from the forces of the stage before it
        let (same, same_forces) = sphere_stages(true, 1, 4, 2);
        assert!(same[1] < same[0]);
        assert_eq!(same[1], same[2]);
        assert_eq!(same[1], same[3]);
        assert_eq!(same_forces[1], same_forces[2]);
        assert_eq!(same_forces[1], same_forces[3]);
    }

    /// A re-forcing for a new wall velocity gives the marker forces and the
    /// force field of a fresh one-iteration stage at the same positions,
    /// bit for bit, cold and warm-started (after two stages on new fluid
    /// states, so that the carried forces are not zero); with more than one
    /// forcing iteration it is refused.
    #[test]
    fn reforce_is_a_fresh_stage_for_the_new_velocity() {
        let (cfg, grid, v, t) = sphere_problem();
        let first = vec![[0.01, 0.0, -0.02]; v.len()];
        let second: Vec<[f64; 3]> = v
            .iter()
            .map(|x| [0.012, 3.0 * (x[0] - 0.0115), -0.018])
            .collect();
        for warm in [false, true] {
            let run = |reforce: bool| {
                let mut fluid: Fluid<f64> = Fluid::new(&cfg).unwrap();
                fluid.initialise(|p| (1.0, [0.001 * p[1].sin(), 0.0, 0.0]));
                let mut wall = ImmersedWall::new(grid, &v, &t, H, Kernel::Peskin4, 1).unwrap();
                wall.forcing.warm_start = warm;
                for _ in 0..2 {
                    wall.apply(&mut fluid, &v, &first, None).unwrap();
                }
                wall.fluid_unchanged();
                wall.apply(&mut fluid, &v, &first, None).unwrap();
                if reforce {
                    assert!(wall.can_reforce());
                    wall.reforce(&second, fluid.units()).unwrap();
                    wall.write_force_field(&mut fluid).unwrap();
                } else {
                    wall.fluid_unchanged();
                    wall.apply(&mut fluid, &v, &second, None).unwrap();
                }
                (
                    wall.forcing.marker_force_n.clone(),
                    fluid.force_field_lattice_mut().unwrap().to_vec(),
                )
            };
            let (fresh_forces, fresh_field) = run(false);
            let (forces, field) = run(true);
            assert!(fresh_forces.iter().flatten().any(|f| f.abs() > 0.0));
            assert_eq!(forces, fresh_forces, "warm start {warm}");
            assert_eq!(field, fresh_field, "warm start {warm}");
        }
        let mut fluid: Fluid<f64> = Fluid::new(&cfg).unwrap();
        fluid.initialise(|_| (1.0, [0.0; 3]));
        let mut wall = ImmersedWall::new(grid, &v, &t, H, Kernel::Peskin4, 3).unwrap();
        wall.apply(&mut fluid, &v, &first, None).unwrap();
        assert!(!wall.can_reforce());
        assert!(wall.reforce(&second, fluid.units()).is_err());
    }

    /// With the force field deferred to `write_force_field`, the fluid
    /// steps with the field of the non-deferred stages, bit for bit: over
    /// steps of one stage, of a stage and a reforce, and of two stages on
    /// one fluid state, with the wall moving between steps (its support
    /// changes nodes). Before `write_force_field` the deferred field is zero.
    #[test]
    fn deferred_force_field_is_the_field_of_the_stages() {
        let (cfg, grid, v, t) = sphere_problem();
        let velocity: Vec<[f64; 3]> = v
            .iter()
            .map(|x| [0.012, 3.0 * (x[0] - 0.0115), -0.018])
            .collect();
        let run = |defer: bool| {
            let mut fluid: Fluid<f64> = Fluid::new(&cfg).unwrap();
            fluid.initialise(|p| (1.0, [0.001 * p[1].sin(), 0.0, 0.0]));
            let mut wall = ImmersedWall::new(grid, &v, &t, H, Kernel::Peskin4, 1).unwrap();
            wall.forcing.warm_start = true;
            wall.defer_force_field(defer);
            let mut fields = Vec::new();
            for step in 0..6 {
                // the wall moves by 0.3 h per step
                let x: Vec<[f64; 3]> = v
                    .iter()
                    .map(|p| {
                        [
                            p[0] + 0.3 * H * step as f64,
                            p[1],
                            p[2] - 0.2 * H * step as f64,
                        ]
                    })
                    .collect();
                let slow: Vec<[f64; 3]> = velocity.iter().map(|u| u.map(|c| 0.5 * c)).collect();
                wall.apply(&mut fluid, &x, &velocity, None).unwrap();
                if defer {
                    let f = fluid.force_field_lattice_mut().unwrap();
                    assert!(f.iter().all(|&c| c == 0.0), "step {step}");
                }
                match step % 3 {
                    1 => {
                        wall.reforce(&slow, fluid.units()).unwrap();
                    }
                    2 => {
                        wall.fluid_unchanged();
                        wall.apply(&mut fluid, &x, &slow, None).unwrap();
                    }
                    _ => {}
                }
                wall.write_force_field(&mut fluid).unwrap();
                let field = fluid.force_field_lattice_mut().unwrap().to_vec();
                assert!(field.iter().any(|&c| c != 0.0));
                fields.push(field.iter().map(|c| c.to_bits()).collect::<Vec<_>>());
                fluid.step().unwrap();
            }
            fields
        };
        assert_eq!(run(true), run(false));
    }

    /// After an odd number of steps a solid node's slots hold the
    /// populations streaming into it: as a "fluid" it would move. The
    /// forcing reads it as a wall at rest at both parities.
    #[test]
    fn solid_stencil_nodes_read_as_wall_at_rest() {
        let cfg = FluidConfig::lattice([8, 8, 4], 0.1, Operator::Trt);
        let mut fluid: Fluid<f64> = Fluid::new(&cfg).unwrap();
        fluid.set_solid([4, 4, 2], 0).unwrap();
        let c = fluid.cell_index([4, 4, 2]);
        fluid.initialise(|_| (1.0, [0.05, 0.0, 0.0]));
        for step in 1..=2 {
            fluid.step().unwrap();
            let raw = fluid.density_velocity_lattice(c).1;
            if step == 1 {
                assert!(raw[0].abs() > 1e-3, "odd parity: {raw:?}");
            }
            let read = |c: usize, ijk: [usize; 3]| {
                let mut u = [[f64::NAN; 3]];
                fluid.velocity_lattice_run(c, ijk, &mut u);
                u[0]
            };
            assert_eq!(read(c, [4, 4, 2]), [0.0; 3]);
            let fluid_cell = fluid.cell_index([1, 1, 1]);
            assert_eq!(
                read(fluid_cell, [1, 1, 1]),
                fluid.density_velocity_lattice(fluid_cell).1
            );
        }
    }
}

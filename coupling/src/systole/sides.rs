//! The two sides of the interface iteration over the real solvers, and
//! stress sampling of the fluid next to the wall.

use crate::error::{CouplingError, fluid_error};
use crate::explicit_structure::advanced_positions;
use crate::fsi::FluidSolver;
use crate::grid::Grid;
use crate::ib::ImmersedWall;
use crate::particles::{GridVelocity, VelocitySampler};
use crate::wss::StressSampler;
use lbm::Fluid;
use lbm::real::Storage;

/// The fluid side: per sub-iteration, the forcing stage for the wall
/// moving at the iterate velocity, whose marker forces give the traction
/// per surface node; once the iteration has converged, one LBM step with
/// the last forcing (see [`crate::fsi`]). The first sub-iteration places
/// the wall at its mid-step position for the first iterate; the others
/// keep that position and re-force for their velocity
/// ([`ImmersedWall::reforce`], with one forcing iteration).
pub(super) struct FluidSide<'a, T: Storage> {
    pub fluid: &'a mut Fluid<T>,
    pub wall: &'a mut ImmersedWall,
    /// Surface positions at the start of the step [m].
    pub x_start: &'a [[f64; 3]],
    pub x_mid: &'a mut [[f64; 3]],
    /// Hydrodynamic nodal loads [N] (scratch).
    pub loads: &'a mut [[f64; 3]],
    /// The FE's lumped area per surface node [m^2].
    pub areas: &'a [f64],
    /// Unit normals into the cavity at the start of the step.
    pub normals: &'a [[f64; 3]],
    /// Pressure the fictitious exterior is held at [Pa]: the wall's
    /// traction is the immersed-boundary jump minus $p_{ext}\,\mathbf n_c$.
    pub exterior_pressure_pa: f64,
    /// Forcing stages run in this step: after the first, the fluid is
    /// still the step's start state ([`ImmersedWall::fluid_unchanged`]).
    pub passes: usize,
}

impl<T: Storage> FluidSolver for FluidSide<'_, T> {
    fn interface_nodes(&self) -> usize {
        self.x_start.len()
    }

    fn begin_step(&mut self) {
        self.passes = 0;
    }

    fn wall_traction(
        &mut self,
        dt_s: f64,
        wall_velocity_m_s: &[[f64; 3]],
        traction_pa: &mut [[f64; 3]],
    ) -> Result<(), CouplingError> {
        if self.passes > 0 && self.wall.can_reforce() {
            // the same fluid state and (to about a millionth of a lattice
            // spacing, estimated) the same wall position: the forcing for
            // the new velocity without a transfer ([`ImmersedWall::reforce`])
            self.wall.reforce(wall_velocity_m_s, self.fluid.units())?;
        } else {
            advanced_positions(self.x_mid, self.x_start, wall_velocity_m_s, 0.5 * dt_s);
            if self.passes > 0 {
                self.wall.fluid_unchanged();
            }
            self.wall
                .apply(self.fluid, self.x_mid, wall_velocity_m_s, None)?;
        }
        self.passes += 1;
        self.wall.vertex_loads_n(self.loads);
        let pe = self.exterior_pressure_pa;
        for (((t, f), &a), n) in traction_pa
            .iter_mut()
            .zip(self.loads.iter())
            .zip(self.areas)
            .zip(self.normals)
        {
            *t = if a > 0.0 {
                [0, 1, 2].map(|k| f[k] / a - pe * n[k])
            } else {
                [0.0; 3]
            };
        }
        Ok(())
    }

    fn complete_step(&mut self, _dt_s: f64) -> Result<(), CouplingError> {
        self.wall.write_force_field(self.fluid)?;
        self.fluid.step().map_err(fluid_error)
    }
}

/// The eight cells around a point and their trilinear weights; `None`
/// unless the point lies inside the grid's node box.
fn surrounding_cells(grid: &Grid, x_m: [f64; 3]) -> Option<[(usize, f64); 8]> {
    let s = grid.grid_coordinates(x_m);
    let mut base = [0usize; 3];
    let mut frac = [0.0; 3];
    for a in 0..3 {
        let f = s[a].floor();
        if !(f >= 0.0 && (f as usize) + 1 < grid.dims[a]) {
            return None;
        }
        base[a] = f as usize;
        frac[a] = s[a] - f;
    }
    Some(std::array::from_fn(|corner| {
        let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
        let w: f64 = (0..3)
            .map(|a| if o[a] == 1 { frac[a] } else { 1.0 - frac[a] })
            .product();
        (grid.index([0, 1, 2].map(|a| base[a] + o[a])), w)
    }))
}

/// The pressure of a fluid cell, $c_s^2(\rho - 1)$ in lattice units [Pa].
fn cell_pressure_pa<T: Storage>(fluid: &Fluid<T>, cell: usize) -> f64 {
    lbm::lattice::CS2 * (fluid.density_velocity_lattice(cell).0 - 1.0) * fluid.units().pressure_pa()
}

/// Deviatoric stress and pressure [Pa] of the fluid at a point, by
/// trilinear interpolation of the cell values computed on demand (only
/// the eight cells around each probe are evaluated). Solid cells are
/// skipped and the weights renormalised; `None` outside the grid or with
/// no fluid cell around.
pub(super) struct FluidStress<'a, T: Storage> {
    pub fluid: &'a Fluid<T>,
    pub grid: &'a Grid,
}

impl<T: Storage> StressSampler for FluidStress<'_, T> {
    fn stress_pa(&self, x_m: [f64; 3]) -> Option<([f64; 6], f64)> {
        let (mut stress, mut p, mut wsum) = ([0.0; 6], 0.0, 0.0);
        for (c, w) in surrounding_cells(self.grid, x_m)? {
            if self.fluid.is_solid(c) {
                continue;
            }
            let sc = self.fluid.viscous_stress_pa(c);
            for k in 0..6 {
                stress[k] += w * sc[k];
            }
            p += w * cell_pressure_pa(self.fluid, c);
            wsum += w;
        }
        (wsum > 1e-12).then(|| (stress.map(|v| v / wsum), p / wsum))
    }
}

/// The resolved flow for the wall layers ([`crate::wall_layer::OuterFlow`]):
/// the sampled velocity field (trilinear) and the pressure
/// $c_s^2(\rho - 1)$ (trilinear) of the cavity side of the cap plane.
/// A pressure sample whose cell touches a solid node (the plate, a closed
/// valve) or lies above the cap plane is undefined: across the plate the
/// chamber holds the aortic pressure, and a difference over it is not the
/// cavity's gradient.
pub(super) struct SampledFlow<'a, T: Storage> {
    pub fluid: &'a Fluid<T>,
    pub velocity: GridVelocity<'a>,
    pub z_cap_m: f64,
}

impl<T: Storage> crate::wall_layer::OuterFlow for SampledFlow<'_, T> {
    fn velocity_m_s(&self, x_m: [f64; 3]) -> Option<[f64; 3]> {
        self.velocity.velocity_m_s(x_m)
    }

    fn pressure_pa(&self, x_m: [f64; 3]) -> Option<f64> {
        if x_m[2] >= self.z_cap_m {
            return None;
        }
        let mut p = 0.0;
        for (c, w) in surrounding_cells(self.velocity.grid, x_m)? {
            if self.fluid.is_solid(c) {
                return None;
            }
            p += w * cell_pressure_pa(self.fluid, c);
        }
        Some(p)
    }
}

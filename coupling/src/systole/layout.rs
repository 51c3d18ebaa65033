//! The lattice around the ventricle: extent, plate, valve cells, the
//! outflow measuring plane and the virtual pressure sensor.
//!
//! Node planes: $k = 0$ is the bottom pressure boundary (the fictitious
//! region's reservoir, held at the LV pressure: see [`super`]); $k_{cap}$ lies exactly in the cap plane;
//! the chamber has [`CHAMBER_CELLS`] planes above it and its top plane is
//! the aortic pressure boundary. The side faces are walls. In $x, y$ the
//! lattice spans the widest surface node plus [`MARGIN_CELLS`], with the LV
//! axis halfway between nodes.

use super::SystoleSetup;
use crate::error::CouplingError;
use crate::grid::Grid;
use lbm::boundary::open::Face;
use lbm::real::Storage;
use lbm::{Fluid, FluidConfig, InputError, LatticeUnits, PhysicalFluid, TimeStep};

/// Default lattice spacings between the wall's expected extreme positions
/// and the box faces (`SystoleSetup::margin_cells`): the Peskin kernel's
/// two, the one more the clearance check asks for, and one spare.
pub const MARGIN_CELLS: usize = 4;
/// Room below the apex for elongation, as a fraction of the cavity depth:
/// 1.5 times the largest descent measured (3.2 mm lattice, the calibrated
/// seed-1 actuators, 0.3 s: control 19.3 mm, optimized 10.2 mm, i.e. 0.34
/// and 0.18 of the 57.6 mm depth). The FE model is the same at every
/// lattice spacing, so the wall's motion is too, to the fluid's load.
pub const APEX_ROOM: f64 = 0.5;
/// Room around the wall for outward bulging, as a fraction of the widest
/// endocardial radius: more than twice the largest bulge measured
/// (the control's 1.1 mm beyond the 28.6 mm base radius, 0.04).
pub const RADIAL_ROOM: f64 = 0.1;
/// Planes of the outflow chamber above the cap, the top one included.
pub const CHAMBER_CELLS: usize = 6;
/// Radius of the virtual pressure sensor, in lattice spacings.
pub const SENSOR_RADIUS_CELLS: f64 = 2.0;

/// Cells open at the open-area fraction `fraction` of an opening whose
/// rings end (exclusive, innermost first) at `ring_ends`: whole rings, each
/// open once $(n_{start} + n_{end})/2 \le f\,N$, and the innermost ring
/// as soon as $f > 0$ (an open valve always carries flow, so its closing
/// on reverse flow is never decided on the round-off of a closed one).
fn cells_open_at(ring_ends: &[usize], fraction: f64) -> usize {
    let (Some(&first), Some(&n)) = (ring_ends.first(), ring_ends.last()) else {
        return 0;
    };
    if fraction <= 0.0 {
        return 0;
    }
    let mut start = first;
    for &end in &ring_ends[1..] {
        if 0.5 * (start + end) as f64 > fraction * n as f64 {
            return start;
        }
        start = end;
    }
    start
}

/// Centre of the opening in the cap plane (x, y) [m].
fn outlet_centre(shape: crate::valve::OutletShape) -> [f64; 2] {
    match shape {
        crate::valve::OutletShape::WholeCap => [0.0, 0.0],
        crate::valve::OutletShape::Orifice { centre_m, .. } => [centre_m[0], centre_m[1]],
    }
}

/// Where things are on the lattice.
#[derive(Debug, Clone)]
pub struct Layout {
    pub grid: Grid,
    pub units: LatticeUnits,
    /// Node plane of the cap.
    pub k_cap: usize,
    /// Cap-plane nodes over the opening (solid while the valve is closed),
    /// in order of their distance from the opening's centre.
    pub valve_cells: Vec<usize>,
    /// End (exclusive) in `valve_cells` of each ring of nodes at one
    /// distance from the opening's centre, innermost first.
    pub valve_ring_ends: Vec<usize>,
    /// Cap-plane nodes outside the opening (always solid).
    pub plate_cells: usize,
    /// Chamber plane two nodes above the cap (a diagnostic flux plane).
    pub flux_cells: Vec<usize>,
    /// Index of the aortic pressure boundary among the fluid's open boundaries.
    pub aortic_boundary: usize,
    /// Index of the exterior (fictitious region's) pressure boundary.
    pub exterior_boundary: usize,
}

impl Layout {
    /// The lattice for `setup` around the endocardium at `surface_m`.
    pub fn new(setup: &SystoleSetup, surface_m: &[[f64; 3]]) -> Result<Self, CouplingError> {
        let f = &setup.fluid;
        let units = LatticeUnits::new(&PhysicalFluid {
            dx_m: f.dx_m,
            time_step: TimeStep::Seconds(f.dt_s),
            density_kg_m3: f.density_kg_m3,
            viscosity_pa_s: f.viscosity_pa_s,
            velocity_scale_m_s: f.velocity_scale_m_s,
        })
        .map_err(|e| CouplingError::Solver {
            which: "fluid",
            what: e.to_string(),
        })?;
        let h = f.dx_m;
        let r_max = surface_m
            .iter()
            .map(|x| (x[0] * x[0] + x[1] * x[1]).sqrt())
            .fold(setup.cavity_radius_m, f64::max);
        let z_min = surface_m
            .iter()
            .map(|x| x[2])
            .fold(setup.z_cap_m - setup.cavity_depth_m, f64::min);
        // even node count: the axis falls halfway between two nodes
        let half = (r_max * (1.0 + RADIAL_ROOM) / h).ceil() as usize + setup.margin_cells;
        let nxy = 2 * half;
        // below the apex and around the wall, room for the motion the
        // designs produce (APEX_ROOM, RADIAL_ROOM); the run stops as soon
        // as the wall comes within the kernel's reach of a face
        // (`Systole::step`)
        let below = ((setup.z_cap_m - z_min) * (1.0 + APEX_ROOM) / h).ceil() as usize;
        let k_cap = below + setup.margin_cells;
        let nz = k_cap + 1 + CHAMBER_CELLS;
        let origin = [
            -((nxy - 1) as f64) * 0.5 * h,
            -((nxy - 1) as f64) * 0.5 * h,
            setup.z_cap_m - k_cap as f64 * h,
        ];
        let grid = Grid::new(origin, h, [nxy, nxy, nz], [false; 3])?;
        let mut valve_cells: Vec<(f64, usize)> = Vec::new();
        let mut plate_cells = 0;
        let mut flux_cells = Vec::new();
        let rim = setup.cavity_radius_m;
        let centre = outlet_centre(setup.outlet);
        let outlet =
            crate::valve::Outlet::new([0.0, 0.0, setup.z_cap_m], [0.0, 0.0, 1.0], setup.outlet)?;
        for j in 1..nxy - 1 {
            for i in 1..nxy - 1 {
                let x = grid.position_m([i, j, k_cap]);
                let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
                if r < rim && outlet.in_opening(x) {
                    let d2 = (x[0] - centre[0]).powi(2) + (x[1] - centre[1]).powi(2);
                    valve_cells.push((d2, grid.index([i, j, k_cap])));
                } else {
                    plate_cells += 1;
                }
                flux_cells.push(grid.index([i, j, k_cap + 2]));
            }
        }
        if valve_cells.is_empty() {
            return Err(CouplingError::OutOfRange {
                name: "outlet.diameter_mm",
                value: match setup.outlet {
                    crate::valve::OutletShape::Orifice { diameter_m, .. } => diameter_m * 1e3,
                    _ => 0.0,
                },
                allowed: "an opening that covers at least one lattice node inside the rim",
            });
        }
        // innermost first; a ring is the nodes at one distance (to round-off)
        valve_cells.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut valve_ring_ends = Vec::new();
        for k in 1..=valve_cells.len() {
            if k == valve_cells.len() || valve_cells[k].0 > valve_cells[k - 1].0 + 1e-6 * h * h {
                valve_ring_ends.push(k);
            }
        }
        let valve_cells = valve_cells.into_iter().map(|(_, c)| c).collect();
        Ok(Layout {
            grid,
            units,
            k_cap,
            valve_cells,
            valve_ring_ends,
            plate_cells,
            flux_cells,
            aortic_boundary: 1,
            exterior_boundary: 0,
        })
    }

    /// The fluid with walls, the two pressure boundaries, the plate and the
    /// closed valve.
    pub fn build_fluid<T: Storage>(&self, setup: &SystoleSetup) -> Result<Fluid<T>, CouplingError> {
        let e = |e: InputError| CouplingError::Solver {
            which: "fluid",
            what: e.to_string(),
        };
        let cfg = FluidConfig {
            dims: self.grid.dims,
            periodic: [false; 3],
            operator: setup.fluid.operator,
            arithmetic: setup.fluid.arithmetic,
            wale_cw: setup.fluid.wale_cw,
            units: self.units,
            origin_m: self.grid.origin_m,
            force_field: true,
            fault_check_interval: 100,
            runaway_speed_lattice: 0.35,
        };
        let mut fluid = Fluid::<T>::new(&cfg).map_err(e)?;
        fluid.close_non_periodic_faces();
        fluid.add_pressure_boundary(Face::ZMin, 0.0).map_err(e)?;
        fluid.add_pressure_boundary(Face::ZMax, 0.0).map_err(e)?;
        let [nx, ny, _] = self.grid.dims;
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                fluid.set_solid([i, j, self.k_cap], 0).map_err(e)?;
            }
        }
        fluid.finalize_geometry().map_err(e)?;
        Ok(fluid)
    }

    /// Number of valve cells open at an open-area fraction `fraction` of
    /// the opening: whole rings, innermost first, each ring open once the
    /// fraction reaches its middle, $(n_{start} + n_{end})/2 \le f\,N$,
    /// so the open node count follows $f N$ within half a ring; the
    /// innermost ring opens as soon as $f > 0$.
    pub fn valve_cells_open_at(&self, fraction: f64) -> usize {
        cells_open_at(&self.valve_ring_ends, fraction)
    }

    /// Valve cells open now (fluid): they open innermost first, so they are
    /// a prefix of `valve_cells`.
    pub fn valve_cells_open<T: Storage>(&self, fluid: &Fluid<T>) -> usize {
        self.valve_cells
            .iter()
            .take_while(|&&c| !fluid.is_solid(c))
            .count()
    }

    /// Open the valve to the open-area fraction `fraction` in [0, 1]
    /// ([`Layout::valve_cells_open_at`]): 0 closes it, 1 opens it fully;
    /// the rings that should be open and are not become fluid, those that
    /// should not be become solid (a change rebuilds the fluid's link lists
    /// at its next step). When nothing changes, as on most steps, it reads
    /// two cells.
    pub fn set_valve_opening<T: Storage>(
        &self,
        fluid: &mut Fluid<T>,
        fraction: f64,
    ) -> Result<(), InputError> {
        let target = self.valve_cells_open_at(fraction);
        // the open cells are a prefix: it ends at `target` iff the cell
        // before is fluid and the cell at `target` is solid
        let ends_at_target = (target == 0 || !fluid.is_solid(self.valve_cells[target - 1]))
            && self
                .valve_cells
                .get(target)
                .is_none_or(|&c| fluid.is_solid(c));
        if ends_at_target {
            return Ok(());
        }
        let now = self.valve_cells_open(fluid);
        if target > now {
            fluid.set_cells_solid(&self.valve_cells[now..target], false, 0)
        } else {
            fluid.set_cells_solid(&self.valve_cells[target..now], true, 0)
        }
    }

    /// Aortic pressure [Pa] on the chamber's top boundary.
    pub fn set_aortic_pressure<T: Storage>(
        &self,
        fluid: &mut Fluid<T>,
        p_pa: f64,
    ) -> Result<(), InputError> {
        fluid.set_open_boundary_pressure(self.aortic_boundary, p_pa)
    }

    /// Pressure [Pa] of the fictitious region's reservoir (bottom face).
    pub fn set_exterior_pressure<T: Storage>(
        &self,
        fluid: &mut Fluid<T>,
        p_pa: f64,
    ) -> Result<(), InputError> {
        fluid.set_open_boundary_pressure(self.exterior_boundary, p_pa)
    }

    /// Outflow [m^3/s] through the valve, $Q = \sum \rho u_z h^2$ over the
    /// valve nodes (lattice density, so it is the mass flux over $\rho_0$);
    /// exactly zero while the valve is closed (its nodes are solid).
    pub fn outflow_m3_s<T: Storage>(&self, fluid: &Fluid<T>) -> f64 {
        self.flux_through(fluid, &self.valve_cells)
    }

    /// $\sum \rho u_z h^2$ [m^3/s] over the fluid nodes among `cells`.
    pub fn flux_through<T: Storage>(&self, fluid: &Fluid<T>, cells: &[usize]) -> f64 {
        let h = self.grid.dx_m;
        let vs = self.units.velocity_m_s();
        cells
            .iter()
            .filter(|&&c| !fluid.is_solid(c))
            .map(|&c| {
                let (r, u) = fluid.density_velocity_lattice(c);
                r * u[2]
            })
            .sum::<f64>()
            * h
            * h
            * vs
    }

    /// LV pressure [Pa]: the mean over the nodes within
    /// [`SENSOR_RADIUS_CELLS`] of a virtual sensor on the axis, halfway
    /// between the cap and the current endocardial apex.
    pub fn lv_pressure_pa<T: Storage>(&self, fluid: &Fluid<T>, surface_m: &[[f64; 3]]) -> f64 {
        let z_cap = self.grid.origin_m[2] + self.k_cap as f64 * self.grid.dx_m;
        let z_apex = surface_m.iter().map(|x| x[2]).fold(z_cap, f64::min);
        let centre = [0.0, 0.0, 0.5 * (z_cap + z_apex)];
        self.mean_pressure_pa(fluid, centre, SENSOR_RADIUS_CELLS * self.grid.dx_m)
    }

    /// Mean pressure [Pa] over the fluid nodes within `radius_m` of `centre_m`.
    pub fn mean_pressure_pa<T: Storage>(
        &self,
        fluid: &Fluid<T>,
        centre_m: [f64; 3],
        radius_m: f64,
    ) -> f64 {
        let g = self.grid.grid_coordinates(centre_m);
        let r = radius_m / self.grid.dx_m;
        let lo = g.map(|v| (v - r).floor().max(0.0) as usize);
        let hi = [0, 1, 2].map(|a| ((g[a] + r).ceil() as usize).min(self.grid.dims[a] - 1));
        let (mut sum, mut n) = (0.0, 0usize);
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    let d2 = (i as f64 - g[0]).powi(2)
                        + (j as f64 - g[1]).powi(2)
                        + (k as f64 - g[2]).powi(2);
                    let c = self.grid.index([i, j, k]);
                    if d2 <= r * r && !fluid.is_solid(c) {
                        sum += fluid.density_velocity_lattice(c).0;
                        n += 1;
                    }
                }
            }
        }
        if n == 0 {
            return 0.0;
        }
        lbm::lattice::CS2 * (sum / n as f64 - 1.0) * self.units.pressure_pa()
    }
}

/// The surface node closest to a boundary face of the grid (the side
/// walls and the bottom reservoir; the top, beyond the cap, is guarded
/// by the outlet-crossing check): (vertex index, face name, distance
/// [m] from the face's node plane).
pub fn closest_to_edge(g: &Grid, surface_m: &[[f64; 3]]) -> (usize, &'static str, f64) {
    const FACES: [[&str; 2]; 3] = [["x-min", "x-max"], ["y-min", "y-max"], ["z-min", "z-max"]];
    let mut best = (0, "none", f64::INFINITY);
    for (k, x) in surface_m.iter().enumerate() {
        let c = g.grid_coordinates(*x);
        for a in 0..3 {
            let lo = c[a] * g.dx_m;
            if lo < best.2 {
                best = (k, FACES[a][0], lo);
            }
            if a < 2 {
                let hi = ((g.dims[a] - 1) as f64 - c[a]) * g.dx_m;
                if hi < best.2 {
                    best = (k, FACES[a][1], hi);
                }
            }
        }
    }
    best
}

/// The wall's smallest distance from a grid face [m] ([`closest_to_edge`]),
/// or, under `needed_m`, the [`CouplingError::WallNearGridEdge`] fault for
/// the closest surface node at `step` / `time_s`. `surface_nodes` maps the
/// surface vertices to mesh nodes, whose reference positions
/// `reference_m` give how far the node has moved.
pub fn grid_clearance(
    g: &Grid,
    surface_m: &[[f64; 3]],
    surface_nodes: &[usize],
    reference_m: &[[f64; 3]],
    needed_m: f64,
    step: u64,
    time_s: f64,
) -> Result<f64, CouplingError> {
    let (k, face, clearance) = closest_to_edge(g, surface_m);
    if clearance >= needed_m {
        return Ok(clearance);
    }
    let (x, x0) = (surface_m[k], reference_m[surface_nodes[k]]);
    let moved = [0, 1, 2]
        .map(|a| (x[a] - x0[a]).powi(2))
        .iter()
        .sum::<f64>()
        .sqrt();
    Err(CouplingError::WallNearGridEdge {
        step,
        time_s,
        node: surface_nodes[k],
        position_m: x,
        face,
        clearance_m: clearance,
        needed_m,
        moved_m: moved,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_valve_opens_ring_by_ring_with_its_area() {
        let ends = [4, 12, 16, 24];
        assert_eq!(cells_open_at(&ends, 0.0), 0);
        assert_eq!(cells_open_at(&ends, 1e-9), 4, "the first ring at once");
        assert_eq!(cells_open_at(&ends, 1.0 / 24.0), 4);
        assert_eq!(cells_open_at(&ends, 2.0 / 24.0), 4);
        assert_eq!(cells_open_at(&ends, 7.9 / 24.0), 4);
        assert_eq!(cells_open_at(&ends, 8.0 / 24.0), 12);
        assert_eq!(cells_open_at(&ends, 1.0), 24);
        // monotone, whole rings, within half the largest ring (8) of f N
        let mut last = 0;
        for k in 0..=1000 {
            let f = k as f64 / 1000.0;
            let n = cells_open_at(&ends, f);
            assert!(n >= last && ends.contains(&n) == (k > 0), "{f} {n}");
            assert!((n as f64 - 24.0 * f).abs() <= 4.0 + 1e-12, "{f} {n}");
            last = n;
        }
    }

    #[test]
    fn the_closest_face_and_its_distance() {
        let g = Grid::new([0.0; 3], 1e-3, [10, 12, 20], [false; 3]).unwrap();
        // 1.5 mm from x-min; 2.5 mm from y-max (node plane 11 at 11 mm)
        let (k, face, d) = closest_to_edge(&g, &[[5e-3, 8.5e-3, 9e-3], [1.5e-3, 6e-3, 9e-3]]);
        assert_eq!((k, face), (1, "x-min"));
        assert!((d - 1.5e-3).abs() < 1e-12);
        let (k, face, d) = closest_to_edge(&g, &[[5e-3, 9.5e-3, 9e-3], [4e-3, 6e-3, 2.0e-3]]);
        assert_eq!((k, face), (0, "y-max"));
        assert!((d - 1.5e-3).abs() < 1e-12);
        // the bottom (reservoir) face counts, the top (chamber) face does not
        let (_, face, d) = closest_to_edge(&g, &[[5e-3, 6e-3, 0.5e-3], [5e-3, 6e-3, 18.9e-3]]);
        assert_eq!(face, "z-min");
        assert!((d - 0.5e-3).abs() < 1e-12);
    }
}

//! The fluid state and its time step.
//!
//! A step is a sequence of named stages, called in order from
//! [`Fluid::step`]: open boundaries (non-equilibrium extrapolation), the
//! fused stream-collide sweep (AA pattern, [`crate::kernel`]), interpolated
//! bounce-back on the links of curved obstacles
//! ([`crate::boundary::interpolated`]), and every `fault_check_interval`
//! steps the fault check. Nothing is allocated and
//! nothing is dispatched dynamically inside a step; the operator, the
//! precision, WALE, the parity of the step and the instruction set are
//! compile-time parameters of the sweep, selected once per step by a
//! `match` (whether a force field exists is checked once per bundle).

use rayon::prelude::*;

use crate::boundary::interpolated::{InterpolatedWalls, Link};
use crate::boundary::{Face, OpenBoundary, OpenKind};
use crate::collision::{self, Operator};
use crate::error::{Fault, InputError, LbmError};
use crate::geometry::Shape;
use crate::kernel::{MAX_OBSTACLES, ObstacleMomentum, Simd, Sweep, kind};
use crate::lattice::{C, CF, CS2, OPP, Q, W};
use crate::memory::Field;
use crate::real::{Arithmetic, Storage};
use crate::units::LatticeUnits;
use crate::wale::{self, derivative};

/// Most cells per run of [`Fluid::velocity_lattice_run`]: the run's
/// moments (4 x 64 f64, 2 KiB) stay in L1 while each population is read
/// as one contiguous slice.
pub const VELOCITY_RUN: usize = 64;

mod checkpoint;
mod open_slots;
pub use checkpoint::FluidCheckpoint;

/// Set-up of a fluid grid.
#[derive(Debug, Clone)]
pub struct FluidConfig {
    /// Nodes along x, y, z.
    pub dims: [usize; 3],
    /// Which axes wrap around. A non-periodic axis needs solid or open
    /// boundary nodes on both of its faces.
    pub periodic: [bool; 3],
    pub operator: Operator,
    /// Arithmetic of the bulk cells ([`Arithmetic`]); `F32` needs `f32`
    /// storage. Default `F64`.
    pub arithmetic: Arithmetic,
    /// WALE constant $C_w$; `None` runs without a subgrid model.
    pub wale_cw: Option<f64>,
    pub units: LatticeUnits,
    /// Position of node (0, 0, 0) [m].
    pub origin_m: [f64; 3],
    /// Allocate a per-cell body-force field (for immersed-boundary forcing).
    pub force_field: bool,
    /// Steps between NaN / runaway checks (0 disables them).
    pub fault_check_interval: u64,
    /// A lattice speed above this is a runaway (default 0.5, Ma 0.87).
    pub runaway_speed_lattice: f64,
}

impl FluidConfig {
    /// A periodic box in lattice units.
    pub fn lattice(dims: [usize; 3], nu_lattice: f64, operator: Operator) -> Self {
        FluidConfig {
            dims,
            periodic: [true; 3],
            operator,
            arithmetic: Arithmetic::F64,
            wale_cw: None,
            units: LatticeUnits::lattice(nu_lattice, 0.0),
            origin_m: [0.0; 3],
            force_field: false,
            fault_check_interval: 0,
            runaway_speed_lattice: 0.5,
        }
    }
}

/// Macroscopic values of the last state that passed the fault check.
#[derive(Debug, Clone, Default)]
pub struct Snapshot<T> {
    pub step: u64,
    /// Lattice density (n).
    pub density: Vec<T>,
    /// Lattice velocity, x block, y block, z block (3 n).
    pub velocity: Vec<T>,
}

/// Fluid state on a uniform grid, populations stored as `T`.
pub struct Fluid<T: Storage> {
    pub(crate) dims: [usize; 3],
    pub(crate) n: usize,
    pub(crate) periodic: [bool; 3],
    pub(crate) operator: Operator,
    pub(crate) cw_delta_sq: Option<f64>,
    pub(crate) units: LatticeUnits,
    origin_m: [f64; 3],
    pub(crate) pops: Field<T>,
    pub(crate) kind: Vec<u8>,
    pub(crate) obstacle: Vec<u8>,
    obstacles: usize,
    pub(crate) wall_velocity: [[f64; 3]; MAX_OBSTACLES],
    pub(crate) velocity: [Field<T>; 2],
    pub(crate) current_velocity: usize,
    pub(crate) force_field: Field<f64>,
    pub(crate) uniform_force: [f64; 3],
    pub(crate) open: Vec<OpenBoundary>,
    /// New populations of the open-boundary nodes (scratch of a step).
    open_scratch: Vec<[f64; Q]>,
    /// Where the open-boundary nodes' populations live, per parity.
    open_slots: open_slots::OpenSlots,
    /// Obstacles whose walls keep their analytic shape (interpolated bounce-back).
    pub(crate) curved: Vec<(usize, Shape)>,
    walls: InterpolatedWalls,
    /// Momentum of the curved links in the last even step, held for the
    /// two-step average.
    link_momentum: ObstacleMomentum,
    pub(crate) ready: bool,
    /// [`Fluid::geometry_label`].
    geometry_label: u64,
    pub(crate) time_step: u64,
    obstacle_force: ObstacleMomentum,
    fault_check_interval: u64,
    runaway_speed: f64,
    last_good: Snapshot<T>,
    pub(crate) simd: Simd,
    pub(crate) arithmetic: Arithmetic,
}

/// `F32` arithmetic needs `f32` storage.
fn check_arithmetic<T: Storage>(a: Arithmetic) -> Result<(), InputError> {
    if a == Arithmetic::F32 && T::BYTES != 4 {
        return Err(InputError::ArithmeticNeedsF32Storage {
            arithmetic: a.name(),
            storage: T::NAME,
        });
    }
    Ok(())
}

/// A fresh [`Fluid::geometry_label`].
fn new_geometry_label() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

fn index(dims: [usize; 3], p: [usize; 3]) -> usize {
    p[0] + dims[0] * (p[1] + dims[1] * p[2])
}

impl<T: Storage> Fluid<T> {
    /// An all-fluid grid at rest, density 1.
    pub fn new(cfg: &FluidConfig) -> Result<Self, InputError> {
        for (a, &d) in cfg.dims.iter().enumerate() {
            if d == 0 || d > (1 << 20) {
                return Err(InputError::OutOfRange {
                    name: ["dims.x", "dims.y", "dims.z"][a],
                    value: d as f64,
                    allowed: "1 ..= 2^20 nodes".into(),
                });
            }
            if !cfg.periodic[a] && d < 3 {
                return Err(InputError::OutOfRange {
                    name: ["dims.x", "dims.y", "dims.z"][a],
                    value: d as f64,
                    allowed: ">= 3 nodes on a non-periodic axis".into(),
                });
            }
        }
        // Only a positive viscosity is required here; whether an operator is
        // stable at this tau is the case check's business (`units::check_case`),
        // so that stability studies can run past the limits.
        let nu = cfg.units.nu_lattice;
        if !(nu.is_finite() && nu > 0.0) {
            return Err(InputError::OutOfRange {
                name: "nu_lattice",
                value: nu,
                allowed: "> 0 (tau > 1/2)".into(),
            });
        }
        if let Some(cw) = cfg.wale_cw
            && !(cw.is_finite() && (0.0..=2.0).contains(&cw))
        {
            return Err(InputError::OutOfRange {
                name: "wale_cw",
                value: cw,
                allowed: "0 ..= 2".into(),
            });
        }
        if !(cfg.runaway_speed_lattice > 0.0 && cfg.runaway_speed_lattice <= 1.0) {
            return Err(InputError::OutOfRange {
                name: "runaway_speed_lattice",
                value: cfg.runaway_speed_lattice,
                allowed: "(0, 1]".into(),
            });
        }
        check_arithmetic::<T>(cfg.arithmetic)?;
        let n = cfg.dims[0] * cfg.dims[1] * cfg.dims[2];
        let les = cfg.wale_cw.is_some();
        Ok(Fluid {
            dims: cfg.dims,
            n,
            periodic: cfg.periodic,
            operator: cfg.operator,
            cw_delta_sq: cfg.wale_cw.map(|c| c * c),
            units: cfg.units,
            origin_m: cfg.origin_m,
            pops: Field::new(Q * n, T::default()),
            kind: vec![kind::BULK; n],
            obstacle: vec![0; n],
            obstacles: 1,
            wall_velocity: [[0.0; 3]; MAX_OBSTACLES],
            velocity: if les {
                [
                    Field::new(3 * n, T::default()),
                    Field::new(3 * n, T::default()),
                ]
            } else {
                [Field::default(), Field::default()]
            },
            current_velocity: 0,
            force_field: if cfg.force_field {
                Field::new(3 * n, 0.0)
            } else {
                Field::default()
            },
            uniform_force: [0.0; 3],
            open: Vec::new(),
            open_scratch: Vec::new(),
            open_slots: Default::default(),
            curved: Vec::new(),
            walls: InterpolatedWalls::default(),
            link_momentum: [[0.0; 3]; MAX_OBSTACLES],
            ready: false,
            geometry_label: new_geometry_label(),
            time_step: 0,
            obstacle_force: [[0.0; 3]; MAX_OBSTACLES],
            fault_check_interval: cfg.fault_check_interval,
            runaway_speed: cfg.runaway_speed_lattice,
            last_good: Snapshot::default(),
            simd: Simd::detect(),
            arithmetic: cfg.arithmetic,
        })
    }

    // ----- geometry -------------------------------------------------------

    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
    pub fn cells(&self) -> usize {
        self.n
    }
    pub fn units(&self) -> &LatticeUnits {
        &self.units
    }
    pub fn operator(&self) -> Operator {
        self.operator
    }
    pub fn time_step(&self) -> u64 {
        self.time_step
    }
    /// Instruction set of the bulk sweep.
    pub fn simd(&self) -> Simd {
        self.simd
    }
    /// Restrict the instruction set (for benchmarks and tests).
    pub fn set_simd(&mut self, simd: Simd) {
        if simd == Simd::Portable || Simd::detect() == Simd::Avx512 || simd == Simd::detect() {
            self.simd = simd;
        }
    }
    /// Arithmetic of the bulk cells.
    pub fn arithmetic(&self) -> Arithmetic {
        self.arithmetic
    }
    /// Change the arithmetic of the bulk cells (between steps; the state is
    /// kept). `F32` with `f64` storage is refused.
    pub fn set_arithmetic(&mut self, arithmetic: Arithmetic) -> Result<(), InputError> {
        check_arithmetic::<T>(arithmetic)?;
        self.arithmetic = arithmetic;
        Ok(())
    }
    pub fn cell_index(&self, ijk: [usize; 3]) -> usize {
        index(self.dims, ijk)
    }
    pub fn cell_ijk(&self, c: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [c % nx, (c / nx) % ny, c / (nx * ny)]
    }
    /// Position of a node [m].
    pub fn position_m(&self, ijk: [usize; 3]) -> [f64; 3] {
        let dx = self.units.dx_m;
        [0, 1, 2].map(|a| self.origin_m[a] + dx * ijk[a] as f64)
    }
    pub fn is_solid(&self, c: usize) -> bool {
        self.kind[c] == kind::SOLID
    }

    /// A label of the current solid/fluid layout of the cells: a new one
    /// whenever a cell may have turned solid or fluid (whenever the
    /// geometry must be finalized again), never shared by two fluids of the
    /// process. While it stays the same, so do the answers of
    /// [`Fluid::is_solid`], and a reader may keep what it derived from them.
    pub fn geometry_label(&self) -> u64 {
        self.geometry_label
    }

    /// Every change of cell kinds: the geometry is finalized again before
    /// the next step, under a new [`Fluid::geometry_label`].
    pub(crate) fn geometry_changed(&mut self) {
        self.ready = false;
        self.geometry_label = new_geometry_label();
    }

    pub fn fluid_cells(&self) -> usize {
        self.kind.iter().filter(|&&k| k != kind::SOLID).count()
    }

    /// Mark one node solid, as part of obstacle `id` (0: domain walls).
    pub fn set_solid(&mut self, ijk: [usize; 3], id: usize) -> Result<(), InputError> {
        if id >= self.obstacles {
            return Err(InputError::OutOfRange {
                name: "obstacle id",
                value: id as f64,
                allowed: format!("0 ..= {}", self.obstacles - 1),
            });
        }
        if (0..3).any(|a| ijk[a] >= self.dims[a]) {
            return Err(InputError::Geometry {
                what: format!("node {ijk:?} is outside the grid {:?}", self.dims),
            });
        }
        let c = self.cell_index(ijk);
        self.kind[c] = kind::SOLID;
        self.obstacle[c] = id as u8;
        self.geometry_changed();
        Ok(())
    }

    /// Make both faces of every non-periodic axis solid walls (obstacle 0),
    /// except where open boundaries will be placed later.
    pub fn close_non_periodic_faces(&mut self) {
        let [nx, ny, nz] = self.dims;
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let p = [x, y, z];
                    let on_face = (0..3)
                        .any(|a| !self.periodic[a] && (p[a] == 0 || p[a] == self.dims[a] - 1));
                    if on_face {
                        let c = self.cell_index(p);
                        self.kind[c] = kind::SOLID;
                        self.obstacle[c] = 0;
                    }
                }
            }
        }
        self.geometry_changed();
    }

    /// Add a solid obstacle with a (rigid) wall velocity [m/s]; returns its
    /// id for [`Fluid::obstacle_force_n`].
    pub fn add_obstacle(
        &mut self,
        shape: &Shape,
        wall_velocity_m_s: [f64; 3],
    ) -> Result<usize, InputError> {
        shape.validate()?;
        if self.obstacles >= MAX_OBSTACLES {
            return Err(InputError::OutOfRange {
                name: "number of obstacles",
                value: (self.obstacles + 1) as f64,
                allowed: format!("at most {} including the domain walls", MAX_OBSTACLES - 1),
            });
        }
        let id = self.obstacles;
        self.obstacles += 1;
        let mut inside = vec![false; self.n];
        shape.voxelize(self.dims, self.origin_m, self.units.dx_m, &mut inside);
        for (c, &s) in inside.iter().enumerate() {
            if s {
                self.kind[c] = kind::SOLID;
                self.obstacle[c] = id as u8;
            }
        }
        self.set_wall_velocity(id, wall_velocity_m_s)?;
        self.geometry_changed();
        Ok(id)
    }

    /// Add an obstacle of analytic shape whose walls keep that shape:
    /// interpolated bounce-back at the exact wall distance of each link
    /// ([`crate::boundary::interpolated`]) instead of the staircase of
    /// half-way bounce-back, and the matching momentum-exchange force. A
    /// mesh is refused (it has no analytic inside test).
    pub fn add_curved_obstacle(
        &mut self,
        shape: &Shape,
        wall_velocity_m_s: [f64; 3],
    ) -> Result<usize, InputError> {
        if !shape.is_analytic() {
            return Err(InputError::Geometry {
                what: "a curved (interpolated bounce-back) obstacle needs an analytic shape \
                       (sphere, cylinder, cuboid), not a mesh"
                    .into(),
            });
        }
        let id = self.add_obstacle(shape, wall_velocity_m_s)?;
        self.curved.push((id, shape.clone()));
        Ok(id)
    }

    /// The interpolated bounce-back links of the curved obstacles (valid
    /// once the geometry is final, after the first step).
    pub fn curved_links(&self) -> &[Link] {
        self.walls.links()
    }

    /// Velocity [m/s] of the walls of obstacle `id` (0: the domain walls),
    /// for moving-wall bounce-back. May change between steps.
    pub fn set_wall_velocity(&mut self, id: usize, u_m_s: [f64; 3]) -> Result<(), InputError> {
        if id >= self.obstacles {
            return Err(InputError::OutOfRange {
                name: "obstacle id",
                value: id as f64,
                allowed: format!("0 ..= {}", self.obstacles - 1),
            });
        }
        let s = self.units.velocity_m_s();
        self.wall_velocity[id] = u_m_s.map(|v| v / s);
        Ok(())
    }

    fn face_nodes(&self, face: Face) -> Vec<(usize, usize)> {
        let (axis, high) = face.axis_side();
        let [nx, ny, nz] = self.dims;
        let mut out = Vec::new();
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let p = [x, y, z];
                    let at = if high { self.dims[axis] - 1 } else { 0 };
                    if p[axis] != at {
                        continue;
                    }
                    // keep solid nodes of the other axes' walls solid
                    let other_wall = (0..3).any(|a| {
                        a != axis && !self.periodic[a] && (p[a] == 0 || p[a] == self.dims[a] - 1)
                    });
                    if other_wall {
                        continue;
                    }
                    let mut q = p;
                    q[axis] = if high { at - 1 } else { 1 };
                    out.push((self.cell_index(p), self.cell_index(q)));
                }
            }
        }
        out
    }

    fn add_open(&mut self, face: Face, kind_: OpenKind) -> Result<usize, InputError> {
        let (axis, _) = face.axis_side();
        if self.periodic[axis] {
            return Err(InputError::Geometry {
                what: format!(
                    "open boundary on {face:?}: axis {axis} is periodic; make it non-periodic"
                ),
            });
        }
        let nodes = self.face_nodes(face);
        for &(b, _) in &nodes {
            self.kind[b] = kind::EDGE;
        }
        self.open.push(OpenBoundary {
            face,
            kind: kind_,
            nodes,
        });
        self.geometry_changed();
        Ok(self.open.len() - 1)
    }

    /// A velocity inlet on `face`: the velocity [m/s] at each node is
    /// `profile(position_m)` times a scale (initially 1) that can change
    /// in time. Returns the boundary's index.
    pub fn add_velocity_boundary(
        &mut self,
        face: Face,
        profile: impl Fn([f64; 3]) -> [f64; 3],
    ) -> Result<usize, InputError> {
        let s = self.units.velocity_m_s();
        let nodes = self.face_nodes(face);
        let prof = nodes
            .iter()
            .map(|&(b, _)| profile(self.position_m(self.cell_ijk(b))).map(|v| v / s))
            .collect::<Vec<_>>();
        if let Some(bad) = prof.iter().flatten().find(|v| !v.is_finite()) {
            return Err(InputError::OutOfRange {
                name: "velocity boundary profile",
                value: *bad,
                allowed: "finite values".into(),
            });
        }
        self.add_open(
            face,
            OpenKind::Velocity {
                profile: prof,
                scale: 1.0,
            },
        )
    }

    /// A pressure boundary on `face`, pressure [Pa] relative to the reference.
    pub fn add_pressure_boundary(
        &mut self,
        face: Face,
        pressure_pa: f64,
    ) -> Result<usize, InputError> {
        let p = self.pressure_to_lattice(pressure_pa)?;
        self.add_open(face, OpenKind::Pressure { pressure: p })
    }

    fn pressure_to_lattice(&self, pressure_pa: f64) -> Result<f64, InputError> {
        let p = pressure_pa / self.units.pressure_pa();
        if !(p.is_finite() && p.abs() < 0.1) {
            return Err(InputError::OutOfRange {
                name: "pressure_pa",
                value: pressure_pa,
                allowed: format!(
                    "|p| < {:.4e} Pa (density change below 30 %)",
                    0.1 * self.units.pressure_pa()
                ),
            });
        }
        Ok(p)
    }

    /// Change the scale of a velocity boundary's profile (time-varying inflow).
    pub fn set_open_boundary_scale(
        &mut self,
        boundary: usize,
        scale: f64,
    ) -> Result<(), InputError> {
        match self.open.get_mut(boundary).map(|b| &mut b.kind) {
            Some(OpenKind::Velocity { scale: s, .. }) if scale.is_finite() => {
                *s = scale;
                Ok(())
            }
            _ => Err(InputError::OutOfRange {
                name: "velocity boundary scale",
                value: scale,
                allowed: "a finite scale on an existing velocity boundary".into(),
            }),
        }
    }

    /// Change the pressure [Pa] of a pressure boundary.
    pub fn set_open_boundary_pressure(
        &mut self,
        boundary: usize,
        pressure_pa: f64,
    ) -> Result<(), InputError> {
        let p = self.pressure_to_lattice(pressure_pa)?;
        match self.open.get_mut(boundary).map(|b| &mut b.kind) {
            Some(OpenKind::Pressure { pressure }) => {
                *pressure = p;
                Ok(())
            }
            _ => Err(InputError::OutOfRange {
                name: "pressure boundary index",
                value: boundary as f64,
                allowed: "an existing pressure boundary".into(),
            }),
        }
    }

    /// Classify cells (bulk / edge) and check that every non-periodic face
    /// is closed. Called by [`Fluid::step`] when the geometry changed.
    pub fn finalize_geometry(&mut self) -> Result<(), InputError> {
        let [nx, ny, nz] = self.dims;
        let open: Vec<bool> = {
            let mut o = vec![false; self.n];
            for b in &self.open {
                for &(c, _) in &b.nodes {
                    o[c] = true;
                }
            }
            o
        };
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let p = [x, y, z];
                    let c = self.cell_index(p);
                    if self.kind[c] == kind::SOLID {
                        continue;
                    }
                    let on_face = (0..3)
                        .any(|a| !self.periodic[a] && (p[a] == 0 || p[a] == self.dims[a] - 1));
                    if on_face && !open[c] {
                        return Err(InputError::Geometry {
                            what: format!(
                                "fluid node {p:?} lies on a face of a non-periodic axis; \
                                 close the face with walls or an open boundary"
                            ),
                        });
                    }
                    let near_wall = (1..Q).any(|i| {
                        let q = [0, 1, 2].map(|a| {
                            (p[a] as isize + C[i][a] as isize).rem_euclid(self.dims[a] as isize)
                                as usize
                        });
                        self.kind[self.cell_index(q)] == kind::SOLID
                    });
                    self.kind[c] = if on_face || near_wall || open[c] {
                        kind::EDGE
                    } else {
                        kind::BULK
                    };
                }
            }
        }
        for b in &self.open {
            for &(c, f) in &b.nodes {
                if self.kind[f] == kind::SOLID {
                    return Err(InputError::Geometry {
                        what: format!(
                            "open boundary {:?}: inward neighbour {:?} of node {:?} is solid",
                            b.face,
                            self.cell_ijk(f),
                            self.cell_ijk(c)
                        ),
                    });
                }
            }
        }
        self.walls = InterpolatedWalls::new(self.find_curved_links());
        if self.fault_check_interval > 0 && self.last_good.density.len() != self.n {
            self.last_good.density = vec![T::default(); self.n];
            self.last_good.velocity = vec![T::default(); 3 * self.n];
        }
        self.ready = true;
        Ok(())
    }

    /// Every link from a fluid node to a solid node of a curved obstacle,
    /// with its wall distance from the analytic shape (half-way if the
    /// shape does not cross the link, e.g. where another obstacle overlaps).
    fn find_curved_links(&self) -> Vec<Link> {
        let mut links = Vec::new();
        if self.curved.is_empty() {
            return links;
        }
        let dx = self.units.dx_m;
        let step_to = |p: [usize; 3], d: [i32; 3]| -> Option<usize> {
            let mut q = [0; 3];
            for a in 0..3 {
                let v = p[a] as isize + d[a] as isize;
                let n = self.dims[a] as isize;
                if !self.periodic[a] && (v < 0 || v >= n) {
                    return None;
                }
                q[a] = v.rem_euclid(n) as usize;
            }
            Some(self.cell_index(q))
        };
        for c in 0..self.n {
            if self.kind[c] != kind::EDGE {
                continue;
            }
            let p = self.cell_ijk(c);
            for i in 1..Q {
                let Some(m) = step_to(p, C[i]) else { continue };
                if self.kind[m] != kind::SOLID {
                    continue;
                }
                let o = self.obstacle[m] as usize;
                let Some((_, shape)) = self.curved.iter().find(|(id, _)| *id == o) else {
                    continue;
                };
                let from = self.position_m(p);
                let to = [0, 1, 2].map(|a| from[a] + dx * CF[i][a]);
                let q = shape.wall_fraction(from, to).unwrap_or(0.5);
                let back = step_to(p, C[OPP[i]]);
                let (behind, behind_obstacle) = match back {
                    Some(b) if self.kind[b] != kind::SOLID => (b, 0),
                    Some(b) => (usize::MAX, self.obstacle[b]),
                    None => (usize::MAX, 0),
                };
                links.push(Link {
                    cell: c,
                    dir: i,
                    q,
                    obstacle: o as u8,
                    behind,
                    behind_obstacle,
                });
            }
        }
        links
    }

    // ----- initial state and forcing --------------------------------------

    /// Set every fluid node to equilibrium at lattice density and velocity
    /// `state(position_m) -> (rho_lattice, u_m_s)`. Resets the step counter.
    pub fn initialise(&mut self, state: impl Fn([f64; 3]) -> (f64, [f64; 3]) + Sync) {
        self.time_step = 0;
        let s = self.units.velocity_m_s();
        let n = self.n;
        let les = self.cw_delta_sq.is_some();
        for c in 0..n {
            let (rho, u) = state(self.position_m(self.cell_ijk(c)));
            let u = u.map(|v| v / s);
            let mut feq = [0.0; Q];
            collision::equilibrium(rho, u, &mut feq);
            for i in 0..Q {
                self.pops[i * n + c] = T::from_f64(feq[i]);
            }
            if les {
                for a in 0..3 {
                    self.velocity[0][a * n + c] = T::from_f64(u[a]);
                    self.velocity[1][a * n + c] = T::from_f64(u[a]);
                }
            }
        }
    }

    /// Uniform body-force density [N/m³] added to the force field.
    pub fn set_uniform_force_density(&mut self, f_n_m3: [f64; 3]) {
        let s = self.units.force_density_n_m3();
        self.uniform_force = f_n_m3.map(|v| v / s);
    }

    /// Per-cell body force in lattice units (x block, y block, z block), for
    /// immersed-boundary spreading; `None` unless the config asked for it.
    /// Multiply a force density [N/m³] by `1 / units().force_density_n_m3()`.
    pub fn force_field_lattice_mut(&mut self) -> Option<&mut [f64]> {
        (!self.force_field.is_empty()).then_some(&mut self.force_field[..])
    }

    // ----- the step ---------------------------------------------------------

    /// Advance one time step.
    pub fn step(&mut self) -> Result<(), LbmError> {
        if !self.ready {
            self.finalize_geometry()?;
        }
        self.apply_open_boundaries();
        let odd = self.time_step % 2 == 1;
        let acc = self.sweep(odd);
        let links = self
            .walls
            .apply(&mut self.pops, self.n, odd, &self.wall_velocity);
        if odd {
            for (id, o) in self.obstacle_force.iter_mut().enumerate() {
                let (a, b) = if self.walls.is_curved(id) {
                    (self.link_momentum[id], links[id])
                } else {
                    (acc[id], [0.0; 3])
                };
                *o = [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]));
            }
        } else {
            self.link_momentum = links;
        }
        if self.cw_delta_sq.is_some() {
            self.current_velocity ^= 1;
        }
        self.time_step += 1;
        if self.fault_check_interval > 0 && self.time_step.is_multiple_of(self.fault_check_interval)
        {
            self.fault_check()?;
        }
        Ok(())
    }

    /// Advance `steps` time steps.
    pub fn run(&mut self, steps: u64) -> Result<(), LbmError> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// The stream-collide sweep ([`crate::kernel`]) over the whole grid.
    fn sweep(&mut self, odd: bool) -> ObstacleMomentum {
        let les = self.cw_delta_sq.is_some();
        let (u_prev, u_next) =
            crate::kernel::velocity_buffers(&mut self.velocity, self.current_velocity, les);
        let sweep = Sweep {
            pops: self.pops.as_mut_ptr(),
            n: self.n,
            dims: self.dims,
            periodic: self.periodic,
            kind: self.kind.as_ptr(),
            obstacle: self.obstacle.as_ptr(),
            wall_velocity: self.wall_velocity,
            force_field: if self.force_field.is_empty() {
                std::ptr::null()
            } else {
                self.force_field.as_ptr()
            },
            uniform_force: self.uniform_force,
            u_prev,
            u_next,
            nu: self.units.nu_lattice,
            cw_delta_sq: self.cw_delta_sq.unwrap_or(0.0),
        };
        T::sweep(&sweep, self.operator, odd, les, self.simd, self.arithmetic)
    }

    // ----- reading the state between steps ----------------------------------

    /// Slot holding the pre-collision population `i` of cell `c` (at
    /// `ijk`) for the next step, and the moving-wall term a read adds to it.
    /// After an even number of steps that is slot `i` of the cell; after an
    /// odd number, slot $\bar i$ of the neighbour $\mathbf x - \mathbf c_i$, or
    /// the cell's own slot `i` plus the wall term if that neighbour is solid.
    #[inline]
    fn pre_collision_slot(&self, c: usize, ijk: [usize; 3], i: usize) -> (usize, f64) {
        match self.link_slot(c, ijk, i, !self.time_step.is_multiple_of(2)) {
            (s, None) => (s, 0.0),
            (s, Some(m)) => {
                let uw = self.wall_velocity[self.obstacle[m] as usize];
                (
                    s,
                    6.0 * W[i] * (CF[i][0] * uw[0] + CF[i][1] * uw[1] + CF[i][2] * uw[2]),
                )
            }
        }
    }

    /// [`Fluid::pre_collision_slot`] at a given parity (`odd`: after an odd
    /// number of steps), without the wall term: the slot, and the solid
    /// neighbour whose wall velocity the term takes, if the link crosses one.
    #[inline]
    fn link_slot(&self, c: usize, ijk: [usize; 3], i: usize, odd: bool) -> (usize, Option<usize>) {
        if !odd {
            return (i * self.n + c, None);
        }
        let j = OPP[i];
        // one step along c_j with wrap-around (|c_j| <= 1: one compare per axis)
        let q = [0, 1, 2].map(|a| {
            let d = self.dims[a];
            match C[j][a] {
                -1 if ijk[a] == 0 => d - 1,
                -1 => ijk[a] - 1,
                1 if ijk[a] + 1 == d => 0,
                1 => ijk[a] + 1,
                _ => ijk[a],
            }
        });
        let m = self.cell_index(q);
        if self.kind[m] == kind::SOLID {
            (i * self.n + c, Some(m))
        } else {
            (j * self.n + m, None)
        }
    }

    /// Shifted pre-collision populations $\tilde f_i = f_i - w_i$ of a cell.
    pub fn populations(&self, c: usize) -> [f64; Q] {
        self.populations_by_slots(c, self.cell_ijk(c))
    }

    /// The populations of cell `c` at `ijk`, slot by slot through
    /// [`Fluid::pre_collision_slot`] (any cell, either parity).
    fn populations_by_slots(&self, c: usize, ijk: [usize; 3]) -> [f64; Q] {
        let mut f = [0.0; Q];
        for (i, fi) in f.iter_mut().enumerate() {
            let (s, corr) = self.pre_collision_slot(c, ijk, i);
            *fi = self.pops[s].to_f64() + corr;
        }
        f
    }

    fn set_populations(&mut self, c: usize, f: &[f64; Q]) {
        let ijk = self.cell_ijk(c);
        for (i, fi) in f.iter().enumerate() {
            let (s, corr) = self.pre_collision_slot(c, ijk, i);
            self.pops[s] = T::from_f64(fi - corr);
        }
    }

    fn force_lattice(&self, c: usize) -> [f64; 3] {
        let mut f = self.uniform_force;
        if !self.force_field.is_empty() {
            for (a, fa) in f.iter_mut().enumerate() {
                *fa += self.force_field[a * self.n + c];
            }
        }
        f
    }

    /// Lattice density and half-force-corrected lattice velocity of a cell.
    pub fn density_velocity_lattice(&self, c: usize) -> (f64, [f64; 3]) {
        collision::moments(&self.populations(c), self.force_lattice(c))
    }

    /// [`Fluid::density_velocity_lattice`] of cell `c` at `ijk` (for a
    /// caller that has both, e.g. reading many cells of a plane): the same
    /// bits, from [`Fluid::populations_at`].
    pub fn density_velocity_lattice_at(&self, c: usize, ijk: [usize; 3]) -> (f64, [f64; 3]) {
        collision::moments(&self.populations_at(c, ijk), self.force_lattice(c))
    }

    /// [`Fluid::populations`] of cell `c` at `ijk`: the same bits, without
    /// recovering `ijk` from `c`, and for a cell off the faces with the
    /// neighbours of the odd-parity read found by fixed index offsets
    /// instead of a wrap-around per axis.
    pub fn populations_at(&self, c: usize, ijk: [usize; 3]) -> [f64; Q] {
        debug_assert_eq!(c, self.cell_index(ijk));
        let interior = (0..3).all(|a| ijk[a] >= 1 && ijk[a] + 1 < self.dims[a]);
        if self.time_step.is_multiple_of(2) || !interior {
            return self.populations_by_slots(c, ijk);
        }
        let mut f = [0.0; Q];
        for (i, fi) in f.iter_mut().enumerate() {
            let j = OPP[i];
            let m = (c as isize + self.neighbour_offset(j)) as usize;
            let (s, corr) = if self.kind[m] == kind::SOLID {
                self.pre_collision_slot(c, ijk, i)
            } else {
                (j * self.n + m, 0.0)
            };
            *fi = self.pops[s].to_f64() + corr;
        }
        f
    }

    fn apply_open_boundaries(&mut self) {
        let total: usize = self.open.iter().map(|b| b.nodes.len()).sum();
        if total == 0 {
            return;
        }
        // the populations' slots from the table where they fit in it
        // ([`open_slots`]), else found link by link: the same bits
        let cached = self.refresh_open_slots();
        let table = std::mem::take(&mut self.open_slots);
        let parity = usize::from(!self.time_step.is_multiple_of(2));
        // all reads first (in parallel), then all writes: a boundary node's
        // new populations depend on its inward neighbour's pre-collision
        // state, which another node's write touches only where that
        // neighbour is a boundary node itself (a corner of two open faces);
        // there every node reads the state before any write, whatever the
        // order of the boundaries
        let mut fb = std::mem::take(&mut self.open_scratch);
        fb.resize(total, [0.0; Q]);
        {
            let this = &*self;
            let mut rest = &mut fb[..];
            let mut first = 0;
            for b in &this.open {
                let (mine, tail) = rest.split_at_mut(b.nodes.len());
                rest = tail;
                let slots = if cached {
                    &table.nodes[parity][1][first..first + b.nodes.len()]
                } else {
                    &[][..]
                };
                first += b.nodes.len();
                mine.par_iter_mut()
                    .zip(b.nodes.par_iter())
                    .enumerate()
                    .with_min_len(256)
                    .for_each(|(m, (out, &(_, f)))| {
                        let pf = match slots.get(m) {
                            Some(s) => this.populations_through(f, s),
                            None => this.populations_at(f, this.cell_ijk(f)),
                        };
                        *out = this.open_node_populations(b, m, f, &pf);
                    });
            }
        }
        let mut k = 0;
        for bi in 0..self.open.len() {
            for m in 0..self.open[bi].nodes.len() {
                let b = self.open[bi].nodes[m].0;
                match table.nodes[parity][0].get(k).filter(|_| cached) {
                    Some(s) => self.set_populations_through(b, s, &fb[k]),
                    None => self.set_populations(b, &fb[k]),
                }
                k += 1;
            }
        }
        self.open_scratch = fb;
        self.open_slots = table;
    }

    /// Non-equilibrium extrapolation at node `m` of open boundary `b`
    /// (inward neighbour `f`, whose pre-collision populations are `pf`): the boundary node's pre-collision
    /// populations $f^{eq}(\rho_b, \mathbf u_b) + f_f - f^{eq}(\rho_f, \mathbf u_f)$.
    fn open_node_populations(
        &self,
        b: &OpenBoundary,
        m: usize,
        f: usize,
        pf: &[f64; Q],
    ) -> [f64; Q] {
        let force = self.force_lattice(f);
        let (rho_f, u_f) = collision::moments(pf, force);
        let (rho_b, u_b) = match &b.kind {
            OpenKind::Velocity { profile, scale } => (rho_f, profile[m].map(|v| v * scale)),
            OpenKind::Pressure { pressure } => (1.0 + pressure / CS2, u_f),
        };
        let mut eq_f = [0.0; Q];
        let mut eq_b = [0.0; Q];
        collision::equilibrium(rho_f, u_f, &mut eq_f);
        collision::equilibrium(rho_b, u_b, &mut eq_b);
        let mut fb = [0.0; Q];
        for i in 0..Q {
            fb[i] = eq_b[i] + pf[i] - eq_f[i];
        }
        fb
    }

    /// Local $\tau = 3(\nu + \nu_t) + 1/2$ as the next step will use it.
    pub fn local_tau(&self, c: usize) -> f64 {
        3.0 * (self.units.nu_lattice + self.eddy_viscosity_lattice(c)) + 0.5
    }

    /// WALE eddy viscosity (lattice units) of a fluid cell, as the next step
    /// will compute it from the stored velocity of the last step (in `f64`;
    /// with [`Arithmetic::F32`] the sweep's bulk cells evaluate the same
    /// formula in `f32`, which differs by its round-off).
    pub fn eddy_viscosity_lattice(&self, c: usize) -> f64 {
        let Some(cw2) = self.cw_delta_sq else {
            return 0.0;
        };
        if self.kind[c] == kind::SOLID {
            return 0.0;
        }
        let u = &self.velocity[self.current_velocity];
        let n = self.n;
        let p = self.cell_ijk(c);
        let nb = |axis: usize, sign: isize| -> Option<usize> {
            let v = p[axis] as isize + sign;
            let d = self.dims[axis];
            if (v < 0 || v >= d as isize) && !self.periodic[axis] {
                return None;
            }
            let mut q = p;
            q[axis] = v.rem_euclid(d as isize) as usize;
            let m = self.cell_index(q);
            (self.kind[m] != kind::SOLID).then_some(m)
        };
        let mut g = [[0.0; 3]; 3];
        for b in 0..3 {
            let (m, pl) = (nb(b, -1), nb(b, 1));
            for (a, row) in g.iter_mut().enumerate() {
                let at = |k: usize| u[a * n + k].to_f64();
                row[b] = derivative(m.map(at), at(c), pl.map(at));
            }
        }
        wale::eddy_viscosity(&g, cw2)
    }

    // ----- fields in SI -------------------------------------------------------

    /// Velocity [m/s] (x, y, z blocks of n); zero in solid nodes. In
    /// parallel over z planes (each cell's value is its own: the same bits
    /// on any number of threads).
    pub fn velocity_field_m_s(&self, out: &mut [f64]) {
        let s = self.units.velocity_m_s();
        let n = self.n;
        let [nx, ny, _] = self.dims;
        let plane = nx * ny;
        let (ox, rest) = out[..3 * n].split_at_mut(n);
        let (oy, oz) = rest.split_at_mut(n);
        ox.par_chunks_mut(plane)
            .zip(oy.par_chunks_mut(plane))
            .zip(oz.par_chunks_mut(plane))
            .enumerate()
            .for_each(|(z, ((ox, oy), oz))| {
                let mut run = [[0.0; 3]; VELOCITY_RUN];
                for y in 0..ny {
                    for x0 in (0..nx).step_by(VELOCITY_RUN) {
                        let len = VELOCITY_RUN.min(nx - x0);
                        let i0 = y * nx + x0;
                        self.velocity_lattice_run(z * plane + i0, [x0, y, z], &mut run[..len]);
                        for (k, u) in run[..len].iter().enumerate() {
                            ox[i0 + k] = u[0] * s;
                            oy[i0 + k] = u[1] * s;
                            oz[i0 + k] = u[2] * s;
                        }
                    }
                }
            });
    }

    /// The half-force-corrected lattice velocity of the consecutive cells
    /// `c0 .. c0 + out.len()` (at most [`VELOCITY_RUN`]; `ijk0` is `c0`'s
    /// position), zero at solid cells: the bits of
    /// [`Fluid::density_velocity_lattice_at`] per cell. Each population is
    /// read for the whole run as one contiguous slice and the moments are
    /// summed population by population, each cell's in the order of
    /// [`collision::moments`]. After an even number of steps the slice is
    /// the cells' own slots; after an odd number it is slot $\bar i$ of the
    /// neighbours $\mathbf x - \mathbf c_i$, a slice too when the run lies
    /// in one row off the faces and no neighbour is solid. A run that is
    /// neither is read cell by cell.
    pub fn velocity_lattice_run(&self, c0: usize, ijk0: [usize; 3], out: &mut [[f64; 3]]) {
        let len = out.len();
        assert!(
            len <= VELOCITY_RUN && c0 + len <= self.n,
            "run of {len} cells at {c0}"
        );
        debug_assert_eq!(c0, self.cell_index(ijk0));
        let n = self.n;
        let mut start = [0usize; Q];
        let sliced = if self.time_step.is_multiple_of(2) {
            for (i, s) in start.iter_mut().enumerate() {
                *s = i * n + c0;
            }
            true
        } else {
            let d = self.dims;
            let interior = ijk0[0] >= 1
                && ijk0[0] + len < d[0]
                && (1..d[1] - 1).contains(&ijk0[1])
                && (1..d[2] - 1).contains(&ijk0[2]);
            interior
                && (0..Q).all(|i| {
                    let j = OPP[i];
                    let m0 = (c0 as isize + self.neighbour_offset(j)) as usize;
                    start[i] = j * n + m0;
                    !self.kind[m0..m0 + len].contains(&kind::SOLID)
                })
        };
        if !sliced {
            for (k, o) in out.iter_mut().enumerate() {
                let c = c0 + k;
                *o = if self.is_solid(c) {
                    [0.0; 3]
                } else {
                    self.density_velocity_lattice_at(c, self.cell_ijk(c)).1
                };
            }
            return;
        }
        let mut rho = [1.0; VELOCITY_RUN];
        let mut j = [[0.0; VELOCITY_RUN]; 3];
        for (i, &s) in start.iter().enumerate() {
            let f = &self.pops[s..][..len];
            for (k, fk) in f.iter().enumerate() {
                rho[k] += fk.to_f64();
            }
            for (a, ja) in j.iter_mut().enumerate() {
                let cf = CF[i][a];
                if cf != 0.0 {
                    for (k, fk) in f.iter().enumerate() {
                        ja[k] += cf * fk.to_f64();
                    }
                }
            }
        }
        for (k, o) in out.iter_mut().enumerate() {
            let c = c0 + k;
            *o = if self.kind[c] == kind::SOLID {
                [0.0; 3]
            } else {
                let force = self.force_lattice(c);
                let inv = 1.0 / rho[k];
                [0, 1, 2].map(|a| (j[a][k] + 0.5 * force[a]) * inv)
            };
        }
    }

    /// The index offset from a cell off the faces to its neighbour
    /// $\mathbf x + \mathbf c_j$: $c_{jx} + n_x (c_{jy} + n_y c_{jz})$. After
    /// an odd number of steps population $i$ of a cell is read there, in
    /// slot $j = \bar i$.
    #[inline(always)]
    fn neighbour_offset(&self, j: usize) -> isize {
        let (nx, nxy) = (
            self.dims[0] as isize,
            (self.dims[0] * self.dims[1]) as isize,
        );
        C[j][0] as isize + nx * C[j][1] as isize + nxy * C[j][2] as isize
    }

    /// Asks the processor to start loading the populations that
    /// [`Fluid::velocity_lattice_run`] reads for a run starting at cell `c`
    /// (the first cache line of each population's slice; the neighbours'
    /// slots after an odd number of steps), so that a caller reading
    /// scattered runs can overlap the next runs' memory latency with this
    /// one's sums. Only a hint: it changes no value, and an address off the
    /// lattice (a face cell's neighbour) is not dereferenced.
    /// (The immersed boundary's predicted-velocity read uses it; its
    /// measured effect is given there.)
    #[inline]
    pub fn prefetch_run(&self, c: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
            let n = self.n;
            let even = self.time_step.is_multiple_of(2);
            let base = self.pops.as_ptr();
            for i in 0..Q {
                let slot = if even {
                    (i * n + c) as isize
                } else {
                    let j = OPP[i];
                    (j * n + c) as isize + self.neighbour_offset(j)
                };
                let p = base.wrapping_offset(slot).cast::<i8>();
                // SAFETY: a prefetch is a hint that never faults, whatever
                // the address; `wrapping_offset` makes no claim about it
                unsafe { _mm_prefetch::<_MM_HINT_T0>(p) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = c;
    }

    /// Pressure relative to the reference [Pa], $p = c_s^2(\rho - 1)$ scaled.
    pub fn pressure_field_pa(&self, out: &mut [f64]) {
        let s = self.units.pressure_pa();
        for (c, o) in out.iter_mut().enumerate().take(self.n) {
            *o = if self.is_solid(c) {
                0.0
            } else {
                CS2 * (self.density_velocity_lattice(c).0 - 1.0) * s
            };
        }
    }

    /// Eddy viscosity [m²/s].
    pub fn eddy_viscosity_field_m2_s(&self, out: &mut [f64]) {
        let s = self.units.viscosity_m2_s();
        for (c, o) in out.iter_mut().enumerate().take(self.n) {
            *o = self.eddy_viscosity_lattice(c) * s;
        }
    }

    /// Deviatoric viscous stress [Pa] (molecular + eddy) of a cell, from
    /// the forcing-corrected non-equilibrium moments:
    /// $\sigma = -(1 - \omega/2)\,\mathrm{dev}(\Pi^{neq})$; order xx yy zz xy xz yz.
    pub fn viscous_stress_pa(&self, c: usize) -> [f64; 6] {
        if self.is_solid(c) {
            return [0.0; 6];
        }
        let (_, _, p) =
            collision::nonequilibrium_stress(&self.populations(c), self.force_lattice(c));
        let omega = 1.0 / self.local_tau(c);
        let k = -(1.0 - 0.5 * omega) * self.units.pressure_pa();
        let tr = (p[0] + p[1] + p[2]) / 3.0;
        [
            k * (p[0] - tr),
            k * (p[1] - tr),
            k * (p[2] - tr),
            k * p[3],
            k * p[4],
            k * p[5],
        ]
    }

    /// Stress field [Pa], 6 blocks of n (xx yy zz xy xz yz).
    pub fn viscous_stress_field_pa(&self, out: &mut [f64]) {
        let n = self.n;
        for c in 0..n {
            let s = self.viscous_stress_pa(c);
            for k in 0..6 {
                out[k * n + c] = s[k];
            }
        }
    }

    /// Total mass in lattice units, $\sum_{fluid} \rho$.
    pub fn total_mass_lattice(&self) -> f64 {
        (0..self.n)
            .into_par_iter()
            .filter(|&c| !self.is_solid(c))
            .map(|c| 1.0 + self.populations(c).iter().sum::<f64>())
            .sum()
    }

    /// Kinetic energy $\tfrac12\sum \rho u^2$ in lattice units.
    pub fn kinetic_energy_lattice(&self) -> f64 {
        (0..self.n)
            .into_par_iter()
            .filter(|&c| !self.is_solid(c))
            .map(|c| {
                let (r, u) = self.density_velocity_lattice(c);
                0.5 * r * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
            })
            .sum()
    }

    /// Force [N] on obstacle `id` by momentum exchange, averaged over the
    /// last two steps (updated every second step).
    pub fn obstacle_force_n(&self, id: usize) -> [f64; 3] {
        let s = self.units.force_n();
        self.obstacle_force
            .get(id)
            .copied()
            .unwrap_or([0.0; 3])
            .map(|v| v * s)
    }

    /// Same, in lattice units (momentum per step).
    pub fn obstacle_force_lattice(&self, id: usize) -> [f64; 3] {
        self.obstacle_force.get(id).copied().unwrap_or([0.0; 3])
    }

    // ----- faults ---------------------------------------------------------------

    /// Check every fluid node for NaN and runaway speed. On success the
    /// state is saved as the last good snapshot; on failure the snapshot is
    /// left as it was and the first bad node is reported.
    pub fn fault_check(&mut self) -> Result<(), Box<Fault>> {
        let limit2 = self.runaway_speed * self.runaway_speed;
        let bad = (0..self.n).into_par_iter().find_first(|&c| {
            if self.is_solid(c) {
                return false;
            }
            let (r, u) = self.density_velocity_lattice(c);
            let u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            !(r.is_finite() && u2.is_finite() && u2 <= limit2 && r > 0.0)
        });
        if let Some(c) = bad {
            let (r, u) = self.density_velocity_lattice(c);
            let ijk = self.cell_ijk(c);
            let reason = if r.is_finite() && u.iter().all(|v| v.is_finite()) {
                if r > 0.0 {
                    "runaway velocity"
                } else {
                    "non-positive density"
                }
            } else {
                "NaN or infinite value"
            };
            return Err(Box::new(Fault {
                reason,
                step: self.time_step,
                cell: c,
                ijk,
                position_m: self.position_m(ijk),
                tau: self.local_tau(c),
                velocity_lattice: u,
                density_lattice: r,
            }));
        }
        if self.last_good.density.len() == self.n {
            let n = self.n;
            for c in 0..n {
                let (r, u) = if self.is_solid(c) {
                    (1.0, [0.0; 3])
                } else {
                    self.density_velocity_lattice(c)
                };
                self.last_good.density[c] = T::from_f64(r);
                for a in 0..3 {
                    self.last_good.velocity[a * n + c] = T::from_f64(u[a]);
                }
            }
            self.last_good.step = self.time_step;
        }
        Ok(())
    }

    /// The last state that passed the fault check (empty before the first).
    pub fn last_good_snapshot(&self) -> &Snapshot<T> {
        &self.last_good
    }
}

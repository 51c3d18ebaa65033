//! The laminar boundary layer between a wall and the first resolved point
//! of the fluid: a wall model for the wall shear stress.
//!
//! A diffuse immersed boundary resolves the flow only from about two
//! lattice spacings off the wall ([`crate::wss`]). Where the boundary layer
//! is thinner than that, as the Stokes layer of an ejection
//! ($\delta \sim \sqrt{\nu t}$, about 1 mm after 0.3 s of blood), the stress
//! there is not the wall's, and extrapolating it reads the wall shear low.
//! This model solves the layer itself on a one-dimensional grid along the
//! wall normal at each surface vertex, from the wall ($y = 0$) to a probe
//! at $y = d$ in the resolved fluid, for the tangential velocity
//! $\mathbf u(y, t)$ (the thin-boundary-layer equation of a laminar flow,
//! the unsteady Stokes problem of the layer):
//! $$\frac{\partial \mathbf u}{\partial t} = \frac{\nu}{A}\frac{\partial}{\partial y}\!\left(A\,\frac{\partial \mathbf u}{\partial y}\right) + \mathbf g_t,\qquad A(y) = (1 - \kappa_1 y)(1 - \kappa_2 y),$$
//! - $\mathbf u(0, t)$: the wall's tangential velocity [m/s];
//! - $\mathbf u(d, t)$: the fluid's tangential velocity at the probe [m/s];
//! - $\mathbf g_t$: the tangential driving acceleration at the probe
//!   [m/s²], $(\mathbf f - \nabla p)/\rho$ less the convective
//!   acceleration there ([`sample_outer_flow`]), taken uniform across the
//!   layer (boundary-layer approximation);
//! - $A$: the area of the parallel surface at $y$ per unit wall area, with
//!   $\kappa_{1,2}$ the wall's principal curvatures [1/m], positive where
//!   the wall is concave towards the fluid (the inside of a pipe of radius
//!   $R$: $1/R$ and 0, where the operator is the exact radial Laplacian);
//! - the wall shear stress is $\boldsymbol\tau_w = \mu\,\partial_y\mathbf u(0, t)$ [Pa].
//!
//! Left out: convection inside the layer, the fluid's normal velocity
//! relative to the wall and the eddy viscosity (laminar layer). With them
//! out, steady Poiseuille flow and oscillatory Womersley flow in a pipe
//! are exact solutions, so the model's error is the fluid's at the probe
//! and the discretization's.
//!
//! Discretization: $n$ interior nodes, $\Delta y = d/(n + 1)$, central
//! differences (second order), Crank-Nicolson in time with the interval
//! between two calls split into sub-steps of
//! $\nu\,\Delta t/\Delta y^2 \le 1$, the boundary values and the drive
//! linear in time over the interval. The profile is a 3-vector per node,
//! projected at every call on the current tangent plane, so a turning wall
//! carries its layer along. The wall gradient is the second-order
//! one-sided difference $(-3u_0 + 4u_1 - u_2)/(2\Delta y)$.

use crate::error::{CouplingError, length, positive, sample_interval};
use crate::particles::{GridVelocity, VelocitySampler};
use crate::surface::{norm, tangent_basis};
use crate::wss::tangential;

/// Interior nodes across the layer by default: $\Delta y = d/33$, 0.12 mm
/// for the probe at 2.5 lattice spacings of 1.6 mm.
pub const DEFAULT_INTERIOR_NODES: usize = 32;

/// The layer's size and the fluid's viscosity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLayerSettings {
    /// Distance of the probe from the wall, $d$ [m].
    pub depth_m: f64,
    /// Interior nodes $n$ (4 to 1000).
    pub interior_nodes: usize,
    /// Dynamic viscosity $\mu$ [Pa s].
    pub viscosity_pa_s: f64,
    /// Density $\rho$ [kg/m³].
    pub density_kg_m3: f64,
}

impl WallLayerSettings {
    pub fn validate(&self) -> Result<(), CouplingError> {
        positive("wss layer depth_m", self.depth_m)?;
        positive("fluid viscosity_pa_s", self.viscosity_pa_s)?;
        positive("fluid density_kg_m3", self.density_kg_m3)?;
        if !(4..=1000).contains(&self.interior_nodes) {
            return Err(CouplingError::OutOfRange {
                name: "wss.layer_nodes",
                value: self.interior_nodes as f64,
                allowed: "4 to 1000",
            });
        }
        Ok(())
    }
}

/// What the layer needs at one time, per surface vertex.
#[derive(Debug, Clone, Copy)]
pub struct LayerInputs<'a> {
    /// Unit normals into the fluid.
    pub normals: &'a [[f64; 3]],
    /// Principal curvatures [1/m] ([`crate::surface::principal_curvatures`]).
    pub curvatures_1_m: &'a [[f64; 2]],
    /// The wall's velocity [m/s].
    pub wall_velocity_m_s: &'a [[f64; 3]],
    /// The fluid's velocity at the probe [m/s].
    pub outer_velocity_m_s: &'a [[f64; 3]],
    /// $(\mathbf f - \nabla p)/\rho$ at the probe [m/s²].
    pub drive_m_s2: &'a [[f64; 3]],
}

/// The layers of all surface vertices and their state.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct WallLayer {
    depth_m: f64,
    nodes: usize,
    nu_m2_s: f64,
    mu_pa_s: f64,
    /// Velocity at the interior nodes, `nodes` per vertex, vertex-major [m/s].
    profile_m_s: Vec<[f64; 3]>,
    /// Per vertex at the last call: wall velocity, outer velocity, drive.
    last: Vec<[[f64; 3]; 3]>,
    time_s: Option<f64>,
    #[serde(skip)]
    scratch: Vec<(f64, [f64; 3])>,
}

/// Each curvature is kept within $[-2/d, 1/(2d)]$, so that the parallel
/// surfaces across the layer keep at least a quarter of the wall's area
/// (a crease sharper than the layer is not a boundary layer).
fn clamp_curvature(k: f64, d: f64) -> f64 {
    if k.is_finite() {
        k.clamp(-2.0 / d, 0.5 / d)
    } else {
        0.0
    }
}

impl WallLayer {
    pub fn new(vertices: usize, settings: WallLayerSettings) -> Result<Self, CouplingError> {
        settings.validate()?;
        let n = settings.interior_nodes;
        Ok(WallLayer {
            depth_m: settings.depth_m,
            nodes: n,
            nu_m2_s: settings.viscosity_pa_s / settings.density_kg_m3,
            mu_pa_s: settings.viscosity_pa_s,
            profile_m_s: vec![[0.0; 3]; vertices * n],
            last: vec![[[0.0; 3]; 3]; vertices],
            time_s: None,
            scratch: Vec::with_capacity(n),
        })
    }

    pub fn vertices(&self) -> usize {
        self.last.len()
    }

    pub fn depth_m(&self) -> f64 {
        self.depth_m
    }

    /// The node spacing $\Delta y$ [m].
    pub fn spacing_m(&self) -> f64 {
        self.depth_m / (self.nodes + 1) as f64
    }

    /// Time of the last call [s].
    pub fn time_s(&self) -> Option<f64> {
        self.time_s
    }

    /// The velocity profile of one vertex at the interior nodes
    /// $y_k = k\,\Delta y$, $k = 1..n$ [m/s].
    pub fn profile_m_s(&self, vertex: usize) -> &[[f64; 3]] {
        &self.profile_m_s[vertex * self.nodes..(vertex + 1) * self.nodes]
    }

    /// Advance every layer to `t_s` and write the wall shear stress [Pa].
    /// The first call starts each layer from the linear profile between
    /// the wall's and the probe's velocities (a fluid at rest: zero).
    pub fn advance(
        &mut self,
        t_s: f64,
        inputs: &LayerInputs,
        out_wss_pa: &mut [[f64; 3]],
    ) -> Result<(), CouplingError> {
        let nv = self.vertices();
        length("wall layer normals", inputs.normals.len(), nv)?;
        length("wall layer curvatures", inputs.curvatures_1_m.len(), nv)?;
        length(
            "wall layer wall velocity",
            inputs.wall_velocity_m_s.len(),
            nv,
        )?;
        length(
            "wall layer outer velocity",
            inputs.outer_velocity_m_s.len(),
            nv,
        )?;
        length("wall layer drive", inputs.drive_m_s2.len(), nv)?;
        length("wall layer output", out_wss_pa.len(), nv)?;
        let interval = match self.time_s {
            None => None,
            Some(t0) => Some(sample_interval("wall layer time step [s]", t0, t_s)?),
        };
        let n = self.nodes;
        let d = self.depth_m;
        let dy = self.spacing_m();
        self.scratch.resize(n, (0.0, [0.0; 3]));
        for (v, wss) in out_wss_pa.iter_mut().enumerate() {
            let nrm = inputs.normals[v];
            let uw = tangential(inputs.wall_velocity_m_s[v], nrm);
            let uo = tangential(inputs.outer_velocity_m_s[v], nrm);
            let g = tangential(inputs.drive_m_s2[v], nrm);
            let profile = &mut self.profile_m_s[v * n..(v + 1) * n];
            match interval {
                None => {
                    for (k, u) in profile.iter_mut().enumerate() {
                        let s = (k + 1) as f64 / (n + 1) as f64;
                        *u = [0, 1, 2].map(|a| (1.0 - s) * uw[a] + s * uo[a]);
                    }
                }
                Some(dt) => {
                    let [uw0, uo0, g0] = self.last[v].map(|w| tangential(w, nrm));
                    for u in profile.iter_mut() {
                        *u = tangential(*u, nrm);
                    }
                    let kap = inputs.curvatures_1_m[v].map(|k| clamp_curvature(k, d));
                    advance_layer(
                        profile,
                        &mut self.scratch,
                        self.nu_m2_s,
                        dy,
                        kap,
                        dt,
                        [uw0, uo0, g0],
                        [uw, uo, g],
                    );
                }
            }
            self.last[v] = [uw, uo, g];
            let (u1, u2) = (profile[0], profile[1]);
            *wss = tangential(
                [0, 1, 2].map(|a| self.mu_pa_s * (-3.0 * uw[a] + 4.0 * u1[a] - u2[a]) / (2.0 * dy)),
                nrm,
            );
            if !wss.iter().all(|x| x.is_finite()) {
                return Err(CouplingError::Mesh {
                    what: format!(
                        "the wall layer's shear stress is not finite at vertex {v}, t = {t_s} s"
                    ),
                });
            }
        }
        self.time_s = Some(t_s);
        Ok(())
    }
}

/// One vertex's layer over an interval `dt`, from the boundary values and
/// drive `old` = [wall, outer, drive] to `new`, by Crank-Nicolson
/// sub-steps (see the module doc). `scratch` holds the Thomas sweep.
#[allow(clippy::too_many_arguments)]
fn advance_layer(
    profile: &mut [[f64; 3]],
    scratch: &mut [(f64, [f64; 3])],
    nu: f64,
    dy: f64,
    kappa: [f64; 2],
    dt: f64,
    old: [[f64; 3]; 3],
    new: [[f64; 3]; 3],
) {
    let n = profile.len();
    let diffusion_number = nu * dt / (dy * dy);
    let substeps = diffusion_number.ceil().max(1.0) as usize;
    let tau = dt / substeps as f64;
    let lambda = nu * tau / (dy * dy);
    // A'/A at node k: -sum kappa_i / (1 - kappa_i y)
    let metric = |k: usize| {
        let y = k as f64 * dy;
        -kappa[0] / (1.0 - kappa[0] * y) - kappa[1] / (1.0 - kappa[1] * y)
    };
    let lerp = |which: usize, s: f64| -> [f64; 3] {
        [0, 1, 2].map(|a| (1.0 - s) * old[which][a] + s * new[which][a])
    };
    for step in 0..substeps {
        let (s0, s1) = (
            step as f64 / substeps as f64,
            (step + 1) as f64 / substeps as f64,
        );
        let (uw0, uo0, g0) = (lerp(0, s0), lerp(1, s0), lerp(2, s0));
        let (uw1, uo1, g1) = (lerp(0, s1), lerp(1, s1), lerp(2, s1));
        // forward sweep: rows -lo u_{k-1} + (1 + lambda) u_k - up u_{k+1} = rhs
        let mut below_old = uw0;
        let mut prev_c = 0.0;
        let mut prev_d = [0.0; 3];
        for k in 0..n {
            let c = metric(k + 1) * dy * 0.5;
            let lo = 0.5 * lambda * (1.0 - c);
            let up = 0.5 * lambda * (1.0 + c);
            let here = profile[k];
            let above_old = if k + 1 < n { profile[k + 1] } else { uo0 };
            let mut rhs = [0, 1, 2].map(|a| {
                lo * below_old[a]
                    + (1.0 - lambda) * here[a]
                    + up * above_old[a]
                    + 0.5 * tau * (g0[a] + g1[a])
            });
            if k == 0 {
                for a in 0..3 {
                    rhs[a] += lo * uw1[a];
                }
            }
            if k + 1 == n {
                for a in 0..3 {
                    rhs[a] += up * uo1[a];
                }
            }
            let sub = if k == 0 { 0.0 } else { -lo };
            let sup = if k + 1 == n { 0.0 } else { -up };
            let denom = (1.0 + lambda) - sub * prev_c;
            let cc = sup / denom;
            let dd = [0, 1, 2].map(|a| (rhs[a] - sub * prev_d[a]) / denom);
            scratch[k] = (cc, dd);
            prev_c = cc;
            prev_d = dd;
            below_old = here;
        }
        // back substitution
        let mut next = [0.0; 3];
        for k in (0..n).rev() {
            let (cc, dd) = scratch[k];
            let u = if k + 1 == n {
                dd
            } else {
                [0, 1, 2].map(|a| dd[a] - cc * next[a])
            };
            profile[k] = u;
            next = u;
        }
    }
}

/// The resolved fluid where the layers end: velocity [m/s] and pressure
/// [Pa] at a point, `None` where undefined.
pub trait OuterFlow {
    fn velocity_m_s(&self, x_m: [f64; 3]) -> Option<[f64; 3]>;
    fn pressure_pa(&self, x_m: [f64; 3]) -> Option<f64>;
}

/// Trilinear sampling of a 3-block velocity field [m/s] and a pressure
/// field [Pa] on the same grid.
#[derive(Debug, Clone, Copy)]
pub struct GridFlow<'a> {
    pub velocity: GridVelocity<'a>,
    pub pressure_pa: &'a [f64],
}

impl OuterFlow for GridFlow<'_> {
    fn velocity_m_s(&self, x_m: [f64; 3]) -> Option<[f64; 3]> {
        self.velocity.velocity_m_s(x_m)
    }

    fn pressure_pa(&self, x_m: [f64; 3]) -> Option<f64> {
        let mut p = [0.0];
        self.velocity
            .grid
            .trilinear(self.pressure_pa, 1, x_m, &mut p)
            .then_some(p[0])
    }
}

/// Each vertex's probe, $\mathbf x + d\,\hat{\mathbf n}$ [m].
pub fn probe_points(
    vertices_m: &[[f64; 3]],
    normals: &[[f64; 3]],
    depth_m: f64,
    out: &mut [[f64; 3]],
) {
    for ((o, x), n) in out.iter_mut().zip(vertices_m).zip(normals) {
        *o = [0, 1, 2].map(|a| x[a] + depth_m * n[a]);
    }
}

/// The layers' outer conditions at each vertex's probe (`probes_m`, from
/// [`probe_points`] or moved off another wall by the caller):
/// the fluid's velocity, and the drive
/// $\mathbf g = \mathbf a_{body} - \nabla_t p/\rho - ((\mathbf u - \mathbf u_w)\cdot\nabla)\mathbf u$.
/// The last term is the convective acceleration at the probe relative to
/// the wall, which the layer equation leaves out: with it the drive is
/// what the fluid's momentum balance at the probe leaves for the local
/// acceleration and the viscous stress, the same two terms the layer
/// carries, so a steady outer flow that speeds up along the wall (the
/// pressure falls towards the outlet) does not push the layer past the
/// probe's velocity. The pressure part is
/// the tangential pressure gradient by central differences of
/// `gradient_step_m` along two tangent directions, one-sided where one
/// neighbour lies outside the flow, zero where both do (a body acceleration
/// `body_m_s2` [m/s²], e.g. a pipe's driving force over the density). A
/// vertex whose probe falls outside the flow's velocity gets the wall's
/// condition (zero drive, the wall's velocity); the count of such
/// vertices is returned. The velocity derivative along $\mathbf u - \mathbf u_w$
/// is a central difference of `gradient_step_m`, one-sided next to a wall.
#[allow(clippy::too_many_arguments)]
pub fn sample_outer_flow<F: OuterFlow>(
    flow: &F,
    gradient_step_m: f64,
    density_kg_m3: f64,
    body_m_s2: [f64; 3],
    probes_m: &[[f64; 3]],
    normals: &[[f64; 3]],
    wall_velocity_m_s: &[[f64; 3]],
    outer_out: &mut [[f64; 3]],
    drive_out: &mut [[f64; 3]],
) -> usize {
    let mut missing = 0;
    for (v, (&probe, n)) in probes_m.iter().zip(normals).enumerate() {
        let (e1, e2) = tangent_basis(*n);
        let at = |e: [f64; 3], s: f64| [0, 1, 2].map(|a| probe[a] + s * gradient_step_m * e[a]);
        // dp/ds along e: central, or one-sided where one neighbour is
        // outside the flow (a wall or a plate next to the probe), or zero
        let slope = |e: [f64; 3], p0: Option<f64>| -> f64 {
            match (
                flow.pressure_pa(at(e, 1.0)),
                p0,
                flow.pressure_pa(at(e, -1.0)),
            ) {
                (Some(a), _, Some(b)) => (a - b) / (2.0 * gradient_step_m),
                (Some(a), Some(p0), None) => (a - p0) / gradient_step_m,
                (None, Some(p0), Some(b)) => (p0 - b) / gradient_step_m,
                _ => 0.0,
            }
        };
        let sampled = flow.velocity_m_s(probe).map(|u| {
            let p0 = flow.pressure_pa(probe);
            let (g1, g2) = (slope(e1, p0), slope(e2, p0));
            // the convective acceleration relative to the wall,
            // ((u - u_w).grad) u = |w| du/ds along s = w/|w|
            let w = [0, 1, 2].map(|a| u[a] - wall_velocity_m_s[v][a]);
            let speed = norm(w);
            let mut convective = [0.0; 3];
            if speed > 0.0 {
                let along = |sg: f64| {
                    flow.velocity_m_s(
                        [0, 1, 2].map(|a| probe[a] + sg * gradient_step_m * w[a] / speed),
                    )
                };
                let du = match (along(1.0), along(-1.0)) {
                    (Some(a), Some(b)) => {
                        [0, 1, 2].map(|c| (a[c] - b[c]) / (2.0 * gradient_step_m))
                    }
                    (Some(a), None) => [0, 1, 2].map(|c| (a[c] - u[c]) / gradient_step_m),
                    (None, Some(b)) => [0, 1, 2].map(|c| (u[c] - b[c]) / gradient_step_m),
                    (None, None) => [0.0; 3],
                };
                convective = du.map(|x| speed * x);
            }
            (
                u,
                [0, 1, 2].map(|a| {
                    body_m_s2[a] - (g1 * e1[a] + g2 * e2[a]) / density_kg_m3 - convective[a]
                }),
            )
        });
        match sampled {
            Some((u, g)) => {
                outer_out[v] = u;
                drive_out[v] = g;
            }
            None => {
                outer_out[v] = wall_velocity_m_s[v];
                drive_out[v] = [0.0; 3];
                missing += 1;
            }
        }
    }
    missing
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const RHO: f64 = 1050.0;
    const MU: f64 = 0.0035;

    fn layer(depth: f64, nodes: usize) -> WallLayer {
        WallLayer::new(
            1,
            WallLayerSettings {
                depth_m: depth,
                interior_nodes: nodes,
                viscosity_pa_s: MU,
                density_kg_m3: RHO,
            },
        )
        .unwrap()
    }

    /// Stokes' second problem: a wall oscillating in its plane,
    /// $u_w = U\cos\omega t$, in a fluid at rest far away. The exact
    /// layer $u = U e^{-y/\delta}\cos(\omega t - y/\delta)$,
    /// $\delta = \sqrt{2\nu/\omega}$, is imposed at the probe; the wall
    /// shear $\tau = \frac{\mu U}{\delta}\left(\sin\omega t - \cos\omega t\right)$.
    #[test]
    fn stokes_oscillating_wall_shear() {
        let nu = MU / RHO;
        let omega = 2.0 * PI * 2.0;
        let delta = (2.0 * nu / omega).sqrt();
        let u0 = 0.1;
        let d = 3.0 * delta;
        let exact_u = |y: f64, t: f64| u0 * (-y / delta).exp() * (omega * t - y / delta).cos();
        let normal = [[0.0, 0.0, 1.0]];
        let kap = [[0.0; 2]];
        let steps_per_period = 400;
        let dt = 2.0 * PI / omega / steps_per_period as f64;
        let amplitude = 2f64.sqrt() * MU * u0 / delta;
        // worst error over the 6th period, relative to the amplitude
        let run = |nodes: usize| {
            let mut l = layer(d, nodes);
            let mut out = [[0.0; 3]];
            let mut worst = 0.0f64;
            for s in 0..=(6 * steps_per_period) {
                let t = s as f64 * dt;
                let inputs = LayerInputs {
                    normals: &normal,
                    curvatures_1_m: &kap,
                    wall_velocity_m_s: &[[exact_u(0.0, t), 0.0, 0.0]],
                    outer_velocity_m_s: &[[exact_u(d, t), 0.0, 0.0]],
                    drive_m_s2: &[[0.0; 3]],
                };
                l.advance(t, &inputs, &mut out).unwrap();
                assert!(out[0][1].abs() < 1e-15 && out[0][2].abs() < 1e-15);
                if s >= 5 * steps_per_period {
                    let exact = MU * u0 / delta * ((omega * t).sin() - (omega * t).cos());
                    worst = worst.max((out[0][0] - exact).abs());
                }
            }
            worst / amplitude
        };
        let (coarse, fine) = (run(16), run(32));
        eprintln!("worst error over the amplitude: 16 nodes {coarse:.3e}, 32 nodes {fine:.3e}");
        // second order in the node spacing (dy = d/33 = 0.09 delta at 32)
        assert!(fine < 0.01, "32 nodes: {fine:e} of the amplitude");
        assert!(coarse / fine > 3.5, "order: {coarse:e} -> {fine:e}");
    }

    /// Steady Poiseuille flow in a pipe of radius R: the drive G/rho, the
    /// exact velocity at the probe and the wall's curvature 1/R give the
    /// wall shear G R / 2; a flat wall (no curvature) reads it high by
    /// about d/(2R).
    #[test]
    fn steady_pipe_wall_shear_needs_the_curvature() {
        let radius = 0.004;
        let d = 0.3 * radius;
        let big_g = 50.0;
        let u = |r: f64| big_g / (4.0 * MU) * (radius * radius - r * r);
        let run = |kappa: [f64; 2]| {
            let mut l = layer(d, 32);
            let mut out = [[0.0; 3]];
            let nu = MU / RHO;
            let dt = 0.02 * radius * radius / nu;
            for s in 0..400 {
                let inputs = LayerInputs {
                    normals: &[[1.0, 0.0, 0.0]],
                    curvatures_1_m: &[kappa],
                    wall_velocity_m_s: &[[0.0; 3]],
                    outer_velocity_m_s: &[[0.0, 0.0, u(radius - d)]],
                    drive_m_s2: &[[0.0, 0.0, big_g / RHO]],
                };
                l.advance(s as f64 * dt, &inputs, &mut out).unwrap();
            }
            out[0][2] / (big_g * radius / 2.0)
        };
        let curved = run([1.0 / radius, 0.0]);
        let flat = run([0.0, 0.0]);
        assert!((curved - 1.0).abs() < 1e-3, "curved wall: {curved}");
        assert!((flat - 1.0 - 0.3 / 2.0).abs() < 0.02, "flat wall: {flat}");
    }

    /// Plane stagnation-point flow onto the wall y = 0, $\mathbf u = (kx, -ky, 0)$,
    /// $p = -\rho k^2 (x^2 + y^2)/2$: along the wall the pressure gradient
    /// is all convective acceleration, so the drive left for the layer is
    /// zero (without the convective term it would be $k^2 x$ and push the
    /// layer past the probe's velocity).
    #[test]
    fn the_drive_leaves_out_the_convective_acceleration() {
        struct Stagnation {
            k: f64,
        }
        impl OuterFlow for Stagnation {
            fn velocity_m_s(&self, x: [f64; 3]) -> Option<[f64; 3]> {
                Some([self.k * x[0], -self.k * x[1], 0.0])
            }
            fn pressure_pa(&self, x: [f64; 3]) -> Option<f64> {
                Some(-RHO * self.k * self.k * (x[0] * x[0] + x[1] * x[1]) / 2.0)
            }
        }
        let flow = Stagnation { k: 20.0 };
        let (x0, d) = (0.01, 0.002);
        let mut probes = [[0.0; 3]];
        probe_points(&[[x0, 0.0, 0.0]], &[[0.0, 1.0, 0.0]], d, &mut probes);
        let (mut outer, mut drive) = ([[0.0; 3]], [[0.0; 3]]);
        let missing = sample_outer_flow(
            &flow,
            0.5e-3,
            RHO,
            [0.0; 3],
            &probes,
            &[[0.0, 1.0, 0.0]],
            &[[0.0; 3]],
            &mut outer,
            &mut drive,
        );
        assert_eq!(missing, 0);
        assert!((outer[0][0] - 20.0 * x0).abs() < 1e-12);
        let pressure_part = 20.0f64 * 20.0 * x0;
        assert!(
            drive[0][0].abs() < 1e-9 * pressure_part,
            "{:?} against {pressure_part}",
            drive[0]
        );
    }

    /// A wall that turns carries its layer: the profile stays in the
    /// current tangent plane, and bad times are refused.
    #[test]
    fn the_profile_follows_the_tangent_plane_and_times_must_increase() {
        let mut l = layer(0.001, 8);
        let mut out = [[0.0; 3]];
        let kap = [[0.0; 2]];
        let mut inputs = LayerInputs {
            normals: &[[0.0, 0.0, 1.0]],
            curvatures_1_m: &kap,
            wall_velocity_m_s: &[[0.0; 3]],
            outer_velocity_m_s: &[[0.1, 0.1, 0.0]],
            drive_m_s2: &[[0.0; 3]],
        };
        l.advance(0.0, &inputs, &mut out).unwrap();
        let turned = [[1.0, 0.0, 0.0]];
        inputs.normals = &turned;
        l.advance(1e-3, &inputs, &mut out).unwrap();
        for u in l.profile_m_s(0) {
            assert!(u[0].abs() < 1e-15, "{u:?}");
        }
        assert!(out[0][0].abs() < 1e-15 && out[0][1] > 0.0);
        let err = l.advance(1e-3, &inputs, &mut out).unwrap_err();
        assert!(err.to_string().contains("time"), "{err}");
    }
}

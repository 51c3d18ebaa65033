//! Wall shear stress, its time average (TAWSS) and the oscillatory shear
//! index (OSI) on a wall surface.
//!
//! The traction the fluid exerts on the wall, with $\mathbf n$ the unit
//! normal pointing from the wall into the fluid, is
//! $\mathbf t = (\boldsymbol\sigma' - p\,\mathbf I)\,\mathbf n$, $\boldsymbol\sigma'$
//! the deviatoric (viscous + eddy) stress. The wall shear stress is its
//! tangential part, $\boldsymbol\tau_w = \mathbf t - (\mathbf t\cdot\mathbf n)\,\mathbf n
//! = (\mathbf I - \mathbf n\mathbf n)\,\boldsymbol\sigma'\mathbf n$ (the pressure drops out).
//!
//! **Sampling next to an immersed boundary.** A diffuse interface smears
//! the velocity jump over the kernel's support (2 h for Peskin 4-point),
//! so the stress computed in the cells the kernel touches is not the wall
//! stress. The stress is therefore sampled (trilinearly) at two probes on
//! the normal, at $d_1$ and $d_2$ into the fluid, projected on the wall's
//! tangent plane, and extrapolated linearly to the wall:
//! $\boldsymbol\tau_w = \frac{d_2\,\boldsymbol\tau(d_1) - d_1\,\boldsymbol\tau(d_2)}{d_2 - d_1}$.
//! This is exact for a stress linear along the normal (Poiseuille flow),
//! with an error $O(d_1 d_2\,\partial_n^2\tau)$ otherwise. The default
//! ([`Probes::outside_kernel`]) is $d_1 = (w + \tfrac12)h$, $d_2 = d_1 + h$
//! for a kernel of half-width $w$ (2.5 h and 3.5 h for Peskin 4-point):
//! the nearest nodes the trilinear interpolation reads are then $1.5h$ or
//! more from the wall, where the kernel's weight is at most 0.073. In the
//! `ib-poiseuille` problem at $R = 8h$ the mean WSS error is -0.6 % with
//! these probes and -4.7 % with probes at $2h$ and $3h$ (markers on the
//! wall), -0.02 % with the markers retracted by the kernel's 0.46 h
//! ([`crate::ib::MarkerSet`]; the probe distances are from the wall).
//! A stress that varies across a boundary layer is read low: in the
//! `ib-womersley` problem the exact field through these probes is 13.1 %
//! low at a Stokes layer of 2.8 h and 0.65 % at 8.5 h, and the measured
//! TAWSS follows it within 0.62 %. WSS is within 3 % where the boundary
//! layer is about 6 h thick or more. Where it is thinner, as in a systole
//! (about 1 mm), [`WssModel::BoundaryLayer`] solves the layer between the
//! wall and the near probe instead ([`crate::wall_layer`]): in the same
//! problem at $\alpha = 8$ and 12 ($R = 8h$, Stokes layers of 1.4 h and
//! 0.94 h) the extrapolation reads the TAWSS 48 % and 75 % low, the layer
//! within 1.4 %.
//!
//! Time averages, over the sampled interval $T$:
//! $$\mathrm{TAWSS} = \frac1T\int_0^T|\boldsymbol\tau_w|\,dt,\qquad
//! \mathrm{OSI} = \frac12\left(1 - \frac{\left|\int_0^T\boldsymbol\tau_w\,dt\right|}{\int_0^T|\boldsymbol\tau_w|\,dt}\right),$$
//! integrated with the trapezoidal rule between samples.

use crate::error::{CouplingError, length, positive, sample_interval};
use crate::grid::Grid;
use crate::surface::{dot, norm};

/// Something that gives the deviatoric stress [Pa] (xx yy zz xy xz yz) and
/// the pressure [Pa] at a point, `None` where undefined.
pub trait StressSampler {
    fn stress_pa(&self, x_m: [f64; 3]) -> Option<([f64; 6], f64)>;
}

/// Trilinear sampling of grid fields: a 6-block deviatoric stress [Pa]
/// and a 1-block pressure [Pa].
#[derive(Debug, Clone, Copy)]
pub struct GridStress<'a> {
    pub grid: &'a Grid,
    pub stress_pa: &'a [f64],
    pub pressure_pa: &'a [f64],
}

impl StressSampler for GridStress<'_> {
    fn stress_pa(&self, x_m: [f64; 3]) -> Option<([f64; 6], f64)> {
        let mut s = [0.0; 6];
        let mut p = [0.0];
        (self.grid.trilinear(self.stress_pa, 6, x_m, &mut s)
            && self.grid.trilinear(self.pressure_pa, 1, x_m, &mut p))
        .then_some((s, p[0]))
    }
}

/// $\boldsymbol\sigma\mathbf n$ for a symmetric tensor in xx yy zz xy xz yz order.
#[inline]
pub fn tensor_times(s: [f64; 6], n: [f64; 3]) -> [f64; 3] {
    [
        s[0] * n[0] + s[3] * n[1] + s[4] * n[2],
        s[3] * n[0] + s[1] * n[1] + s[5] * n[2],
        s[4] * n[0] + s[5] * n[1] + s[2] * n[2],
    ]
}

/// Traction on the wall [Pa], $(\boldsymbol\sigma' - p\mathbf I)\mathbf n$, `n` into the fluid.
#[inline]
pub fn traction(stress_dev_pa: [f64; 6], pressure_pa: f64, n: [f64; 3]) -> [f64; 3] {
    let t = tensor_times(stress_dev_pa, n);
    [0, 1, 2].map(|a| t[a] - pressure_pa * n[a])
}

/// Tangential part $(\mathbf I - \mathbf n\mathbf n)\mathbf v$.
#[inline]
pub fn tangential(v: [f64; 3], n: [f64; 3]) -> [f64; 3] {
    let vn = dot(v, n);
    [0, 1, 2].map(|a| v[a] - vn * n[a])
}

/// How the wall shear stress is taken from the fluid next to the wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WssModel {
    /// The resolved stress at two probes outside the kernel, extrapolated
    /// linearly to the wall ([`wall_shear_stress`]): right where the
    /// boundary layer is about 6 lattice spacings thick or more.
    #[default]
    Extrapolated,
    /// A laminar boundary layer solved between the wall and the near probe
    /// ([`crate::wall_layer`]), driven by the fluid's velocity and pressure
    /// gradient there: right also for layers thinner than the probe
    /// distance.
    BoundaryLayer,
}

/// Where the two stress probes sit, as distances into the fluid [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probes {
    pub near_m: f64,
    pub far_m: f64,
}

impl Probes {
    /// The default for a kernel of half-width `w` (grid units) on spacing
    /// `h`: $d_1 = (w + 1/2) h$, $d_2 = (w + 3/2) h$.
    pub fn outside_kernel(dx_m: f64, kernel_half_width: f64) -> Self {
        Probes {
            near_m: (kernel_half_width + 0.5) * dx_m,
            far_m: (kernel_half_width + 1.5) * dx_m,
        }
    }

    pub fn validate(&self) -> Result<(), CouplingError> {
        positive("wss.probe_near_m", self.near_m)?;
        if !(self.far_m > self.near_m && self.far_m.is_finite()) {
            return Err(CouplingError::OutOfRange {
                name: "wss.probe_far_m",
                value: self.far_m,
                allowed: "> wss.probe_near_m",
            });
        }
        Ok(())
    }
}

/// Wall shear stress [Pa] at each vertex (`normals` unit, into the fluid),
/// by two-probe extrapolation. A vertex whose probes fall outside the
/// sampler's domain gets zero; the number of such vertices is returned.
pub fn wall_shear_stress<S: StressSampler>(
    sampler: &S,
    probes: Probes,
    vertices_m: &[[f64; 3]],
    normals: &[[f64; 3]],
    out_pa: &mut [[f64; 3]],
) -> Result<usize, CouplingError> {
    probes.validate()?;
    length("wss normals", normals.len(), vertices_m.len())?;
    length("wss output", out_pa.len(), vertices_m.len())?;
    let (d1, d2) = (probes.near_m, probes.far_m);
    let (w1, w2) = (d2 / (d2 - d1), -d1 / (d2 - d1));
    let mut missing = 0;
    for ((x, n), o) in vertices_m.iter().zip(normals).zip(out_pa.iter_mut()) {
        let p1 = [0, 1, 2].map(|a| x[a] + d1 * n[a]);
        let p2 = [0, 1, 2].map(|a| x[a] + d2 * n[a]);
        match (sampler.stress_pa(p1), sampler.stress_pa(p2)) {
            (Some((s1, _)), Some((s2, _))) => {
                let t1 = tangential(tensor_times(s1, *n), *n);
                let t2 = tangential(tensor_times(s2, *n), *n);
                *o = [0, 1, 2].map(|a| w1 * t1[a] + w2 * t2[a]);
            }
            _ => {
                *o = [0.0; 3];
                missing += 1;
            }
        }
    }
    Ok(missing)
}

/// Running time integrals of the wall shear stress at each vertex.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct ShearAccumulator {
    /// $\int |\boldsymbol\tau_w|\,dt$ [Pa s].
    pub integral_magnitude: Vec<f64>,
    /// $\int \boldsymbol\tau_w\,dt$ [Pa s].
    pub integral_vector: Vec<[f64; 3]>,
    previous: Vec<[f64; 3]>,
    previous_time_s: Option<f64>,
    start_time_s: f64,
}

impl ShearAccumulator {
    pub fn new(vertices: usize) -> Self {
        ShearAccumulator {
            integral_magnitude: vec![0.0; vertices],
            integral_vector: vec![[0.0; 3]; vertices],
            previous: vec![[0.0; 3]; vertices],
            previous_time_s: None,
            start_time_s: 0.0,
        }
    }

    /// Add the sample $\boldsymbol\tau_w(t)$; the first sample starts the
    /// interval, later ones add a trapezoid. Times must increase.
    pub fn sample(&mut self, t_s: f64, wss_pa: &[[f64; 3]]) -> Result<(), CouplingError> {
        length("wss sample", wss_pa.len(), self.previous.len())?;
        if let Some(t0) = self.previous_time_s {
            let dt = sample_interval("wss sample time step (s)", t0, t_s)?;
            for (k, &b) in wss_pa.iter().enumerate() {
                let a = self.previous[k];
                self.integral_magnitude[k] += 0.5 * dt * (norm(a) + norm(b));
                for c in 0..3 {
                    self.integral_vector[k][c] += 0.5 * dt * (a[c] + b[c]);
                }
            }
        } else {
            self.start_time_s = t_s;
        }
        self.previous.copy_from_slice(wss_pa);
        self.previous_time_s = Some(t_s);
        Ok(())
    }

    /// Length $T$ of the sampled interval [s].
    pub fn duration_s(&self) -> f64 {
        self.previous_time_s.map_or(0.0, |t| t - self.start_time_s)
    }

    /// TAWSS [Pa] per vertex (zero before two samples).
    pub fn tawss_pa(&self, out: &mut [f64]) {
        let t = self.duration_s();
        for (o, i) in out.iter_mut().zip(&self.integral_magnitude) {
            *o = if t > 0.0 { i / t } else { 0.0 };
        }
    }

    /// OSI per vertex, in [0, 1/2] (zero where the shear never acted).
    pub fn osi(&self, out: &mut [f64]) {
        for ((o, m), v) in out
            .iter_mut()
            .zip(&self.integral_magnitude)
            .zip(&self.integral_vector)
        {
            *o = if *m > 0.0 {
                (0.5 * (1.0 - norm(*v) / m)).max(0.0)
            } else {
                0.0
            };
        }
    }
}

/// Area fraction of the surface where `values` < `threshold`, with
/// per-vertex areas [m²] (see [`crate::surface::vertex_areas`]).
pub fn area_fraction_below(values: &[f64], areas_m2: &[f64], threshold: f64) -> f64 {
    let total: f64 = areas_m2.iter().sum();
    if total <= 0.0 {
        return 0.0;
    }
    let below: f64 = values
        .iter()
        .zip(areas_m2)
        .filter(|(v, _)| **v < threshold)
        .fold(0.0, |s, (_, a)| s + a);
    below / total
}

/// The area-weighted quantile `q` in [0, 1] of per-vertex `values`: the
/// smallest value whose vertices, with all smaller ones, hold at least
/// `q` of the area (the median TAWSS of the endocardium at 0.5). NaN for
/// an empty or zero-area surface.
pub fn area_weighted_quantile(values: &[f64], areas_m2: &[f64], q: f64) -> f64 {
    let total: f64 = areas_m2.iter().sum();
    if values.is_empty() || total.is_nan() || total <= 0.0 {
        return f64::NAN;
    }
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut held = 0.0;
    for &i in &order {
        held += areas_m2[i];
        if held >= q.clamp(0.0, 1.0) * total {
            return values[i];
        }
    }
    values[order[order.len() - 1]]
}

/// A closed-surface-free test geometry: the lateral wall of a cylinder of
/// radius `r` along z from `z0` to `z1`, `n_theta` x `n_z` quads split in
/// two, normals pointing inward (into the fluid of a pipe).
pub fn pipe_wall(
    centre_xy: [f64; 2],
    r: f64,
    z0: f64,
    z1: f64,
    n_theta: usize,
    n_z: usize,
) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    use std::f64::consts::PI;
    let mut v = Vec::with_capacity(n_theta * (n_z + 1));
    for k in 0..=n_z {
        let z = z0 + (z1 - z0) * k as f64 / n_z as f64;
        for j in 0..n_theta {
            let th = 2.0 * PI * j as f64 / n_theta as f64;
            v.push([centre_xy[0] + r * th.cos(), centre_xy[1] + r * th.sin(), z]);
        }
    }
    let id = |k: usize, j: usize| k * n_theta + j % n_theta;
    let mut t = Vec::with_capacity(2 * n_theta * n_z);
    for k in 0..n_z {
        for j in 0..n_theta {
            // inward normal: (theta, z) ordered clockwise seen from outside
            t.push([id(k, j), id(k + 1, j), id(k + 1, j + 1)]);
            t.push([id(k, j), id(k + 1, j + 1), id(k, j + 1)]);
        }
    }
    (v, t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{vertex_areas, vertex_normals};

    /// Poiseuille pipe of radius R along z, |dp/dz| = G, flow +z:
    /// sigma_xz = -G x / 2, sigma_yz = -G y / 2 about the axis, tau_w = G R / 2.
    fn poiseuille_fields(g: &Grid, centre: [f64; 2], big_g: f64) -> (Vec<f64>, Vec<f64>) {
        let n = g.nodes();
        let mut s = vec![0.0; 6 * n];
        let mut p = vec![0.0; n];
        for k in 0..g.dims[2] {
            for j in 0..g.dims[1] {
                for i in 0..g.dims[0] {
                    let x = g.position_m([i, j, k]);
                    let c = g.index([i, j, k]);
                    s[4 * n + c] = -big_g * (x[0] - centre[0]) / 2.0;
                    s[5 * n + c] = -big_g * (x[1] - centre[1]) / 2.0;
                    p[c] = 1000.0 - big_g * x[2];
                }
            }
        }
        (s, p)
    }

    #[test]
    fn poiseuille_wall_shear_is_recovered_at_every_vertex() {
        let h = 5e-4;
        let g = Grid::new([0.0; 3], h, [40, 40, 20], [false; 3]).unwrap();
        let centre = [0.0101, 0.0097];
        let r = 0.006;
        let big_g = 80.0; // Pa/m
        let (s, p) = poiseuille_fields(&g, centre, big_g);
        let sampler = GridStress {
            grid: &g,
            stress_pa: &s,
            pressure_pa: &p,
        };
        let (v, t) = pipe_wall(centre, r, 0.002, 0.007, 48, 10);
        let mut normals = vec![[0.0; 3]; v.len()];
        vertex_normals(&v, &t, &mut normals);
        // inward normals
        for (x, n) in v.iter().zip(&normals) {
            assert!(n[0] * (x[0] - centre[0]) + n[1] * (x[1] - centre[1]) < 0.0);
        }
        let mut wss = vec![[0.0; 3]; v.len()];
        let probes = Probes::outside_kernel(h, 2.0);
        let missing = wall_shear_stress(&sampler, probes, &v, &normals, &mut wss).unwrap();
        assert_eq!(missing, 0);
        let tau_w = big_g * r / 2.0;
        for (k, w) in wss.iter().enumerate() {
            // the area-weighted vertex normal of the diagonally split quads
            // is a few 1e-2 rad off radial (measured error 2.4e-4); the
            // extrapolation itself is exact for this linear stress
            assert!(
                (w[2] / tau_w - 1.0).abs() < 1e-3,
                "vertex {k}: {w:?} vs {tau_w}"
            );
            assert!(w[0].abs() + w[1].abs() < 1e-9 * tau_w);
        }
        // a single probe at 2h would read (R - 2h)/R of it: the extrapolation matters
        let one_probe = (r - 2.0 * h) / r;
        assert!(one_probe < 0.9);
        // traction includes the pressure along the normal
        let (s0, p0) = sampler.stress_pa([0.0101 + r, 0.0097, 0.005]).unwrap();
        let tr = traction(s0, p0, [-1.0, 0.0, 0.0]);
        assert!((tr[0] - p0).abs() < 1e-9 && (tr[2] - tau_w).abs() < 1e-9);
    }

    #[test]
    fn area_weighted_quartiles() {
        // values 1, 2, 3, 4 holding 10, 20, 30, 40 % of the area
        let v = [3.0, 1.0, 4.0, 2.0];
        let a = [0.3, 0.1, 0.4, 0.2];
        assert_eq!(area_weighted_quantile(&v, &a, 0.25), 2.0);
        assert_eq!(area_weighted_quantile(&v, &a, 0.5), 3.0);
        assert_eq!(area_weighted_quantile(&v, &a, 0.75), 4.0);
        assert_eq!(area_weighted_quantile(&v, &a, 0.0), 1.0);
        assert!(area_weighted_quantile(&[], &[], 0.5).is_nan());
    }

    #[test]
    fn tawss_and_osi_of_steady_and_reversing_shear() {
        use std::f64::consts::PI;
        let mut acc = ShearAccumulator::new(2);
        let steps = 2000;
        let period = 0.5;
        for k in 0..=steps {
            let t = period * k as f64 / steps as f64;
            let osc = (2.0 * PI * t / period).sin();
            acc.sample(t, &[[0.0, 0.0, 1.5], [0.0, 0.3 * osc, 0.0]])
                .unwrap();
        }
        let mut tawss = [0.0; 2];
        let mut osi = [0.0; 2];
        acc.tawss_pa(&mut tawss);
        acc.osi(&mut osi);
        assert!((acc.duration_s() - period).abs() < 1e-12);
        assert!((tawss[0] - 1.5).abs() < 1e-12);
        assert!(osi[0].abs() < 1e-12);
        assert!((tawss[1] - 0.3 * 2.0 / PI).abs() < 1e-5, "{}", tawss[1]);
        assert!((osi[1] - 0.5).abs() < 1e-6);
        assert!(acc.sample(0.1, &[[0.0; 3]; 2]).is_err());
        assert_eq!(area_fraction_below(&tawss, &[1.0, 3.0], 0.4), 0.75);
    }

    #[test]
    fn pipe_wall_area_matches_the_cylinder() {
        let (v, t) = pipe_wall([0.0, 0.0], 0.01, 0.0, 0.05, 256, 20);
        let mut a = vec![0.0; v.len()];
        vertex_areas(&v, &t, &mut a);
        let exact = 2.0 * std::f64::consts::PI * 0.01 * 0.05;
        assert!((a.iter().sum::<f64>() / exact - 1.0).abs() < 1e-3);
    }
}

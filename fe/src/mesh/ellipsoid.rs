//! Idealized left ventricle: a truncated prolate-ellipsoidal shell.
//!
//! A point is placed by the transmural coordinate $t\in[0,1]$ (0 endocardium,
//! 1 epicardium), the longitudinal coordinate $s\in[0,1]$ (0 apex, 1 base) and
//! the circumferential angle $v$:
//!
//! $$ r_s(t) = r_s^{endo} + t\,(r_s^{epi}-r_s^{endo}),\quad r_l(t) = r_l^{endo} + t\,(r_l^{epi}-r_l^{endo}), $$
//! $$ u(t,s) = \pi + s\,(u_b(t) - \pi),\quad u_b(t) = \arccos(z_b / r_l(t)), $$
//! $$ \mathbf x = (r_s \sin u \cos v,\; r_s \sin u \sin v,\; r_l \cos u), $$
//!
//! the parametrization of Land et al. 2015 (base plane $z = z_b$, apex on the
//! negative z axis). The apex is a pole: the first ring of elements has two
//! coincident nodes per layer (collapsed hexahedra, J > 0 at all Gauss points).
//!
//! Local frame at each Gauss point: circumferential $\mathbf e_c \propto \partial\mathbf x/\partial v$,
//! longitudinal $\mathbf e_l \propto \partial\mathbf x/\partial s$ (apex to base) made orthogonal to
//! $\mathbf e_c$, transmural $\mathbf e_t = \mathbf e_c\times\mathbf e_l$ (outward). The fibre is
//! $\mathbf f = \cos\alpha\,\mathbf e_c + \sin\alpha\,\mathbf e_l$ with the helix angle linear
//! through the wall, $\alpha = \alpha_{endo} + t(\alpha_{epi}-\alpha_{endo})$; the frame columns are
//! $(\mathbf f,\ \mathbf e_t\times\mathbf f,\ \mathbf e_t)$.
//!
//! Sets: node sets `base`, `endo`, `epi`, `apex_endo`, `apex_epi`, `all`;
//! surface sets `endo` (normal into the cavity), `epi`, `base`; element set
//! `all` and `layer_<k>` per transmural layer.

use std::collections::BTreeMap;

use super::{Frame, Mesh, check_divisions, cross, frames_from_params, normalize};
use crate::element::hex8::FACES;
use crate::error::{FeError, check_finite, check_positive, check_range};

/// LV mesh parameters (metres, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipsoidSpec {
    pub endo_short_radius_m: f64,
    pub endo_long_radius_m: f64,
    pub epi_short_radius_m: f64,
    pub epi_long_radius_m: f64,
    /// Height of the base plane [m]; must lie in (-endo_long, endo_long).
    pub base_z_m: f64,
    pub circumferential_divisions: usize,
    pub longitudinal_divisions: usize,
    pub transmural_divisions: usize,
    pub helix_endo_rad: f64,
    pub helix_epi_rad: f64,
}

impl EllipsoidSpec {
    /// Land et al. 2015 geometry (P2/P3), helix +90 deg endo to -90 deg epi.
    pub fn land2015(circ: usize, long: usize, trans: usize) -> Self {
        Self {
            endo_short_radius_m: 7e-3,
            endo_long_radius_m: 17e-3,
            epi_short_radius_m: 10e-3,
            epi_long_radius_m: 20e-3,
            base_z_m: 5e-3,
            circumferential_divisions: circ,
            longitudinal_divisions: long,
            transmural_divisions: trans,
            helix_endo_rad: std::f64::consts::FRAC_PI_2,
            helix_epi_rad: -std::f64::consts::FRAC_PI_2,
        }
    }

    /// Position and frame parameters at (t, s, v).
    fn position(&self, t: f64, s: f64, v: f64) -> [f64; 3] {
        let rs =
            self.endo_short_radius_m + t * (self.epi_short_radius_m - self.endo_short_radius_m);
        let rl = self.endo_long_radius_m + t * (self.epi_long_radius_m - self.endo_long_radius_m);
        let ub = (self.base_z_m / rl).acos();
        let u = std::f64::consts::PI + s * (ub - std::f64::consts::PI);
        [rs * u.sin() * v.cos(), rs * u.sin() * v.sin(), rl * u.cos()]
    }

    fn frame(&self, p: [f64; 3]) -> Frame {
        let [t, s, v] = p;
        let h = 1e-6;
        let d = |a: [f64; 3], b: [f64; 3]| {
            [
                (a[0] - b[0]) / (2.0 * h),
                (a[1] - b[1]) / (2.0 * h),
                (a[2] - b[2]) / (2.0 * h),
            ]
        };
        let ec = normalize(d(self.position(t, s, v + h), self.position(t, s, v - h)));
        let dl = d(
            self.position(t, (s + h).min(1.0), v),
            self.position(t, (s - h).max(0.0), v),
        );
        let el0 = normalize(dl);
        let et = normalize(cross(ec, el0));
        let el = cross(et, ec);
        let alpha = self.helix_endo_rad + t * (self.helix_epi_rad - self.helix_endo_rad);
        let f: [f64; 3] = std::array::from_fn(|i| alpha.cos() * ec[i] + alpha.sin() * el[i]);
        let sh = cross(et, f);
        [f, sh, et]
    }

    pub fn build(&self) -> Result<Mesh, FeError> {
        check_positive("endo_short_radius_m", self.endo_short_radius_m)?;
        check_positive("endo_long_radius_m", self.endo_long_radius_m)?;
        check_range(
            "epi_short_radius_m",
            self.epi_short_radius_m,
            self.endo_short_radius_m,
            f64::INFINITY,
            false,
            false,
            "> endo_short_radius_m",
        )?;
        check_range(
            "epi_long_radius_m",
            self.epi_long_radius_m,
            self.endo_long_radius_m,
            f64::INFINITY,
            false,
            false,
            "> endo_long_radius_m",
        )?;
        check_range(
            "base_z_m",
            self.base_z_m,
            -self.endo_long_radius_m,
            self.endo_long_radius_m,
            false,
            false,
            "in (-endo_long_radius_m, endo_long_radius_m)",
        )?;
        check_finite("helix_endo_rad", self.helix_endo_rad)?;
        check_finite("helix_epi_rad", self.helix_epi_rad)?;
        check_divisions(
            "circumferential_divisions",
            self.circumferential_divisions,
            3,
        )?;
        check_divisions("longitudinal_divisions", self.longitudinal_divisions, 1)?;
        check_divisions("transmural_divisions", self.transmural_divisions, 1)?;
        let (nc, nl, nt) = (
            self.circumferential_divisions,
            self.longitudinal_divisions,
            self.transmural_divisions,
        );
        let per_layer = 1 + nl * nc;
        // node (i, j, k): j = 0 is the apex (one node per layer)
        let id = |i: usize, j: usize, k: usize| {
            k * per_layer
                + if j == 0 {
                    0
                } else {
                    1 + (j - 1) * nc + (i % nc)
                }
        };
        let dv = 2.0 * std::f64::consts::PI / nc as f64;
        let mut nodes = Vec::with_capacity(per_layer * (nt + 1));
        let mut ns: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for k in 0..=nt {
            let t = k as f64 / nt as f64;
            for j in 0..=nl {
                let s = j as f64 / nl as f64;
                let count = if j == 0 { 1 } else { nc };
                for i in 0..count {
                    let n = nodes.len();
                    debug_assert_eq!(n, id(i, j, k));
                    nodes.push(self.position(t, s, i as f64 * dv));
                    if j == nl {
                        ns.entry("base".into()).or_default().push(n);
                    }
                    if k == 0 {
                        ns.entry("endo".into()).or_default().push(n);
                    }
                    if k == nt {
                        ns.entry("epi".into()).or_default().push(n);
                    }
                    if j == 0 && k == 0 {
                        ns.entry("apex_endo".into()).or_default().push(n);
                    }
                    if j == 0 && k == nt {
                        ns.entry("apex_epi".into()).or_default().push(n);
                    }
                }
            }
        }
        ns.insert("all".into(), (0..nodes.len()).collect());
        let mut elements = Vec::with_capacity(nc * nl * nt);
        let mut frames = Vec::with_capacity(nc * nl * nt);
        let mut ss: BTreeMap<String, Vec<[usize; 4]>> = BTreeMap::new();
        let mut es: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for k in 0..nt {
            for j in 0..nl {
                for i in 0..nc {
                    let corners = [
                        (i, j, k),
                        (i + 1, j, k),
                        (i + 1, j + 1, k),
                        (i, j + 1, k),
                        (i, j, k + 1),
                        (i + 1, j, k + 1),
                        (i + 1, j + 1, k + 1),
                        (i, j + 1, k + 1),
                    ];
                    let el: [usize; 8] = std::array::from_fn(|a| {
                        let (ii, jj, kk) = corners[a];
                        id(ii, jj, kk)
                    });
                    let params: [[f64; 3]; 8] = std::array::from_fn(|a| {
                        let (ii, jj, kk) = corners[a];
                        [kk as f64 / nt as f64, jj as f64 / nl as f64, ii as f64 * dv]
                    });
                    frames.push(frames_from_params(&params, |p| self.frame(p)));
                    let e = elements.len();
                    if k == 0 {
                        let f = FACES[4];
                        ss.entry("endo".into())
                            .or_default()
                            .push([el[f[0]], el[f[1]], el[f[2]], el[f[3]]]);
                    }
                    if k + 1 == nt {
                        let f = FACES[5];
                        ss.entry("epi".into())
                            .or_default()
                            .push([el[f[0]], el[f[1]], el[f[2]], el[f[3]]]);
                    }
                    if j + 1 == nl {
                        let f = FACES[3];
                        ss.entry("base".into())
                            .or_default()
                            .push([el[f[0]], el[f[1]], el[f[2]], el[f[3]]]);
                    }
                    es.entry(format!("layer_{k}")).or_default().push(e);
                    elements.push(el);
                }
            }
        }
        es.insert("all".into(), (0..elements.len()).collect());
        Mesh::from_parts(nodes, elements, Some(frames), ns, ss, es)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn land_geometry_volume_and_frames() {
        let spec = EllipsoidSpec::land2015(24, 16, 3);
        let m = spec.build().unwrap();
        // analytic wall volume of the truncated ellipsoids: V(rs, rl) of the
        // cap below z_b = pi rs^2 (zb + rl - (zb^3 + rl^3)/(3 rl^2))
        let cap = |rs: f64, rl: f64, zb: f64| {
            std::f64::consts::PI * rs * rs * (zb + rl - (zb.powi(3) + rl.powi(3)) / (3.0 * rl * rl))
        };
        let exact = cap(10e-3, 20e-3, 5e-3) - cap(7e-3, 17e-3, 5e-3);
        let rel = (m.volume() - exact).abs() / exact;
        assert!(rel < 0.02, "wall volume error {rel}");
        let cav = m.cavity_volume("endo", &m.nodes, 5e-3).unwrap();
        let rel_c = (cav - cap(7e-3, 17e-3, 5e-3)).abs() / cap(7e-3, 17e-3, 5e-3);
        assert!(rel_c < 0.02, "cavity volume error {rel_c}");
        // apex nodes on the axis at -rl
        let a = m.node_sets["apex_endo"][0];
        assert!((m.nodes[a][2] + 17e-3).abs() < 1e-15);
        // frames orthonormal, fibre longitudinal at endo (alpha = 90 deg)
        for fr in &m.frames {
            for q in fr {
                for c in 0..3 {
                    let n: f64 = q[c].iter().map(|v| v * v).sum();
                    assert!((n - 1.0).abs() < 1e-9);
                }
                let d: f64 = (0..3).map(|i| q[0][i] * q[2][i]).sum();
                assert!(d.abs() < 1e-9);
            }
        }
        assert_eq!(m.surface_sets["endo"].len(), 24 * 16);
    }
}

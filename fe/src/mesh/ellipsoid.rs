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
//! negative z axis). The apex is closed by [`ApexCap`]: a pole, where the
//! first ring of elements has two coincident nodes per layer (collapsed
//! hexahedra, J > 0 at all Gauss points), or a square core of hexahedra
//! with no collapsed element.
//!
//! Numbering (both caps): per transmural layer $k$ the cap's nodes, then the
//! rings $j = 1..n_l$ of $n_c$ nodes ([`EllipsoidSpec::ring_node`]); element
//! $(i, j, k)$ of the rings at index $(k n_l + j) n_c + i$, where $j = 0$ is the
//! ring next to the cap; the square core's elements follow all of those.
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
    /// How the mesh closes the apex.
    pub apex: ApexCap,
}

/// The elements that close the apex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ApexCap {
    /// The first ring of elements meets at one node per layer on the axis
    /// (collapsed hexahedra, two coincident corners per layer).
    #[default]
    Pole,
    /// A square core of $(n_c/4)^2$ hexahedra per layer around the axis,
    /// joined to the first node ring by a ring of $n_c$ quadrilateral-based
    /// hexahedra: no collapsed element. Needs $n_c$ a multiple of 8 and at
    /// least two longitudinal divisions.
    Square,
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
            apex: ApexCap::Pole,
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

    /// Nodes per transmural layer: the apex cap's, then `nl` rings of `nc`.
    pub fn nodes_per_layer(&self) -> usize {
        self.cap_nodes() + self.longitudinal_divisions * self.circumferential_divisions
    }

    /// Node id of ring node `i` (circumferential, wrapped), ring `j >= 1`
    /// (longitudinal, `j = nl` the base), layer `k` (0 the endocardium).
    pub fn ring_node(&self, i: usize, j: usize, k: usize) -> usize {
        debug_assert!(j >= 1 && j <= self.longitudinal_divisions);
        let nc = self.circumferential_divisions;
        k * self.nodes_per_layer() + self.cap_nodes() + (j - 1) * nc + (i % nc)
    }

    /// Nodes of the apex cap in one layer: 1 (the pole) or $(m+1)^2$ (the
    /// square core, $m = n_c/4$).
    fn cap_nodes(&self) -> usize {
        match self.apex {
            ApexCap::Pole => 1,
            ApexCap::Square => (self.circumferential_divisions / 4 + 1).pow(2),
        }
    }

    /// The generator parameters `(k, s, v)` (transmural layer index,
    /// longitudinal coordinate, angle) of every node, in node order.
    pub fn node_parameters(&self) -> Vec<(usize, f64, f64)> {
        let (nc, nl, nt) = (
            self.circumferential_divisions,
            self.longitudinal_divisions,
            self.transmural_divisions,
        );
        let dv = 2.0 * std::f64::consts::PI / nc as f64;
        let s1 = 1.0 / nl as f64;
        let cap: Vec<(f64, f64)> = match self.apex {
            ApexCap::Pole => vec![(0.0, 0.0)],
            ApexCap::Square => square_core(nc)
                .iter()
                .map(|&[x, y]| {
                    let r = x.hypot(y);
                    let v = if r == 0.0 { 0.0 } else { y.atan2(x) };
                    (r * s1, v.rem_euclid(2.0 * std::f64::consts::PI))
                })
                .collect(),
        };
        let mut out = Vec::with_capacity(self.nodes_per_layer() * (nt + 1));
        for k in 0..=nt {
            out.extend(cap.iter().map(|&(s, v)| (k, s, v)));
            for j in 1..=nl {
                out.extend((0..nc).map(|i| (k, j as f64 / nl as f64, i as f64 * dv)));
            }
        }
        out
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
        if self.apex == ApexCap::Square && (nc % 8 != 0 || nl < 2) {
            return Err(FeError::InvalidParameter {
                name: "mesh.apex = \"square\" (circumferential divisions)",
                value: if nc % 8 != 0 { nc as f64 } else { nl as f64 },
                allowed: "circumferential divisions a multiple of 8 and at least 2 longitudinal ones",
            });
        }
        let params = self.node_parameters();
        let nodes: Vec<[f64; 3]> = params
            .iter()
            .map(|&(k, s, v)| self.position(k as f64 / nt as f64, s, v))
            .collect();
        let per_layer = self.nodes_per_layer();
        let cap = self.cap_nodes();
        let apex_node = |k: usize| match self.apex {
            ApexCap::Pole => k * per_layer,
            ApexCap::Square => {
                let m = nc / 4;
                k * per_layer + m / 2 * (m + 2)
            }
        };
        let mut ns: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        let layer_nodes = |k: usize| k * per_layer..(k + 1) * per_layer;
        ns.insert("endo".into(), layer_nodes(0).collect());
        ns.insert("epi".into(), layer_nodes(nt).collect());
        ns.insert(
            "base".into(),
            (0..=nt)
                .flat_map(|k| (0..nc).map(move |i| (i, k)))
                .map(|(i, k)| self.ring_node(i, nl, k))
                .collect(),
        );
        ns.insert("apex_endo".into(), vec![apex_node(0)]);
        ns.insert("apex_epi".into(), vec![apex_node(nt)]);
        ns.insert("all".into(), (0..nodes.len()).collect());

        // the node of the logical point (i, j) of a layer's surface: j = 0 is
        // the cap's boundary (the pole, or the square core's perimeter)
        let core = square_perimeter(nc);
        let surface_node = |i: usize, j: usize, k: usize| -> usize {
            if j >= 1 {
                return self.ring_node(i, j, k);
            }
            match self.apex {
                ApexCap::Pole => k * per_layer,
                ApexCap::Square => k * per_layer + core[i % nc],
            }
        };
        let dv = 2.0 * std::f64::consts::PI / nc as f64;
        let mut elements = Vec::with_capacity(nc * nl * nt);
        let mut frames = Vec::with_capacity(nc * nl * nt);
        let mut ss: BTreeMap<String, Vec<[usize; 4]>> = BTreeMap::new();
        let mut es: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        let mut push = |el: [usize; 8],
                        k: usize,
                        base: bool,
                        frame: [super::Frame; crate::element::hex8::NQP],
                        elements: &mut Vec<[usize; 8]>,
                        frames: &mut Vec<_>| {
            let e = elements.len();
            let facet = |f: [usize; 4]| [el[f[0]], el[f[1]], el[f[2]], el[f[3]]];
            if k == 0 {
                ss.entry("endo".into()).or_default().push(facet(FACES[4]));
            }
            if k + 1 == nt {
                ss.entry("epi".into()).or_default().push(facet(FACES[5]));
            }
            if base {
                ss.entry("base".into()).or_default().push(facet(FACES[3]));
            }
            es.entry(format!("layer_{k}")).or_default().push(e);
            elements.push(el);
            frames.push(frame);
        };
        // the ring elements (j = 0: the pole's wedges, or the ring between the
        // square core and the first node ring), element (i, j, k) at index
        // (k nl + j) nc + i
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
                        surface_node(ii, jj, kk)
                    });
                    let par: [[f64; 3]; 8] = std::array::from_fn(|a| {
                        let (ii, jj, kk) = corners[a];
                        let s = if jj == 0 {
                            params[el[a]].1
                        } else {
                            jj as f64 / nl as f64
                        };
                        [kk as f64 / nt as f64, s, ii as f64 * dv]
                    });
                    let frame = frames_from_params(&par, |p| self.frame(p));
                    push(el, k, j + 1 == nl, frame, &mut elements, &mut frames);
                }
            }
        }
        // the square core, after all ring elements: cell (a, b) with corner
        // order (a, b), (a, b+1), (a+1, b+1), (a+1, b), so that its first two
        // logical axes turn as the rings' (i along +v, j outward)
        if self.apex == ApexCap::Square {
            let m = nc / 4;
            let xy = square_core(nc);
            let s1 = 1.0 / nl as f64;
            let node = |a: usize, b: usize| a + (m + 1) * b;
            for k in 0..nt {
                for b in 0..m {
                    for a in 0..m {
                        let quad = [
                            node(a, b),
                            node(a, b + 1),
                            node(a + 1, b + 1),
                            node(a + 1, b),
                        ];
                        let el: [usize; 8] =
                            std::array::from_fn(|c| (k + c / 4) * per_layer + quad[c % 4]);
                        // frames from the smooth core coordinates (x, y), not
                        // from (s, v), which is singular at the pole
                        let par: [[f64; 3]; 8] = std::array::from_fn(|c| {
                            let [x, y] = xy[quad[c % 4]];
                            [(k + c / 4) as f64 / nt as f64, x, y]
                        });
                        let frame = frames_from_params(&par, |[t, x, y]| {
                            let v = y.atan2(x);
                            self.frame([t, x.hypot(y) * s1, v])
                        });
                        push(el, k, false, frame, &mut elements, &mut frames);
                    }
                }
            }
        }
        debug_assert_eq!(cap, self.cap_nodes());
        es.insert("all".into(), (0..elements.len()).collect());
        Mesh::from_parts(nodes, elements, Some(frames), ns, ss, es)
    }
}

/// Radius of the square core's corners in units of the first node ring's
/// (the core's perimeter lies between 0.42 and 0.5 of it).
const CORE_RADIUS: f64 = 0.5;

/// The square core's perimeter: for ring index `p` (angle $p\,\Delta v$), the
/// core node `a + (m + 1) b` it faces, walking the core's boundary
/// counter-clockwise from its corner (0, 0) at $v = 0$.
fn square_perimeter(nc: usize) -> Vec<usize> {
    let m = nc / 4;
    let node = |a: usize, b: usize| a + (m + 1) * b;
    (0..nc)
        .map(|p| match p / m {
            0 => node(p, 0),
            1 => node(m, p - m),
            2 => node(m - (p - 2 * m), m),
            _ => node(0, m - (p - 3 * m)),
        })
        .collect()
}

/// Positions of the square core's $(m+1)^2$ nodes in the cap's polar plane
/// $(x, y) = \sigma(\cos v, \sin v)$, $\sigma = s/s_1$ ($s_1$ the first node
/// ring's $s$). The perimeter node facing ring node `p` sits at the ring's
/// angle $v_p = p\,\Delta v$ on the curve $\sigma = \sigma_c\,(|\cos v| + |\sin v|)^{-1/2}$
/// (between the square with corners on the axes and a circle), so that the
/// elements between core and ring are quadrilaterals with radial sides;
/// the interior nodes are the transfinite (Coons) interpolation of the four
/// sides. The centre node is the pole, exactly.
fn square_core(nc: usize) -> Vec<[f64; 2]> {
    let m = nc / 4;
    let dv = 2.0 * std::f64::consts::PI / nc as f64;
    let boundary = |p: usize| {
        let v = p as f64 * dv;
        let r = CORE_RADIUS / (v.cos().abs() + v.sin().abs()).sqrt();
        [r * v.cos(), r * v.sin()]
    };
    let perimeter = square_perimeter(nc);
    let mut xy = vec![[0.0; 2]; (m + 1) * (m + 1)];
    for (p, &n) in perimeter.iter().enumerate() {
        xy[n] = boundary(p);
    }
    let at = |xy: &Vec<[f64; 2]>, a: usize, b: usize| xy[a + (m + 1) * b];
    let edges = xy.clone();
    for b in 1..m {
        for a in 1..m {
            let (u, w) = (a as f64 / m as f64, b as f64 / m as f64);
            let mut p = [0.0; 2];
            for d in 0..2 {
                p[d] = (1.0 - u) * at(&edges, 0, b)[d]
                    + u * at(&edges, m, b)[d]
                    + (1.0 - w) * at(&edges, a, 0)[d]
                    + w * at(&edges, a, m)[d]
                    - (1.0 - u) * (1.0 - w) * at(&edges, 0, 0)[d]
                    - u * (1.0 - w) * at(&edges, m, 0)[d]
                    - (1.0 - u) * w * at(&edges, 0, m)[d]
                    - u * w * at(&edges, m, m)[d];
            }
            xy[a + (m + 1) * b] = p;
        }
    }
    xy[m / 2 * (m + 2)] = [0.0, 0.0];
    xy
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

    /// The square cap: no collapsed element, the same volumes as the pole
    /// cap to its accuracy, a closed endocardium, and the apex on the axis.
    #[test]
    fn square_apex_cap_is_a_valid_closed_mesh() {
        let cap = |rs: f64, rl: f64, zb: f64| {
            std::f64::consts::PI * rs * rs * (zb + rl - (zb.powi(3) + rl.powi(3)) / (3.0 * rl * rl))
        };
        let exact_wall = cap(10e-3, 20e-3, 5e-3) - cap(7e-3, 17e-3, 5e-3);
        let exact_cavity = cap(7e-3, 17e-3, 5e-3);
        for (nc, nl, nt) in [(8, 2, 1), (24, 16, 3), (32, 14, 4)] {
            let pole = EllipsoidSpec::land2015(nc, nl, nt);
            let spec = EllipsoidSpec {
                apex: ApexCap::Square,
                ..pole
            };
            // Mesh::check (in build) has passed: J > 0 at every Gauss point
            let m = spec.build().unwrap();
            let p = pole.build().unwrap();
            let core = (nc / 4) * (nc / 4);
            assert_eq!(m.elements.len(), (nc * nl + core) * nt);
            assert_eq!(m.nodes.len(), spec.nodes_per_layer() * (nt + 1));
            for el in &m.elements {
                let mut ids = el.to_vec();
                ids.sort_unstable();
                ids.dedup();
                assert_eq!(ids.len(), 8, "collapsed element {el:?}");
            }
            // every node belongs to an element
            let mut used = vec![false; m.nodes.len()];
            m.elements.iter().flatten().for_each(|&n| used[n] = true);
            assert!(used.iter().all(|&u| u));
            let wall = (m.volume() - exact_wall).abs() / exact_wall;
            let wall_pole = (p.volume() - exact_wall).abs() / exact_wall;
            let cav = m.cavity_volume("endo", &m.nodes, 5e-3).unwrap();
            let cav_pole = p.cavity_volume("endo", &p.nodes, 5e-3).unwrap();
            let (e_sq, e_pole) = (
                (cav - exact_cavity).abs() / exact_cavity,
                (cav_pole - exact_cavity).abs() / exact_cavity,
            );
            // the cap's nodes lie on the same surfaces, so the polyhedral
            // volumes differ only by the facets' chords near the apex
            assert!(
                wall < 1.2 * wall_pole + 1e-3,
                "{nc}: wall {wall} vs {wall_pole}"
            );
            assert!(
                e_sq < 1.2 * e_pole + 1e-3,
                "{nc}: cavity {e_sq} vs {e_pole}"
            );
            // the endocardium is closed but for the basal rim: each edge of its
            // facets is shared by two facets, the rim's by one
            let mut edges = std::collections::BTreeMap::new();
            for f in &m.surface_sets["endo"] {
                for a in 0..4 {
                    let (u, v) = (f[a], f[(a + 1) % 4]);
                    *edges.entry((u.min(v), u.max(v))).or_insert(0) += 1;
                }
            }
            let rim = edges.values().filter(|&&c| c == 1).count();
            assert_eq!(rim, nc);
            assert!(edges.values().all(|&c| c == 1 || c == 2));
            for (set, z) in [("apex_endo", -17e-3), ("apex_epi", -20e-3)] {
                let x = m.nodes[m.node_sets[set][0]];
                assert!(
                    x[0].hypot(x[1]) < 1e-15 && (x[2] - z).abs() < 1e-15,
                    "{set}: {x:?}"
                );
            }
            // ring nodes keep their places
            for k in [0, nt] {
                assert_eq!(
                    m.nodes[spec.ring_node(3, 2, k)],
                    p.nodes[pole.ring_node(3, 2, k)]
                );
            }
        }
        assert!(
            EllipsoidSpec {
                apex: ApexCap::Square,
                ..EllipsoidSpec::land2015(12, 4, 1)
            }
            .build()
            .is_err()
        );
    }
}

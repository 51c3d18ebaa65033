//! Thick-walled cylindrical tube along z, open or closed by end caps.
//!
//! Open tube: node sets `inner`, `outer`, `bottom` (z = 0), `top` (z = L),
//! `seam` (angle 0), `all`; surface sets `inner` (normal towards the axis),
//! `outer`, `bottom`, `top` (the annular ends). Frame columns:
//! circumferential, axial, radial.
//!
//! Capped tube (a closed vessel): flat discs of thickness $t_c$ close both
//! ends, outside the cavity $r < R_i$, $0 < z < L$. The wall is one block of
//! (circumferential, meridional, transmural) cells whose meridional lines
//! follow the cavity boundary: the bottom disc from the axis out to $R_i$,
//! the cylinder from $z = 0$ to $L$, the top disc back to the axis. Each
//! transmural line is straight: vertical through a disc, radial through the
//! cylinder, and diagonal at the two rims, from $(R_i, 0)$ to $(R_o, -t_c)$ and
//! from $(R_i, L)$ to $(R_o, L + t_c)$. On the axis the circumferential
//! nodes collapse onto one per layer (collapsed hexahedra, J > 0 at all
//! Gauss points, as at the LV apex). Node sets `inner` (cavity surface),
//! `outer`, `cap_bottom`, `cap_top` (nodes of the discs, rims included),
//! `wall` (the cylinder, rims included), `axis_bottom`, `axis_top` (on the
//! axis), `seam` (angle 0), `all`; surface sets `inner` (normal into the
//! cavity: the pressurised surface), `outer`; element sets `all`, `wall`,
//! `cap_bottom`, `cap_top`. Frame columns: circumferential, meridional,
//! transmural (outward).
//!
//! Volume: $\pi(R_o^2 - R_i^2)L + 2\pi R_o^2 t_c$ (see [`TubeSpec::volume`]).

use std::collections::BTreeMap;

use super::block::{Block, add_to_sets, element_sets_by_index};
use super::{Frame, Mesh, check_divisions, frames_from_params};
use crate::error::{FeError, check_positive, check_range};

/// End caps of a tube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeCaps {
    /// Disc thickness $t_c$ [m].
    pub thickness_m: f64,
    /// Cells from the axis to the inner radius, per disc.
    pub radial_divisions: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeSpec {
    pub inner_radius_m: f64,
    pub outer_radius_m: f64,
    /// Cavity length L [m] (the open tube's length).
    pub length_m: f64,
    pub circumferential_divisions: usize,
    pub axial_divisions: usize,
    /// Cells through the wall (and through each cap).
    pub radial_divisions: usize,
    /// `None`: an open tube.
    pub caps: Option<TubeCaps>,
}

impl TubeSpec {
    /// Exact volume of the solid [m^3].
    pub fn volume(&self) -> f64 {
        let (ri, ro) = (self.inner_radius_m, self.outer_radius_m);
        let pi = std::f64::consts::PI;
        pi * (ro * ro - ri * ri) * self.length_m
            + self
                .caps
                .map_or(0.0, |c| 2.0 * pi * ro * ro * c.thickness_m)
    }

    pub fn build(&self) -> Result<Mesh, FeError> {
        check_positive("inner_radius_m", self.inner_radius_m)?;
        check_range(
            "outer_radius_m",
            self.outer_radius_m,
            self.inner_radius_m,
            f64::INFINITY,
            false,
            false,
            "> inner_radius_m",
        )?;
        check_positive("length_m", self.length_m)?;
        check_divisions(
            "circumferential_divisions",
            self.circumferential_divisions,
            3,
        )?;
        check_divisions("axial_divisions", self.axial_divisions, 1)?;
        check_divisions("radial_divisions", self.radial_divisions, 1)?;
        if let Some(c) = self.caps {
            check_positive("caps.thickness_m", c.thickness_m)?;
            check_divisions("caps.radial_divisions", c.radial_divisions, 1)?;
        }
        let (nc, na, nr) = (
            self.circumferential_divisions,
            self.axial_divisions,
            self.radial_divisions,
        );
        let ncap = self.caps.map_or(0, |c| c.radial_divisions);
        let tc = self.caps.map_or(0.0, |c| c.thickness_m);
        // meridional grid lines: j in [0, nm]; the wall is j in [ncap, ncap + na]
        let nm = na + 2 * ncap;
        let (ri, ro, l) = (self.inner_radius_m, self.outer_radius_m, self.length_m);
        // (r, z) of the cavity-side and outer ends of transmural line j
        let line = |j: usize| -> ([f64; 2], [f64; 2]) {
            if j < ncap {
                let r = ri * j as f64 / ncap as f64;
                ([r, 0.0], [r, -tc])
            } else if j > ncap + na {
                let r = ri * (nm - j) as f64 / ncap as f64;
                ([r, l], [r, l + tc])
            } else {
                let z = l * (j - ncap) as f64 / na as f64;
                let zo = match (self.caps.is_some(), j) {
                    (true, j) if j == ncap => -tc,
                    (true, j) if j == ncap + na => l + tc,
                    _ => z,
                };
                ([ri, z], [ro, zo])
            }
        };
        let capped = self.caps.is_some();
        let pole = |j: usize| capped && (j == 0 || j == nm);
        // node numbering: poles hold one node per layer
        let mut ids = vec![usize::MAX; nc * (nm + 1) * (nr + 1)];
        let slot = |i: usize, j: usize, k: usize| (i % nc) + nc * (j + (nm + 1) * k);
        let dv = 2.0 * std::f64::consts::PI / nc as f64;
        let mut nodes = Vec::new();
        let mut ns: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for k in 0..=nr {
            for j in 0..=nm {
                let (pi, po) = line(j);
                let t = k as f64 / nr as f64;
                let (r, z) = (pi[0] + t * (po[0] - pi[0]), pi[1] + t * (po[1] - pi[1]));
                for i in 0..nc {
                    if pole(j) && i > 0 {
                        ids[slot(i, j, k)] = ids[slot(0, j, k)];
                        continue;
                    }
                    let n = nodes.len();
                    ids[slot(i, j, k)] = n;
                    let v = i as f64 * dv;
                    nodes.push([r * v.cos(), r * v.sin(), z]);
                    let named: &[(bool, &str)] = if capped {
                        &[
                            (k == 0, "inner"),
                            (k == nr, "outer"),
                            (j <= ncap, "cap_bottom"),
                            (j >= ncap + na, "cap_top"),
                            (j >= ncap && j <= ncap + na, "wall"),
                            (j == 0, "axis_bottom"),
                            (j == nm, "axis_top"),
                            (i == 0, "seam"),
                        ]
                    } else {
                        &[
                            (k == 0, "inner"),
                            (k == nr, "outer"),
                            (j == 0, "bottom"),
                            (j == na, "top"),
                            (i == 0, "seam"),
                        ]
                    };
                    add_to_sets(&mut ns, n, named);
                }
            }
        }
        ns.insert("all".into(), (0..nodes.len()).collect());
        let mut ss = BTreeMap::new();
        let face_names = if capped {
            [None, None, None, None, Some("inner"), Some("outer")]
        } else {
            [
                None,
                None,
                Some("bottom"),
                Some("top"),
                Some("inner"),
                Some("outer"),
            ]
        };
        let cells = Block {
            cells: [nc, nm, nr],
        }
        .build(|[i, j, k]| ids[slot(i, j, k)], face_names, &mut ss);
        let frames = cells
            .index
            .iter()
            .map(|&c| {
                let params = Block::corners(c).map(|[i, j, k]| [k as f64, j as f64, i as f64 * dv]);
                frames_from_params(&params, |p| {
                    let v = p[2];
                    let (ec, er, ez) = (
                        [-v.sin(), v.cos(), 0.0],
                        [v.cos(), v.sin(), 0.0],
                        [0.0, 0.0, 1.0],
                    );
                    let neg = |a: [f64; 3]| a.map(|x| -x);
                    // (circumferential, meridional, transmural), right-handed
                    let f: Frame = if p[1] < ncap as f64 {
                        [ec, er, neg(ez)]
                    } else if p[1] > (ncap + na) as f64 {
                        [ec, neg(er), ez]
                    } else {
                        [ec, ez, er]
                    };
                    f
                })
            })
            .collect();
        let in_wall = |c: [usize; 3]| c[1] >= ncap && c[1] < ncap + na;
        let es = if capped {
            element_sets_by_index(
                &cells.index,
                &[
                    ("wall", &in_wall),
                    ("cap_bottom", &|c: [usize; 3]| c[1] < ncap),
                    ("cap_top", &|c: [usize; 3]| c[1] >= ncap + na),
                ],
            )
        } else {
            element_sets_by_index(&cells.index, &[])
        };
        Mesh::from_parts(nodes, cells.elements, Some(frames), ns, ss, es)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tube_volume_converges() {
        let m = TubeSpec {
            inner_radius_m: 1.0,
            outer_radius_m: 1.5,
            length_m: 2.0,
            circumferential_divisions: 64,
            axial_divisions: 2,
            radial_divisions: 2,
            caps: None,
        }
        .build()
        .unwrap();
        let exact = std::f64::consts::PI * (1.5f64.powi(2) - 1.0) * 2.0;
        assert!((m.volume() - exact).abs() / exact < 2e-3);
    }

    fn capped(nc: usize) -> TubeSpec {
        TubeSpec {
            inner_radius_m: 10e-3,
            outer_radius_m: 13e-3,
            length_m: 60e-3,
            circumferential_divisions: nc,
            axial_divisions: 12,
            radial_divisions: 2,
            caps: Some(TubeCaps {
                thickness_m: 2e-3,
                radial_divisions: 3,
            }),
        }
    }

    #[test]
    fn capped_tube_is_valid_and_its_volume_converges() {
        // mesh.check() inside build(): J > 0 at every Gauss point, collapsed
        // axis cells included
        let err = |nc: usize| {
            let s = capped(nc);
            (s.build().unwrap().volume() - s.volume()) / s.volume()
        };
        let (e1, e2) = (err(16), err(32));
        // inscribed polygons: from below, second order in the angle
        assert!(e1 < 0.0 && e2 < 0.0, "{e1} {e2}");
        assert!(e2.abs() < 1e-2, "{e2}");
        let ratio = e1 / e2;
        assert!((3.0..5.0).contains(&ratio), "ratio {ratio}");
    }

    #[test]
    fn capped_tube_sets_close_the_cavity() {
        let s = capped(16);
        let m = s.build().unwrap();
        let r = |n: usize| (m.nodes[n][0].powi(2) + m.nodes[n][1].powi(2)).sqrt();
        let z = |n: usize| m.nodes[n][2];
        let tol = 1e-12;
        for name in [
            "inner",
            "outer",
            "cap_bottom",
            "cap_top",
            "wall",
            "axis_bottom",
            "axis_top",
            "seam",
        ] {
            assert!(!m.node_sets[name].is_empty(), "{name}");
        }
        // cavity surface: r = Ri on the wall, z = 0 or L on the caps
        for &n in &m.node_sets["inner"] {
            let on_wall =
                (r(n) - s.inner_radius_m).abs() < 1e-9 && z(n) > -tol && z(n) < s.length_m + tol;
            let on_cap = (z(n).abs() < tol || (z(n) - s.length_m).abs() < tol)
                && r(n) <= s.inner_radius_m + 1e-9;
            assert!(on_wall || on_cap, "node {n} at r {} z {}", r(n), z(n));
        }
        // one node per layer on the axis
        assert_eq!(m.node_sets["axis_bottom"].len(), 3);
        assert!(m.node_sets["axis_top"].iter().all(|&n| r(n) < tol));
        // the inner facets close the cavity: the divergence theorem gives its volume
        let v = m.cavity_volume("inner", &m.nodes, 0.0).unwrap();
        let exact = std::f64::consts::PI * s.inner_radius_m.powi(2) * s.length_m;
        let polygon =
            16.0 / (2.0 * std::f64::consts::PI) * (2.0 * std::f64::consts::PI / 16.0).sin();
        assert!(
            (v - exact * polygon).abs() / exact < 1e-12,
            "{v} vs {}",
            exact * polygon
        );
        // every cap element is outside the cavity
        for set in ["cap_bottom", "cap_top"] {
            for &e in &m.element_sets[set] {
                let c = m.centroid(e, &m.nodes);
                assert!(
                    c[2] < 0.0 || c[2] > s.length_m,
                    "{set} element {e} at z {}",
                    c[2]
                );
            }
        }
        let ne = m.element_sets["wall"].len()
            + m.element_sets["cap_bottom"].len()
            + m.element_sets["cap_top"].len();
        assert_eq!(ne, m.elements.len());
    }
}

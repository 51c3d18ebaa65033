//! Thick-walled cylindrical tube along z.
//!
//! Node sets `inner`, `outer`, `bottom` (z = 0), `top` (z = L), `all`;
//! surface sets `inner` (normal towards the axis), `outer`, `bottom`, `top`
//! (the annular ends, where later issues attach caps). Frame columns:
//! circumferential, axial, radial.

use std::collections::BTreeMap;

use super::{Mesh, check_divisions, frames_from_params};
use crate::element::hex8::FACES;
use crate::error::{FeError, check_positive, check_range};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeSpec {
    pub inner_radius_m: f64,
    pub outer_radius_m: f64,
    pub length_m: f64,
    pub circumferential_divisions: usize,
    pub axial_divisions: usize,
    pub radial_divisions: usize,
}

impl TubeSpec {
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
        let (nc, na, nr) = (
            self.circumferential_divisions,
            self.axial_divisions,
            self.radial_divisions,
        );
        let id = |i: usize, j: usize, k: usize| (i % nc) + nc * (j + (na + 1) * k);
        let dv = 2.0 * std::f64::consts::PI / nc as f64;
        let pos = |k: f64, j: f64, v: f64| {
            let r = self.inner_radius_m + k * (self.outer_radius_m - self.inner_radius_m);
            [r * v.cos(), r * v.sin(), j * self.length_m]
        };
        let mut nodes = Vec::new();
        let mut ns: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for k in 0..=nr {
            for j in 0..=na {
                for i in 0..nc {
                    let n = nodes.len();
                    nodes.push(pos(
                        k as f64 / nr as f64,
                        j as f64 / na as f64,
                        i as f64 * dv,
                    ));
                    for (c, name) in [
                        (k == 0, "inner"),
                        (k == nr, "outer"),
                        (j == 0, "bottom"),
                        (j == na, "top"),
                    ] {
                        if c {
                            ns.entry(name.into()).or_default().push(n);
                        }
                    }
                }
            }
        }
        ns.insert("all".into(), (0..nodes.len()).collect());
        let mut elements = Vec::new();
        let mut frames = Vec::new();
        let mut ss: BTreeMap<String, Vec<[usize; 4]>> = BTreeMap::new();
        for k in 0..nr {
            for j in 0..na {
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
                        [kk as f64, jj as f64, ii as f64 * dv]
                    });
                    frames.push(frames_from_params(&params, |p| {
                        let v = p[2];
                        [
                            [-v.sin(), v.cos(), 0.0],
                            [0.0, 0.0, 1.0],
                            [v.cos(), v.sin(), 0.0],
                        ]
                    }));
                    for (c, face, name) in [
                        (k == 0, 4, "inner"),
                        (k + 1 == nr, 5, "outer"),
                        (j == 0, 2, "bottom"),
                        (j + 1 == na, 3, "top"),
                    ] {
                        if c {
                            let f = FACES[face];
                            ss.entry(name.into())
                                .or_default()
                                .push([el[f[0]], el[f[1]], el[f[2]], el[f[3]]]);
                        }
                    }
                    elements.push(el);
                }
            }
        }
        let mut es = BTreeMap::new();
        es.insert("all".to_string(), (0..elements.len()).collect());
        let mesh = Mesh {
            nodes,
            elements,
            frames,
            node_sets: ns,
            surface_sets: ss,
            element_sets: es,
        };
        mesh.check()?;
        Ok(mesh)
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
        }
        .build()
        .unwrap();
        let exact = std::f64::consts::PI * (1.5f64.powi(2) - 1.0) * 2.0;
        assert!((m.volume() - exact).abs() / exact < 2e-3);
    }
}

//! Dog-bone tensile specimen (ASTM D412 type C-like), length along x,
//! width along y (centred on y = 0), thickness along z.
//!
//! The planform is symmetric about the centre $x_c = L/2$. With the gauge
//! half-width $a = W_g/2$, the grip half-width $b = W/2$ and the fillet radius
//! $R \ge b - a$, the half-width at $s = |x - x_c|$ is
//!
//! $$ h(s) = \begin{cases} a, & s \le L_g/2 \\
//!    a + R - \sqrt{R^2 - (s - L_g/2)^2}, & L_g/2 < s < L_g/2 + d \\
//!    b, & s \ge L_g/2 + d \end{cases},\qquad d = \sqrt{R^2 - (R - b + a)^2}, $$
//!
//! an arc tangent to the gauge section that meets the grip edge at the
//! shoulder; the grips are $L_{grip} = (L - L_g)/2 - d$ long. The mesh is a
//! structured block: the x grid lines are uniform within each of the five
//! segments (grip, fillet, gauge, fillet, grip), and each line spans the
//! local width uniformly.
//!
//! Node sets `x_min`, `x_max` (the specimen ends), `y_min`, `y_max` (the
//! sides), `z_min`, `z_max`, `grip_min`, `grip_max` (nodes of the grip
//! segments, shoulders included), `gauge` (the straight narrow section),
//! `all`; surface sets `x_min`, `x_max`, `y_min`, `y_max`, `z_min`, `z_max`;
//! element sets `all`, `gauge`, `fillet`, `grip_min`, `grip_max`. Frames are
//! the global axes.

use std::collections::BTreeMap;

use super::block::{Block, add_to_sets, element_sets_by_index};
use super::box_mesh::FACE_NAMES;
use super::{Mesh, check_divisions};
use crate::error::{FeError, check_positive, check_range};

/// Dog-bone parameters (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DogboneSpec {
    /// Overall length L.
    pub length_m: f64,
    /// Grip (tab) width W.
    pub grip_width_m: f64,
    /// Length of the straight narrow section $L_g$.
    pub gauge_length_m: f64,
    /// Width of the narrow section $W_g$.
    pub gauge_width_m: f64,
    /// Fillet radius R, at least $(W - W_g)/2$.
    pub fillet_radius_m: f64,
    pub thickness_m: f64,
    /// Cells along the length (at least 5: one per segment), the width and
    /// the thickness.
    pub divisions: [usize; 3],
}

impl DogboneSpec {
    /// ASTM D412 type C-like proportions: 115 mm long, 25 mm grips, a 33 mm
    /// by 6 mm narrow section, 14 mm fillets, 2 mm thick.
    pub fn d412_c(divisions: [usize; 3]) -> Self {
        Self {
            length_m: 115e-3,
            grip_width_m: 25e-3,
            gauge_length_m: 33e-3,
            gauge_width_m: 6e-3,
            fillet_radius_m: 14e-3,
            thickness_m: 2e-3,
            divisions,
        }
    }

    /// Axial extent d of one fillet [m].
    pub fn fillet_length_m(&self) -> f64 {
        let (r, step) = (
            self.fillet_radius_m,
            0.5 * (self.grip_width_m - self.gauge_width_m),
        );
        (r * r - (r - step) * (r - step)).max(0.0).sqrt()
    }

    /// Length of one grip segment [m].
    pub fn grip_length_m(&self) -> f64 {
        0.5 * (self.length_m - self.gauge_length_m) - self.fillet_length_m()
    }

    /// Half-width h at axial distance `s` from the centre [m].
    pub fn half_width_m(&self, s: f64) -> f64 {
        let (a, r) = (0.5 * self.gauge_width_m, self.fillet_radius_m);
        let u = s - 0.5 * self.gauge_length_m;
        if u <= 0.0 {
            a
        } else if u < self.fillet_length_m() {
            a + r - (r * r - u * u).sqrt()
        } else {
            0.5 * self.grip_width_m
        }
    }

    /// Exact volume of the specimen [m^3]: thickness times the planform area.
    pub fn volume(&self) -> f64 {
        let (a, r, d) = (
            0.5 * self.gauge_width_m,
            self.fillet_radius_m,
            self.fillet_length_m(),
        );
        // integral of h over one fillet
        let fillet = (a + r) * d - 0.5 * (d * (r * r - d * d).sqrt() + r * r * (d / r).asin());
        let half_area =
            self.grip_width_m * self.grip_length_m() + a * self.gauge_length_m + 2.0 * fillet;
        2.0 * half_area * self.thickness_m
    }

    fn validate(&self) -> Result<(), FeError> {
        for (name, v) in [
            ("length_m", self.length_m),
            ("grip_width_m", self.grip_width_m),
            ("gauge_length_m", self.gauge_length_m),
            ("gauge_width_m", self.gauge_width_m),
            ("fillet_radius_m", self.fillet_radius_m),
            ("thickness_m", self.thickness_m),
        ] {
            check_positive(name, v)?;
        }
        check_range(
            "gauge_width_m",
            self.gauge_width_m,
            0.0,
            self.grip_width_m,
            false,
            false,
            "in (0, grip_width_m)",
        )?;
        check_range(
            "fillet_radius_m",
            self.fillet_radius_m,
            0.5 * (self.grip_width_m - self.gauge_width_m),
            f64::INFINITY,
            true,
            false,
            ">= (grip_width_m - gauge_width_m) / 2, so the arc reaches the grip width",
        )?;
        check_range(
            "gauge_length_m",
            self.gauge_length_m,
            0.0,
            self.length_m - 2.0 * self.fillet_length_m(),
            false,
            false,
            "in (0, length_m - 2 x fillet length): the grips need a positive length",
        )?;
        check_divisions("divisions[0] (along the length)", self.divisions[0], 5)?;
        check_divisions("divisions[1] (across the width)", self.divisions[1], 1)?;
        check_divisions("divisions[2] (through the thickness)", self.divisions[2], 1)?;
        Ok(())
    }

    /// x grid lines and the segment (0 grip, 1 fillet, 2 gauge, 3 fillet,
    /// 4 grip) of the cells between them.
    fn x_lines(&self) -> (Vec<f64>, Vec<usize>) {
        let seg = [
            self.grip_length_m(),
            self.fillet_length_m(),
            self.gauge_length_m,
            self.fillet_length_m(),
            self.grip_length_m(),
        ];
        let nx = self.divisions[0];
        let mut counts: Vec<usize> = seg
            .iter()
            .map(|s| ((nx as f64 * s / self.length_m).round() as usize).max(1))
            .collect();
        // the gauge takes what rounding left over (at least one cell)
        let others: usize = counts
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != 2)
            .map(|(_, c)| c)
            .sum();
        counts[2] = nx.saturating_sub(others).max(1);
        let mut x = vec![0.0];
        let mut segment = Vec::new();
        let mut x0 = 0.0;
        for (sidx, (&len, &n)) in seg.iter().zip(&counts).enumerate() {
            for c in 1..=n {
                x.push(x0 + len * c as f64 / n as f64);
                segment.push(sidx);
            }
            x0 += len;
        }
        *x.last_mut().expect("non-empty") = self.length_m;
        (x, segment)
    }

    pub fn build(&self) -> Result<Mesh, FeError> {
        self.validate()?;
        let (xs, segment) = self.x_lines();
        let nx = xs.len() - 1;
        let [_, ny, nz] = self.divisions;
        let id = |i: usize, j: usize, k: usize| i + (nx + 1) * (j + (ny + 1) * k);
        let xc = 0.5 * self.length_m;
        let (grip_end, gauge_half) = (self.grip_length_m(), 0.5 * self.gauge_length_m);
        let tol = 1e-9 * self.length_m;
        let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
        let mut ns: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for k in 0..=nz {
            for j in 0..=ny {
                for (i, &x) in xs.iter().enumerate() {
                    let h = self.half_width_m((x - xc).abs());
                    let y = h * (2.0 * j as f64 / ny as f64 - 1.0);
                    let z = self.thickness_m * k as f64 / nz as f64;
                    let n = nodes.len();
                    nodes.push([x, y, z]);
                    add_to_sets(
                        &mut ns,
                        n,
                        &[
                            (i == 0, "x_min"),
                            (i == nx, "x_max"),
                            (j == 0, "y_min"),
                            (j == ny, "y_max"),
                            (k == 0, "z_min"),
                            (k == nz, "z_max"),
                            (x <= grip_end + tol, "grip_min"),
                            (x >= self.length_m - grip_end - tol, "grip_max"),
                            ((x - xc).abs() <= gauge_half + tol, "gauge"),
                        ],
                    );
                }
            }
        }
        ns.insert("all".into(), (0..nodes.len()).collect());
        let mut ss = BTreeMap::new();
        let cells = Block {
            cells: [nx, ny, nz],
        }
        .build(|[i, j, k]| id(i, j, k), FACE_NAMES.map(Some), &mut ss);
        let seg_of = |c: [usize; 3]| segment[c[0]];
        let es = element_sets_by_index(
            &cells.index,
            &[
                ("grip_min", &|c: [usize; 3]| seg_of(c) == 0),
                ("fillet", &|c: [usize; 3]| seg_of(c) == 1 || seg_of(c) == 3),
                ("gauge", &|c: [usize; 3]| seg_of(c) == 2),
                ("grip_max", &|c: [usize; 3]| seg_of(c) == 4),
            ],
        );
        Mesh::from_parts(nodes, cells.elements, None, ns, ss, es)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (relative volume error, chord estimate of it) at `5n x n x 2` cells.
    fn relative_volume_error(n: usize) -> (f64, f64) {
        let s = DogboneSpec::d412_c([5 * n, n, 2]);
        let m = s.build().unwrap();
        // chords of length h on an arc of radius R miss h^3 / (12 R) each:
        // four arcs of length R theta, sin theta = d / R, in m chords each
        let cells = m.element_sets["fillet"].len() / (2 * n * 2);
        let r = s.fillet_radius_m;
        let arc = r * (s.fillet_length_m() / r).asin();
        let chord = arc / cells as f64;
        let estimate = 4.0 * cells as f64 * chord.powi(3) / (12.0 * r) * s.thickness_m / s.volume();
        ((m.volume() - s.volume()) / s.volume(), estimate)
    }

    #[test]
    fn volume_converges_to_the_analytic_planform() {
        // the arcs are resolved by chords (above the convex profile): second
        // order in the fillet cell length, which rounding makes grow 5 -> 9
        // cells here, so the error ratio is near (9/5)^2 = 3.2, first order 1.8
        let ((e1, _), (e2, est2)) = (relative_volume_error(8), relative_volume_error(16));
        assert!(e1 > 0.0 && e2 > 0.0, "{e1} {e2}");
        // uniform x spacing makes the chords on the steep part of the arc
        // longer than the mean: within twice the uniform-chord estimate
        assert!(e2 < 2.0 * est2, "{e2} against the chord estimate {est2}");
        let ratio = e1 / e2;
        assert!(ratio > 2.5, "ratio {ratio} ({e1}, {e2})");
    }

    #[test]
    fn sets_are_where_they_belong() {
        let s = DogboneSpec::d412_c([40, 4, 2]);
        let m = s.build().unwrap();
        let x = |n: usize| m.nodes[n][0];
        let xc = 0.5 * s.length_m;
        let tol = 1e-12;
        for name in [
            "x_min", "x_max", "y_min", "y_max", "z_min", "z_max", "grip_min", "grip_max", "gauge",
        ] {
            assert!(!m.node_sets[name].is_empty(), "{name}");
        }
        assert!(m.node_sets["x_min"].iter().all(|&n| x(n).abs() < tol));
        assert!(
            m.node_sets["x_max"]
                .iter()
                .all(|&n| (x(n) - s.length_m).abs() < tol)
        );
        assert!(m.node_sets["gauge"].iter().all(|&n| {
            (x(n) - xc).abs() <= 0.5 * s.gauge_length_m + tol
                && m.nodes[n][1].abs() <= 0.5 * s.gauge_width_m + tol
        }));
        assert!(
            m.node_sets["grip_min"]
                .iter()
                .all(|&n| x(n) <= s.grip_length_m() + tol)
        );
        // the side nodes lie on the profile
        for &n in &m.node_sets["y_max"] {
            let h = s.half_width_m((x(n) - xc).abs());
            assert!((m.nodes[n][1] - h).abs() < tol);
        }
        // each end face: (width + 1) x (thickness + 1) nodes, 4 x 2 facets
        assert_eq!(m.node_sets["x_min"].len(), 5 * 3);
        assert_eq!(m.surface_sets["x_max"].len(), 8);
        assert_eq!(m.surface_sets["z_max"].len(), 40 * 4);
        let ne = m.elements.len();
        let parts: usize = ["grip_min", "fillet", "gauge", "grip_max"]
            .iter()
            .map(|k| m.element_sets[*k].len())
            .sum();
        assert_eq!(parts, ne);
        // gauge elements are all inside the narrow section
        for &e in &m.element_sets["gauge"] {
            let c = m.centroid(e, &m.nodes);
            assert!((c[0] - xc).abs() < 0.5 * s.gauge_length_m);
        }
    }

    #[test]
    fn bad_parameters_name_the_key() {
        let mut s = DogboneSpec::d412_c([40, 4, 2]);
        s.fillet_radius_m = 5e-3; // below the 9.5 mm step
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains("fillet_radius_m"), "{e}");
        let mut s = DogboneSpec::d412_c([4, 4, 2]);
        s.divisions[0] = 4;
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains("along the length"), "{e}");
        let mut s = DogboneSpec::d412_c([40, 4, 2]);
        s.gauge_length_m = 100e-3;
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains("gauge_length_m"), "{e}");
    }
}

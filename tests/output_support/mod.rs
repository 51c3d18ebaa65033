//! Synthetic snapshots for the output tests: every field kind, both precisions,
//! values that are known functions of position, index and time so that a read-back
//! can be compared exactly.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::Path;

use systole::output::{
    ElementKind, ElementSet, Field, OutputOptions, OutputWriter, Particles, Snapshot, SolidMesh,
    Surface, TimeSeries, UniformGrid,
};

pub const CASE_TEXT: &str =
    "# synthetic case for the output tests\n[output]\ninterval_ms = 1.0\nname = \"ünïcode ok\"\n";
pub const CODE_VERSION: &str = "0.1.0-test";
/// Fluid cells along x, y, z (distinct so that an axis swap is caught).
pub const FLUID_CELLS: [usize; 3] = [5, 4, 3];

/// Pressure in cell (i, j, k) at time t, Pa.
pub fn fluid_pressure(i: usize, j: usize, k: usize, t: f64) -> f64 {
    1000.0 * t + 100.0 * i as f64 + 10.0 * j as f64 + k as f64
}

/// Velocity component `c` in cell (i, j, k) at time t, m/s (stored as f32).
pub fn fluid_velocity(i: usize, j: usize, k: usize, c: usize, t: f64) -> f32 {
    (0.5 * i as f64 - 0.25 * j as f64 + 0.125 * k as f64 + c as f64 + t) as f32
}

pub fn fluid(t: f64) -> UniformGrid {
    let [nx, ny, nz] = FLUID_CELLS;
    let (mut p, mut u, mut s) = (vec![], vec![], vec![]);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                p.push(fluid_pressure(i, j, k, t));
                for c in 0..3 {
                    u.push(fluid_velocity(i, j, k, c, t));
                }
                for c in 0..6 {
                    s.push(fluid_pressure(i, j, k, t) * (c as f64 + 1.0));
                }
            }
        }
    }
    UniformGrid {
        origin_m: [-0.01, 0.002, 0.5],
        spacing_m: [0.001, 0.002, 0.003],
        cells: FLUID_CELLS,
        cell_fields: vec![
            Field::scalar("pressure", "Pa", p),
            Field::vector("velocity", "m/s", u),
            Field::symmetric_tensor("viscous_stress", "Pa", s),
        ],
    }
}

/// A block of `n^3` hexahedra on the unit cube (0.01 m side), as elements of `kind`
/// (6 tetrahedra per hexahedron for Tet4 and Tet10), with quadratic nodes at the
/// midpoints of edges, faces and body in VTK order.
pub fn solid(kind: ElementKind, n: usize, t: f64) -> SolidMesh {
    let side = 0.01;
    let id = |i: usize, j: usize, k: usize| i + (n + 1) * (j + (n + 1) * k);
    let mut nodes: Vec<[f64; 3]> = Vec::new();
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                nodes.push([i, j, k].map(|a| a as f64 * side / n as f64));
            }
        }
    }
    let mut corners_of: Vec<Vec<usize>> = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let h = [
                    id(i, j, k),
                    id(i + 1, j, k),
                    id(i + 1, j + 1, k),
                    id(i, j + 1, k),
                    id(i, j, k + 1),
                    id(i + 1, j, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i, j + 1, k + 1),
                ];
                match kind {
                    ElementKind::Tet4 | ElementKind::Tet10 => {
                        // Kuhn split along the 0-6 diagonal: 6 positively oriented tetrahedra.
                        for [a, b, c] in [
                            [1, 2, 6],
                            [2, 3, 6],
                            [3, 7, 6],
                            [7, 4, 6],
                            [4, 5, 6],
                            [5, 1, 6],
                        ] {
                            corners_of.push(vec![h[0], h[a], h[b], h[c]]);
                        }
                    }
                    _ => corners_of.push(h.to_vec()),
                }
            }
        }
    }
    // Higher-order nodes: the centroid of a set of corners, shared between elements.
    let tet_edges: &[&[usize]] = &[&[0, 1], &[1, 2], &[0, 2], &[0, 3], &[1, 3], &[2, 3]];
    let hex_edges: &[&[usize]] = &[
        &[0, 1],
        &[1, 2],
        &[2, 3],
        &[3, 0],
        &[4, 5],
        &[5, 6],
        &[6, 7],
        &[7, 4],
        &[0, 4],
        &[1, 5],
        &[2, 6],
        &[3, 7],
    ];
    let hex_faces: &[&[usize]] = &[
        &[0, 4, 7, 3],
        &[1, 2, 6, 5],
        &[0, 1, 5, 4],
        &[3, 2, 6, 7],
        &[0, 1, 2, 3],
        &[4, 5, 6, 7],
    ];
    let body: &[&[usize]] = &[&[0, 1, 2, 3, 4, 5, 6, 7]];
    let extra: Vec<&[usize]> = match kind {
        ElementKind::Tet4 | ElementKind::Hex8 => vec![],
        ElementKind::Tet10 => tet_edges.to_vec(),
        ElementKind::Hex20 => hex_edges.to_vec(),
        ElementKind::Hex27 => [hex_edges, hex_faces, body].concat(),
    };
    let mut shared: HashMap<Vec<usize>, usize> = HashMap::new();
    let mut elements = Vec::new();
    for corners in &corners_of {
        elements.extend_from_slice(corners);
        for local in &extra {
            let mut key: Vec<usize> = local.iter().map(|&l| corners[l]).collect();
            key.sort_unstable();
            let next = nodes.len();
            let idx = *shared.entry(key.clone()).or_insert(next);
            if idx == next {
                let mut c = [0.0; 3];
                for &g in &key {
                    for a in 0..3 {
                        c[a] += nodes[g][a] / key.len() as f64;
                    }
                }
                nodes.push(c);
            }
            elements.push(idx);
        }
    }
    assert_eq!(elements.len(), corners_of.len() * kind.nodes());
    let ne = corners_of.len();
    // Deform: displacement u = t * (x^2, 0.5 y, -z) (m), so positions move with time.
    let displacement: Vec<f64> = nodes
        .iter()
        .flat_map(|x| [t * x[0] * x[0] * 100.0, 0.5 * t * x[1], -t * x[2]])
        .collect();
    let current: Vec<[f64; 3]> = nodes
        .iter()
        .zip(displacement.chunks(3))
        .map(|(x, u)| [x[0] + u[0], x[1] + u[1], x[2] + u[2]])
        .collect();
    let tension: Vec<f64> = (0..ne)
        .map(|e| 1.0e3 * (e as f64 + 1.0) * (1.0 + t))
        .collect();
    let strain: Vec<f32> = (0..ne * 6)
        .map(|v| (v as f32) * 1.0e-3 + t as f32)
        .collect();
    let half = ne / 2;
    SolidMesh {
        nodes_m: current,
        element_kind: kind,
        elements,
        element_sets: vec![
            ElementSet {
                name: "actuator_0".into(),
                elements: (0..half).collect(),
            },
            ElementSet {
                name: "actuator_1".into(),
                elements: (half..ne).collect(),
            },
        ],
        node_fields: vec![Field::vector("displacement", "m", displacement)],
        element_fields: vec![
            Field::scalar("active_tension", "Pa", tension),
            Field::symmetric_tensor("green_strain", "1", strain),
        ],
    }
}

/// A 4 x 3 vertex grid of triangles in the plane z = 0.
pub fn surface(name: &str, t: f64) -> Surface {
    let (nu, nv) = (4, 3);
    let vertices: Vec<[f64; 3]> = (0..nv)
        .flat_map(|j| (0..nu).map(move |i| [i as f64 * 0.002, j as f64 * 0.003, 0.0]))
        .collect();
    let mut triangles = vec![];
    for j in 0..nv - 1 {
        for i in 0..nu - 1 {
            let a = i + nu * j;
            triangles.push([a, a + 1, a + nu + 1]);
            triangles.push([a, a + nu + 1, a + nu]);
        }
    }
    let nt = triangles.len();
    Surface {
        name: name.into(),
        vertex_fields: vec![Field::scalar(
            "wall_pressure",
            "Pa",
            (0..vertices.len())
                .map(|v| 10.0 * v as f64 + t)
                .collect::<Vec<f64>>(),
        )],
        face_fields: vec![
            Field::vector(
                "wss",
                "Pa",
                (0..nt * 3)
                    .map(|v| v as f32 * 0.1 + t as f32)
                    .collect::<Vec<f32>>(),
            ),
            Field::scalar(
                "tawss",
                "Pa",
                (0..nt).map(|f| f as f64 * 0.5).collect::<Vec<f64>>(),
            ),
        ],
        vertices_m: vertices,
        triangles,
    }
}

pub fn particles(t: f64) -> Particles {
    let n = 7;
    Particles {
        positions_m: (0..n)
            .map(|p| [p as f64 * 1e-3, t, -(p as f64) * 1e-3])
            .collect(),
        velocities_m_s: (0..n).map(|p| [0.1, p as f64 * 0.01, t]).collect(),
        alive: (0..n).map(|p| p % 3 != 0).collect(),
    }
}

pub fn snapshot(t: f64, kind: ElementKind) -> Snapshot {
    Snapshot {
        time_s: t,
        fluid: Some(fluid(t)),
        solid: Some(solid(kind, 2, t)),
        surfaces: vec![surface("endocardium", t), surface("aortic_root", t)],
        particles: Some(particles(t)),
    }
}

pub fn time_series(rows: usize) -> TimeSeries {
    let mut ts = TimeSeries::heart();
    for r in 0..rows {
        let t = r as f64 * 1e-3;
        ts.push_row(&[t, 1.2e-4 - t * 1e-3, 1.6e4 * t, 1.0e4, 5e-5 * t, 10.0 * t])
            .unwrap();
    }
    ts
}

/// Writes a complete synthetic run of `n` snapshots at t = 0, 1, 2, ... ms, and a time series.
pub fn write_run(dir: &Path, n: usize, kind: ElementKind) -> OutputWriter {
    let mut w =
        OutputWriter::create(dir, CASE_TEXT, CODE_VERSION, OutputOptions::default()).unwrap();
    for s in 0..n {
        w.write_snapshot(&snapshot(s as f64 * 1e-3, kind)).unwrap();
        w.write_time_series(&time_series(10 * (s + 1))).unwrap();
    }
    w
}

/// `(dims, file, dataset path)` of every HDF5 `DataItem` in an XDMF text.
pub fn xdmf_refs(text: &str) -> Vec<(Vec<usize>, String, String)> {
    let mut out = vec![];
    for line in text.lines().filter(|l| l.contains("<DataItem")) {
        let dims = line
            .split("Dimensions=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        let dims = dims
            .split_whitespace()
            .map(|d| d.parse().unwrap())
            .collect();
        let body = line.split('>').nth(1).unwrap().split('<').next().unwrap();
        let (file, path) = body.split_once(':').unwrap();
        out.push((dims, file.to_owned(), path.to_owned()));
    }
    out
}

/// Snapshot files listed in an XDMF text, in order, without repeats.
pub fn listed_files(text: &str) -> Vec<String> {
    let mut files: Vec<String> = vec![];
    for (_, f, _) in xdmf_refs(text) {
        if files.last() != Some(&f) {
            files.push(f);
        }
    }
    files
}

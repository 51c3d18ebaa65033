//! STL reading (ASCII and binary) into a closed triangle mesh for the
//! fluid's obstacle voxelizer. Coordinates are scaled to metres and
//! identical vertices are merged so that closedness can be checked.

use std::collections::HashMap;

/// Parse STL bytes; `scale` converts file units to metres (1e-3 for mm).
pub fn read_stl(bytes: &[u8], scale: f64) -> Result<lbm::geometry::TriangleMesh, String> {
    let triangles = if bytes.starts_with(b"solid")
        && std::str::from_utf8(bytes).is_ok_and(|t| t.contains("vertex"))
    {
        ascii(std::str::from_utf8(bytes).map_err(|e| e.to_string())?)?
    } else {
        binary(bytes)?
    };
    if triangles.is_empty() {
        return Err("the STL file has no triangles".into());
    }
    let mut index: HashMap<[u64; 3], usize> = HashMap::new();
    let mut vertices = Vec::new();
    let mut tris = Vec::with_capacity(triangles.len());
    for t in &triangles {
        let mut ids = [0usize; 3];
        for (k, v) in t.iter().enumerate() {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(format!("non-finite vertex {v:?}"));
            }
            let key = v.map(|x| (x + 0.0).to_bits());
            ids[k] = *index.entry(key).or_insert_with(|| {
                vertices.push(v.map(|x| x * scale));
                vertices.len() - 1
            });
        }
        tris.push(ids);
    }
    Ok(lbm::geometry::TriangleMesh {
        vertices,
        triangles: tris,
    })
}

fn ascii(text: &str) -> Result<Vec<[[f64; 3]; 3]>, String> {
    let mut out = Vec::new();
    let mut cur: Vec<[f64; 3]> = Vec::with_capacity(3);
    for (ln, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        if w.next() == Some("vertex") {
            let mut v = [0.0; 3];
            for x in &mut v {
                *x = w
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(|| format!("line {}: a vertex needs three numbers", ln + 1))?;
            }
            cur.push(v);
            if cur.len() == 3 {
                out.push([cur[0], cur[1], cur[2]]);
                cur.clear();
            }
        }
    }
    if !cur.is_empty() {
        return Err("the last facet has fewer than three vertices".into());
    }
    Ok(out)
}

fn binary(b: &[u8]) -> Result<Vec<[[f64; 3]; 3]>, String> {
    if b.len() < 84 {
        return Err("not an STL file: shorter than a binary STL header".into());
    }
    let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize;
    if b.len() < 84 + 50 * n {
        return Err(format!(
            "binary STL truncated: {n} triangles announced, {} bytes present",
            b.len()
        ));
    }
    let f = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as f64;
    Ok((0..n)
        .map(|t| {
            let o = 84 + 50 * t + 12;
            [0, 1, 2].map(|v| [0, 1, 2].map(|a| f(o + 12 * v + 4 * a)))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA: &str = "solid t\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\n\
facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\n\
facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\n\
facet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid t\n";

    #[test]
    fn ascii_tetrahedron_merges_vertices_and_is_closed() {
        let m = read_stl(TETRA.as_bytes(), 1e-3).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangles.len(), 4);
        assert!(m.check_closed().is_ok());
        assert!(m.vertices.iter().any(|v| (v[0] - 1e-3).abs() < 1e-15));
    }

    #[test]
    fn binary_matches_ascii() {
        let a = read_stl(TETRA.as_bytes(), 1.0).unwrap();
        let mut b = vec![0u8; 80];
        b.extend((a.triangles.len() as u32).to_le_bytes());
        for t in &a.triangles {
            b.extend([0u8; 12]);
            for &v in t {
                for x in a.vertices[v] {
                    b.extend((x as f32).to_le_bytes());
                }
            }
            b.extend([0u8; 2]);
        }
        let m = read_stl(&b, 1.0).unwrap();
        assert_eq!(m.triangles.len(), 4);
        assert_eq!(m.vertices.len(), 4);
    }

    #[test]
    fn truncated_files_are_refused() {
        assert!(read_stl(b"solid x\nvertex 1 2\n", 1.0).is_err());
        assert!(
            read_stl(&[0u8; 90], 1.0).is_err()
                || read_stl(&[0u8; 90], 1.0).unwrap().triangles.is_empty()
        );
        let mut b = vec![0u8; 80];
        b.extend(5u32.to_le_bytes());
        assert!(read_stl(&b, 1.0).is_err());
    }
}

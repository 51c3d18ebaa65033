//! Logically structured blocks of hexahedra, shared by the generators.
//!
//! A block is an $n_0\times n_1\times n_2$ grid of cells $(i, j, k)$. The generator
//! supplies the node id of every logical grid point $(i, j, k)$, so that it
//! can close a periodic seam (a tube's circumference) or collapse a pole (an
//! apex, a cap centre) onto one node. The block emits the elements in
//! $k$-$j$-$i$ order with VTK corner order, and collects the facets of cells
//! on each of its six logical faces into named surface sets, oriented out of
//! the solid ([`FACES`] order: $i^-, i^+, j^-, j^+, k^-, k^+$).

use std::collections::BTreeMap;

use crate::element::hex8::FACES;

/// Logical offsets of the 8 corners of a cell (VTK order).
pub const CORNERS: [[usize; 3]; 8] = [
    [0, 0, 0],
    [1, 0, 0],
    [1, 1, 0],
    [0, 1, 0],
    [0, 0, 1],
    [1, 0, 1],
    [1, 1, 1],
    [0, 1, 1],
];

/// A structured block of `cells[0] x cells[1] x cells[2]` hexahedra.
#[derive(Debug, Clone, Copy)]
pub struct Block {
    pub cells: [usize; 3],
}

/// Elements of a block and the logical index of each.
pub struct BlockCells {
    pub elements: Vec<[usize; 8]>,
    pub index: Vec<[usize; 3]>,
}

impl Block {
    /// Logical grid points of the corners of cell `c`.
    pub fn corners(c: [usize; 3]) -> [[usize; 3]; 8] {
        std::array::from_fn(|a| std::array::from_fn(|d| c[d] + CORNERS[a][d]))
    }

    /// Builds the cells with node ids from `id`, and appends the facets on the
    /// block faces that have a name in `face_names` (FACES order) to
    /// `surfaces`.
    pub fn build(
        &self,
        id: impl Fn([usize; 3]) -> usize,
        face_names: [Option<&str>; 6],
        surfaces: &mut BTreeMap<String, Vec<[usize; 4]>>,
    ) -> BlockCells {
        let [n0, n1, n2] = self.cells;
        let mut elements = Vec::with_capacity(n0 * n1 * n2);
        let mut index = Vec::with_capacity(n0 * n1 * n2);
        for k in 0..n2 {
            for j in 0..n1 {
                for i in 0..n0 {
                    let c = [i, j, k];
                    let el: [usize; 8] = Self::corners(c).map(&id);
                    let on_face = [
                        i == 0,
                        i + 1 == n0,
                        j == 0,
                        j + 1 == n1,
                        k == 0,
                        k + 1 == n2,
                    ];
                    for (f, name) in face_names.iter().enumerate() {
                        if let (true, Some(name)) = (on_face[f], name) {
                            let q = FACES[f];
                            surfaces
                                .entry((*name).into())
                                .or_default()
                                .push([el[q[0]], el[q[1]], el[q[2]], el[q[3]]]);
                        }
                    }
                    elements.push(el);
                    index.push(c);
                }
            }
        }
        BlockCells { elements, index }
    }
}

/// Appends node `n` to every set in `sets` whose condition holds.
pub fn add_to_sets(sets: &mut BTreeMap<String, Vec<usize>>, n: usize, named: &[(bool, &str)]) {
    for &(cond, name) in named {
        if cond {
            sets.entry(name.into()).or_default().push(n);
        }
    }
}

/// A condition on a cell's logical index.
pub type CellPredicate<'a> = &'a dyn Fn([usize; 3]) -> bool;

/// Element sets `all` and one per (name, condition on the logical index).
pub fn element_sets_by_index(
    index: &[[usize; 3]],
    named: &[(&str, CellPredicate<'_>)],
) -> BTreeMap<String, Vec<usize>> {
    let mut es = BTreeMap::new();
    es.insert("all".to_string(), (0..index.len()).collect());
    for (name, cond) in named {
        es.insert(
            (*name).to_string(),
            (0..index.len()).filter(|&e| cond(index[e])).collect(),
        );
    }
    es
}

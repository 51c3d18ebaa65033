//! Fill-reducing orderings of the tangent for the sparse direct solvers.
//!
//! The tangent couples the three displacement components of every node
//! pair that shares an element, so its graph is the node graph with each
//! vertex replaced by a dense 3x3 block. Orderings are computed on the node
//! graph (three times smaller than the dof graph) and expanded, keeping the
//! three dofs of a node adjacent; this also lets the supernodal Cholesky
//! find its blocks.
//!
//! Nested dissection (METIS `NodeND`) recursively removes small vertex
//! separators and numbers them last. On a thin shell (a few elements through
//! the wall) the graph is 2D-like, and nested dissection gives the
//! $O(n\log n)$ fill and $O(n^{3/2})$ work of a 2D problem, where a minimum
//! degree ordering grows its fronts along the shell.

use std::ptr;

use crate::error::StepFailure;

/// Which fill-reducing permutation to apply before Cholesky.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FillOrdering {
    /// Nested dissection of the node graph (METIS `METIS_NodeND`).
    #[default]
    NestedDissection,
    /// faer's approximate minimum degree on the dof graph.
    Amd,
}

/// A node graph in compressed adjacency form (no self loops, symmetric).
#[derive(Debug, Clone, Default)]
pub struct NodeGraph {
    pub offsets: Vec<usize>,
    pub neighbours: Vec<u32>,
}

impl NodeGraph {
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn neighbours_of(&self, v: usize) -> &[u32] {
        &self.neighbours[self.offsets[v]..self.offsets[v + 1]]
    }
}

/// Nested-dissection order of the nodes: `order[k]` is the node eliminated
/// k-th. Isolated nodes (e.g. fully fixed ones, decoupled by the identity
/// rows) come first; METIS orders the rest.
pub fn nested_dissection(graph: &NodeGraph) -> Result<Vec<u32>, StepFailure> {
    let n = graph.len();
    let (isolated, connected): (Vec<u32>, Vec<u32>) =
        (0..n as u32).partition(|&v| graph.neighbours_of(v as usize).is_empty());
    let mut order = isolated;
    if connected.is_empty() {
        return Ok(order);
    }
    // compact numbering of the connected nodes, METIS wants idx_t = i32
    let overflow = || StepFailure::Factorization {
        reason: format!(
            "nested dissection: {} graph entries exceed METIS's 32-bit indices",
            graph.neighbours.len()
        ),
    };
    let mut local = vec![u32::MAX; n];
    for (k, &v) in connected.iter().enumerate() {
        local[v as usize] = k as u32;
    }
    let mut xadj: Vec<i32> = Vec::with_capacity(connected.len() + 1);
    let mut adjncy: Vec<i32> = Vec::with_capacity(graph.neighbours.len());
    xadj.push(0);
    for &v in &connected {
        for &w in graph.neighbours_of(v as usize) {
            adjncy.push(local[w as usize] as i32);
        }
        xadj.push(i32::try_from(adjncy.len()).map_err(|_| overflow())?);
    }
    let mut nv = i32::try_from(connected.len()).map_err(|_| overflow())?;
    let mut options = [0i32; metis_sys::METIS_NOPTIONS as usize];
    let mut perm = vec![0i32; connected.len()];
    let mut iperm = vec![0i32; connected.len()];
    // SAFETY: xadj/adjncy describe a symmetric graph without self loops on
    // nv vertices with indices in [0, nv); perm and iperm hold nv entries;
    // options has METIS_NOPTIONS entries, as METIS requires.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        options[metis_sys::moptions_et_METIS_OPTION_NUMBERING as usize] = 0;
        metis_sys::METIS_NodeND(
            &mut nv,
            xadj.as_mut_ptr(),
            adjncy.as_mut_ptr(),
            ptr::null_mut(),
            options.as_mut_ptr(),
            perm.as_mut_ptr(),
            iperm.as_mut_ptr(),
        )
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return Err(StepFailure::Factorization {
            reason: format!("METIS_NodeND returned status {status}"),
        });
    }
    // METIS: perm[k] is the (local) vertex placed at position k
    order.extend(perm.iter().map(|&k| connected[k as usize]));
    Ok(order)
}

/// Expands a node elimination order to the dofs (`dofs_per_node` per node,
/// numbered `dofs_per_node * node + c`): returns (forward, inverse) with
/// `forward[new] = old` and `inverse[old] = new`, faer's convention.
pub fn expand_to_dofs(node_order: &[u32], dofs_per_node: usize) -> (Vec<u32>, Vec<u32>) {
    let n = node_order.len() * dofs_per_node;
    let mut fwd = Vec::with_capacity(n);
    for &v in node_order {
        for c in 0..dofs_per_node {
            fwd.push(dofs_per_node as u32 * v + c as u32);
        }
    }
    let mut inv = vec![0u32; n];
    for (new, &old) in fwd.iter().enumerate() {
        inv[old as usize] = new as u32;
    }
    (fwd, inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Path graph 0-1-2-...-(n-1) plus an isolated vertex n.
    fn path(n: usize) -> NodeGraph {
        let mut g = NodeGraph {
            offsets: vec![0],
            neighbours: Vec::new(),
        };
        for v in 0..n {
            if v > 0 {
                g.neighbours.push(v as u32 - 1);
            }
            if v + 1 < n {
                g.neighbours.push(v as u32 + 1);
            }
            g.offsets.push(g.neighbours.len());
        }
        g.offsets.push(g.neighbours.len());
        g
    }

    #[test]
    fn nested_dissection_is_a_permutation_with_isolated_nodes_first() {
        let g = path(50);
        let order = nested_dissection(&g).unwrap();
        assert_eq!(order.len(), 51);
        assert_eq!(order[0], 50);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(k, &v)| v as usize == k));
        // a separator of the path is eliminated after both halves: the last
        // vertex is interior, not an end
        let last = *order.last().unwrap();
        assert!(last != 0 && last != 49, "{order:?}");
    }

    #[test]
    fn dof_expansion_is_consistent() {
        let (fwd, inv) = expand_to_dofs(&[2, 0, 1], 3);
        assert_eq!(fwd, vec![6, 7, 8, 0, 1, 2, 3, 4, 5]);
        for (new, &old) in fwd.iter().enumerate() {
            assert_eq!(inv[old as usize] as usize, new);
        }
    }
}

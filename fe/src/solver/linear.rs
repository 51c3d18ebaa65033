//! Sparse direct solves with faer: the ordering and symbolic analysis are
//! done once per pattern, each Newton iteration only refactors numerically.
//!
//! The assembled tangent keeps every node-pair block, constrained dofs
//! included (identity rows and columns). The factored matrix drops the
//! couplings of constrained dofs, which are numerically zero, so they cause
//! no symbolic fill; its values are gathered from the assembled ones through
//! a fixed index table. Cholesky works on the lower triangle only, with a
//! nested-dissection ordering of the node graph (see [`super::ordering`]);
//! the factor storage and the workspace are kept between factorizations.

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::linalg::solvers::Solve;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

use crate::assembly::global::Pattern;
use crate::error::StepFailure;
use crate::solver::ordering::{self, FillOrdering, NodeGraph};

/// Which factorization to use for the tangent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearSolverKind {
    /// Cholesky when the tangent is symmetric (no follower pressure, or
    /// follower pressure only on surfaces whose boundary is fully fixed,
    /// see [`crate::element::quad4`]); LU otherwise. Falls back to LU if
    /// Cholesky finds the matrix not positive definite.
    Auto,
    /// Sparse Cholesky of the lower triangle (the tangent must be symmetric
    /// positive definite; the upper triangle is ignored).
    Cholesky,
    /// Sparse LU with partial pivoting (any tangent).
    Lu,
}

/// A sub-pattern of the assembled matrix and where its values come from.
struct Gathered {
    symbolic: SymbolicSparseColMat<u32>,
    /// Index into the assembled values of each entry.
    source: Vec<u32>,
    values: Vec<f64>,
}

impl Gathered {
    /// Entries (row, col) of `pat` with `keep(row, col)`, always the
    /// diagonal, except couplings of constrained dofs.
    fn new(pat: &Pattern, keep: impl Fn(usize, usize) -> bool) -> Self {
        let mut col_ptr = Vec::with_capacity(pat.n + 1);
        let mut row_idx = Vec::new();
        let mut source = Vec::new();
        col_ptr.push(0u32);
        for col in 0..pat.n {
            for p in pat.col_ptr[col] as usize..pat.col_ptr[col + 1] as usize {
                let row = pat.row_idx[p] as usize;
                let free = !pat.constrained[row] && !pat.constrained[col];
                if row == col || (free && keep(row, col)) {
                    row_idx.push(row as u32);
                    source.push(p as u32);
                }
            }
            col_ptr.push(row_idx.len() as u32);
        }
        let values = vec![0.0; source.len()];
        Self {
            symbolic: SymbolicSparseColMat::new_checked(pat.n, pat.n, col_ptr, None, row_idx),
            source,
            values,
        }
    }

    fn gather(&mut self, assembled: &[f64]) -> SparseColMatRef<'_, u32, f64> {
        for (v, &s) in self.values.iter_mut().zip(&self.source) {
            *v = assembled[s as usize];
        }
        SparseColMatRef::new(self.symbolic.as_ref(), &self.values)
    }
}

/// Symbolic Cholesky with its reusable numeric storage.
struct CholeskyWork {
    lower: Gathered,
    symbolic: SymbolicCholesky<u32>,
    factor: Vec<f64>,
    stack: MemBuffer,
    /// (right-hand sides, threads) the workspace was sized for.
    stack_key: (usize, usize),
}

/// A reusable factorization context for one pattern.
pub struct LinearSolver {
    n: usize,
    /// Node graph of the free couplings (for nested dissection).
    graph: NodeGraph,
    ordering: FillOrdering,
    cholesky: Option<CholeskyWork>,
    lu: Option<(Gathered, SymbolicLu<u32>)>,
    pub kind: LinearSolverKind,
    /// True when `Auto` chose Cholesky for this model.
    pub symmetric: bool,
    /// Numeric factorizations done so far: (Cholesky, LU).
    pub factorizations: (usize, usize),
    /// Cholesky attempts that found the tangent not positive definite.
    pub cholesky_failures: usize,
    /// Wall time of orderings and symbolic analyses [s].
    pub symbolic_seconds: f64,
    /// Stored entries of the Cholesky factor (0 before the first one).
    pub factor_entries: usize,
    /// Floating-point operations of one numeric Cholesky factorization
    /// (supernodal estimate, see [`cholesky_flops`]).
    pub factor_flops: f64,
}

impl LinearSolver {
    pub fn new(
        pat: &Pattern,
        kind: LinearSolverKind,
        symmetric: bool,
        ordering: FillOrdering,
    ) -> Result<Self, StepFailure> {
        Ok(Self {
            n: pat.n,
            graph: free_node_graph(pat),
            ordering,
            cholesky: None,
            lu: None,
            kind,
            symmetric,
            factorizations: (0, 0),
            cholesky_failures: 0,
            symbolic_seconds: 0.0,
            factor_entries: 0,
            factor_flops: 0.0,
        })
    }

    fn use_cholesky(&self) -> bool {
        match self.kind {
            LinearSolverKind::Auto => self.symmetric,
            LinearSolverKind::Cholesky => true,
            LinearSolverKind::Lu => false,
        }
    }

    /// Computes the ordering and the symbolic Cholesky factor now (otherwise
    /// done by the first Cholesky solve).
    pub fn analyze(&mut self, pat: &Pattern) -> Result<(), StepFailure> {
        self.cholesky_work(pat).map(|_| ())
    }

    fn cholesky_work(&mut self, pat: &Pattern) -> Result<&mut CholeskyWork, StepFailure> {
        if self.cholesky.is_none() {
            let t0 = Instant::now();
            let lower = Gathered::new(pat, |row, col| row >= col);
            let fail = |e: String| StepFailure::Factorization {
                reason: format!("Cholesky symbolic analysis: {e}"),
            };
            let node_order;
            let perm;
            let ord = match self.ordering {
                FillOrdering::Amd => SymmetricOrdering::Amd,
                FillOrdering::NestedDissection => {
                    node_order = ordering::nested_dissection(&self.graph)?;
                    perm = ordering::expand_to_dofs(&node_order, 3);
                    SymmetricOrdering::Custom(PermRef::new_checked(&perm.0, &perm.1, self.n))
                }
            };
            let symbolic = factorize_symbolic_cholesky(
                lower.symbolic.as_ref(),
                Side::Lower,
                ord,
                CholeskySymbolicParams::default(),
            )
            .map_err(|e| fail(format!("{e:?}")))?;
            let factor = vec![0.0; symbolic.len_val()];
            self.factor_entries = factor.len();
            self.factor_flops = cholesky_flops(&symbolic);
            self.symbolic_seconds += t0.elapsed().as_secs_f64();
            self.cholesky = Some(CholeskyWork {
                lower,
                symbolic,
                factor,
                stack: MemBuffer::new(StackReq::EMPTY),
                stack_key: (0, 0),
            });
        }
        Ok(self.cholesky.as_mut().expect("set above"))
    }

    /// Solves $\mathbf K \mathbf x = \mathbf b$ in place (`rhs` holds b, then x); `values` are the
    /// entries of `pat` as assembled; `rhs` may hold several right-hand sides,
    /// column-major (length a multiple of n).
    pub fn solve(
        &mut self,
        pat: &Pattern,
        values: &[f64],
        rhs: &mut [f64],
    ) -> Result<(), StepFailure> {
        let n = self.n;
        let ncols = rhs.len() / n.max(1);
        // faer runs on the caller's rayon pool with all its threads
        let par = Par::rayon(0);
        if self.use_cholesky() {
            let kind = self.kind;
            let w = self.cholesky_work(pat)?;
            // workspace for this many right-hand sides and threads, kept
            let key = (ncols.max(w.stack_key.0), par.degree());
            if key != w.stack_key {
                let req = w
                    .symbolic
                    .factorize_numeric_llt_scratch::<f64>(par, Default::default())
                    .or(w.symbolic.solve_in_place_scratch::<f64>(key.0, par));
                w.stack = MemBuffer::try_new(req).map_err(|e| StepFailure::Factorization {
                    reason: format!("Cholesky workspace: {e:?}"),
                })?;
                w.stack_key = key;
            }
            let a = w.lower.gather(values);
            let res = w.symbolic.factorize_numeric_llt::<f64>(
                &mut w.factor,
                a,
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut w.stack),
                Default::default(),
            );
            match res.map(|_| ()) {
                Ok(()) => {
                    LltRef::new(&w.symbolic, &w.factor).solve_in_place_with_conj(
                        Conj::No,
                        MatMut::from_column_major_slice_mut(rhs, n, ncols),
                        par,
                        MemStack::new(&mut w.stack),
                    );
                    self.factorizations.0 += 1;
                    return Ok(());
                }
                Err(e) => {
                    if kind == LinearSolverKind::Cholesky {
                        return Err(StepFailure::Factorization {
                            reason: format!("Cholesky: {e:?}"),
                        });
                    }
                    // Auto: this tangent is not positive definite (a Newton
                    // iterate far from equilibrium, or near a limit point):
                    // LU for this iteration only
                    self.cholesky_failures += 1;
                }
            }
        }
        if self.lu.is_none() {
            let t0 = Instant::now();
            let full = Gathered::new(pat, |_, _| true);
            let symbolic = SymbolicLu::try_new(full.symbolic.as_ref()).map_err(|e| {
                StepFailure::Factorization {
                    reason: format!("LU symbolic analysis: {e:?}"),
                }
            })?;
            self.symbolic_seconds += t0.elapsed().as_secs_f64();
            self.lu = Some((full, symbolic));
        }
        let (full, symbolic) = self.lu.as_mut().expect("set above");
        let f = Lu::try_new_with_symbolic(symbolic.clone(), full.gather(values)).map_err(|e| {
            StepFailure::Factorization {
                reason: format!("LU: {e:?}"),
            }
        })?;
        self.factorizations.1 += 1;
        f.solve_in_place(MatMut::from_column_major_slice_mut(rhs, n, ncols));
        Ok(())
    }
}

/// Operation count of a numeric Cholesky factorization: per supernode of
/// width $w$ with $p$ off-diagonal rows, $w^3/3$ for the diagonal block,
/// $w^2 p$ for the panel solve and $w p^2$ for the update of the ancestors
/// (multiply-adds counted as two operations); per column of a simplicial
/// factor with $c$ off-diagonal entries, $c^2 + 2c$.
pub fn cholesky_flops(symbolic: &SymbolicCholesky<u32>) -> f64 {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(sn) => (0..sn.n_supernodes())
            .map(|s| {
                let w = (sn.supernode_end()[s] - sn.supernode_begin()[s]) as f64;
                let p = sn.supernode(s).pattern().len() as f64;
                2.0 * (w * w * w / 3.0 + w * w * p + w * p * p)
            })
            .sum(),
        SymbolicCholeskyRaw::Simplicial(sp) => {
            let cp = sp.col_ptr();
            cp.windows(2)
                .map(|w| {
                    let c = (w[1] - w[0]) as f64 - 1.0;
                    c * c + 2.0 * c
                })
                .sum()
        }
    }
}

/// Node graph of the pattern without the couplings of constrained dofs: an
/// edge a-b when some free dof of a couples to some free dof of b.
fn free_node_graph(pat: &Pattern) -> NodeGraph {
    let nn = pat.n / 3;
    let mut g = NodeGraph {
        offsets: Vec::with_capacity(nn + 1),
        neighbours: Vec::new(),
    };
    g.offsets.push(0);
    for b in 0..nn {
        let free_b = (0..3).any(|c| !pat.constrained[3 * b + c]);
        if free_b {
            // the rows of column 3b are the 3x3 blocks of b's neighbours, in order
            let col = 3 * b;
            let rows = &pat.row_idx[pat.col_ptr[col] as usize..pat.col_ptr[col + 1] as usize];
            for blk in rows.chunks_exact(3) {
                let a = blk[0] as usize / 3;
                if a != b && (0..3).any(|c| !pat.constrained[3 * a + c]) {
                    g.neighbours.push(a as u32);
                }
            }
        }
        g.offsets.push(g.neighbours.len());
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_nonsymmetric_system_not_its_transpose() {
        // K = [[4, 1, 0], [2, 5, 1], [0, 3, 6]] stored by columns
        let col_ptr = vec![0u32, 2, 5, 7];
        let row_idx = vec![0u32, 1, 0, 1, 2, 1, 2];
        let vals = vec![4.0, 2.0, 1.0, 5.0, 3.0, 1.0, 6.0];
        let pat = Pattern::from_csc_for_tests(3, col_ptr, row_idx);
        let mut s =
            LinearSolver::new(&pat, LinearSolverKind::Lu, false, FillOrdering::Amd).unwrap();
        let x = [1.0, -2.0, 3.0];
        let mut b = vec![
            4.0 * x[0] + x[1],
            2.0 * x[0] + 5.0 * x[1] + x[2],
            3.0 * x[1] + 6.0 * x[2],
        ];
        s.solve(&pat, &vals, &mut b).unwrap();
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-13, "{b:?}");
        }
    }
}

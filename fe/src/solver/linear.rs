//! Sparse direct solves with faer: symbolic analysis once per pattern,
//! numeric refactorization per Newton iteration.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, Lu, SymbolicLlt, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{MatMut, Side};

use crate::assembly::global::Pattern;
use crate::error::StepFailure;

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

/// A reusable factorization context for one pattern.
pub struct LinearSolver {
    symbolic: SymbolicSparseColMat<u32>,
    llt: Option<SymbolicLlt<u32>>,
    lu: Option<SymbolicLu<u32>>,
    pub kind: LinearSolverKind,
    /// True when `Auto` chose Cholesky for this model.
    pub symmetric: bool,
}

impl LinearSolver {
    pub fn new(
        pat: &Pattern,
        kind: LinearSolverKind,
        symmetric: bool,
    ) -> Result<Self, StepFailure> {
        let symbolic = SymbolicSparseColMat::new_checked(
            pat.n,
            pat.n,
            pat.col_ptr.clone(),
            None,
            pat.row_idx.clone(),
        );
        Ok(Self {
            symbolic,
            llt: None,
            lu: None,
            kind,
            symmetric,
        })
    }

    fn use_cholesky(&self) -> bool {
        match self.kind {
            LinearSolverKind::Auto => self.symmetric,
            LinearSolverKind::Cholesky => true,
            LinearSolverKind::Lu => false,
        }
    }

    /// Solves $\mathbf K \mathbf x = \mathbf b$ in place (`rhs` holds b, then x); `rhs`
    /// may hold several right-hand sides, column-major (length a multiple of n).
    pub fn solve(&mut self, values: &[f64], rhs: &mut [f64]) -> Result<(), StepFailure> {
        let n = self.symbolic.nrows();
        let ncols = rhs.len() / n.max(1);
        let mat = SparseColMatRef::new(self.symbolic.as_ref(), values);
        if self.use_cholesky() {
            if self.llt.is_none() {
                self.llt = Some(
                    SymbolicLlt::try_new(self.symbolic.as_ref(), Side::Lower).map_err(|e| {
                        StepFailure::Factorization {
                            reason: format!("{e:?}"),
                        }
                    })?,
                );
            }
            match Llt::try_new_with_symbolic(self.llt.clone().expect("set"), mat, Side::Lower) {
                Ok(f) => {
                    f.solve_in_place(MatMut::from_column_major_slice_mut(rhs, n, ncols));
                    return Ok(());
                }
                Err(e) => {
                    if self.kind == LinearSolverKind::Cholesky {
                        return Err(StepFailure::Factorization {
                            reason: format!("Cholesky: {e:?}"),
                        });
                    }
                    // Auto: indefinite tangent (near a limit point): use LU from now on
                    self.symmetric = false;
                }
            }
        }
        if self.lu.is_none() {
            self.lu = Some(SymbolicLu::try_new(self.symbolic.as_ref()).map_err(|e| {
                StepFailure::Factorization {
                    reason: format!("{e:?}"),
                }
            })?);
        }
        let f = Lu::try_new_with_symbolic(self.lu.clone().expect("set"), mat).map_err(|e| {
            StepFailure::Factorization {
                reason: format!("LU: {e:?}"),
            }
        })?;
        f.solve_in_place(MatMut::from_column_major_slice_mut(rhs, n, ncols));
        Ok(())
    }
}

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
    /// Numeric factorizations done so far: (Cholesky, LU).
    pub factorizations: (usize, usize),
    /// Cholesky attempts that found the tangent not positive definite.
    pub cholesky_failures: usize,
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
            factorizations: (0, 0),
            cholesky_failures: 0,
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
                    self.factorizations.0 += 1;
                    f.solve_in_place(MatMut::from_column_major_slice_mut(rhs, n, ncols));
                    return Ok(());
                }
                Err(e) => {
                    if self.kind == LinearSolverKind::Cholesky {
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
        self.factorizations.1 += 1;
        f.solve_in_place(MatMut::from_column_major_slice_mut(rhs, n, ncols));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::SymbolicSparseColMat;

    #[test]
    fn lu_solves_nonsymmetric_system_not_its_transpose() {
        // K = [[4, 1, 0], [2, 5, 1], [0, 3, 6]] stored by columns
        let col_ptr = vec![0u32, 2, 5, 7];
        let row_idx = vec![0u32, 1, 0, 1, 2, 1, 2];
        let vals = vec![4.0, 2.0, 1.0, 5.0, 3.0, 1.0, 6.0];
        let symbolic = SymbolicSparseColMat::new_checked(3, 3, col_ptr, None, row_idx);
        let mut s = LinearSolver {
            symbolic,
            llt: None,
            lu: None,
            kind: LinearSolverKind::Lu,
            symmetric: false,
            factorizations: (0, 0),
            cholesky_failures: 0,
        };
        let x = [1.0, -2.0, 3.0];
        let mut b = vec![
            4.0 * x[0] + x[1],
            2.0 * x[0] + 5.0 * x[1] + x[2],
            3.0 * x[1] + 6.0 * x[2],
        ];
        s.solve(&vals, &mut b).unwrap();
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-13, "{b:?}");
        }
    }
}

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

use rayon::prelude::*;

use crate::assembly::global::Pattern;
use crate::error::StepFailure;
use crate::solver::ordering::{self, FillOrdering, NodeGraph};

/// Which factorization to use for the tangent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearSolverKind {
    /// Cholesky when the tangent is symmetric (no follower pressure, or
    /// follower pressure only on surfaces whose boundary is fully fixed,
    /// see [`crate::element::quad4`]); LU otherwise. Where Cholesky finds
    /// the matrix not positive definite, Bunch-Kaufman LBL^T on the same
    /// symbolic factor (kept if its solve's relative residual is below
    /// 1e-10), else LU.
    Auto,
    /// Sparse Cholesky of the lower triangle (the tangent must be symmetric
    /// positive definite; the upper triangle is ignored).
    Cholesky,
    /// Sparse LU with partial pivoting (any tangent).
    Lu,
}

/// Reuse of the Cholesky factor $\mathbf L_0\mathbf L_0^T = \mathbf K_0$ of an earlier tangent: the
/// system $\mathbf K\mathbf x = \mathbf b$ of the current tangent is solved by conjugate gradients
/// preconditioned with $\mathbf K_0^{-1}$ (two triangular solves per iteration), a Newton
/// step to the given tolerance at the cost of a few solves instead of a factorization.
/// The error contracts per iteration at least like $\|\mathbf I - \mathbf K_0^{-1}\mathbf K\|$, so
/// while the tangent changes little between Newton iterations CG converges in a
/// few iterations; when it does not converge in `max_iterations` (or $\mathbf K$ is
/// found indefinite) the current tangent is factored and solved directly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorReuse {
    /// Tightest relative residual $\|\mathbf K\mathbf x - \mathbf b\| / \|\mathbf b\|$ CG iterates to, in (0, 1e-3].
    pub tolerance: f64,
    /// Loosest relative residual accepted when the caller allows it
    /// (inexact Newton), in [tolerance, 0.5].
    pub max_forcing: f64,
    /// Conjugate-gradient iterations before refactoring, in [1, 1000]; also
    /// capped so that CG costs no more than a factorization (operation count).
    pub max_iterations: usize,
}

impl Default for FactorReuse {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_forcing: 1e-2,
            max_iterations: 30,
        }
    }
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

    /// The full pattern without constrained couplings, each value taken from
    /// the lower triangle: the symmetric matrix that Cholesky of the lower
    /// triangle factors.
    fn symmetric(pat: &Pattern) -> Self {
        let mut g = Self::new(pat, |_, _| true);
        let cp = g.symbolic.col_ptr().to_vec();
        let ri = g.symbolic.row_idx().to_vec();
        for col in 0..pat.n {
            for k in cp[col] as usize..cp[col + 1] as usize {
                let row = ri[k] as usize;
                if row < col {
                    // mirrored entry (col, row) lives in column `row`
                    let (s, e) = (pat.col_ptr[row] as usize, pat.col_ptr[row + 1] as usize);
                    let off = pat.row_idx[s..e]
                        .binary_search(&(col as u32))
                        .expect("pattern is structurally symmetric");
                    g.source[k] = (s + off) as u32;
                }
            }
        }
        g
    }

    /// y = A x (A symmetric: column j dotted with x gives row j).
    fn symmetric_product(&self, x: &[f64], y: &mut [f64]) {
        let cp = self.symbolic.col_ptr();
        let ri = self.symbolic.row_idx();
        let v = &self.values;
        y.par_iter_mut()
            .with_min_len(1024)
            .enumerate()
            .for_each(|(j, yj)| {
                let (s, e) = (cp[j] as usize, cp[j + 1] as usize);
                *yj = ri[s..e]
                    .iter()
                    .zip(&v[s..e])
                    .map(|(&r, &a)| a * x[r as usize])
                    .sum();
            });
    }

    /// The symmetric operator of `slot` (built on first use, see
    /// [`Gathered::symmetric`]) holding the values of `assembled`.
    fn symmetric_of<'a>(
        slot: &'a mut Option<Gathered>,
        pat: &Pattern,
        assembled: &[f64],
    ) -> &'a Gathered {
        let op = slot.get_or_insert_with(|| Gathered::symmetric(pat));
        op.gather(assembled);
        op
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
    /// The current tangent for conjugate gradients (built on first reuse).
    operator: Option<Gathered>,
    /// True when `factor` holds a valid factorization (of some earlier tangent).
    factor_valid: bool,
    /// CG vectors: residual, preconditioned residual, direction, K direction,
    /// the right-hand side kept for a fallback to refactoring.
    cg: [Vec<f64>; 5],
    symbolic: SymbolicCholesky<u32>,
    factor: Vec<f64>,
    /// Bunch-Kaufman LBL^T extras (a symmetric indefinite tangent): the
    /// block-diagonal subdiagonal and the intranode pivoting permutation.
    subdiag: Vec<f64>,
    pivot_forward: Vec<u32>,
    pivot_inverse: Vec<u32>,
    stack: MemBuffer,
    /// (right-hand sides, threads) the workspace was sized for.
    stack_key: (usize, usize),
}

impl CholeskyWork {
    /// True if `x` (column-major, as many columns as `b`, which `cg[4]`
    /// holds) solves the symmetric tangent `values` to a relative residual
    /// of 1e-10 per column.
    fn solved_accurately(&mut self, pat: &Pattern, values: &[f64], x: &[f64]) -> bool {
        let n = pat.n;
        let op = Gathered::symmetric_of(&mut self.operator, pat, values);
        let [y, _, _, _, b] = &mut self.cg;
        y.resize(n, 0.0);
        x.chunks(n).zip(b.chunks(n)).all(|(xj, bj)| {
            op.symmetric_product(xj, y);
            let r2: f64 = y.iter().zip(bj).map(|(a, c)| (c - a) * (c - a)).sum();
            let b2: f64 = bj.iter().map(|c| c * c).sum();
            r2.is_finite() && r2 <= 1e-20 * b2
        })
    }

    /// Preconditioned conjugate gradients on the current tangent `values`
    /// with the stored factor, column by column of `rhs`. Returns the total
    /// iterations, or `None` (with `rhs` unchanged) if a column did not
    /// converge or the tangent showed a non-positive curvature.
    fn conjugate_gradients(
        &mut self,
        pat: &Pattern,
        values: &[f64],
        rhs: &mut [f64],
        tolerance: f64,
        max_iterations: usize,
        par: Par,
    ) -> Option<usize> {
        let n = pat.n;
        let op = Gathered::symmetric_of(&mut self.operator, pat, values);
        let [r, z, p, q, saved] = &mut self.cg;
        for v in [&mut *r, &mut *z, &mut *p, &mut *q] {
            v.resize(n, 0.0);
        }
        saved.clear();
        saved.extend_from_slice(rhs);
        let llt = LltRef::new(&self.symbolic, &self.factor);
        let stack = &mut self.stack;
        let mut precondition = |r: &[f64], z: &mut [f64]| {
            z.copy_from_slice(r);
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(z, n, 1),
                par,
                MemStack::new(stack),
            );
        };
        let mut total = 0;
        for (x, b) in rhs.chunks_exact_mut(n).zip(saved.chunks_exact(n)) {
            let bnorm = dot(b, b).sqrt();
            x.iter_mut().for_each(|v| *v = 0.0);
            if bnorm == 0.0 {
                continue;
            }
            r.copy_from_slice(b);
            precondition(r, z);
            p.copy_from_slice(z);
            let mut rz = dot(r, z);
            let mut converged = false;
            for _ in 0..max_iterations {
                total += 1;
                op.symmetric_product(p, q);
                let curvature = dot(p, q);
                if curvature.is_nan() || curvature <= 0.0 {
                    break;
                }
                let alpha = rz / curvature;
                for i in 0..n {
                    x[i] += alpha * p[i];
                    r[i] -= alpha * q[i];
                }
                if dot(r, r).sqrt() <= tolerance * bnorm {
                    converged = true;
                    break;
                }
                precondition(r, z);
                let rz_next = dot(r, z);
                let beta = rz_next / rz;
                rz = rz_next;
                for i in 0..n {
                    p[i] = z[i] + beta * p[i];
                }
            }
            if !converged {
                rhs.copy_from_slice(saved);
                return None;
            }
        }
        Some(total)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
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
    /// Preconditioned CG with an earlier factor before refactoring (`None`: factor every solve).
    pub reuse: Option<FactorReuse>,
    /// Solves done by CG with an earlier factor, and their CG iterations.
    pub reused_solves: usize,
    pub cg_iterations: usize,
    /// Wall time of numeric factorizations with their direct solves, and of
    /// CG solves (failed attempts included) [s].
    pub factor_seconds: f64,
    pub cg_seconds: f64,
    /// True when `Auto` chose Cholesky for this model.
    pub symmetric: bool,
    /// Numeric factorizations done so far: (Cholesky, LU, LBL^T).
    pub factorizations: (usize, usize, usize),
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
        reuse: Option<FactorReuse>,
    ) -> Result<Self, StepFailure> {
        Ok(Self {
            reuse,
            reused_solves: 0,
            cg_iterations: 0,
            factor_seconds: 0.0,
            cg_seconds: 0.0,
            n: pat.n,
            graph: free_node_graph(pat),
            ordering,
            cholesky: None,
            lu: None,
            kind,
            symmetric,
            factorizations: (0, 0, 0),
            cholesky_failures: 0,
            symbolic_seconds: 0.0,
            factor_entries: 0,
            factor_flops: 0.0,
        })
    }

    /// A solver of the same kind for the (grown) pattern `pat`, with this
    /// one's counters; its ordering and symbolic analysis are redone.
    pub fn rebuilt_for(&self, pat: &Pattern) -> Result<Self, StepFailure> {
        let mut s = Self::new(pat, self.kind, self.symmetric, self.ordering, self.reuse)?;
        s.reused_solves = self.reused_solves;
        s.cg_iterations = self.cg_iterations;
        s.factor_seconds = self.factor_seconds;
        s.cg_seconds = self.cg_seconds;
        s.factorizations = self.factorizations;
        s.cholesky_failures = self.cholesky_failures;
        s.symbolic_seconds = self.symbolic_seconds;
        Ok(s)
    }

    fn use_cholesky(&self) -> bool {
        match self.kind {
            LinearSolverKind::Auto => self.symmetric,
            LinearSolverKind::Cholesky => true,
            LinearSolverKind::Lu => false,
        }
    }

    /// Drops the numeric factor (the next Cholesky solve refactors), so that
    /// a solve does not depend on the solver's history.
    pub fn forget_factor(&mut self) {
        if let Some(w) = self.cholesky.as_mut() {
            w.factor_valid = false;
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
                operator: None,
                factor_valid: false,
                cg: Default::default(),
                subdiag: vec![0.0; self.n],
                pivot_forward: vec![0; self.n],
                pivot_inverse: vec![0; self.n],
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
    /// column-major (length a multiple of n). A direct solve is exact; an
    /// iterative one (factor reuse) stops at [`FactorReuse::tolerance`].
    pub fn solve(
        &mut self,
        pat: &Pattern,
        values: &[f64],
        rhs: &mut [f64],
    ) -> Result<(), StepFailure> {
        self.solve_to(pat, values, rhs, 0.0)
    }

    /// [`Self::solve`], where an iterative solve may stop at the relative
    /// residual `forcing` (the forcing term of an inexact Newton method),
    /// though not above [`FactorReuse::max_forcing`] nor below
    /// [`FactorReuse::tolerance`].
    pub fn solve_to(
        &mut self,
        pat: &Pattern,
        values: &[f64],
        rhs: &mut [f64],
        forcing: f64,
    ) -> Result<(), StepFailure> {
        let n = self.n;
        let ncols = rhs.len() / n.max(1);
        // faer runs on the caller's rayon pool with all its threads
        let par = Par::rayon(0);
        if self.use_cholesky() {
            let kind = self.kind;
            self.cholesky_work(pat)?;
            let w = self.cholesky.as_mut().expect("analyzed above");
            // workspace for this many right-hand sides and threads, kept
            let key = (ncols.max(w.stack_key.0), par.degree());
            if key != w.stack_key {
                let req = w
                    .symbolic
                    .factorize_numeric_llt_scratch::<f64>(par, Default::default())
                    .or(w
                        .symbolic
                        .factorize_numeric_intranode_lblt_scratch::<f64>(par, Default::default()))
                    .or(w.symbolic.solve_in_place_scratch::<f64>(key.0, par));
                w.stack = MemBuffer::try_new(req).map_err(|e| StepFailure::Factorization {
                    reason: format!("Cholesky workspace: {e:?}"),
                })?;
                w.stack_key = key;
            }
            if let (Some(reuse), true) = (self.reuse, w.factor_valid) {
                let tol = forcing.min(reuse.max_forcing).max(reuse.tolerance);
                // never spend more on CG than a refactorization would cost: a
                // CG iteration streams the factor twice and the matrix once, at
                // about a tenth of the dense-kernel rate of the factorization
                // (an operation-count budget, so results do not depend on timing)
                let per_iteration =
                    10.0 * (4.0 * w.factor.len() as f64 + 2.0 * w.lower.values.len() as f64);
                let affordable = (self.factor_flops / per_iteration) as usize;
                let budget = reuse.max_iterations.min(affordable.max(2));
                let t0 = Instant::now();
                let result = w.conjugate_gradients(pat, values, rhs, tol, budget, par);
                self.cg_seconds += t0.elapsed().as_secs_f64();
                match result {
                    Some(iterations) => {
                        self.reused_solves += 1;
                        self.cg_iterations += iterations;
                        return Ok(());
                    }
                    None => {
                        // not converged: rhs was restored, refactor below
                        self.cg_iterations += budget;
                    }
                }
            }
            let t0 = Instant::now();
            let a = w.lower.gather(values);
            w.factor_valid = false;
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
                    w.factor_valid = true;
                    LltRef::new(&w.symbolic, &w.factor).solve_in_place_with_conj(
                        Conj::No,
                        MatMut::from_column_major_slice_mut(rhs, n, ncols),
                        par,
                        MemStack::new(&mut w.stack),
                    );
                    self.factorizations.0 += 1;
                    self.factor_seconds += t0.elapsed().as_secs_f64();
                    return Ok(());
                }
                Err(e) => {
                    if kind == LinearSolverKind::Cholesky {
                        return Err(StepFailure::Factorization {
                            reason: format!("Cholesky: {e:?}"),
                        });
                    }
                    // Auto: this tangent is not positive definite (a Newton
                    // iterate far from equilibrium, near a limit point, or a
                    // pressure load stiffer than the wall): the symmetric
                    // indefinite LBL^T on the same symbolic factor, about a
                    // tenth of an LU; LU if its solve is not accurate
                    self.cholesky_failures += 1;
                    w.cg[4].clear();
                    w.cg[4].extend_from_slice(rhs);
                    let a = w.lower.gather(values);
                    let f = w.symbolic.factorize_numeric_intranode_lblt::<f64>(
                        &mut w.factor,
                        &mut w.subdiag,
                        &mut w.pivot_forward,
                        &mut w.pivot_inverse,
                        a,
                        Side::Lower,
                        par,
                        MemStack::new(&mut w.stack),
                        Default::default(),
                    );
                    f.solve_in_place_with_conj(
                        Conj::No,
                        MatMut::from_column_major_slice_mut(rhs, n, ncols),
                        par,
                        MemStack::new(&mut w.stack),
                    );
                    if w.solved_accurately(pat, values, rhs) {
                        self.factorizations.2 += 1;
                        self.factor_seconds += t0.elapsed().as_secs_f64();
                        return Ok(());
                    }
                    rhs.copy_from_slice(&w.cg[4]);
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
        let t0 = Instant::now();
        let (full, symbolic) = self.lu.as_mut().expect("set above");
        let f = Lu::try_new_with_symbolic(symbolic.clone(), full.gather(values)).map_err(|e| {
            StepFailure::Factorization {
                reason: format!("LU: {e:?}"),
            }
        })?;
        self.factorizations.1 += 1;
        f.solve_in_place(MatMut::from_column_major_slice_mut(rhs, n, ncols));
        self.factor_seconds += t0.elapsed().as_secs_f64();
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
            LinearSolver::new(&pat, LinearSolverKind::Lu, false, FillOrdering::Amd, None).unwrap();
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

    #[test]
    fn symmetric_indefinite_tangent_is_solved_by_lblt_not_lu() {
        // K = [[1, 2, 0], [2, 1, 1], [0, 1, -3]]: symmetric, eigenvalues of both signs
        let col_ptr = vec![0u32, 2, 5, 7];
        let row_idx = vec![0u32, 1, 0, 1, 2, 1, 2];
        let vals = vec![1.0, 2.0, 2.0, 1.0, 1.0, 1.0, -3.0];
        let pat = Pattern::from_csc_for_tests(3, col_ptr, row_idx);
        let mut s =
            LinearSolver::new(&pat, LinearSolverKind::Auto, true, FillOrdering::Amd, None).unwrap();
        let x = [1.0, -2.0, 3.0];
        let mut b = vec![
            x[0] + 2.0 * x[1],
            2.0 * x[0] + x[1] + x[2],
            x[1] - 3.0 * x[2],
        ];
        s.solve(&pat, &vals, &mut b).unwrap();
        assert_eq!(s.factorizations, (0, 0, 1), "Cholesky fails, LBL^T is kept");
        assert_eq!(s.cholesky_failures, 1);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-13, "{b:?}");
        }
    }
}

//! Sparse symmetric positive-definite solves for the pose graph's normal equations: a thin
//! wrapper over `faer`'s sparse Cholesky (AMD fill-reducing ordering, supernodal numeric
//! factorization), with the symbolic analysis reusable while the sparsity pattern is the
//! same (all Gauss-Newton iterations of one optimisation, and marginal queries after it).

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use faer::{Mat, Side};

use crate::error::{Result, SlamError};

/// The pattern of a symmetric matrix's upper triangle (duplicates are summed) and its
/// symbolic Cholesky analysis.
#[derive(Debug, Clone)]
pub(crate) struct Pattern {
    n: usize,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    llt: SymbolicLlt<usize>,
}

impl Pattern {
    /// Analyses the upper-triangle entries `(row, col)` (row <= col) of an `n` x `n` matrix.
    pub(crate) fn new(n: usize, entries: &[(usize, usize)]) -> Result<Pattern> {
        let pairs: Vec<Pair<usize, usize>> =
            entries.iter().map(|&(r, c)| Pair::new(r, c)).collect();
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
            .map_err(|e| SlamError::Singular(format!("sparse pattern: {e:?}")))?;
        let llt = SymbolicLlt::try_new(symbolic.as_ref(), Side::Upper)
            .map_err(|e| SlamError::Singular(format!("symbolic Cholesky: {e:?}")))?;
        Ok(Pattern {
            n,
            symbolic,
            argsort,
            llt,
        })
    }

    /// Factorizes the matrix whose entries, in the order given to [`Pattern::new`], are `values`.
    pub(crate) fn factorize(&self, values: &[f64]) -> Result<Factor> {
        let mat = SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .map_err(|e| SlamError::Singular(format!("sparse values: {e:?}")))?;
        let llt = Llt::try_new_with_symbolic(self.llt.clone(), mat.as_ref(), Side::Upper)
            .map_err(|e| SlamError::Singular(format!("{e}")))?;
        Ok(Factor { n: self.n, llt })
    }
}

/// A numeric Cholesky factorization `H = L L^T`.
#[derive(Debug, Clone)]
pub(crate) struct Factor {
    n: usize,
    llt: Llt<usize, f64>,
}

impl Factor {
    /// Solves `H x = b` in place.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let mut m = Mat::<f64>::from_fn(self.n, 1, |i, _| b[i]);
        self.llt.solve_in_place(m.as_mut());
        for (i, v) in b.iter_mut().enumerate() {
            *v = m[(i, 0)];
        }
    }

    /// Columns `cols` of `H^-1` (an `n` x `cols.len()` matrix, column-major).
    pub(crate) fn inverse_columns(&self, cols: &[usize]) -> Mat<f64> {
        let mut m = Mat::<f64>::zeros(self.n, cols.len());
        for (k, &c) in cols.iter().enumerate() {
            m[(c, k)] = 1.0;
        }
        self.llt.solve_in_place(m.as_mut());
        m
    }
}

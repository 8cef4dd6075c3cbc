//! The one linear solver: a sparse Cholesky factor L L^T (nalgebra-sparse's), for the statics,
//! the start and every step of a run.

use alloc::vec::Vec;

use nalgebra::DVector;
use nalgebra_sparse::CscMatrix;
use nalgebra_sparse::factorization::CscCholesky;

/// A Cholesky factor with the reciprocals of L's diagonal.
///
/// Two substitution orders, kept because the golden hashes pin both (tests/fe_golden.rs;
/// using one for everything moves every bit of every run):
/// - [`Factor::solve`], every step's: nalgebra-sparse's own solve divides by the diagonal, and
///   each division lies on the triangular solve's dependency chain (one row needs the row
///   before); multiplying by the reciprocal made the whole run about a fifth faster.
/// - [`Factor::solve_dividing`], nalgebra-sparse's own solve: the statics and a run's start.
pub(crate) struct Factor {
    chol: CscCholesky<f64>,
    inv_diag: Vec<f64>,
}

impl Factor {
    /// The factor of `m`, or None if `m` is not positive definite.
    pub(crate) fn new(m: &CscMatrix<f64>) -> Option<Self> {
        let chol = CscCholesky::factor(m).ok()?;
        let l = chol.l();
        let (offsets, rows, values) = (l.col_offsets(), l.row_indices(), l.values());
        // L's columns hold sorted rows from the diagonal down: the diagonal comes first.
        let inv_diag = (0..l.ncols())
            .map(|j| {
                debug_assert_eq!(rows[offsets[j]], j);
                1.0 / values[offsets[j]]
            })
            .collect();
        Some(Factor { chol, inv_diag })
    }

    /// x with L L^T x = rhs, multiplying by the diagonal's reciprocals.
    pub(crate) fn solve(&self, rhs: &DVector<f64>) -> DVector<f64> {
        let mut x = rhs.clone();
        let l = self.chol.l();
        let (offsets, rows, values) = (l.col_offsets(), l.row_indices(), l.values());
        let n = x.len();
        // L y = rhs, column by column.
        for j in 0..n {
            let xj = x[j] * self.inv_diag[j];
            x[j] = xj;
            for k in offsets[j] + 1..offsets[j + 1] {
                x[rows[k]] -= values[k] * xj;
            }
        }
        // L^T x = y, row by row from the bottom; the nearest row, just solved, is taken last.
        for i in (0..n).rev() {
            let mut s = x[i];
            for k in (offsets[i] + 1..offsets[i + 1]).rev() {
                s -= values[k] * x[rows[k]];
            }
            x[i] = s * self.inv_diag[i];
        }
        x
    }

    /// x with L L^T x = rhs, by nalgebra-sparse's solve (dividing by the diagonal).
    pub(crate) fn solve_dividing(&self, rhs: &DVector<f64>) -> DVector<f64> {
        let mut x = rhs.clone();
        let n = x.len();
        self.chol
            .solve_mut(nalgebra::DMatrixViewMut::from_slice(x.as_mut_slice(), n, 1));
        x
    }
}

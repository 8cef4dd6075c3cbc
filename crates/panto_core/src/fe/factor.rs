//! The statics' linear solver: a sparse Cholesky factor L L^T (nalgebra-sparse's), for the
//! static state, the elasticity and a run's start. A run's every step solves on the band
//! instead (`band`).

use nalgebra::DVector;
use nalgebra_sparse::CscMatrix;
use nalgebra_sparse::factorization::CscCholesky;

/// A sparse Cholesky factor.
pub(crate) struct Factor {
    chol: CscCholesky<f64>,
}

impl Factor {
    /// The factor of `m`, or None if `m` is not positive definite.
    pub(crate) fn new(m: &CscMatrix<f64>) -> Option<Self> {
        Some(Factor {
            chol: CscCholesky::factor(m).ok()?,
        })
    }

    /// x with L L^T x = rhs (nalgebra-sparse's solve, dividing by the diagonal).
    pub(crate) fn solve(&self, rhs: &DVector<f64>) -> DVector<f64> {
        let mut x = rhs.clone();
        let n = x.len();
        self.chol
            .solve_mut(nalgebra::DMatrixViewMut::from_slice(x.as_mut_slice(), n, 1));
        x
    }
}

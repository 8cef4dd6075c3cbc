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
    /// L below its diagonal as a dense band, column by column (`band[j B + k - 1]` =
    /// L[j + k, j], zero where L has no entry), when its half-bandwidth B is at most
    /// [`MAX_BAND`]: the catenary numbered node by node has B = 5.
    band: Option<(usize, Vec<f64>)>,
}

/// The widest band [`Factor::solve`] runs as a band.
const MAX_BAND: usize = 8;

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
        let width = (0..l.ncols())
            .map(|j| {
                rows[offsets[j]..offsets[j + 1]]
                    .last()
                    .map_or(0, |&r| r - j)
            })
            .max()
            .unwrap_or(0);
        let band = (1..=MAX_BAND).contains(&width).then(|| {
            let mut b = alloc::vec![0.0; l.ncols() * width];
            for j in 0..l.ncols() {
                for k in offsets[j] + 1..offsets[j + 1] {
                    b[j * width + rows[k] - j - 1] = values[k];
                }
            }
            (width, b)
        });
        Some(Factor {
            chol,
            inv_diag,
            band,
        })
    }

    /// x with L L^T x = rhs, multiplying by the diagonal's reciprocals. A banded L runs the
    /// same operations in the same order over its dense band (the band's zeros subtract
    /// nothing), with no index lookups: the same bits, faster.
    pub(crate) fn solve(&self, rhs: &DVector<f64>) -> DVector<f64> {
        match &self.band {
            Some((5, b)) => self.solve_band::<5>(rhs, b),
            Some((4, b)) => self.solve_band::<4>(rhs, b),
            Some((6, b)) => self.solve_band::<6>(rhs, b),
            Some((7, b)) => self.solve_band::<7>(rhs, b),
            Some((8, b)) => self.solve_band::<8>(rhs, b),
            Some((3, b)) => self.solve_band::<3>(rhs, b),
            Some((2, b)) => self.solve_band::<2>(rhs, b),
            Some((1, b)) => self.solve_band::<1>(rhs, b),
            _ => self.solve_sparse(rhs),
        }
    }

    /// [`Factor::solve`] over a band of half-width B.
    fn solve_band<const B: usize>(&self, rhs: &DVector<f64>, band: &[f64]) -> DVector<f64> {
        let mut x = rhs.clone();
        let n = x.len();
        let xs = x.as_mut_slice();
        let inv = &self.inv_diag;
        // L y = rhs, column by column (as the sparse loop, rows in increasing order).
        for j in 0..n {
            let xj = xs[j] * inv[j];
            xs[j] = xj;
            let col = &band[j * B..j * B + B];
            if j + B < n {
                for k in 0..B {
                    xs[j + 1 + k] -= col[k] * xj;
                }
            } else {
                for k in 0..n - 1 - j {
                    xs[j + 1 + k] -= col[k] * xj;
                }
            }
        }
        // L^T x = y, row by row from the bottom, the farthest row first.
        for i in (0..n).rev() {
            let mut s = xs[i];
            let col = &band[i * B..i * B + B];
            let last = B.min(n - 1 - i);
            for k in (0..last).rev() {
                s -= col[k] * xs[i + 1 + k];
            }
            xs[i] = s * inv[i];
        }
        x
    }

    /// [`Factor::solve`] on nalgebra-sparse's CSC factor.
    fn solve_sparse(&self, rhs: &DVector<f64>) -> DVector<f64> {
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

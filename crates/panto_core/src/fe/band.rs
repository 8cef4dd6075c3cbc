//! The run's linear algebra on the catenary's band.
//!
//! Numbered node by node (four degrees of freedom a node, elements between neighbouring
//! nodes, droppers within a node), every matrix of the catenary couples a degree of freedom
//! only with those at most [`HALF_BAND`] rows away. So a run keeps its matrices as dense
//! diagonals and its factor as dense rows, with no index lookups:
//! - [`SymBand`]: a symmetric band by diagonals; [`band_product`] takes its product with a
//!   vector, every diagonal in one pass of SIMD lanes;
//! - [`BandCholesky`]: L D L^T (L unit lower triangular), so each row of a substitution
//!   costs one fused multiply-add on the chain of dependent rows and no scaling (the solve is
//!   bound by that chain: 2 n rows, one after the other, about 4 cycles each).
//!
//! Every product and substitution is a fused multiply-add (`f64::mul_add`: one rounding on
//! every CPU), compiled with FMA where the CPU has it (multiversion), so the bits do not depend
//! on the machine.

use alloc::vec::Vec;

use multiversion::multiversion;
use nalgebra_sparse::CscMatrix;

/// The widest coupling between two unknowns of the catenary numbered node by node: an
/// element joins a node's height to the next node's slope, 5 rows on.
pub(crate) const HALF_BAND: usize = 5;
const B: usize = HALF_BAND;
// The substitution names its window's registers one by one.
const _: () = assert!(B == 5);

/// A symmetric matrix of order n and half-bandwidth at most [`HALF_BAND`], by diagonals:
/// `diag[k][i]` = A[i, i + k], zero where i + k >= n.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SymBand {
    n: usize,
    diag: [Vec<f64>; B + 1],
}

impl SymBand {
    /// The band of `m` (symmetric, its entries read from the upper triangle), or the
    /// half-bandwidth of `m` if it is wider than [`HALF_BAND`].
    pub(crate) fn from_csc(m: &CscMatrix<f64>) -> Result<Self, usize> {
        let n = m.nrows();
        let width = m
            .triplet_iter()
            .map(|(row, col, _)| row.abs_diff(col))
            .max()
            .unwrap_or(0);
        if width > B {
            return Err(width);
        }
        let mut diag: [Vec<f64>; B + 1] = core::array::from_fn(|_| alloc::vec![0.0; n]);
        for (row, col, &v) in m.triplet_iter().filter(|(row, col, _)| row <= col) {
            diag[col - row][row] = v;
        }
        Ok(SymBand { n, diag })
    }

    /// a X + b Y on the same order.
    pub(crate) fn combined(a: f64, x: &SymBand, b: f64, y: &SymBand) -> SymBand {
        debug_assert_eq!(x.n, y.n);
        SymBand {
            n: x.n,
            diag: core::array::from_fn(|k| {
                x.diag[k]
                    .iter()
                    .zip(&y.diag[k])
                    .map(|(&xv, &yv)| a * xv + b * yv)
                    .collect()
            }),
        }
    }

    /// Entry (i, j) = entry (j, i); `i` and `j` must lie within the band.
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        self.diag[i.abs_diff(j)][i.min(j)]
    }

    /// Sets entries (i, j) and (j, i) to v; `i` and `j` must lie within the band.
    pub(crate) fn set(&mut self, i: usize, j: usize, v: f64) {
        self.diag[i.abs_diff(j)][i.min(j)] = v;
    }
}

/// out = A x [units of the product]; `out` and `x` have the order of A.
pub(crate) fn band_product(a: &SymBand, x: &[f64], out: &mut [f64]) {
    assert!(x.len() == a.n && out.len() == a.n);
    band_product_kernel(&a.diag, x, out);
}

#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn band_product_kernel(a: &[Vec<f64>; B + 1], x: &[f64], out: &mut [f64]) {
    let n = out.len();
    // Row i gathers, in a fixed order: the main diagonal, then for each k the entry above
    // (A[i, i+k] x[i+k]) and the one below (A[i-k, i] x[i-k]). Rows with all 2 B + 1 terms
    // run as one pass of SIMD lanes; the B rows at each end, whose terms past the matrix are
    // left out, run one by one in the same order, so the bits do not depend on where a row
    // falls.
    let edge = |i: usize| {
        let mut v = a[0][i] * x[i];
        for k in 1..=B {
            if i + k < n {
                v = a[k][i].mul_add(x[i + k], v);
            }
            if i >= k {
                v = a[k][i - k].mul_add(x[i - k], v);
            }
        }
        v
    };
    if n <= 2 * B {
        for (i, o) in out.iter_mut().enumerate() {
            *o = edge(i);
        }
        return;
    }
    let m = n - 2 * B;
    // Row B + r for r < m: the slices below are all m long, so the loop has no bounds checks.
    let x0 = &x[B..B + m];
    let above: [(&[f64], &[f64]); B] = core::array::from_fn(|j| {
        let k = j + 1;
        (&a[k][B..B + m], &x[B + k..B + k + m])
    });
    let below: [(&[f64], &[f64]); B] = core::array::from_fn(|j| {
        let k = j + 1;
        (&a[k][B - k..B - k + m], &x[B - k..B - k + m])
    });
    let a0 = &a[0][B..B + m];
    let inner = &mut out[B..B + m];
    for r in 0..m {
        let mut v = a0[r] * x0[r];
        for j in 0..B {
            v = above[j].0[r].mul_add(above[j].1[r], v);
            v = below[j].0[r].mul_add(below[j].1[r], v);
        }
        inner[r] = v;
    }
    for i in (0..B).chain(n - B..n) {
        out[i] = edge(i);
    }
}

/// The factor L D L^T of a [`SymBand`] (L unit lower triangular, D diagonal), kept as the
/// substitutions read it: `neg_low[i][k - 1]` = -L[i, i - k] (B rows of zeros past the end),
/// `inv_d[i]` = 1 / D_i. Then
/// - L y = b: y_i = b_i + sum over k of `neg_low[i][k - 1]` y_{i-k};
/// - z = y / D, entry by entry, off the chain;
/// - L^T x = z: x_i = z_i + sum over k of `neg_low[i + k][k - 1]` x_{i+k}.
///
/// Each row of either chain waits on one fused multiply-add, with no scaling (a Cholesky
/// L L^T divides, or multiplies by a reciprocal, on the chain; this one does not), and the
/// factor is 6 numbers a row, so a step's matrices and vectors stay in L2.
#[derive(Debug, Clone)]
pub(crate) struct BandCholesky {
    /// D, kept for [`BandCholesky::refactor_from`].
    d: Vec<f64>,
    inv_d: Vec<f64>,
    neg_low: Vec<[f64; B]>,
}

impl BandCholesky {
    /// The factor of `a`, or None if `a` is not positive definite (a pivot not positive, or
    /// not finite).
    pub(crate) fn new(a: &SymBand) -> Option<Self> {
        let n = a.n;
        let mut f = BandCholesky {
            d: alloc::vec![0.0; n],
            inv_d: alloc::vec![0.0; n],
            neg_low: alloc::vec![[0.0; B]; n + B],
        };
        f.refactor_from(a, 0).then_some(f)
    }

    /// Refactors for `a` from row `from` on; the rows before `from` must be those of the
    /// matrix the factor was made for (a row of L D L^T depends only on the rows above it),
    /// and come out as a whole factorisation's, bit for bit. False if `a` is not positive
    /// definite (the factor is then not to be used).
    pub(crate) fn refactor_from(&mut self, a: &SymBand, from: usize) -> bool {
        let (d, inv_d, neg_low) = (&mut self.d, &mut self.inv_d, &mut self.neg_low);
        for i in from..a.n {
            let reach = B.min(i);
            // row[k - 1] = L[i, i - k].
            let mut row = [0.0; B];
            for k in (1..=reach).rev() {
                let j = i - k;
                // L[i, j] D_j = A[i, j] - sum over the columns c = i - m < j both rows
                // reach of L[i, c] D_c L[j, c], with L[j, c] = -neg_low[j][m - k - 1].
                let mut s = a.diag[k][j];
                for m in k + 1..=reach {
                    s += row[m - 1] * d[i - m] * neg_low[j][m - k - 1];
                }
                // A product with 1 / D_j, not a division: the row's entries wait on each
                // other, and a division takes four times a multiplication's latency.
                row[k - 1] = s * inv_d[j];
            }
            let mut pivot = a.diag[0][i];
            for k in 1..=reach {
                pivot -= row[k - 1] * row[k - 1] * d[i - k];
            }
            if !(pivot > 0.0 && pivot.is_finite()) {
                return false;
            }
            d[i] = pivot;
            inv_d[i] = 1.0 / pivot;
            neg_low[i] = row.map(|l| -l);
        }
        true
    }

    /// Order.
    pub(crate) fn order(&self) -> usize {
        self.inv_d.len()
    }

    /// x with L L^T x = b; `x` and `b` have the factor's order.
    pub(crate) fn solve(&self, b: &[f64], x: &mut [f64]) {
        self.solve_plus(b, &alloc::vec![0.0; b.len()], x);
    }

    /// x = base + A^-1 b (`base` added as the back substitution stores each row: no pass of
    /// its own); every slice has the factor's order.
    pub(crate) fn solve_plus(&self, b: &[f64], base: &[f64], x: &mut [f64]) {
        let n = self.order();
        assert!(b.len() == n && base.len() == n && x.len() == n);
        substitute(&self.inv_d, &self.neg_low, b, base, x);
    }
}

#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn substitute(inv_d: &[f64], neg_low: &[[f64; B]], b: &[f64], base: &[f64], x: &mut [f64]) {
    let n = x.len();
    // The last B values solved, nearest first, in registers (named, not an array: an array
    // shifted a row goes through memory, and each load of it waits on the store before).
    // Only the nearest one's multiply-add waits for the row before; the others run ahead.
    let mut w = Window::default();
    let rows = x.chunks_mut(QUIET_BLOCK).zip(b.chunks(QUIET_BLOCK));
    let coefficients = inv_d.chunks(QUIET_BLOCK).zip(neg_low.chunks(QUIET_BLOCK));
    for ((xs, bs), (ds, ls)) in rows.zip(coefficients) {
        if w.quiet() && bs.iter().all(|&v| v == 0.0) {
            xs.fill(0.0);
            w = Window::default();
            continue;
        }
        for (((xi, &bi), &di), l) in xs.iter_mut().zip(bs).zip(ds).zip(ls) {
            let y = w.next(l, bi);
            // The back substitution starts from z_i = y_i / D_i.
            *xi = y * di;
        }
    }
    let mut w = Window::default();
    for start in (0..n).step_by(QUIET_BLOCK).rev() {
        let end = (start + QUIET_BLOCK).min(n);
        if w.quiet() && x[start..end].iter().all(|&v| v == 0.0) {
            w = Window::default();
            x[start..end].copy_from_slice(&base[start..end]);
            continue;
        }
        // Column i of L below the diagonal, from the next B rows (zeros past the end).
        let columns = neg_low[start..end + B].windows(B + 1);
        let rows = x[start..end].iter_mut().zip(&base[start..end]);
        for ((xi, &zi), rows) in rows.zip(columns).rev() {
            let c = core::array::from_fn(|k| rows[k + 1][k]);
            *xi = w.next(&c, *xi) + zi;
        }
    }
}

/// Rows a substitution looks at together for a quiet stretch.
const QUIET_BLOCK: usize = 16;
/// Below this magnitude a substitution's running values count as zero. Ahead of the waves the
/// right-hand side is zero, and the solution's tail decays row by row from the disturbed part
/// into the subnormal numbers, where each multiply-add costs a hundred cycles or more
/// (measured: 75 us for a solve whose tail sank through about 70 subnormal rows, against 38 us
/// for one without). A block of zero right-hand side entered with every value of the window
/// below this is set to zero: an error of at most 1e-150 relative, and the tail never reaches
/// the subnormal numbers.
const QUIET: f64 = 1e-150;

/// The last B values a substitution solved, nearest first.
#[derive(Default, Clone, Copy)]
struct Window {
    w0: f64,
    w1: f64,
    w2: f64,
    w3: f64,
    w4: f64,
}

impl Window {
    /// The next value, start + c . window (only c[0] w0, the nearest, waits on the row
    /// before), shifted in.
    #[inline(always)]
    fn next(&mut self, c: &[f64; B], start: f64) -> f64 {
        let s = c[4].mul_add(self.w4, start);
        let s = c[3].mul_add(self.w3, s);
        let s = c[2].mul_add(self.w2, s);
        let s = c[1].mul_add(self.w1, s);
        let v = c[0].mul_add(self.w0, s);
        *self = Window {
            w0: v,
            w1: self.w0,
            w2: self.w1,
            w3: self.w2,
            w4: self.w3,
        };
        v
    }

    /// Every value below [`QUIET`].
    #[inline(always)]
    fn quiet(&self) -> bool {
        [self.w0, self.w1, self.w2, self.w3, self.w4]
            .iter()
            .all(|v| v.abs() < QUIET)
    }
}

/// o += a x, entry by entry (fused).
pub(crate) fn scaled_add(o: &mut [f64], a: f64, x: &[f64]) {
    assert_eq!(o.len(), x.len());
    scaled_add_kernel(o, a, x);
}

#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn scaled_add_kernel(o: &mut [f64], a: f64, x: &[f64]) {
    for (o, &x) in o.iter_mut().zip(x) {
        *o = x.mul_add(a, *o);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use nalgebra_sparse::CooMatrix;

    /// A symmetric positive definite matrix of half-bandwidth 5 with uneven entries.
    fn banded(n: usize) -> CscMatrix<f64> {
        let mut coo = CooMatrix::new(n, n);
        for i in 0..n {
            coo.push(i, i, 20.0 + (i % 7) as f64);
            for k in 1..=B {
                if i + k < n && (i + k) % 3 != 1 {
                    let v = 1.0 + ((i * 13 + k * 5) % 11) as f64 / 7.0;
                    coo.push(i, i + k, -v);
                    coo.push(i + k, i, -v);
                }
            }
        }
        CscMatrix::from(&coo)
    }

    fn dense(m: &CscMatrix<f64>) -> DMatrix<f64> {
        let mut d = DMatrix::zeros(m.nrows(), m.ncols());
        for (r, c, &v) in m.triplet_iter() {
            d[(r, c)] += v;
        }
        d
    }

    #[test]
    fn the_band_solve_inverts_the_matrix() {
        for n in (1..=12).chain([600, 8801]) {
            let m = banded(n);
            let f = BandCholesky::new(&SymBand::from_csc(&m).unwrap()).unwrap();
            let b = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin() + 0.5);
            let base = DVector::from_fn(n, |i, _| 0.25 * (i as f64).cos());
            let mut x = alloc::vec![0.0; n];
            f.solve_plus(b.as_slice(), base.as_slice(), &mut x);
            let x = DVector::from_column_slice(&x) - &base;
            let res = dense(&m) * x - &b;
            assert!(
                res.amax() < 1e-12 * b.amax(),
                "n = {n}: residual {}",
                res.amax()
            );
        }
    }

    #[test]
    fn a_refactorisation_from_a_row_is_a_whole_one_bit_for_bit() {
        let n = 3001;
        let a = SymBand::from_csc(&banded(n)).unwrap();
        for row in [0, 200, 1700, 2998] {
            let mut changed = a.clone();
            changed.set(row, row, a.get(row, row) - 3.0);
            changed.set(row, row + 2, a.get(row, row + 2) + 1.5);
            let mut f = BandCholesky::new(&a).unwrap();
            assert!(f.refactor_from(&changed, row));
            let g = BandCholesky::new(&changed).unwrap();
            assert_eq!((&f.d, &f.inv_d, &f.neg_low), (&g.d, &g.inv_d, &g.neg_low));
        }
    }

    #[test]
    fn the_band_product_is_the_dense_product() {
        for n in [1, 3, 7, 300, 1000] {
            let m = banded(n);
            let x = DVector::from_fn(n, |i, _| (i as f64).cos());
            let mut out = alloc::vec![0.0; n];
            band_product(&SymBand::from_csc(&m).unwrap(), x.as_slice(), &mut out);
            let want = dense(&m) * &x;
            let d = (DVector::from_column_slice(&out) - &want).amax();
            assert!(d < 1e-12 * want.amax(), "n = {n}: {d}");
        }
    }

    #[test]
    fn a_matrix_that_is_not_positive_definite_or_not_banded_is_refused() {
        let mut coo = CooMatrix::new(3, 3);
        coo.push(0, 0, 1.0);
        coo.push(1, 1, -1.0);
        coo.push(2, 2, 1.0);
        let m = CscMatrix::from(&coo);
        assert!(BandCholesky::new(&SymBand::from_csc(&m).unwrap()).is_none());
        let mut coo = CooMatrix::new(8, 8);
        coo.push(0, 7, 1.0);
        assert_eq!(SymBand::from_csc(&CscMatrix::from(&coo)), Err(7));
    }
}

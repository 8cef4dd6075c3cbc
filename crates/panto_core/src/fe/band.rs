//! The run's linear algebra on the catenary's band.
//!
//! Numbered node by node (four degrees of freedom a node, elements between neighbouring
//! nodes, droppers within a node), every matrix of the catenary couples a degree of freedom
//! only with those at most [`HALF_BAND`] rows away. So a run keeps its matrices as dense
//! diagonals, with no index lookups:
//! - [`SymBand`]: a symmetric band by diagonals; [`band_product`] takes its product with a
//!   vector, every diagonal in one pass of SIMD lanes;
//! - the factor and its solve are `twisted`'s (two chains at once).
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

    /// Order.
    pub(crate) fn order(&self) -> usize {
        self.n
    }

    /// Entry (i, j) = entry (j, i), zero outside the band.
    pub(crate) fn entry(&self, i: usize, j: usize) -> f64 {
        self.diag.get(i.abs_diff(j)).map_or(0.0, |d| d[i.min(j)])
    }

    /// Entry (i, j) = entry (j, i); `i` and `j` must lie within the band.
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        self.diag[i.abs_diff(j)][i.min(j)]
    }

    /// Sets entries (i, j) and (j, i) to v; `i` and `j` must lie within the band.
    #[cfg(test)]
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
pub(super) mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use nalgebra_sparse::CooMatrix;

    /// A symmetric positive definite matrix of half-bandwidth 5 with uneven entries.
    pub(in crate::fe) fn banded(n: usize) -> CscMatrix<f64> {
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

    pub(in crate::fe) fn dense(m: &CscMatrix<f64>) -> DMatrix<f64> {
        let mut d = DMatrix::zeros(m.nrows(), m.ncols());
        for (r, c, &v) in m.triplet_iter() {
            d[(r, c)] += v;
        }
        d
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
    fn a_matrix_wider_than_the_band_is_refused() {
        let mut coo = CooMatrix::new(8, 8);
        coo.push(0, 7, 1.0);
        assert_eq!(SymBand::from_csc(&CscMatrix::from(&coo)), Err(7));
    }
}

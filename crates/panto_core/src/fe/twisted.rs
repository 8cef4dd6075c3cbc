//! The run's band solve as two chains at once: a twisted L D L^T.
//!
//! A substitution is a chain: each row waits on the row before (one fused multiply-add, about
//! 4 cycles), 2 n rows a solve. Cut the rows into a top part T = [0, p), an interface I of m
//! rows (m = B or B + 1, so that T and the bottom part get as many rows each) and a bottom part
//! R = [p + m, n). With a half-bandwidth of B, T and R do not touch each other; each touches I
//! only through its B rows nearest to it. So
//! - T is factored top-down, R bottom-up (its rows taken in reverse), as L D L^T each, and the
//!   two are stored row by row side by side: row r of T and row r of R (counted from the far
//!   end) in one pair of SIMD lanes, so that one chain of pairs does the work of two chains;
//! - I takes the Schur complement S = A_II - W_T^T D_T^-1 W_T - W_R^T D_R^-1 W_R with
//!   W = L^-1 A_TI (nonzero only in the B rows next to I), m x m, inverted once;
//! - a solve runs T's and R's forward substitutions as the pair's, solves I (m x m), corrects
//!   the B rows next to I, and runs the back substitutions as the pair's.
//!
//! Exact: the same solution as one L D L^T, up to rounding (another order of operations), with
//! the factor's 6 numbers a row, so no more memory. Every operation is a fused multiply-add.
//! The substitutions run five rows at a time with each row's window named anew, so no value
//! moves between registers from row to row: measured, a 10-span passage took 1.65 s this way,
//! 1.88-1.91 s with the window shifted a row at a time, 1.87-1.99 s with one chain.

// The factorisation and the interface index several arrays (rows, lanes, parts) by the same
// counters; that reads plainer by index than as zipped iterators.
#![allow(clippy::needless_range_loop)]

use alloc::vec::Vec;

use multiversion::multiversion;

use super::band::{HALF_BAND, SymBand};

const B: usize = HALF_BAND;
/// The interface's largest size.
const M: usize = B + 1;
/// Rows a substitution looks at together for a quiet stretch.
const QUIET_BLOCK: usize = 20;
/// Below this magnitude a substitution's running values count as zero. Ahead of the waves the
/// right-hand side is zero, and the solution's tail decays row by row from the disturbed part
/// into the subnormal numbers, where each multiply-add costs a hundred cycles or more
/// (measured: 75 us for a solve whose tail sank through about 70 subnormal rows, against 38 us
/// for one without). A lane entering a block of zero right-hand side with every value of its
/// window below this starts the block from zero: an error of at most 1e-150 relative, and the
/// tail never reaches the subnormal numbers.
const QUIET: f64 = 1e-150;

/// A pair of lanes: the top part's (0) and the bottom part's (1).
type Pair = [f64; 2];

/// The twisted factor of a [`SymBand`].
#[derive(Debug, Clone)]
pub(crate) struct BandFactor {
    n: usize,
    /// Rows of each part.
    p: usize,
    /// Rows of the interface, [p, p + m).
    m: usize,
    /// D of row r of each part (kept for refactoring), and 1 / D.
    d: Vec<Pair>,
    inv_d: Vec<Pair>,
    /// -L[r, r - k - 1] of row r of each part, B rows of zeros past the end.
    neg_low: Vec<[Pair; B]>,
    /// W of each part at its B rows next to the interface (row p - B + i, interface column
    /// c): `w[lane][i][c]`.
    w: [[[f64; M]; B]; 2],
    /// S^-1, m x m.
    s_inv: [[f64; M]; M],
}

impl BandFactor {
    /// The factor of `a`, or None if `a` is not positive definite (a pivot not positive, or
    /// not finite).
    pub(crate) fn new(a: &SymBand) -> Option<Self> {
        let n = a.order();
        let m = if n <= M { n } else { B + (n - B) % 2 };
        let p = (n - m) / 2;
        let mut f = BandFactor {
            n,
            p,
            m,
            d: alloc::vec![[1.0; 2]; p],
            inv_d: alloc::vec![[1.0; 2]; p],
            neg_low: alloc::vec![[[0.0; 2]; B]; p + B],
            w: [[[0.0; M]; B]; 2],
            s_inv: [[0.0; M]; M],
        };
        f.refactor(a, 0, n).then_some(f)
    }

    /// Order.
    pub(crate) fn order(&self) -> usize {
        self.n
    }

    /// Natural row of row r of part `lane`.
    fn natural(&self, lane: usize, r: usize) -> usize {
        if lane == 0 { r } else { self.n - 1 - r }
    }

    /// Refactors for `a`, which differs from the matrix the factor was made for only in rows
    /// [first, last): each part from its first row that sees them (its rows before keep their
    /// factor, bit for bit as a whole factorisation), then the interface. False if `a` is not
    /// positive definite (the factor is then not to be used).
    pub(crate) fn refactor(&mut self, a: &SymBand, first: usize, last: usize) -> bool {
        let (n, p) = (self.n, self.p);
        let from = [first.min(p), (n - last.min(n)).min(p)];
        for (lane, &from) in from.iter().enumerate() {
            if !self.factor_part(a, lane, from) {
                return false;
            }
        }
        self.interface(a)
    }

    /// L D L^T of part `lane`'s rows from its row `from` on.
    fn factor_part(&mut self, a: &SymBand, lane: usize, from: usize) -> bool {
        let n = self.n;
        let natural = move |r: usize| if lane == 0 { r } else { n - 1 - r };
        let at = |i: usize, j: usize| a.get(natural(i), natural(j));
        for i in from..self.p {
            let reach = B.min(i);
            // row[k - 1] = L[i, i - k].
            let mut row = [0.0; B];
            for k in (1..=reach).rev() {
                let j = i - k;
                // L[i, j] D_j = A[i, j] - sum over the columns c = i - mm < j both rows
                // reach of L[i, c] D_c L[j, c], with L[j, c] = -neg_low[j][mm - k - 1].
                let mut s = at(i, j);
                for mm in k + 1..=reach {
                    s += row[mm - 1] * self.d[i - mm][lane] * self.neg_low[j][mm - k - 1][lane];
                }
                // A product with 1 / D_j, not a division: a division's latency is four
                // multiplications', and the row's entries wait on each other.
                row[k - 1] = s * self.inv_d[j][lane];
            }
            let mut pivot = at(i, i);
            for k in 1..=reach {
                pivot -= row[k - 1] * row[k - 1] * self.d[i - k][lane];
            }
            if !(pivot > 0.0 && pivot.is_finite()) {
                return false;
            }
            self.d[i][lane] = pivot;
            self.inv_d[i][lane] = 1.0 / pivot;
            for k in 0..B {
                self.neg_low[i][k][lane] = -row[k];
            }
        }
        true
    }

    /// W of each part and S^-1, from the parts' factors.
    fn interface(&mut self, a: &SymBand) -> bool {
        let (p, m) = (self.p, self.m);
        let near = B.min(p);
        let mut s = [[0.0; M]; M];
        for (r, row) in s.iter_mut().enumerate().take(m) {
            for (c, v) in row.iter_mut().enumerate().take(m) {
                *v = a.get(p + r, p + c);
            }
        }
        for lane in 0..2 {
            // Interface column c in the part's own order: the part's neighbour row is p.
            let column = |c: usize| if lane == 0 { p + c } else { p + m - 1 - c };
            let mut w = [[0.0; M]; B];
            for c in 0..m {
                // W[:, c] = L^-1 A_TI[:, c], by forward substitution over the B rows next to
                // the interface (the rows above it are zero).
                for i in 0..near {
                    let r = p - near + i;
                    let mut v = a.entry(self.natural(lane, r), column(c));
                    for k in 1..=B.min(i) {
                        v += self.neg_low[r][k - 1][lane] * w[i - k][c];
                    }
                    w[i][c] = v;
                }
            }
            // S -= W^T D^-1 W, in the interface's natural order.
            for c1 in 0..m {
                for c2 in 0..m {
                    let mut v = 0.0;
                    for (i, wi) in w.iter().enumerate().take(near) {
                        v += wi[c1] * self.inv_d[p - near + i][lane] * wi[c2];
                    }
                    s[column(c1) - p][column(c2) - p] -= v;
                }
            }
            self.w[lane] = w;
        }
        match invert(&s, m) {
            Some(inv) => {
                self.s_inv = inv;
                true
            }
            None => false,
        }
    }

    /// x with A x = b; `x` and `b` have the factor's order.
    pub(crate) fn solve(&self, b: &[f64], x: &mut [f64]) {
        self.solve_plus(b, &alloc::vec![0.0; b.len()], x);
    }

    /// x = base + A^-1 b; every slice has the factor's order.
    pub(crate) fn solve_plus(&self, b: &[f64], base: &[f64], x: &mut [f64]) {
        let (n, p, m) = (self.n, self.p, self.m);
        assert!(b.len() == n && base.len() == n && x.len() == n);
        let mut z = alloc::vec![[0.0; 2]; p];
        // z = D^-1 L^-1 b of each part.
        forward(&self.inv_d, &self.neg_low, &b[..p], &b[p + m..], &mut z);
        let near = B.min(p);
        // The interface: S x_I = b_I - sum over the parts of W^T z at the rows next to it.
        let mut c = [0.0; M];
        c[..m].copy_from_slice(&b[p..p + m]);
        for lane in 0..2 {
            for i in 0..near {
                let zi = z[p - near + i][lane];
                for (k, ck) in c.iter_mut().enumerate().take(m) {
                    let col = if lane == 0 { k } else { m - 1 - k };
                    *ck -= self.w[lane][i][col] * zi;
                }
            }
        }
        let mut xi = [0.0; M];
        for (r, v) in xi.iter_mut().enumerate().take(m) {
            *v = (0..m).fold(0.0, |s, k| self.s_inv[r][k].mul_add(c[k], s));
        }
        // The rows next to the interface: z -= D^-1 W x_I.
        for lane in 0..2 {
            for i in 0..near {
                let r = p - near + i;
                let mut wx = 0.0;
                for k in 0..m {
                    let col = if lane == 0 { k } else { m - 1 - k };
                    wx = self.w[lane][i][col].mul_add(xi[k], wx);
                }
                z[r][lane] -= wx * self.inv_d[r][lane];
            }
        }
        backward(&self.neg_low, &mut z);
        let (top, rest) = x.split_at_mut(p);
        let (mid, bottom) = rest.split_at_mut(m);
        let (base_top, rest) = base.split_at(p);
        let (base_mid, base_bottom) = rest.split_at(m);
        for ((t, &bt), zi) in top.iter_mut().zip(base_top).zip(&z) {
            *t = zi[0] + bt;
        }
        for ((u, &bb), zi) in bottom
            .iter_mut()
            .rev()
            .zip(base_bottom.iter().rev())
            .zip(&z)
        {
            *u = zi[1] + bb;
        }
        for ((v, &bm), &x) in mid.iter_mut().zip(base_mid).zip(&xi) {
            *v = x + bm;
        }
    }
}

/// The inverse of the m x m symmetric positive definite `s`, by Gauss-Jordan without
/// pivoting; None if a pivot is not positive.
fn invert(s: &[[f64; M]; M], m: usize) -> Option<[[f64; M]; M]> {
    let mut a = *s;
    let mut inv = [[0.0; M]; M];
    for (i, row) in inv.iter_mut().enumerate().take(m) {
        row[i] = 1.0;
    }
    for k in 0..m {
        let pivot = a[k][k];
        if !(pivot > 0.0 && pivot.is_finite()) {
            return None;
        }
        for j in 0..m {
            a[k][j] /= pivot;
            inv[k][j] /= pivot;
        }
        for r in (0..m).filter(|&r| r != k) {
            let f = a[r][k];
            for j in 0..m {
                a[r][j] -= f * a[k][j];
                inv[r][j] -= f * inv[k][j];
            }
        }
    }
    Some(inv)
}

/// Both parts' z = D^-1 L^-1 b into `z` (row r of each part a pair): the top's rows in order,
/// the bottom's from its far end (the natural order reversed).
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn forward(inv_d: &[Pair], neg_low: &[[Pair; B]], b_top: &[f64], b_bottom: &[f64], z: &mut [Pair]) {
    let p = z.len();
    let mut win = Window::default();
    let rhs = b_top.chunks(QUIET_BLOCK).zip(b_bottom.rchunks(QUIET_BLOCK));
    let rows = z.chunks_mut(QUIET_BLOCK).zip(inv_d.chunks(QUIET_BLOCK));
    for ((bt, bb), ((zs, ds), ls)) in rhs.zip(rows.zip(neg_low[..p].chunks(QUIET_BLOCK))) {
        win.settle([bt.iter().all(|&v| v == 0.0), bb.iter().all(|&v| v == 0.0)]);
        if zs.len() == QUIET_BLOCK {
            // Five rows at a time, each row's window named anew: no value moves between rows.
            for g in 0..QUIET_BLOCK / B {
                let r = g * B;
                let start: [Pair; B] =
                    core::array::from_fn(|k| [bt[r + k], bb[bb.len() - 1 - r - k]]);
                let l = &ls[r..r + B];
                let Window { w0, w1, w2, w3, w4 } = win;
                let v0 = dot(&l[0], &start[0], [&w0, &w1, &w2, &w3, &w4]);
                let v1 = dot(&l[1], &start[1], [&v0, &w0, &w1, &w2, &w3]);
                let v2 = dot(&l[2], &start[2], [&v1, &v0, &w0, &w1, &w2]);
                let v3 = dot(&l[3], &start[3], [&v2, &v1, &v0, &w0, &w1]);
                let v4 = dot(&l[4], &start[4], [&v3, &v2, &v1, &v0, &w0]);
                for (k, v) in [v0, v1, v2, v3, v4].iter().enumerate() {
                    let di = ds[r + k];
                    zs[r + k] = [v[0] * di[0], v[1] * di[1]];
                }
                win = Window {
                    w0: v4,
                    w1: v3,
                    w2: v2,
                    w3: v1,
                    w4: v0,
                };
            }
            continue;
        }
        let each = bt.iter().zip(bb.iter().rev());
        for (((&t, &u), zi), (di, l)) in each.zip(zs.iter_mut()).zip(ds.iter().zip(ls)) {
            let y = win.next(l, &[t, u]);
            *zi = [y[0] * di[0], y[1] * di[1]];
        }
    }
}

/// Both parts' back substitution, in place in `z`, from the rows next to the interface out.
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn backward(neg_low: &[[Pair; B]], z: &mut [Pair]) {
    let p = z.len();
    let mut win = Window::default();
    for start in (0..p).step_by(QUIET_BLOCK).rev() {
        let end = (start + QUIET_BLOCK).min(p);
        let zs = &mut z[start..end];
        win.settle([
            zs.iter().all(|v| v[0] == 0.0),
            zs.iter().all(|v| v[1] == 0.0),
        ]);
        // Column r of L below the diagonal, from the next B rows (zeros past the end).
        let col = |r: usize| -> [Pair; B] { core::array::from_fn(|k| neg_low[r + k + 1][k]) };
        if zs.len() == QUIET_BLOCK {
            for g in (0..QUIET_BLOCK / B).rev() {
                let r = g * B;
                let Window { w0, w1, w2, w3, w4 } = win;
                let v4 = dot(&col(start + r + 4), &zs[r + 4], [&w0, &w1, &w2, &w3, &w4]);
                let v3 = dot(&col(start + r + 3), &zs[r + 3], [&v4, &w0, &w1, &w2, &w3]);
                let v2 = dot(&col(start + r + 2), &zs[r + 2], [&v3, &v4, &w0, &w1, &w2]);
                let v1 = dot(&col(start + r + 1), &zs[r + 1], [&v2, &v3, &v4, &w0, &w1]);
                let v0 = dot(&col(start + r), &zs[r], [&v1, &v2, &v3, &v4, &w0]);
                zs[r..r + B].copy_from_slice(&[v0, v1, v2, v3, v4]);
                win = Window {
                    w0: v0,
                    w1: v1,
                    w2: v2,
                    w3: v3,
                    w4: v4,
                };
            }
            continue;
        }
        for (k, zi) in zs.iter_mut().enumerate().rev() {
            *zi = win.next(&col(start + k), zi);
        }
    }
}

/// start + c . w, lane by lane; only c[0] w[0], the nearest row's, waits on the row before.
#[inline(always)]
fn dot(c: &[Pair; B], start: &Pair, w: [&Pair; B]) -> Pair {
    let lane = |j: usize| {
        let s = c[4][j].mul_add(w[4][j], start[j]);
        let s = c[3][j].mul_add(w[3][j], s);
        let s = c[2][j].mul_add(w[2][j], s);
        let s = c[1][j].mul_add(w[1][j], s);
        c[0][j].mul_add(w[0][j], s)
    };
    [lane(0), lane(1)]
}

/// The last B rows a substitution solved, nearest first, a lane a part: named, not an array,
/// so that a row's shift is register renaming (an array is shifted through shuffles, which
/// land on the chain).
#[derive(Default, Clone, Copy)]
struct Window {
    w0: Pair,
    w1: Pair,
    w2: Pair,
    w3: Pair,
    w4: Pair,
}

impl Window {
    /// start + c . window, lane by lane (only c[0] w0, the nearest, waits on the row before),
    /// shifted in.
    #[inline(always)]
    fn next(&mut self, c: &[Pair; B], start: &Pair) -> Pair {
        let v = dot(c, start, [&self.w0, &self.w1, &self.w2, &self.w3, &self.w4]);
        (self.w4, self.w3, self.w2, self.w1, self.w0) = (self.w3, self.w2, self.w1, self.w0, v);
        v
    }

    /// Starts a lane from zero where its right-hand side block is `zero` and its window is
    /// below [`QUIET`] (see there).
    #[inline(always)]
    fn settle(&mut self, zero: [bool; 2]) {
        for (lane, &z) in zero.iter().enumerate() {
            let quiet = [self.w0, self.w1, self.w2, self.w3, self.w4]
                .iter()
                .all(|v| v[lane].abs() < QUIET);
            if z && quiet {
                for v in [
                    &mut self.w0,
                    &mut self.w1,
                    &mut self.w2,
                    &mut self.w3,
                    &mut self.w4,
                ] {
                    v[lane] = 0.0;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::band::tests::{banded, dense};
    use super::*;
    use nalgebra::DVector;
    use nalgebra_sparse::{CooMatrix, CscMatrix};

    #[test]
    fn the_twisted_solve_inverts_the_matrix() {
        for n in (1..=14).chain([15, 16, 17, 600, 601, 8801]) {
            let m = banded(n);
            let f = BandFactor::new(&SymBand::from_csc(&m).unwrap()).unwrap();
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
    fn a_refactorisation_of_some_rows_is_a_whole_one_bit_for_bit() {
        let n = 3001;
        let a = SymBand::from_csc(&banded(n)).unwrap();
        for rows in [
            (1700, 1703),
            (200, 203),
            (1497, 1500),
            (1499, 1502),
            (2998, 3001),
        ] {
            let mut changed = a.clone();
            changed.set(rows.0, rows.0, a.get(rows.0, rows.0) - 3.0);
            changed.set(rows.0, rows.1 - 1, a.get(rows.0, rows.1 - 1) + 1.5);
            changed.set(rows.1 - 1, rows.1 - 1, a.get(rows.1 - 1, rows.1 - 1) - 2.0);
            let mut f = BandFactor::new(&a).unwrap();
            assert!(f.refactor(&changed, rows.0, rows.1));
            let g = BandFactor::new(&changed).unwrap();
            assert_eq!(
                (f.d, f.neg_low, f.w, f.s_inv),
                (g.d, g.neg_low, g.w, g.s_inv)
            );
        }
    }

    #[test]
    fn a_matrix_that_is_not_positive_definite_is_refused() {
        for n in [3, 40] {
            let mut coo = CooMatrix::new(n, n);
            for i in 0..n {
                coo.push(i, i, if i == n / 3 { -1.0 } else { 1.0 });
            }
            let m = CscMatrix::from(&coo);
            assert!(
                BandFactor::new(&SymBand::from_csc(&m).unwrap()).is_none(),
                "n = {n}"
            );
        }
    }
}

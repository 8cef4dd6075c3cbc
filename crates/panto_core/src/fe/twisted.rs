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
    /// D of row r of each part, and 1 / D.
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
        (f.factor_part(a, 0) && f.factor_part(a, 1) && f.interface(a)).then_some(f)
    }

    /// Order.
    pub(crate) fn order(&self) -> usize {
        self.n
    }

    /// Natural row of row r of part `lane`.
    fn natural(&self, lane: usize, r: usize) -> usize {
        if lane == 0 { r } else { self.n - 1 - r }
    }

    /// L D L^T of part `lane`'s rows; false if a pivot is not positive (or not finite).
    fn factor_part(&mut self, a: &SymBand, lane: usize) -> bool {
        let n = self.n;
        let natural = move |r: usize| if lane == 0 { r } else { n - 1 - r };
        let at = |i: usize, j: usize| a.get(natural(i), natural(j));
        for i in 0..self.p {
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
        x.copy_from_slice(b);
        self.solve_in_place(x, base, &mut LaneRows::default());
    }

    /// x = base + A^-1 x, in place; `rows` is scratch, kept between solves.
    pub(crate) fn solve_in_place(&self, x: &mut [f64], base: &[f64], rows: &mut LaneRows) {
        self.solve_lanes::<2>(&mut [x], &[base], rows);
    }

    /// x_l = base_l + A^-1 x_l, in place, for the W / 2 right-hand sides in `x`, side by side in W SIMD lanes
    /// (rhs l in lane 2 l of the top part and lane 2 l + 1 of the bottom part, so that a row's
    /// coefficients are its pair repeated), so that one chain of rows serves them all. Each
    /// lane's operations are those of a solve alone, in the same order: its bits do not depend
    /// on its lane, on W or on the other sides. `rows` is scratch, kept between solves.
    pub(crate) fn solve_lanes<const W: usize>(
        &self,
        x: &mut [&mut [f64]],
        base: &[&[f64]],
        rows: &mut LaneRows,
    ) where
        LaneRows: Rows<W>,
    {
        let (n, p, m) = (self.n, self.p, self.m);
        let sides = W / 2;
        assert!(base.len() == sides && x.len() == sides);
        assert!(base.iter().all(|v| v.len() == n) && x.iter().all(|v| v.len() == n));
        let z = rows.rows();
        z.resize(p, [0.0; W]);
        // z = D^-1 L^-1 b of each part, row r of both parts side by side.
        forward::<W>(&self.inv_d, &self.neg_low, x, m, z);
        let near = B.min(p);
        for l in 0..sides {
            // The interface: S x_I = b_I - sum over the parts of W^T z at the rows next to it.
            let lanes = [2 * l, 2 * l + 1];
            let mut c = [0.0; M];
            c[..m].copy_from_slice(&x[l][p..p + m]);
            for part in 0..2 {
                for i in 0..near {
                    let zi = z[p - near + i][lanes[part]];
                    for (k, ck) in c.iter_mut().enumerate().take(m) {
                        let col = if part == 0 { k } else { m - 1 - k };
                        *ck -= self.w[part][i][col] * zi;
                    }
                }
            }
            let mut xi = [0.0; M];
            for (r, v) in xi.iter_mut().enumerate().take(m) {
                *v = (0..m).fold(0.0, |s, k| self.s_inv[r][k].mul_add(c[k], s));
            }
            // The rows next to the interface: z -= D^-1 W x_I.
            for part in 0..2 {
                for i in 0..near {
                    let r = p - near + i;
                    let mut wx = 0.0;
                    for k in 0..m {
                        let col = if part == 0 { k } else { m - 1 - k };
                        wx = self.w[part][i][col].mul_add(xi[k], wx);
                    }
                    z[r][lanes[part]] -= wx * self.inv_d[r][part];
                }
            }
            for ((v, &bm), &x) in x[l][p..p + m].iter_mut().zip(&base[l][p..p + m]).zip(&xi) {
                *v = x + bm;
            }
        }
        backward::<W>(&self.neg_low, z, base, x, m);
    }
}

/// Scratch rows of W lanes for [`BandFactor::solve_lanes`], one store per width.
#[derive(Default)]
pub(crate) struct LaneRows {
    w2: Vec<[f64; 2]>,
    w4: Vec<[f64; 4]>,
    w8: Vec<[f64; 8]>,
    w16: Vec<[f64; 16]>,
}

/// The rows of one width.
pub(crate) trait Rows<const W: usize> {
    fn rows(&mut self) -> &mut Vec<[f64; W]>;
}

macro_rules! rows_of_width {
    ($($w:literal => $field:ident),*) => {$(
        impl Rows<$w> for LaneRows {
            fn rows(&mut self) -> &mut Vec<[f64; $w]> {
                &mut self.$field
            }
        }
    )*};
}
rows_of_width!(2 => w2, 4 => w4, 8 => w8, 16 => w16);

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

/// Both parts' z = D^-1 L^-1 b into `z` (row r of each part in one row of W lanes, as
/// [`BandFactor::solve_lanes`] lays them out), `m` the interface's rows; each block of rows is
/// gathered from `b` just before it is solved, while it is in cache.
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn forward<const W: usize>(
    inv_d: &[Pair],
    neg_low: &[[Pair; B]],
    b: &[&mut [f64]],
    m: usize,
    z: &mut [[f64; W]],
) {
    let p = z.len();
    let mut win = Window::<W>::default();
    for start in (0..p).step_by(QUIET_BLOCK) {
        let end = (start + QUIET_BLOCK).min(p);
        let (zs, ds, ls) = (&mut z[start..end], &inv_d[start..end], &neg_low[start..end]);
        win.settle(&gather(b, 2 * p + m, start, zs));
        if zs.len() == QUIET_BLOCK {
            // Five rows at a time, each row's window named anew: no value moves between rows.
            for g in 0..QUIET_BLOCK / B {
                let r = g * B;
                let l = &ls[r..r + B];
                let Window { w0, w1, w2, w3, w4 } = win;
                let v0 = dot(&l[0], &zs[r], [w0, w1, w2, w3, w4]);
                let v1 = dot(&l[1], &zs[r + 1], [v0, w0, w1, w2, w3]);
                let v2 = dot(&l[2], &zs[r + 2], [v1, v0, w0, w1, w2]);
                let v3 = dot(&l[3], &zs[r + 3], [v2, v1, v0, w0, w1]);
                let v4 = dot(&l[4], &zs[r + 4], [v3, v2, v1, v0, w0]);
                // Stored one by one: an array of the five rows would sit in memory.
                zs[r] = scaled(&v0, &ds[r]);
                zs[r + 1] = scaled(&v1, &ds[r + 1]);
                zs[r + 2] = scaled(&v2, &ds[r + 2]);
                zs[r + 3] = scaled(&v3, &ds[r + 3]);
                zs[r + 4] = scaled(&v4, &ds[r + 4]);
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
        for (zi, (di, l)) in zs.iter_mut().zip(ds.iter().zip(ls)) {
            let y = win.next(l, zi);
            *zi = scaled(&y, di);
        }
    }
}

/// Rows [start, start + zs.len()) of each part from the right-hand sides `b` of order `n` into
/// `zs`: the top's rows in order, the bottom's from its far end (the natural order reversed).
/// Which lanes are all zero there.
#[inline(always)]
fn gather<const W: usize>(
    b: &[&mut [f64]],
    n: usize,
    start: usize,
    zs: &mut [[f64; W]],
) -> [bool; W] {
    let end = start + zs.len();
    let mut zero = [true; W];
    for (l, b) in b.iter().enumerate() {
        let (top, bottom) = (&b[start..end], &b[n - end..n - start]);
        for (zr, &v) in zs.iter_mut().zip(top) {
            zr[2 * l] = v;
        }
        for (zr, &v) in zs.iter_mut().zip(bottom.iter().rev()) {
            zr[2 * l + 1] = v;
        }
        zero[2 * l] = top.iter().all(|&v| v == 0.0);
        zero[2 * l + 1] = bottom.iter().all(|&v| v == 0.0);
    }
    zero
}

/// x_l = base_l + the solution in rows [start, start + zs.len()) of each part of `zs`, for
/// order `n` ([`gather`]'s layout).
#[inline(always)]
fn scatter<const W: usize>(
    zs: &[[f64; W]],
    n: usize,
    start: usize,
    base: &[&[f64]],
    x: &mut [&mut [f64]],
) {
    let end = start + zs.len();
    for (l, (base, x)) in base.iter().zip(x.iter_mut()).enumerate() {
        for ((t, &bt), zr) in x[start..end].iter_mut().zip(&base[start..end]).zip(zs) {
            *t = zr[2 * l] + bt;
        }
        let (lo, hi) = (n - end, n - start);
        let bottom = x[lo..hi].iter_mut().rev().zip(base[lo..hi].iter().rev());
        for ((u, &bb), zr) in bottom.zip(zs) {
            *u = zr[2 * l + 1] + bb;
        }
    }
}

/// Which lanes of `rows` are all zero.
#[inline(always)]
fn zero_lanes<const W: usize>(rows: &[[f64; W]]) -> [bool; W] {
    let mut any = [0.0f64; W];
    for row in rows {
        for j in 0..W {
            any[j] = any[j].max(row[j].abs());
        }
    }
    any.map(|a| a == 0.0)
}

/// v times each part's d, lane by lane.
#[inline(always)]
fn scaled<const W: usize>(v: &[f64; W], d: &Pair) -> [f64; W] {
    let mut out = *v;
    for j in 0..W {
        out[j] *= d[j % 2];
    }
    out
}

/// Both parts' back substitution, in place in `z`, from the rows next to the interface out;
/// each block done goes out to `x` (plus `base`) while it is in cache, `m` the interface's
/// rows.
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn backward<const W: usize>(
    neg_low: &[[Pair; B]],
    z: &mut [[f64; W]],
    base: &[&[f64]],
    x: &mut [&mut [f64]],
    m: usize,
) {
    let p = z.len();
    let n = 2 * p + m;
    let mut win = Window::<W>::default();
    for start in (0..p).step_by(QUIET_BLOCK).rev() {
        let end = (start + QUIET_BLOCK).min(p);
        let zs = &mut z[start..end];
        win.settle(&zero_lanes(zs));
        // Column r of L below the diagonal, from the next B rows (zeros past the end).
        let col = |r: usize| -> [Pair; B] { core::array::from_fn(|k| neg_low[r + k + 1][k]) };
        if zs.len() == QUIET_BLOCK {
            for g in (0..QUIET_BLOCK / B).rev() {
                let r = g * B;
                let Window { w0, w1, w2, w3, w4 } = win;
                let v4 = dot(&col(start + r + 4), &zs[r + 4], [w0, w1, w2, w3, w4]);
                let v3 = dot(&col(start + r + 3), &zs[r + 3], [v4, w0, w1, w2, w3]);
                let v2 = dot(&col(start + r + 2), &zs[r + 2], [v3, v4, w0, w1, w2]);
                let v1 = dot(&col(start + r + 1), &zs[r + 1], [v2, v3, v4, w0, w1]);
                let v0 = dot(&col(start + r), &zs[r], [v1, v2, v3, v4, w0]);
                (zs[r], zs[r + 1], zs[r + 2]) = (v0, v1, v2);
                (zs[r + 3], zs[r + 4]) = (v3, v4);
                win = Window {
                    w0: v0,
                    w1: v1,
                    w2: v2,
                    w3: v3,
                    w4: v4,
                };
            }
        } else {
            for (k, zi) in zs.iter_mut().enumerate().rev() {
                *zi = win.next(&col(start + k), zi);
            }
        }
        scatter(zs, n, start, base, x);
    }
}

/// start + c . w, lane by lane (lane j takes its part's coefficients); only c[0] w[0], the
/// nearest row's, waits on the row before.
#[inline(always)]
fn dot<const W: usize>(c: &[Pair; B], start: &[f64; W], w: [[f64; W]; B]) -> [f64; W] {
    let mut s = *start;
    for k in (0..B).rev() {
        for j in 0..W {
            let ck = c[k][j % 2];
            s[j] = ck.mul_add(w[k][j], s[j]);
        }
    }
    s
}

/// The last B rows a substitution solved, nearest first, W lanes: named, not an array, so
/// that a row's shift is register renaming (an array is shifted through shuffles, which land
/// on the chain).
#[derive(Clone, Copy)]
struct Window<const W: usize> {
    w0: [f64; W],
    w1: [f64; W],
    w2: [f64; W],
    w3: [f64; W],
    w4: [f64; W],
}

impl<const W: usize> Default for Window<W> {
    fn default() -> Self {
        Window {
            w0: [0.0; W],
            w1: [0.0; W],
            w2: [0.0; W],
            w3: [0.0; W],
            w4: [0.0; W],
        }
    }
}

impl<const W: usize> Window<W> {
    /// start + c . window, lane by lane (only c[0] w0, the nearest, waits on the row before),
    /// shifted in.
    #[inline(always)]
    fn next(&mut self, c: &[Pair; B], start: &[f64; W]) -> [f64; W] {
        let v = dot(c, start, [self.w0, self.w1, self.w2, self.w3, self.w4]);
        (self.w4, self.w3, self.w2, self.w1, self.w0) = (self.w3, self.w2, self.w1, self.w0, v);
        v
    }

    /// Starts a lane from zero where its right-hand side block is `zero` and its window is
    /// below [`QUIET`] (see there).
    #[inline(always)]
    fn settle(&mut self, zero: &[bool; W]) {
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
    fn each_lane_of_a_solve_in_lanes_is_the_solve_alone_bit_for_bit() {
        fn lanes<const W: usize>(f: &BandFactor, b: &[Vec<f64>], base: &[f64]) -> Vec<Vec<f64>>
        where
            LaneRows: Rows<W>,
        {
            let mut out: Vec<Vec<f64>> = b.to_vec();
            let bases: Vec<&[f64]> = (0..W / 2).map(|_| base).collect();
            let mut xs: Vec<&mut [f64]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
            f.solve_lanes::<W>(&mut xs, &bases, &mut LaneRows::default());
            out
        }
        for n in [3, 11, 12, 61, 600] {
            let f = BandFactor::new(&SymBand::from_csc(&banded(n)).unwrap()).unwrap();
            let base: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64).cos()).collect();
            // Eight sides, some zero over long stretches (the quiet lanes).
            let b: Vec<Vec<f64>> = (0..8)
                .map(|l| {
                    (0..n)
                        .map(|i| match l % 3 {
                            0 => ((i * (l + 1)) as f64 * 0.37).sin(),
                            1 if i > n / 2 => 0.0,
                            _ => 1e-3 * (i as f64 - l as f64),
                        })
                        .collect()
                })
                .collect();
            let alone: Vec<Vec<f64>> = b
                .iter()
                .map(|bl| {
                    let mut x = alloc::vec![0.0; n];
                    f.solve_plus(bl, &base, &mut x);
                    x
                })
                .collect();
            assert_eq!(lanes::<4>(&f, &b[2..4], &base), alone[2..4], "n = {n}");
            assert_eq!(lanes::<8>(&f, &b[4..8], &base), alone[4..8], "n = {n}");
            assert_eq!(lanes::<16>(&f, &b, &base), alone, "n = {n}");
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

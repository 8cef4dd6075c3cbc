//! Slack droppers as a low-rank change of the all-taut matrix, so that a run factors its matrix
//! once and passages of one catenary can share that factor whatever their droppers do.
//!
//! A slack dropper j takes its stiffness and stiffness-proportional damping out of the Newmark
//! matrix: A = A0 - U K U^T with d_j = e_messenger - e_contact (d_j . u is its stretch) the
//! columns of U and K = diag(ck k_j). Its static tension t0_j and damping force come back as
//! the right-hand side sigma_j d_j, sigma_j = t0_j - k_j (d_j . q). By Woodbury, with
//! W = A0^-1 U and G = K^-1 - U^T W (r x r, positive definite while A is),
//!
//!   base + A^-1 (h + U sigma) = y0 + W G^-1 (U^T (y0 - base) + K^-1 sigma),
//!
//! where y0 = base + A0^-1 h is the all-taut solve. The columns of W are cached for the run
//! (the factor never changes), so a step with slack droppers costs an r x r solve and r
//! column additions on top of the all-taut solve, not a refactorisation and a second solve.

use alloc::vec::Vec;

use nalgebra::{DMatrix, DVector};

use super::assembly::{DropperEntries, Tap};
use super::band::scaled_add;
use super::twisted::BandFactor;

/// A column A0^-1 v where it is not zero: A0^-1 decays fast away from v's rows (the Newmark
/// matrix is dominated by its mass term), and the solve sets its tail below 1e-150 to zero
/// (`twisted`), so the window is a few hundred rows of the thousands.
pub(crate) struct Column {
    /// The window's first row.
    start: usize,
    values: Vec<f64>,
}

impl Column {
    /// A0^-1 v for v with the entries `v` (row, value), zero elsewhere.
    pub(crate) fn solve(factor: &BandFactor, v: &[(usize, f64)]) -> Self {
        let n = factor.order();
        let mut e = alloc::vec![0.0; n];
        for &(row, value) in v {
            e[row] += value;
        }
        let mut col = alloc::vec![0.0; n];
        factor.solve(&e, &mut col);
        let row = v.first().map_or(0, |r| r.0);
        let start = col.iter().position(|&v| v != 0.0).unwrap_or(row);
        let end = col.iter().rposition(|&v| v != 0.0).map_or(row, |e| e + 1);
        Column {
            start,
            values: col[start..end.max(start)].to_vec(),
        }
    }

    /// Entry i.
    pub(crate) fn at(&self, i: usize) -> f64 {
        i.checked_sub(self.start)
            .and_then(|k| self.values.get(k))
            .copied()
            .unwrap_or(0.0)
    }

    /// o += f times the column.
    pub(crate) fn add_to(&self, o: &mut [f64], f: f64) {
        scaled_add(
            &mut o[self.start..self.start + self.values.len()],
            f,
            &self.values,
        );
    }

    /// The height the taps read from the column.
    pub(crate) fn read(&self, taps: &[Tap]) -> f64 {
        taps.iter().map(|t| t.shape * self.at(t.row)).sum()
    }

    /// A dropper's stretch in the column.
    fn stretch(&self, e: &DropperEntries) -> f64 {
        e.messenger.map_or(0.0, |m| self.at(m)) - e.contact.map_or(0.0, |c| self.at(c))
    }
}

/// The columns A0^-1 d_j of the droppers that have gone slack in a run so far: each is solved
/// the first time, then kept (the factor does not change). Shared by the passages of a pack.
pub(crate) struct DropperColumns {
    columns: Vec<Option<Column>>,
}

impl DropperColumns {
    pub(crate) fn new(droppers: usize) -> Self {
        DropperColumns {
            columns: (0..droppers).map(|_| None).collect(),
        }
    }

    /// Solves the columns of the droppers `slack` that are not cached yet.
    pub(crate) fn ensure(
        &mut self,
        factor: &BandFactor,
        droppers: &[DropperEntries],
        slack: &[usize],
    ) {
        for &j in slack {
            if self.columns[j].is_none() {
                self.columns[j] = Some(Column::solve(factor, &direction(&droppers[j])));
            }
        }
    }
}

/// A dropper's d = e_messenger - e_contact as (row, value) entries (an anchored end has none).
fn direction(e: &DropperEntries) -> Vec<(usize, f64)> {
    e.messenger
        .map(|m| (m, 1.0))
        .into_iter()
        .chain(e.contact.map(|c| (c, -1.0)))
        .collect()
}

/// The slack droppers of one solve, by Woodbury on the all-taut factor.
pub(crate) struct Slack<'a> {
    droppers: Vec<&'a DropperEntries>,
    columns: Vec<&'a Column>,
    /// 1 / (ck k_j) of each.
    compliance: Vec<f64>,
    /// G^-1.
    g_inv: DMatrix<f64>,
}

impl<'a> Slack<'a> {
    /// The correction for the droppers `slack` (their columns cached in `columns`); `ck` is
    /// the stiffness's share of the Newmark matrix. None if G is not positive definite (the
    /// slack set frees part of a wire).
    pub(crate) fn new(
        columns: &'a DropperColumns,
        droppers: &'a [DropperEntries],
        slack: &[usize],
        ck: f64,
    ) -> Option<Self> {
        let droppers: Vec<&DropperEntries> = slack.iter().map(|&j| &droppers[j]).collect();
        let columns: Vec<&Column> = slack
            .iter()
            .map(|&j| columns.columns[j].as_ref())
            .collect::<Option<_>>()?;
        let compliance: Vec<f64> = droppers.iter().map(|e| 1.0 / (ck * e.stiffness)).collect();
        let r = slack.len();
        let g = DMatrix::from_fn(r, r, |i, k| {
            let diagonal = if i == k { compliance[i] } else { 0.0 };
            diagonal - columns[k].stretch(droppers[i])
        });
        // G is symmetric up to rounding (W's columns are solves): use its symmetric part.
        let g = (&g + g.transpose()) * 0.5;
        let g_inv = g.cholesky()?.inverse();
        g_inv.iter().all(|v| v.is_finite()).then_some(Slack {
            droppers,
            columns,
            compliance,
            g_inv,
        })
    }

    /// y (= y0 on entry) becomes base + A^-1 (h + U sigma); `sigma` holds each slack
    /// dropper's given-back force [N] in the order of `new`'s `slack`.
    pub(crate) fn correct(&self, y: &mut [f64], base: &[f64], sigma: &[f64]) {
        let g = DVector::from_fn(self.droppers.len(), |i, _| {
            let e = self.droppers[i];
            e.stretch(y) - e.stretch(base) + sigma[i] * self.compliance[i]
        });
        self.add(y, &(&self.g_inv * g), 1.0);
    }

    /// G^-1 W^T N for the taps N: the coefficients of W in A^-1 N - A0^-1 N.
    pub(crate) fn at_taps(&self, taps: &[Tap]) -> (DVector<f64>, DVector<f64>) {
        let wn = DVector::from_iterator(
            self.columns.len(),
            self.columns.iter().map(|c| c.read(taps)),
        );
        let coefficients = &self.g_inv * &wn;
        (wn, coefficients)
    }

    /// o += f W c.
    pub(crate) fn add(&self, o: &mut [f64], c: &DVector<f64>, f: f64) {
        for (col, &ck) in self.columns.iter().zip(c.iter()) {
            col.add_to(o, f * ck);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::band::SymBand;
    use super::super::band::tests::banded;
    use super::*;

    #[test]
    fn the_correction_solves_the_matrix_less_the_slack_droppers() {
        let n = 400;
        let a0 = SymBand::from_csc(&banded(n)).unwrap();
        let f0 = BandFactor::new(&a0).unwrap();
        // Droppers between rows 3 apart (within the band), one with its messenger an anchor.
        let droppers = [
            DropperEntries {
                stiffness: 0.3,
                contact: Some(100),
                messenger: Some(103),
            },
            DropperEntries {
                stiffness: 0.2,
                contact: Some(101),
                messenger: Some(104),
            },
            DropperEntries {
                stiffness: 0.4,
                contact: Some(250),
                messenger: None,
            },
        ];
        let ck = 1.5;
        let slack = [0, 1, 2];
        let mut a = a0.clone();
        for e in &droppers {
            let k = ck * e.stiffness;
            let ends = direction(e);
            for &(i, si) in &ends {
                for &(j, sj) in &ends {
                    if i <= j {
                        a.set(i, j, a.get(i, j) - k * si * sj);
                    }
                }
            }
        }
        let f = BandFactor::new(&a).unwrap();
        let h: Vec<f64> = (0..n).map(|i| (i as f64 * 0.21).sin()).collect();
        let base: Vec<f64> = (0..n).map(|i| 0.01 * i as f64).collect();
        let sigma = [2.0, -1.0, 0.5];
        // base + A^-1 (h + U sigma), directly.
        let mut rhs = h.clone();
        for (e, s) in droppers.iter().zip(sigma) {
            if let Some(m) = e.messenger {
                rhs[m] += s;
            }
            if let Some(c) = e.contact {
                rhs[c] -= s;
            }
        }
        let mut direct = alloc::vec![0.0; n];
        f.solve_plus(&rhs, &base, &mut direct);
        let mut columns = DropperColumns::new(droppers.len());
        columns.ensure(&f0, &droppers, &slack);
        let low = Slack::new(&columns, &droppers, &slack, ck).unwrap();
        let mut y = alloc::vec![0.0; n];
        f0.solve_plus(&h, &base, &mut y);
        low.correct(&mut y, &base, &sigma);
        let worst = y
            .iter()
            .zip(&direct)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let scale = direct.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(worst < 1e-12 * scale, "{worst} of {scale}");
    }
}

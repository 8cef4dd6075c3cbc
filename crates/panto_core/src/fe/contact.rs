//! The penalty contact between a chain's head and the contact wire.
//!
//! The head presses the wire through a spring k_s at the point the element's shape functions
//! interpolate. The point moves every step, so instead of refactoring, the contact's rank-one
//! term k_s n n^T (n = [-N on the wire; +1 on the head]) is solved by the Sherman-Morrison
//! formula with the columns of the all-taut A0^-1 at the taps' rows, each cached for as long as
//! the taps keep its row: one more solve per node passed (an element's far node is the next
//! element's near one). Slack droppers add their low-rank term to A^-1 N (`slack`).

use alloc::vec::Vec;

use nalgebra::{DMatrix, DVector};

use super::assembly::{Tap, read};
use super::slack::{Column, Slack};
use super::twisted::BandFactor;

/// Columns of A0^-1 at the rows the contact taps.
struct ColumnCache {
    /// Each column's row, in the taps' order after [`ColumnCache::at`].
    rows: Vec<usize>,
    columns: Vec<Column>,
}

impl ColumnCache {
    /// The columns at `taps`' rows, in their order: kept where cached, solved where not.
    fn at(&mut self, factor: &BandFactor, taps: &[Tap]) -> &[Column] {
        let fresh =
            taps.len() != self.rows.len() || taps.iter().zip(&self.rows).any(|(t, &r)| t.row != r);
        if fresh {
            let mut old: Vec<(usize, Column)> = core::mem::take(&mut self.rows)
                .into_iter()
                .zip(core::mem::take(&mut self.columns))
                .collect();
            for t in taps {
                let column = match old.iter().position(|c| c.0 == t.row) {
                    Some(k) => old.swap_remove(k).1,
                    None => Column::solve(factor, &[(t.row, 1.0)]),
                };
                self.rows.push(t.row);
                self.columns.push(column);
            }
        }
        &self.columns
    }
}

/// The contact's state: whether the head touches the wire, and the cached columns.
pub(crate) struct Contact {
    pub(crate) touching: bool,
    cache: ColumnCache,
}

/// Displacements of the catenary and the chain at a step's end, and the contact force [N].
pub(crate) struct Solved {
    pub(crate) catenary: DVector<f64>,
    pub(crate) chain: DVector<f64>,
    pub(crate) force: f64,
}

/// Where the head meets the wire this step: the taps of the element holding it, and the
/// wire's static height there [m].
pub(crate) struct ContactPoint<'a> {
    pub(crate) taps: &'a [Tap],
    pub(crate) rest_height: f64,
}

impl Contact {
    /// Touching, with nothing cached.
    pub(crate) fn new() -> Self {
        Contact {
            touching: true,
            cache: ColumnCache {
                rows: Vec::new(),
                columns: Vec::new(),
            },
        }
    }

    /// The joint solution from y = A^-1 b (catenary, A = A0 less the `slack` droppers) and
    /// yp = Ap^-1 bp (chain, whose Newmark matrix has the inverse `inv`), with the penalty
    /// spring k_s [N/m] when touching.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        factor: &BandFactor,
        slack: Option<&Slack<'_>>,
        at: &ContactPoint<'_>,
        y: DVector<f64>,
        yp: DVector<f64>,
        inv: &DMatrix<f64>,
        k_s: f64,
    ) -> Solved {
        if !self.touching {
            return Solved {
                catenary: y,
                chain: yp,
                force: 0.0,
            };
        }
        let taps = at.taps;
        let w_s = at.rest_height;
        let columns = self.cache.at(factor, taps);
        // z = A^-1 (-N) (catenary) and Ap^-1 e_head (chain); n.z from the columns' entries at
        // the taps, so z itself is never formed. With slack droppers A^-1 N = A0^-1 N + W e,
        // e = G^-1 W^T N, and N^T A^-1 N gains (W^T N) . e.
        let low_rank = slack.map(|s| (s, s.at_taps(taps)));
        let zp = inv.column(0).clone_owned();
        let nz = taps
            .iter()
            .map(|t| {
                let z_t: f64 = taps
                    .iter()
                    .zip(columns)
                    .map(|(s, col)| -s.shape * col.at(t.row))
                    .sum();
                -t.shape * z_t
            })
            .sum::<f64>()
            + low_rank.as_ref().map_or(0.0, |(_, (wn, e))| wn.dot(e))
            + zp[0];
        let n_dot = |c: &DVector<f64>, p: &DVector<f64>| -read(taps, c) + p[0];
        // q = y' - z k (n.y') / (1 + k n.z) with y' = y + z k w_s; the gap g = n.q - w_s.
        let s = n_dot(&y, &yp) + k_s * w_s * nz;
        let shift = k_s * w_s - k_s * s / (1.0 + k_s * nz);
        let mut qc = y;
        for (t, col) in taps.iter().zip(columns) {
            col.add_to(qc.as_mut_slice(), -shift * t.shape);
        }
        if let Some((s, (_, e))) = &low_rank {
            s.add(qc.as_mut_slice(), e, -shift);
        }
        let qp = &yp + &zp * shift;
        let gap = n_dot(&qc, &qp) - w_s;
        Solved {
            catenary: qc,
            chain: qp,
            force: k_s * gap,
        }
    }

    /// Updates whether the head touches for the solution `s` (a touching head pulls off when
    /// its force would turn negative; a free one lands when it reaches the wire); true if that
    /// changed.
    pub(crate) fn update(&mut self, s: &Solved, at: &ContactPoint<'_>) -> bool {
        let gap = s.chain[0] - at.rest_height - read(at.taps, &s.catenary);
        let touching = if self.touching {
            s.force >= 0.0
        } else {
            gap > 0.0
        };
        let changed = touching != self.touching;
        self.touching = touching;
        changed
    }
}

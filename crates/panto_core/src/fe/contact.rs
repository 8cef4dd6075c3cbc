//! The penalty contact between a chain's head and the contact wire.
//!
//! The head presses the wire through a spring k_s at the point the element's shape functions
//! interpolate. The point moves every step, so instead of refactoring, the contact's rank-one
//! term k_s n n^T (n = [-N on the wire; +1 on the head]) is solved by the Sherman-Morrison
//! formula with the columns of A^-1 at the taps' rows, each cached while the factor stays: one
//! more solve per node passed (an element's far node is the next element's near one).

use alloc::vec::Vec;

use nalgebra::{DMatrix, DVector};

use super::assembly::{Tap, read};
use super::band::scaled_add;
use super::twisted::BandFactor;

/// A column of A^-1 where it is not zero: A^-1 decays fast away from its row (the Newmark
/// matrix is dominated by its mass term), and the solve sets its tail below 1e-150 to zero
/// (`band`), so the window is a few hundred rows of the thousands.
struct Column {
    row: usize,
    /// The window's first row.
    start: usize,
    values: Vec<f64>,
}

impl Column {
    /// A^-1 e_row.
    fn solve(factor: &BandFactor, row: usize) -> Self {
        let n = factor.order();
        let mut e = alloc::vec![0.0; n];
        e[row] = 1.0;
        let mut col = alloc::vec![0.0; n];
        factor.solve(&e, &mut col);
        let start = col.iter().position(|&v| v != 0.0).unwrap_or(row);
        let end = col.iter().rposition(|&v| v != 0.0).map_or(row, |e| e + 1);
        Column {
            row,
            start,
            values: col[start..end.max(start)].to_vec(),
        }
    }

    /// Entry i.
    fn at(&self, i: usize) -> f64 {
        i.checked_sub(self.start)
            .and_then(|k| self.values.get(k))
            .copied()
            .unwrap_or(0.0)
    }

    /// o += f times the column.
    fn add_to(&self, o: &mut [f64], f: f64) {
        scaled_add(
            &mut o[self.start..self.start + self.values.len()],
            f,
            &self.values,
        );
    }
}

/// Columns of A^-1 at the rows the contact taps, and the factor they belong to.
struct ColumnCache {
    generation: usize,
    /// In the taps' order after [`ColumnCache::at`].
    columns: Vec<Column>,
}

impl ColumnCache {
    /// The columns at `taps`' rows, in their order: kept where cached for this factor, solved
    /// where not.
    fn at(&mut self, factor: &BandFactor, generation: usize, taps: &[Tap]) -> &[Column] {
        if self.generation != generation {
            self.columns.clear();
            self.generation = generation;
        }
        let fresh = taps.len() != self.columns.len()
            || taps.iter().zip(&self.columns).any(|(t, c)| t.row != c.row);
        if fresh {
            let mut old = core::mem::take(&mut self.columns);
            for t in taps {
                let column = match old.iter().position(|c| c.row == t.row) {
                    Some(k) => old.swap_remove(k),
                    None => Column::solve(factor, t.row),
                };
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
                generation: 0,
                columns: Vec::new(),
            },
        }
    }

    /// The joint solution from y = A^-1 b (catenary) and yp = Ap^-1 bp (chain, whose Newmark
    /// matrix has the inverse `inv`), with the penalty spring k_s [N/m] when touching.
    pub(crate) fn solve(
        &mut self,
        factor: &BandFactor,
        generation: usize,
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
        let columns = self.cache.at(factor, generation, taps);
        // z = A^-1 (-N) (catenary) and Ap^-1 e_head (chain); n.z from the columns' entries at
        // the taps, so z itself is never formed.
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
            + zp[0];
        let n_dot = |c: &DVector<f64>, p: &DVector<f64>| -read(taps, c) + p[0];
        // q = y' - z k (n.y') / (1 + k n.z) with y' = y + z k w_s; the gap g = n.q - w_s.
        let s = n_dot(&y, &yp) + k_s * w_s * nz;
        let shift = k_s * w_s - k_s * s / (1.0 + k_s * nz);
        let mut qc = y;
        for (t, col) in taps.iter().zip(columns) {
            col.add_to(qc.as_mut_slice(), -shift * t.shape);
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

//! The penalty contact between a chain's head and the contact wire.
//!
//! The head presses the wire through a spring k_s at the point the element's shape functions
//! interpolate. The point moves every step, so instead of refactoring, the contact's rank-one
//! term k_s n n^T (n = [-N on the wire; +1 on the head]) is solved by the Sherman-Morrison
//! formula: one more solve per element, cached while the element and the factor stay.

use alloc::vec::Vec;

use nalgebra::{DMatrix, DVector};

use super::assembly::{Tap, read};
use super::factor::Factor;

/// Columns of A^-1 at one element's degrees of freedom, and which element and factor they
/// belong to.
struct ColumnCache {
    element: usize,
    generation: usize,
    columns: Vec<DVector<f64>>,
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
    pub(crate) element: usize,
    pub(crate) taps: &'a [Tap],
    pub(crate) rest_height: f64,
}

impl Contact {
    /// Touching, with nothing cached.
    pub(crate) fn new() -> Self {
        Contact {
            touching: true,
            cache: ColumnCache {
                element: usize::MAX,
                generation: 0,
                columns: Vec::new(),
            },
        }
    }

    /// The joint solution from y = A^-1 b (catenary) and yp = Ap^-1 bp (chain, whose Newmark
    /// matrix has the inverse `inv`), with the penalty spring k_s [N/m] when touching.
    pub(crate) fn solve(
        &mut self,
        factor: &Factor,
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
        let cache = &mut self.cache;
        if (cache.element, cache.generation) != (at.element, generation) {
            cache.columns = taps
                .iter()
                .map(|t| {
                    let mut e = DVector::zeros(y.len());
                    e[t.row] = 1.0;
                    factor.solve(&e)
                })
                .collect();
            (cache.element, cache.generation) = (at.element, generation);
        }
        // A^-1 (-N) from the cached columns.
        let mut zc = DVector::zeros(y.len());
        for (t, col) in taps.iter().zip(&cache.columns) {
            zc.axpy(-t.shape, col, 1.0);
        }
        let zp = inv.column(0).clone_owned();
        let n_dot = |c: &DVector<f64>, p: &DVector<f64>| -read(taps, c) + p[0];
        // q = y' - z k (n.y') / (1 + k n.z) with y' = y + z k w_s; the gap g = n.q - w_s.
        let nz = n_dot(&zc, &zp);
        let s = n_dot(&y, &yp) + k_s * w_s * nz;
        let shift = k_s * w_s - k_s * s / (1.0 + k_s * nz);
        let mut qc = y;
        qc.axpy(shift, &zc, 1.0);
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

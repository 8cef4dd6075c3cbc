//! Newmark's average acceleration (beta = 1/4, gamma = 1/2) in displacement form:
//! unconditionally stable, no numerical damping. One set of constants for the catenary and the
//! pantograph, so both advance alike.

use nalgebra::DVector;

/// beta: the average acceleration.
const BETA: f64 = 0.25;
/// gamma: no numerical damping.
const GAMMA: f64 = 0.5;

/// Newmark's constants for a step dt [s]: the new acceleration is
/// a0 (u' - u) - a2 v - a3 a, and the history terms are a0 u + a2 v + a3 a (mass) and
/// a1 u + a4 v + a5 a (damping).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Newmark {
    pub(crate) dt: f64,
    pub(crate) a0: f64,
    pub(crate) a1: f64,
    pub(crate) a2: f64,
    pub(crate) a3: f64,
    pub(crate) a4: f64,
    pub(crate) a5: f64,
}

/// A body's displacements, velocities and accelerations.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Motion {
    pub(crate) u: DVector<f64>,
    pub(crate) v: DVector<f64>,
    pub(crate) a: DVector<f64>,
}

impl Motion {
    /// At `u`, with no velocity or acceleration.
    pub(crate) fn resting(u: DVector<f64>) -> Self {
        let n = u.len();
        Motion {
            u,
            v: DVector::zeros(n),
            a: DVector::zeros(n),
        }
    }
}

impl Newmark {
    pub(crate) fn new(dt: f64) -> Self {
        Newmark {
            dt,
            a0: 1.0 / (BETA * dt * dt),
            a1: GAMMA / (BETA * dt),
            a2: 1.0 / (BETA * dt),
            a3: 1.0 / (2.0 * BETA) - 1.0,
            a4: GAMMA / BETA - 1.0,
            a5: dt / 2.0 * (GAMMA / BETA - 2.0),
        }
    }

    /// The history terms of entry i: (mass's, damping's).
    #[inline]
    pub(crate) fn history(&self, m: &Motion, i: usize) -> (f64, f64) {
        let (u, v, a) = (m.u[i], m.v[i], m.a[i]);
        (
            self.a0 * u + self.a2 * v + self.a3 * a,
            self.a1 * u + self.a4 * v + self.a5 * a,
        )
    }

    /// Moves `m` to the displacements `u_new` solved for the step's end; false if one is not
    /// finite.
    pub(crate) fn advance(&self, m: &mut Motion, u_new: DVector<f64>) -> bool {
        let mut finite = true;
        for i in 0..u_new.len() {
            let an = self.a0 * (u_new[i] - m.u[i]) - self.a2 * m.v[i] - self.a3 * m.a[i];
            m.v[i] += self.dt * ((1.0 - GAMMA) * m.a[i] + GAMMA * an);
            m.a[i] = an;
            finite &= u_new[i].is_finite();
        }
        m.u = u_new;
        finite
    }
}

//! Newmark's average acceleration (beta = 1/4, gamma = 1/2) in displacement form:
//! unconditionally stable, no numerical damping. One set of constants for the catenary and the
//! pantograph, so both advance alike.

use multiversion::multiversion;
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

    /// The history terms of a body with Rayleigh damping C = alpha M + beta K, whose Newmark
    /// matrix is A = ck K + cm M (`shares` = (ck, cm)), in increment form: the step's
    /// right-hand side M p + K r (p = the mass's terms plus alpha times the damping's, r =
    /// beta times the damping's) is A p / cm + K q, so the new displacements are
    /// `base` + A^-1 (K q + loads) with `base` = p / cm and `q` = r - ck `base`. One product
    /// with K a step instead of one with M and one with K; and A^-1 takes only the increment,
    /// not the large a0 M u it would otherwise take back.
    pub(crate) fn history_increment(
        &self,
        m: &Motion,
        rayleigh: (f64, f64),
        shares: (f64, f64),
        base: &mut [f64],
        q: &mut [f64],
    ) {
        let c = self.history_constants(rayleigh, shares);
        history_kernel(&c, m.u.as_slice(), m.v.as_slice(), m.a.as_slice(), base, q);
    }

    /// Moves `m` to the displacements `u_new` solved for the step's end; whether they are all
    /// finite, and the displacements before (their storage, for reuse).
    pub(crate) fn advance(&self, m: &mut Motion, mut u_new: DVector<f64>) -> (bool, DVector<f64>) {
        let c = [self.a0, self.a2, self.a3, self.dt];
        let finite = advance_kernel(
            &c,
            u_new.as_mut_slice(),
            m.u.as_slice(),
            m.v.as_mut_slice(),
            m.a.as_mut_slice(),
        );
        (finite, core::mem::replace(&mut m.u, u_new))
    }

    /// [`Newmark::advance`] and then [`Newmark::history_increment`] of the new state, in one
    /// pass over the entries (the state is read once, not twice): the same bits as the two.
    pub(crate) fn advance_with_history(
        &self,
        m: &mut Motion,
        mut u_new: DVector<f64>,
        rayleigh: (f64, f64),
        shares: (f64, f64),
        base: &mut [f64],
        q: &mut [f64],
    ) -> (bool, DVector<f64>) {
        let c = self.history_constants(rayleigh, shares);
        let finite = advance_history_kernel(
            &[self.a0, self.a2, self.a3, self.dt],
            &c,
            u_new.as_mut_slice(),
            m.u.as_slice(),
            m.v.as_mut_slice(),
            m.a.as_mut_slice(),
            base,
            q,
        );
        (finite, core::mem::replace(&mut m.u, u_new))
    }

    /// [a0, a2, a3, a1, a4, a5, alpha, beta, ck, 1 / cm], as [`history_terms`] takes them.
    fn history_constants(&self, rayleigh: (f64, f64), shares: (f64, f64)) -> [f64; 10] {
        [
            self.a0,
            self.a2,
            self.a3,
            self.a1,
            self.a4,
            self.a5,
            rayleigh.0,
            rayleigh.1,
            shares.0,
            1.0 / shares.1,
        ]
    }
}

/// [`Newmark::history_increment`] over the entries.
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn history_kernel(c: &[f64; 10], u: &[f64], v: &[f64], a: &[f64], base: &mut [f64], q: &mut [f64]) {
    let each = u.iter().zip(v).zip(a);
    for ((bi, qi), ((&u, &v), &a)) in base.iter_mut().zip(q.iter_mut()).zip(each) {
        (*bi, *qi) = history_terms(c, u, v, a);
    }
}

/// One entry's (base, q) of [`Newmark::history_increment`], `c` =
/// [a0, a2, a3, a1, a4, a5, alpha, beta, ck, 1 / cm].
#[inline(always)]
fn history_terms(c: &[f64; 10], u: f64, v: f64, a: f64) -> (f64, f64) {
    let [a0, a2, a3, a1, a4, a5, alpha, beta, ck, inv_cm] = *c;
    let hm = a.mul_add(a3, v.mul_add(a2, a0 * u));
    let hc = a.mul_add(a5, v.mul_add(a4, a1 * u));
    let b = alpha.mul_add(hc, hm) * inv_cm;
    (b, (-ck).mul_add(b, beta * hc))
}

/// [`Newmark::advance_with_history`] over the entries.
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
#[allow(clippy::too_many_arguments)]
fn advance_history_kernel(
    c: &[f64; 4],
    h: &[f64; 10],
    u_new: &mut [f64],
    u: &[f64],
    v: &mut [f64],
    a: &mut [f64],
    base: &mut [f64],
    q: &mut [f64],
) -> bool {
    let mut finite = true;
    let state = u_new.iter_mut().zip(u).zip(v.iter_mut().zip(a.iter_mut()));
    for (((un, &u), (v, a)), (bi, qi)) in state.zip(base.iter_mut().zip(q.iter_mut())) {
        finite &= un.is_finite();
        (*un, *v, *a) = advanced(c, *un, u, *v, *a);
        (*bi, *qi) = history_terms(h, *un, *v, *a);
    }
    finite
}

/// One entry moved to `un` [`Newmark::advance`]: (u, v, a) at the step's end, flushed.
#[inline(always)]
fn advanced(c: &[f64; 4], un: f64, u: f64, v: f64, a: f64) -> (f64, f64, f64) {
    let [a0, a2, a3, dt] = *c;
    let an = a0 * (un - u) - a2 * v - a3 * a;
    let vn = v + dt * ((1.0 - GAMMA) * a + GAMMA * an);
    (flush(un), flush(vn), flush(an))
}

/// [`Newmark::advance`] over the entries, `c` = [a0, a2, a3, dt]: the new velocities and
/// accelerations in `v` and `a`; whether every `u_new` is finite.
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn advance_kernel(
    c: &[f64; 4],
    u_new: &mut [f64],
    u: &[f64],
    v: &mut [f64],
    a: &mut [f64],
) -> bool {
    let mut finite = true;
    for ((un, &u), (v, a)) in u_new.iter_mut().zip(u).zip(v.iter_mut().zip(a.iter_mut())) {
        finite &= un.is_finite();
        (*un, *v, *a) = advanced(c, *un, u, *v, *a);
    }
    finite
}

/// Below this magnitude a state is zero [m, m/s, m/s^2]. The implicit step spreads every
/// disturbance over the whole catenary at once, decaying from row to row: ahead of the waves,
/// that tail sinks through the subnormal numbers, where each multiply-add costs a hundred
/// cycles or more (measured: a step's solves took 75-214 us instead of 38 us until the waves
/// had filled the catenary). Flushed, the tail is an exact zero, which costs nothing.
const TINY: f64 = 1e-150;

#[inline(always)]
fn flush(x: f64) -> f64 {
    if x.abs() < TINY { 0.0 } else { x }
}

//! Classic fixed-step fourth-order Runge-Kutta.

use nalgebra::SVector;

/// One RK4 step of dy/dt = f(t, y) from (t, y) over h, with stages at t, t + h/2, t + h/2, t + h.
#[inline(always)]
pub fn rk4_step<const N: usize>(
    t: f64,
    h: f64,
    y: &SVector<f64, N>,
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
) -> SVector<f64, N> {
    let k1 = f(t, y);
    rk4_step_from_k1(t, h, y, &k1, f)
}

/// The same step when the first stage k1 = f(t, y) is already known (the simulation evaluates
/// it anyway to record u, rho and f at t).
#[inline(always)]
pub fn rk4_step_from_k1<const N: usize>(
    t: f64,
    h: f64,
    y: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
) -> SVector<f64, N> {
    let half = 0.5 * h;
    let k2 = f(t + half, &(y + k1 * half));
    let k3 = f(t + half, &(y + k2 * half));
    let k4 = f(t + h, &(y + k3 * h));
    y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

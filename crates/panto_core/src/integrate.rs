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
    let half = 0.5 * h;
    let k1 = f(t, y);
    let k2 = f(t + half, &(y + k1 * half));
    let k3 = f(t + half, &(y + k2 * half));
    let k4 = f(t + h, &(y + k3 * h));
    y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

//! Classic fixed-step fourth-order Runge-Kutta, generic over the scalar: f64 in the simulator,
//! f32 on a microcontroller, and nalgebra's `SimdRealField` lane types (several scenarios per
//! step) alike.

use nalgebra::{SVector, SimdRealField};

/// One RK4 step of dy/dt = f(t, y) from (t, y) over h, with stages at t, t + h/2, t + h/2, t + h.
#[inline(always)]
pub fn rk4_step<T: SimdRealField + Copy, const N: usize>(
    t: T,
    h: T,
    y: &SVector<T, N>,
    mut f: impl FnMut(T, &SVector<T, N>) -> SVector<T, N>,
) -> SVector<T, N> {
    let k1 = f(t, y);
    rk4_step_from_k1(t, h, y, &k1, f)
}

/// The same step when the first stage k1 = f(t, y) is already known (the simulation evaluates
/// it anyway to record u, rho and f at t).
#[inline(always)]
pub fn rk4_step_from_k1<T: SimdRealField + Copy, const N: usize>(
    t: T,
    h: T,
    y: &SVector<T, N>,
    k1: &SVector<T, N>,
    mut f: impl FnMut(T, &SVector<T, N>) -> SVector<T, N>,
) -> SVector<T, N> {
    let half = nalgebra::convert::<f64, T>(0.5) * h;
    let two = nalgebra::convert::<f64, T>(2.0);
    let sixth = h / nalgebra::convert::<f64, T>(6.0);
    let k2 = f(t + half, &(y + k1 * half));
    let k3 = f(t + half, &(y + k2 * half));
    let k4 = f(t + h, &(y + k3 * h));
    y + (k1 + (k2 + k3) * two + k4) * sixth
}

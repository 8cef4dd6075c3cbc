//! The observer-based output feedback (LQG) as firmware: f32, 1 kHz, on the paper's lumped
//! catenary (its stiffness swings by 100 % over each span). The firmware measures the head's
//! and the frame's positions and the load cell's force C x, never a velocity: the readings
//! carry NaN for both velocities, and the controller's estimate supplies them.
//!
//! The design is done here as `ObserverFeedback.lqg` does it in Python, on a smaller model:
//! the pantograph on the mean catenary stiffness (four states, no actuator lag, no disturbance
//! state). The LQR gain on [chi, x] (Bryson's weights, R = 1e-4) and the Kalman gain on
//! y = [x1, x2, C x] solve their Riccati equations by Newton-Kleinman iteration (Kleinman,
//! "On an iterative technique for Riccati equation computations", IEEE TAC 13(1), 1968), each
//! Lyapunov equation by its Kronecker form. The plant is the simulator, read exactly,
//! integrated by RK4 at 0.1 ms with the command held over each period.
//!
//! What it shows (AMD EPYC, this session): the command never sees a velocity; on this
//! catenary, whose 100 % stiffness swing the model leaves out, the estimate is rough (its error
//! is 0.12 m/s rms against the head velocity's 0.31 m/s) and C x has a std of 56 N over 2-10 s,
//! where the PI of `firmware_span_feedforward` has 32 N: the reduced model is the design's
//! weak point, as `pantors study fe-control` finds on the FE catenary.
//!
//! Run: cargo run --release -p panto_core --example firmware_lqg

#[path = "support/held_plant.rs"]
mod held_plant;

use nalgebra::{DMatrix, DVector, SMatrix, SVector, Vector4, Vector5};
use panto_core::augmented::AugmentedMatrices;
use panto_core::control::firmware::{Firmware, InPrecision, Readings};
use panto_core::integrate::rk4_step;
use panto_core::plant::PlantMatrices;
use panto_core::{AeroForces, ObserverFeedback, PantographParams, Plant, PlantInputs};

const PERIOD: f64 = 1e-3; // control period [s] (1 kHz)
const SUBSTEPS: usize = 10; // plant steps per period (dt = 0.1 ms)
const REFERENCE: f64 = 100.0; // N
const DURATION: f64 = 10.0; // s

/// X of A' X + X A + Q = 0 (A stable), by the Kronecker form (I (x) A' + A' (x) I) vec X =
/// -vec Q.
fn lyapunov<const N: usize>(a: &SMatrix<f64, N, N>, q: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    let mut m = DMatrix::<f64>::zeros(N * N, N * N);
    for i in 0..N {
        for j in 0..N {
            for k in 0..N {
                // Column-major vec: X[(r, c)] at r + N c.
                m[(i + N * j, k + N * j)] += a[(k, i)];
                m[(i + N * j, i + N * k)] += a[(k, j)];
            }
        }
    }
    let rhs = DVector::from_iterator(N * N, q.iter().map(|v| -v));
    let x = m
        .lu()
        .solve(&rhs)
        .expect("A is stable, so the equation has one solution");
    SMatrix::from_fn(|r, c| x[r + N * c])
}

/// The stabilising solution's gain K = R^-1 B' X of A' X + X A - X B R^-1 B' X + Q = 0, by
/// Newton-Kleinman from a stabilising gain `k0` (u = -K x).
fn care_gain<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, M>,
    q: &SMatrix<f64, N, N>,
    r: &SMatrix<f64, M, M>,
    k0: SMatrix<f64, M, N>,
) -> SMatrix<f64, M, N> {
    let r_inv = r.try_inverse().expect("R is positive definite");
    let mut k = k0;
    for _ in 0..50 {
        let closed = a - b * k;
        let x = lyapunov(&closed, &(q + k.transpose() * r * k));
        let next = r_inv * b.transpose() * x;
        let done = (next - k).norm() <= 1e-12 * next.norm();
        k = next;
        if done {
            break;
        }
    }
    k
}

fn main() {
    let params = PantographParams::default();
    let mats = PlantMatrices::new(&params);
    let aug = AugmentedMatrices::new(&params);
    // LQR on xbar = [chi, x1', x2', x1, x2], from the PI (kp = 0.5, ki = 5) as a state feedback
    // (the augmented plant's chi makes K = 0 not stabilising).
    let q = SMatrix::<f64, 5, 5>::from_diagonal(&Vector5::new(1.0, 100.0, 100.0, 1e4, 1e4));
    let mut pi = SMatrix::<f64, 1, 5>::zeros();
    pi[0] = -5.0;
    for j in 0..4 {
        pi[1 + j] = 0.5 * mats.c[j];
    }
    let b_bar = SMatrix::<f64, 5, 1>::from_column_slice(aug.b_bar1.as_slice());
    let k = -care_gain(&aug.a_bar, &b_bar, &q, &SMatrix::<f64, 1, 1>::new(1e-4), pi);
    // Kalman filter on the plant's four states (stable, so L0 = 0), by the dual equation.
    let mut cy = SMatrix::<f64, 3, 4>::zeros();
    cy[(0, 2)] = 1.0;
    cy[(1, 3)] = 1.0;
    for j in 0..4 {
        cy[(2, j)] = mats.c[j];
    }
    let w = SMatrix::<f64, 4, 4>::from_diagonal(&Vector4::new(
        1.0 / (params.m1 * params.m1),
        1.0 / (params.m2 * params.m2),
        1e-12,
        1e-12,
    ));
    let v = SMatrix::<f64, 3, 3>::from_diagonal(&nalgebra::Vector3::new(1e-11, 1e-11, 4e-3));
    let l = care_gain(
        &mats.a.transpose(),
        &cy.transpose(),
        &w,
        &v,
        SMatrix::zeros(),
    )
    .transpose();

    // The rest state under y_r: the passive pantograph settled for 5 s.
    let plant = Plant::new(&params);
    let rest = {
        let mut x = Vector5::new(0.0, 0.0, 0.0, 0.0143, 0.0454);
        let still = PantographParams {
            kc1: 0.0,
            bc1: 0.0,
            ..params
        };
        let calm = Plant::new(&still);
        let inputs = PlantInputs {
            actuator: REFERENCE,
            aero: AeroForces::default(),
        };
        for s in 0..50_000 {
            x = rk4_step(s as f64 * 1e-4, 1e-4, &x, |tt, y| {
                calm.augmented_derivative(tt, y, REFERENCE, &inputs)
            });
        }
        x[0] = 0.0; // the firmware's chi starts at zero
        x
    };
    let pad = |i: usize, j: usize, m: &dyn Fn(usize, usize) -> f64| {
        if i < 4 && j < 4 { m(i, j) } else { 0.0 }
    };
    let design = ObserverFeedback {
        a: SMatrix::from_fn(|i, j| pad(i, j, &|i, j| mats.a[(i, j)])),
        b: SVector::from_fn(|i, _| if i < 4 { mats.b1[i] } else { 0.0 }),
        c: SMatrix::from_fn(|i, j| if j < 4 { cy[(i, j)] } else { 0.0 }),
        l: SMatrix::from_fn(|i, j| if i < 4 { l[(i, j)] } else { 0.0 }),
        k: SVector::from_fn(|i, _| if i < 4 { k[1 + i] } else { 0.0 }),
        k_chi: k[0],
        u0: REFERENCE,
        y0: SVector::from([rest[3], rest[4], REFERENCE]),
        u_op: REFERENCE,
        u_min: -300.0,
        u_max: 300.0,
    }
    .new()
    .expect("valid");
    // Flash: the controller in f32; RAM: chi, the estimate.
    let firmware = Firmware {
        controller: design.in_precision::<f32>(),
        reference: REFERENCE as f32,
        period: PERIOD as f32,
    };
    let mut state = firmware.start();

    let mut xbar = rest;
    let periods = (DURATION / PERIOD) as usize;
    let (mut forces, mut errors) = (Vec::new(), Vec::new());
    for p in 0..periods {
        let readings = Readings {
            head_velocity: f32::NAN,  // not measured
            frame_velocity: f32::NAN, // not measured
            ..plant.readings(&xbar).map(|v| v as f32)
        };
        let u = firmware.step(&mut state, &readings, false) as f64;
        assert!(u.is_finite(), "the command uses no velocity");
        let t0 = p as f64 * PERIOD;
        xbar = held_plant::after_period(&plant, &xbar, t0, PERIOD, SUBSTEPS, REFERENCE, |_| u);
        let t = (p + 1) as f64 * PERIOD;
        let fc = plant.contact_force_raw(&Vector4::new(xbar[1], xbar[2], xbar[3], xbar[4]));
        // The estimate of the head's velocity at the period's end against the true one.
        let estimated = state.controller[0] as f64;
        if t >= 2.0 {
            forces.push(fc);
            errors.push((estimated - xbar[1], xbar[1]));
        }
        if p % 2000 == 0 {
            println!(
                "t = {t:5.2} s  u = {u:8.2} N  C x = {fc:7.2} N  x1' est. = {estimated:7.4} m/s"
            );
        }
    }
    let n = forces.len() as f64;
    let mean = forces.iter().sum::<f64>() / n;
    let std = (forces.iter().map(|f| (f - mean) * (f - mean)).sum::<f64>() / n).sqrt();
    let rms =
        |f: fn(&(f64, f64)) -> f64| (errors.iter().map(|e| f(e) * f(e)).sum::<f64>() / n).sqrt();
    println!(
        "C x over 2-{DURATION} s: mean {mean:.2} N, std {std:.2} N; head velocity: rms {:.4} m/s, \
         estimate's error rms {:.4} m/s",
        rms(|e| e.1),
        rms(|e| e.0)
    );
}

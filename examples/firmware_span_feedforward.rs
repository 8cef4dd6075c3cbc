//! The span-periodic feedforward as firmware: f32, 1 kHz, on the paper's lumped catenary
//! (its stiffness swings by 100 % over each span). The base is the PI of `pantors reproduce`
//! (kp = 0.5, ki = 5 1/s) written as a state feedback on xbar; the feedforward learns the
//! span's first three harmonics on the measured force C x. Its lags and gains come from the
//! loop's frequency response at each harmonic, computed here as the design would
//! (`SpanFeedforward.design` in Python); the plant is the simulator, read exactly, integrated
//! by RK4 at 0.1 ms with the command held over each period.
//!
//! Run: cargo run --release -p panto_core --example firmware_span_feedforward

#[path = "support/held_plant.rs"]
mod held_plant;

use nalgebra::{SMatrix, SVector, Vector4, Vector5};
use panto_core::augmented::AugmentedMatrices;
use panto_core::control::firmware::{Firmware, InPrecision};
use panto_core::control::periodic::Slot;
use panto_core::{HARMONIC_SLOTS, PantographParams, Plant};
use panto_core::{SpanFeedforward, plant::PlantMatrices};

const PERIOD: f64 = 1e-3; // control period [s] (1 kHz)
const SUBSTEPS: usize = 10; // plant steps per period (dt = 0.1 ms)
const REFERENCE: f64 = 100.0; // N
const SETTLING: f64 = 1.0; // each harmonic's settling time [s]
const DURATION: f64 = 20.0; // s

/// The loop's response G(j w) from the feedforward input to C x: c (j w I - A)^-1 b, solved
/// as the real 10 x 10 system [[-A, -w I], [w I, -A]] [p; q] = [b; 0] for z = p + j q.
fn response(a: &SMatrix<f64, 5, 5>, b: &Vector5<f64>, c: &Vector5<f64>, w: f64) -> (f64, f64) {
    let mut m = SMatrix::<f64, 10, 10>::zeros();
    let mut rhs = SVector::<f64, 10>::zeros();
    for i in 0..5 {
        for j in 0..5 {
            m[(i, j)] = -a[(i, j)];
            m[(5 + i, 5 + j)] = -a[(i, j)];
        }
        m[(i, 5 + i)] = -w;
        m[(5 + i, i)] = w;
        rhs[i] = b[i];
    }
    let z = m
        .lu()
        .solve(&rhs)
        .expect("j w is not an eigenvalue of a stable loop");
    let (mut re, mut im) = (0.0, 0.0);
    for i in 0..5 {
        re += c[i] * z[i];
        im += c[i] * z[5 + i];
    }
    (re, im)
}

fn main() {
    let params = PantographParams::default();
    let mats = PlantMatrices::new(&params);
    let aug = AugmentedMatrices::new(&params);
    // The PI u = u0 + kp (y_r - C x) + ki chi as u = K xbar + u0', K = [ki, -kp C].
    let (kp, ki) = (0.5, 5.0);
    let mut k = Vector5::new(ki, 0.0, 0.0, 0.0, 0.0);
    let mut c = Vector5::zeros();
    for j in 0..4 {
        k[1 + j] = -kp * mats.c[j];
        c[1 + j] = mats.c[j];
    }
    let u0 = REFERENCE + kp * REFERENCE;
    let closed = aug.a_bar + aug.b_bar1 * k.transpose();
    let omega = 2.0 * core::f64::consts::PI * params.speed / params.span_length;
    let slots: [Slot; HARMONIC_SLOTS] = core::array::from_fn(|j| {
        let n = (j + 1) as f64;
        let (re, im) = response(&closed, &aug.b_bar1, &c, n * omega);
        Slot {
            harmonic: n,
            gain: 2.0 / (re.hypot(im) * SETTLING),
            lag: -im.atan2(re),
            amplitude: 300.0,
        }
    });
    let design = SpanFeedforward::new(k, u0, omega, 0.0, slots, 0.0, 0.0).expect("valid");
    // Flash: the controller in f32; RAM: chi, the coefficients.
    let firmware = Firmware {
        controller: design.in_precision::<f32>(),
        reference: REFERENCE as f32,
        period: PERIOD as f32,
    };
    let mut state = firmware.start();

    let plant = Plant::new(&params);
    let mut xbar = Vector5::new(0.0, 0.0, 0.0, 0.0143, 0.0454); // near the operating point
    let periods = (DURATION / PERIOD) as usize;
    let (mut first, mut last) = (Vec::new(), Vec::new());
    for p in 0..periods {
        let readings = plant.readings(&xbar).map(|v| v as f32);
        let u = firmware.step(&mut state, &readings, false) as f64;
        let t0 = p as f64 * PERIOD;
        xbar = held_plant::after_period(&plant, &xbar, t0, PERIOD, SUBSTEPS, REFERENCE, |_| u);
        let t = (p + 1) as f64 * PERIOD;
        let fc = plant.contact_force_raw(&Vector4::new(xbar[1], xbar[2], xbar[3], xbar[4]));
        if (1.0..3.0).contains(&t) {
            first.push(fc);
        } else if t >= DURATION - 2.0 {
            last.push(fc);
        }
        if p % 4000 == 0 {
            let z = state.controller;
            println!(
                "t = {t:5.2} s  u = {u:8.2} N  C x = {fc:7.2} N  |a,b| = {:6.2} {:6.2} {:6.2} N",
                z[0].hypot(z[1]),
                z[2].hypot(z[3]),
                z[4].hypot(z[5])
            );
        }
    }
    let std = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt()
    };
    println!(
        "std of C x: {:.2} N over 1-3 s, {:.2} N over the last 2 s (learned)",
        std(&first),
        std(&last)
    );
}

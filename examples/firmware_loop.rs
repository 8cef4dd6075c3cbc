//! Drive the adaptive FTC the way firmware would: a fixed-rate loop that reads its sensors
//! (head and frame position and velocity, the contact force), calls the firmware step once per
//! period and holds the command until the next call. The controller runs in f32 (as on a
//! small microcontroller); the plant here is the simulator, read exactly. This is the step a
//! sampled simulation (`Scenario::sampling`) runs in its loop.
//!
//! Run: cargo run --release -p panto_core --example firmware_loop

#[path = "support/held_plant.rs"]
mod held_plant;

use nalgebra::{Vector4, Vector5};
use panto_core::augmented::b_bar1;
use panto_core::control::firmware::Firmware;
use panto_core::paper::paper_p;
use panto_core::{
    AdaptiveFtc, AdaptiveGains, AdaptiveState, FaultProfile, PantographParams, Plant,
};

const PERIOD: f32 = 1e-5; // control period [s] (100 kHz)
const REFERENCE: f64 = 100.0; // N

fn main() {
    let params = PantographParams::default();
    // Configuration (flash): gains, P Bbar1, initial estimates. State (RAM): the estimates.
    let ctrl = AdaptiveFtc::new(
        &paper_p().map(|v| v as f32),
        &b_bar1(&params).map(|v| v as f32),
        AdaptiveGains::paper(),
        AdaptiveState::paper(),
    )
    .expect("valid design");
    let firmware = Firmware {
        controller: ctrl,
        reference: REFERENCE as f32,
        period: PERIOD,
    };
    let mut state = firmware.start();

    let plant = Plant::new(&params);
    let fault = FaultProfile::paper();
    let mut xbar = Vector5::new(0.0, 0.0, 0.0, 0.0143, 0.0454); // near the operating point
    let dt = PERIOD as f64;
    let steps = (12.0 / dt) as usize;
    let mut sum_after = 0.0;
    let mut n_after = 0usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        // 1. Read the sensors (here: the simulated plant) and run the firmware once.
        let readings = plant.readings(&xbar).map(|v| v as f32);
        let u = firmware.step(&mut state, &readings, false) as f64;
        // 2. The actuator holds u for one period while the plant moves on.
        xbar = held_plant::after_period(&plant, &xbar, t, dt, 1, REFERENCE, |tt| {
            let (rho, f) = fault.at(tt);
            rho * u + f
        });
        let fc = plant.contact_force(&Vector4::new(xbar[1], xbar[2], xbar[3], xbar[4]));
        if t >= 11.0 {
            sum_after += fc;
            n_after += 1;
        }
        if k % 200_000 == 0 {
            println!(
                "t = {t:5.2} s  u = {u:8.2} N  F_c = {fc:7.2} N  k4hat = {:.3}  k5hat = {:.3}",
                state.controller[5], state.controller[6]
            );
        }
    }
    println!(
        "mean contact force over 11-12 s (rho = 0.2 since 10.2 s): {:.2} N",
        sum_after / n_after as f64
    );
}

//! What the firmware examples share: the simulated plant moving on between two of the
//! firmware's samples under the command it holds.

use nalgebra::Vector5;
use panto_core::integrate::rk4_step;
use panto_core::{AeroForces, Plant, PlantInputs};

/// xbar = [chi, x1', x2', x1, x2] after one control period of `substeps` RK4 steps [s each:
/// period / substeps] from `t0` [s], the actuator delivering `delivered(t)` [N] (the held
/// command, through a fault if there is one) and no aerodynamic force; chi integrates
/// `reference` - C x [N].
pub fn after_period(
    plant: &Plant,
    xbar: &Vector5<f64>,
    t0: f64,
    period: f64,
    substeps: usize,
    reference: f64,
    delivered: impl Fn(f64) -> f64,
) -> Vector5<f64> {
    let dt = period / substeps as f64;
    (0..substeps).fold(*xbar, |y0, s| {
        rk4_step(t0 + s as f64 * dt, dt, &y0, |t, y| {
            let inputs = PlantInputs {
                actuator: delivered(t),
                aero: AeroForces::default(),
            };
            plant.augmented_derivative(t, y, reference, &inputs)
        })
    })
}

//! # panto_core
//!
//! The pantograph-catenary system of Zhang, Mao, Jiang and Yan, "Adaptive and Robust
//! Fault-Tolerant Tracking Control of Contact Force of Pantograph-Catenary for High-Speed
//! Trains": a two-mass pantograph on a catenary whose stiffness and damping vary periodically
//! along each span (eqs. 1-4), actuator loss-of-effectiveness and bias faults (eq. 5),
//! band-limited white aerodynamic noise, the augmented integral-of-error system (eq. 7) and the
//! adaptive robust fault-tolerant controller (eqs. 18, 25, 31-35), integrated together by
//! fixed-step RK4.
//!
//! SI units throughout: m, m/s, N, kg, s.
//!
//! `no_std`: build with `default-features = false`. The plant, fault, noise, controller and
//! integrator code never allocates; the simulation loop allocates only its recording buffers
//! (through `alloc`), never inside a step. The `std` feature adds the thread-parallel batch runner.
#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

pub mod augmented;
#[cfg(feature = "std")]
pub mod batch;
pub mod control;
pub mod error;
pub mod fault;
pub mod integrate;
pub mod metrics;
pub mod noise;
pub mod paper;
pub mod params;
pub mod plant;
pub mod sim;

pub use control::adaptive::{AdaptiveFtc, AdaptiveGains, AdaptiveState};
pub use control::{Controller, ControllerState, FixedGain, Measurement, Passive, Pi};
pub use error::CoreError;
pub use fault::{BiasProfile, FaultProfile, Interp, Piecewise, Sinusoid};
pub use noise::{NoiseConfig, NoiseSource};
pub use params::PantographParams;
pub use plant::{Plant, PlantMatrices};
pub use sim::{ControllerSpec, Scenario, SimOutput, simulate};

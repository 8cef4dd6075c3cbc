//! Controllers of the uplift u [N]: the trait the simulation drives, and the baselines.
//!
//! A controller may carry its own continuous state (adaptive estimates); the simulation
//! integrates it in the same RK4 step as the plant, so the trait returns both the command and
//! the rate of that state.

pub mod adaptive;

use nalgebra::{SVector, Vector5};

use crate::error::{CoreError, all_finite, finite, non_negative};

/// Room for a controller's own state: K1hat (5), k4hat, k5hat for the adaptive controller.
pub const CONTROLLER_STATES: usize = 7;

/// A controller's own state (unused entries stay zero).
pub type ControllerState = SVector<f64, CONTROLLER_STATES>;

/// What a controller sees at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time [s].
    pub t: f64,
    /// Augmented state [chi (N s), x1' (m/s), x2' (m/s), x1 (m), x2 (m)].
    pub xbar: Vector5<f64>,
    /// Reference contact force y_r [N].
    pub reference: f64,
    /// Unclipped contact force C x [N].
    pub contact_force_raw: f64,
    /// The controller's [`Decay`] at `t`, evaluated by the loop with the other time-only terms.
    pub decay: f64,
}

/// A controller's one time-only term, `scale exp(-rate t)`: the adaptive law's
/// e_t = epsilon exp(-beta t), none for the others. The loop evaluates it once per stage time
/// (the lane kernel by a recurrence), so no controller calls exp per stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// Value at t = 0.
    pub scale: f64,
    /// Rate [1/s].
    pub rate: f64,
}

impl Decay {
    /// No time-only term.
    pub const NONE: Decay = Decay {
        scale: 0.0,
        rate: 0.0,
    };

    /// `scale exp(-rate t)` at time t [s], with nalgebra's exp (as the adaptive law's own).
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        if self.scale == 0.0 {
            return 0.0;
        }
        self.scale * nalgebra::ComplexField::exp(-self.rate * t)
    }
}

/// A state-feedback controller of the uplift force.
pub trait Controller {
    /// The controller's own state at t = 0.
    fn initial_state(&self) -> ControllerState {
        ControllerState::zeros()
    }

    /// The controller's time-only term, handed back in [`Measurement::decay`].
    fn decay(&self) -> Decay {
        Decay::NONE
    }

    /// Commanded uplift u [N] and the time derivative of the controller's own state.
    fn evaluate(&self, m: &Measurement, z: &ControllerState) -> (f64, ControllerState);
}

/// The passive pantograph: a constant static uplift u = F0 (air spring or spring loading).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passive {
    /// Static uplift F0 [N].
    pub uplift: f64,
}

impl Passive {
    /// Validated constant uplift [N].
    pub fn new(uplift: f64) -> Result<Self, CoreError> {
        let c = Passive { uplift };
        c.validate()?;
        Ok(c)
    }

    /// Refuses a non-finite uplift.
    pub fn validate(&self) -> Result<(), CoreError> {
        finite("controller.uplift", self.uplift).map(|_| ())
    }
}

impl Controller for Passive {
    #[inline(always)]
    fn evaluate(&self, _m: &Measurement, _z: &ControllerState) -> (f64, ControllerState) {
        (self.uplift, ControllerState::zeros())
    }
}

/// Fixed state feedback u = K xbar + u0 (e.g. the LMI gain K1 of Lemma 2: integral action
/// through chi, no adaptation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedGain {
    /// Gain on [chi, x1', x2', x1, x2] [N/(N s), N s/m, N s/m, N/m, N/m].
    pub k: Vector5<f64>,
    /// Feedforward offset [N].
    pub u0: f64,
}

impl FixedGain {
    /// Validated fixed gain.
    pub fn new(k: Vector5<f64>, u0: f64) -> Result<Self, CoreError> {
        let c = FixedGain { k, u0 };
        c.validate()?;
        Ok(c)
    }

    /// Refuses a non-finite gain or offset.
    pub fn validate(&self) -> Result<(), CoreError> {
        all_finite("controller.K", self.k.as_slice())?;
        finite("controller.u0", self.u0).map(|_| ())
    }
}

impl Controller for FixedGain {
    #[inline(always)]
    fn evaluate(&self, m: &Measurement, _z: &ControllerState) -> (f64, ControllerState) {
        (self.k.dot(&m.xbar) + self.u0, ControllerState::zeros())
    }
}

/// PI on the contact force: u = u0 + kp e + ki chi, e = y_r - C x, chi = integral of e
/// (the augmented state already carries the integral).
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(clippy::upper_case_acronyms)] // the name Python users know: pantors.PI
pub struct PI {
    /// Proportional gain [N/N].
    pub kp: f64,
    /// Integral gain [1/s].
    pub ki: f64,
    /// Feedforward offset [N].
    pub u0: f64,
}

impl PI {
    /// Validated PI gains: kp, ki >= 0.
    pub fn new(kp: f64, ki: f64, u0: f64) -> Result<Self, CoreError> {
        let c = PI { kp, ki, u0 };
        c.validate()?;
        Ok(c)
    }

    /// Refuses negative or non-finite gains and a non-finite offset.
    pub fn validate(&self) -> Result<(), CoreError> {
        non_negative("controller.kp", self.kp)?;
        non_negative("controller.ki", self.ki)?;
        finite("controller.u0", self.u0).map(|_| ())
    }
}

impl Controller for PI {
    #[inline(always)]
    fn evaluate(&self, m: &Measurement, _z: &ControllerState) -> (f64, ControllerState) {
        let e = m.reference - m.contact_force_raw;
        (
            self.u0 + self.kp * e + self.ki * m.xbar[0],
            ControllerState::zeros(),
        )
    }
}

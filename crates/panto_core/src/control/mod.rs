//! Controllers of the uplift u [N]: the trait the simulation drives, and the baselines.
//!
//! A controller may carry its own continuous state (adaptive estimates); the simulation
//! integrates it in the same RK4 step as the plant, so the trait returns both the command and
//! the rate of that state.

pub mod adaptive;
pub mod firmware;
pub mod observer;
pub mod periodic;

use nalgebra::{SVector, SimdRealField, SimdValue, Vector5};

use crate::error::{CoreError, all_finite, finite, non_negative};

/// Where a scenario keeps its controller: what the controllers' `new`, which build a
/// scenario's part, locate their errors in (their `validate` names only their own fields).
pub(crate) const IN_SCENARIO: &str = "controller";

/// Room for a controller's own state: K1hat (5), k4hat, k5hat for the adaptive controller;
/// the span feedforward's six coefficients; the observer's six estimates.
pub const CONTROLLER_STATES: usize = 7;

/// A lane value from one f64 per lane (lane l gets `f(l)`; f64 itself has one lane).
#[inline]
pub fn gather<T: SimdValue<Element = f64>>(mut f: impl FnMut(usize) -> f64) -> T {
    let mut v = T::splat(f(0));
    for l in 1..T::LANES {
        v.replace(l, f(l));
    }
    v
}

/// A controller's own state (unused entries stay zero).
pub type ControllerState<T = f64> = SVector<T, CONTROLLER_STATES>;

/// What a controller sees at one instant (f64, or lanes of f64 in a pack of scenarios).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<T = f64> {
    /// Time [s].
    pub t: f64,
    /// Augmented state [chi (N s), x1' (m/s), x2' (m/s), x1 (m), x2 (m)].
    pub xbar: SVector<T, 5>,
    /// Reference contact force y_r [N].
    pub reference: T,
    /// Unclipped contact force C x [N].
    pub contact_force_raw: T,
    /// The controller's [`Decay`] at `t`, evaluated by the loop with the other time-only terms.
    pub decay: T,
}

/// A controller's one time-only term, `scale exp(-rate t)`: the adaptive law's
/// e_t = epsilon exp(-beta t), none for the others. The loop evaluates it once per stage time
/// (the lane kernel by a recurrence), so no controller calls exp per stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay<T = f64> {
    /// Value at t = 0.
    pub scale: T,
    /// Rate [1/s].
    pub rate: T,
}

impl Decay<f64> {
    /// No time-only term.
    pub const NONE: Decay = Decay {
        scale: 0.0,
        rate: 0.0,
    };

    /// `scale exp(-rate t)` at time t [s], with libm's exp in every build: std's would be the
    /// platform's, and glibc picks its exp by CPU (an FMA variant or not), which moved the
    /// paper run's saturated, chaotic rows from one x86-64 machine to another.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        if self.scale == 0.0 {
            return 0.0;
        }
        self.scale * libm::exp(-self.rate * t)
    }
}

/// A state-feedback controller of the uplift force, over f64 or over lanes of f64 (a pack of
/// scenarios, one per lane: the same law, [`crate::lanes`]).
pub trait Controller<T: SimdRealField + Copy = f64> {
    /// The controller's own state at t = 0.
    fn initial_state(&self) -> ControllerState<T> {
        SVector::from([T::zero(); CONTROLLER_STATES])
    }

    /// The controller's time-only term, handed back in [`Measurement::decay`].
    fn decay(&self) -> Decay<T> {
        Decay {
            scale: T::zero(),
            rate: T::zero(),
        }
    }

    /// Commanded uplift u [N] and the time derivative of the controller's own state.
    fn evaluate(&self, m: &Measurement<T>, z: &ControllerState<T>) -> (T, ControllerState<T>);
}

/// The passive pantograph: a constant static uplift u = F0 (air spring or spring loading).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passive<T = f64> {
    /// Static uplift F0 [N].
    pub uplift: T,
}

impl Passive {
    /// Validated constant uplift [N]; errors are located in the scenario's controller
    /// (`controller.uplift`).
    pub fn new(uplift: f64) -> Result<Self, CoreError> {
        let c = Passive { uplift };
        c.validate().map_err(|e| e.within(IN_SCENARIO))?;
        Ok(c)
    }

    /// Refuses a non-finite uplift.
    pub fn validate(&self) -> Result<(), CoreError> {
        finite("uplift", self.uplift).map(|_| ())
    }
}

impl<T: SimdRealField + Copy> Controller<T> for Passive<T> {
    #[inline(always)]
    fn evaluate(&self, _m: &Measurement<T>, _z: &SVector<T, 7>) -> (T, SVector<T, 7>) {
        (self.uplift, SVector::from([T::zero(); 7]))
    }
}

/// Fixed state feedback u = K xbar + u0 (e.g. the LMI gain K1 of Lemma 2: integral action
/// through chi, no adaptation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedGain<T = f64> {
    /// Gain on [chi, x1', x2', x1, x2] [N/(N s), N s/m, N s/m, N/m, N/m].
    pub k: SVector<T, 5>,
    /// Feedforward offset [N].
    pub u0: T,
}

impl FixedGain {
    /// Validated fixed gain; errors are located in the scenario's controller (`controller.K[0]`).
    pub fn new(k: Vector5<f64>, u0: f64) -> Result<Self, CoreError> {
        let c = FixedGain { k, u0 };
        c.validate().map_err(|e| e.within(IN_SCENARIO))?;
        Ok(c)
    }

    /// Refuses a non-finite gain or offset.
    pub fn validate(&self) -> Result<(), CoreError> {
        all_finite("K", self.k.as_slice())?;
        finite("u0", self.u0).map(|_| ())
    }
}

impl<T: SimdRealField + Copy> Controller<T> for FixedGain<T> {
    #[inline(always)]
    fn evaluate(&self, m: &Measurement<T>, _z: &SVector<T, 7>) -> (T, SVector<T, 7>) {
        let mut kx = T::zero();
        for i in 0..5 {
            kx += self.k[i] * m.xbar[i];
        }
        (kx + self.u0, SVector::from([T::zero(); 7]))
    }
}

/// PI on the contact force: u = u0 + kp e + ki chi, e = y_r - C x, chi = integral of e
/// (the augmented state already carries the integral).
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(clippy::upper_case_acronyms)] // the name Python users know: pantors.PI
pub struct PI<T = f64> {
    /// Proportional gain [N/N].
    pub kp: T,
    /// Integral gain [1/s].
    pub ki: T,
    /// Feedforward offset [N].
    pub u0: T,
}

impl PI {
    /// Validated PI gains: kp, ki >= 0; errors are located in the scenario's controller
    /// (`controller.kp`).
    pub fn new(kp: f64, ki: f64, u0: f64) -> Result<Self, CoreError> {
        let c = PI { kp, ki, u0 };
        c.validate().map_err(|e| e.within(IN_SCENARIO))?;
        Ok(c)
    }

    /// Refuses negative or non-finite gains and a non-finite offset.
    pub fn validate(&self) -> Result<(), CoreError> {
        non_negative("kp", self.kp)?;
        non_negative("ki", self.ki)?;
        finite("u0", self.u0).map(|_| ())
    }
}

impl<T: SimdRealField + Copy> Controller<T> for PI<T> {
    #[inline(always)]
    fn evaluate(&self, m: &Measurement<T>, _z: &SVector<T, 7>) -> (T, SVector<T, 7>) {
        let e = m.reference - m.contact_force_raw;
        (
            self.u0 + self.kp * e + self.ki * m.xbar[0],
            SVector::from([T::zero(); 7]),
        )
    }
}

//! The physical actuator between the (faulty) demand rho u + f and the frame: saturation, a
//! rate limit and a first-order lag. Off by default (the paper's ideal actuator).
//!
//! - Static (no rate limit, no lag): F = clamp(rho u + f, u_min, u_max).
//! - Dynamic: F is a state, integrated in the same RK4 step as the plant,
//!   dF/dt = clamp((clamp(rho u + f, u_min, u_max) - F) / tau, -rate_max, rate_max),
//!   tau = `time_constant`, or [`RATE_TRACKING_TIME`] for a pure rate limiter.
//!
//! Windup: the paper's laws integrate chi and the adaptive estimates whatever the actuator
//! does, so a saturated actuator winds them up. With `anti_windup` (the default) they are held
//! while a limit binds (conditional integration, also called clamping).

use crate::error::{CoreError, Rule, at_least, finite, positive};

/// How fast a pure rate limiter (no `time_constant`) follows the command when its rate limit
/// does not bind [s]. Small against the plant's fastest mode (~ 0.01 s), large enough for
/// RK4 at the step sizes this simulator uses (dt <= this is checked).
pub const RATE_TRACKING_TIME: f64 = 1e-4;

crate::schema! {
    /// Limits on the force the actuator delivers, rho u + f [N]. The default (an example, its
    /// limits must be given) is the realistic actuator without its rate limit and lag.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Actuator {
        /// smallest force it can deliver [N].
        u_min: f64 = -300.0 => required,
        /// largest force it can deliver [N] (> u_min).
        u_max: f64 = 300.0 => required,
        /// largest |dF/dt| [N/s], or None for no rate limit.
        rate_max: Option<f64> = None,
        /// first-order lag of the delivered force [s], or None for none; at least the step dt.
        time_constant: Option<f64> = None,
        /// while a limit binds, hold chi and the controller's own states (the adaptive
        /// estimates): conditional integration. Without it the paper's laws keep integrating
        /// against a force the actuator cannot give.
        anti_windup: bool = true,
    }
}

/// The force delivered at one instant and whether a limit binds (f64 and bool, or lanes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delivered<T = f64, B = bool> {
    /// The force on the frame [N].
    pub force: T,
    /// d(force)/dt of a dynamic actuator [N/s] (0 for a static one).
    pub rate: T,
    /// A saturation or rate limit binds.
    pub limited: B,
}

impl Actuator {
    /// [`Actuator::check`], its errors located where a scenario or an active pantograph keeps
    /// its actuator (`actuator.u_min`). The FE run calls this (the FE module still names its
    /// fields in full); the scenario and the binding call `check` and add the location.
    pub fn validate(&self, dt: f64) -> Result<(), CoreError> {
        self.check(dt).map_err(|e| e.within("actuator"))
    }

    /// Refuses non-finite or crossed limits, a non-positive rate limit or time constant, and a
    /// lag too fast for RK4 at the step `dt` [s]. Errors name the actuator's own fields
    /// (`u_min`; the lag is `time_constant`, the rate limit's lag included); the caller adds
    /// where it keeps the actuator.
    pub fn check(&self, dt: f64) -> Result<(), CoreError> {
        finite("u_min", self.u_min)?;
        finite("u_max", self.u_max)?;
        if self.u_max <= self.u_min {
            return Err(CoreError::new(
                "u_max",
                self.u_max,
                Rule::AtLeast { limit: self.u_min },
            ));
        }
        if let Some(r) = self.rate_max {
            positive("rate_max", r)?;
        }
        if let Some(tau) = self.time_constant {
            positive("time_constant", tau)?;
        }
        if self.is_dynamic() {
            at_least("time_constant", self.tracking_time(), dt)?;
        }
        Ok(())
    }

    /// True when the delivered force is a state of its own (rate limit or lag).
    pub fn is_dynamic(&self) -> bool {
        self.rate_max.is_some() || self.time_constant.is_some()
    }

    /// The lag the dynamic actuator follows its command with [s].
    pub fn tracking_time(&self) -> f64 {
        self.time_constant.unwrap_or(RATE_TRACKING_TIME)
    }

    /// The demand clamped to [u_min, u_max], and whether it had to be.
    #[inline]
    pub fn saturate(&self, demand: f64) -> (f64, bool) {
        let f = demand.clamp(self.u_min, self.u_max);
        (f, f != demand)
    }

    /// What the actuator delivers for `demand` = rho u + f [N], its force state being `state`
    /// [N] (used only when dynamic).
    #[inline]
    pub fn deliver(&self, demand: f64, state: f64) -> Delivered {
        let (target, saturated) = self.saturate(demand);
        if !self.is_dynamic() {
            return Delivered {
                force: target,
                rate: 0.0,
                limited: saturated,
            };
        }
        let wanted = (target - state) / self.tracking_time();
        let (rate, rate_limited) = match self.rate_max {
            Some(r) => {
                let c = wanted.clamp(-r, r);
                (c, c != wanted)
            }
            None => (wanted, false),
        };
        Delivered {
            force: state,
            rate,
            limited: saturated || rate_limited,
        }
    }
}

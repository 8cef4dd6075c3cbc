//! Actuator faults (5): u_F = rho(t) u + f(t).
//!
//! rho(t) is a loss of effectiveness in (0, 1]; f(t) a bias force [N].

use alloc::format;
use alloc::vec::Vec;

use crate::error::{CoreError, finite, positive};

/// How a piecewise profile is read between breakpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interp {
    /// Straight lines between breakpoints.
    Linear,
    /// Zero-order hold: the value of the last breakpoint at or before t.
    Hold,
}

/// A profile through breakpoints (t_i, v_i), constant before the first and after the last.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    times: Vec<f64>,
    values: Vec<f64>,
    interp: Interp,
}

impl Piecewise {
    /// Validates: at least one point, equal lengths, finite, times strictly increasing.
    pub fn new(
        field: &str,
        times: Vec<f64>,
        values: Vec<f64>,
        interp: Interp,
    ) -> Result<Self, CoreError> {
        if times.is_empty() {
            return Err(CoreError::invalid(
                format!("{field}.times"),
                "needs at least one breakpoint",
            ));
        }
        if times.len() != values.len() {
            return Err(CoreError::invalid(
                field,
                format!("{} times but {} values", times.len(), values.len()),
            ));
        }
        for (i, (t, v)) in times.iter().zip(&values).enumerate() {
            finite(&format!("{field}.times[{i}]"), *t)?;
            finite(&format!("{field}.values[{i}]"), *v)?;
        }
        for i in 1..times.len() {
            if times[i] <= times[i - 1] {
                return Err(CoreError::invalid(
                    format!("{field}.times"),
                    format!(
                        "must be strictly increasing (no duplicates), got times[{}]={:?} and times[{i}]={:?}",
                        i - 1,
                        times[i - 1],
                        times[i]
                    ),
                ));
            }
        }
        Ok(Piecewise {
            times,
            values,
            interp,
        })
    }

    /// A constant profile.
    pub fn constant(value: f64) -> Self {
        Piecewise {
            times: alloc::vec![0.0],
            values: alloc::vec![value],
            interp: Interp::Hold,
        }
    }

    /// The breakpoint values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The value at time t [s].
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        let ts = &self.times;
        let n = ts.len();
        // A NaN t goes here too: partition_point would return 0 for it and the index below
        // would underflow.
        if t.is_nan() || t <= ts[0] {
            // Hold and linear agree before the first breakpoint.
            return self.values[0];
        }
        if t >= ts[n - 1] {
            return self.values[n - 1];
        }
        // Index of the last breakpoint <= t; profiles are short, so a linear scan is fastest.
        let i = ts.partition_point(|&ti| ti <= t) - 1;
        match self.interp {
            Interp::Hold => self.values[i],
            Interp::Linear => {
                let w = (t - ts[i]) / (ts[i + 1] - ts[i]);
                self.values[i] + w * (self.values[i + 1] - self.values[i])
            }
        }
    }
}

/// One sinusoidal bias component amp * sin(omega t + phase).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid {
    /// Amplitude [N].
    pub amplitude: f64,
    /// Angular frequency [rad/s].
    pub omega: f64,
    /// Phase [rad].
    pub phase: f64,
}

/// Bias f(t) = constant + sum of sinusoids + an optional piecewise profile [N].
#[derive(Debug, Clone, PartialEq)]
pub struct BiasProfile {
    /// Constant part [N].
    pub constant: f64,
    /// Sinusoidal parts.
    pub sinusoids: Vec<Sinusoid>,
    /// Piecewise part (absent = 0).
    pub piecewise: Option<Piecewise>,
}

impl BiasProfile {
    /// No bias.
    pub fn none() -> Self {
        BiasProfile {
            constant: 0.0,
            sinusoids: Vec::new(),
            piecewise: None,
        }
    }

    /// The bias at time t [s], in N.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        let mut f = self.constant;
        for s in &self.sinusoids {
            f += s.amplitude * libm::sin(s.omega * t + s.phase);
        }
        if let Some(p) = &self.piecewise {
            f += p.at(t);
        }
        f
    }

    fn validate(&self) -> Result<(), CoreError> {
        finite("fault.bias_constant", self.constant)?;
        for (i, s) in self.sinusoids.iter().enumerate() {
            finite(&format!("fault.bias_sinusoids[{i}].amplitude"), s.amplitude)?;
            finite(&format!("fault.bias_sinusoids[{i}].omega"), s.omega)?;
            finite(&format!("fault.bias_sinusoids[{i}].phase"), s.phase)?;
        }
        Ok(())
    }
}

/// Loss of effectiveness and bias together.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultProfile {
    /// rho(t) in (0, 1].
    pub rho: Piecewise,
    /// f(t) [N].
    pub bias: BiasProfile,
}

impl FaultProfile {
    /// Builds and validates: every rho breakpoint value in (0, 1].
    pub fn new(rho: Piecewise, bias: BiasProfile) -> Result<Self, CoreError> {
        let fault = FaultProfile { rho, bias };
        fault.validate()?;
        Ok(fault)
    }

    /// Refuses rho breakpoint values outside (0, 1] and a non-finite bias (the fields are public,
    /// so a profile built by hand is checked again before a run).
    pub fn validate(&self) -> Result<(), CoreError> {
        for (i, &r) in self.rho.values().iter().enumerate() {
            positive(&format!("fault.rho_values[{i}]"), r)?;
            if r > 1.0 {
                return Err(CoreError::value(
                    format!("fault.rho_values[{i}]"),
                    r,
                    "in (0, 1]",
                ));
            }
        }
        self.bias.validate()
    }

    /// No fault: rho = 1, f = 0.
    pub fn none() -> Self {
        FaultProfile {
            rho: Piecewise::constant(1.0),
            bias: BiasProfile::none(),
        }
    }

    /// Section 4: rho = 1 until 10 s, linear to 0.2 at 10.2 s, then 0.2; f = 20 sin(3 t).
    pub fn paper() -> Self {
        let rho = Piecewise {
            times: alloc::vec![0.0, 10.0, 10.2],
            values: alloc::vec![1.0, 1.0, 0.2],
            interp: Interp::Linear,
        };
        let bias = BiasProfile {
            constant: 0.0,
            sinusoids: alloc::vec![Sinusoid {
                amplitude: 20.0,
                omega: 3.0,
                phase: 0.0
            }],
            piecewise: None,
        };
        FaultProfile { rho, bias }
    }

    /// rho(t) and f(t) [N] at time t [s].
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64) {
        (self.rho.at(t), self.bias.at(t))
    }
}

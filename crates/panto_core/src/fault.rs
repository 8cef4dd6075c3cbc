//! Actuator faults (5): u_F = rho(t) u + f(t).
//!
//! rho(t) is a loss of effectiveness in (0, 1]; f(t) a bias force [N].

use alloc::vec::Vec;

use crate::error::{CoreError, Rule, all_finite, finite};

/// How a piecewise profile is read between breakpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interp {
    /// Straight lines between breakpoints.
    Linear,
    /// Zero-order hold: the value of the last breakpoint at or before t.
    Hold,
}

/// The field paths of one breakpoint profile, as the user spells them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BreakpointFields {
    /// Path of the times, e.g. `fault.rho_times`.
    pub times: &'static str,
    /// Path of the values, e.g. `fault.rho_values`.
    pub values: &'static str,
}

/// rho(t)'s breakpoints.
pub const RHO_FIELDS: BreakpointFields = BreakpointFields {
    times: "fault.rho_times",
    values: "fault.rho_values",
};

/// The piecewise bias's breakpoints.
pub const BIAS_FIELDS: BreakpointFields = BreakpointFields {
    times: "fault.bias_times",
    values: "fault.bias_values",
};

/// A profile through breakpoints (t_i, v_i), constant before the first and after the last.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    times: Vec<f64>,
    values: Vec<f64>,
    interp: Interp,
}

impl Piecewise {
    /// Validates: at least one point, equal lengths, finite, times strictly increasing. Errors
    /// name `fields`.
    pub fn new(
        fields: BreakpointFields,
        times: Vec<f64>,
        values: Vec<f64>,
        interp: Interp,
    ) -> Result<Self, CoreError> {
        check_breakpoints(fields, &times, &values)?;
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

    /// The breakpoint times [s].
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The breakpoint values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// How the profile is read between breakpoints.
    pub fn interp(&self) -> Interp {
        self.interp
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
            for (field, v) in [
                ("fault.bias_sinusoids[].amplitude", s.amplitude),
                ("fault.bias_sinusoids[].omega", s.omega),
                ("fault.bias_sinusoids[].phase", s.phase),
            ] {
                if !v.is_finite() {
                    return Err(CoreError::at(field, i, v, Rule::Finite));
                }
            }
        }
        match &self.piecewise {
            Some(p) => check_breakpoints(BIAS_FIELDS, &p.times, &p.values),
            None => Ok(()),
        }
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
        check_breakpoints(RHO_FIELDS, &self.rho.times, &self.rho.values)?;
        for (i, &r) in self.rho.values().iter().enumerate() {
            if !(r > 0.0 && r <= 1.0) {
                return Err(CoreError::at(RHO_FIELDS.values, i, r, Rule::UnitInterval));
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

/// The rule of every breakpoint profile: at least one point, as many values as times, all
/// finite, times strictly increasing.
pub fn check_breakpoints(
    fields: BreakpointFields,
    times: &[f64],
    values: &[f64],
) -> Result<(), CoreError> {
    if times.is_empty() {
        return Err(CoreError::new(fields.times, 0.0, Rule::NotEmpty));
    }
    if times.len() != values.len() {
        return Err(CoreError::new(
            fields.values,
            values.len() as f64,
            Rule::SameLength {
                other: fields.times,
                len: times.len(),
            },
        ));
    }
    all_finite(fields.times, times)?;
    all_finite(fields.values, values)?;
    for i in 1..times.len() {
        if times[i] <= times[i - 1] {
            return Err(CoreError::at(
                fields.times,
                i,
                times[i],
                Rule::StrictlyIncreasing {
                    previous: times[i - 1],
                },
            ));
        }
    }
    Ok(())
}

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

/// The fields of one breakpoint profile, as the fault names them (the user spells them in
/// `fault`: `fault.rho_times`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BreakpointFields {
    /// The times, e.g. `rho_times`.
    pub times: &'static str,
    /// The values, e.g. `rho_values`.
    pub values: &'static str,
}

/// rho(t)'s breakpoints.
pub const RHO_FIELDS: BreakpointFields = BreakpointFields {
    times: "rho_times",
    values: "rho_values",
};

/// The piecewise bias's breakpoints.
pub const BIAS_FIELDS: BreakpointFields = BreakpointFields {
    times: "bias_times",
    values: "bias_values",
};

/// Where a scenario keeps its fault: what [`Piecewise::new`] and [`FaultProfile::new`], which
/// build a scenario's part, locate their errors in.
const IN_SCENARIO: &str = "fault";

/// A profile through breakpoints (t_i, v_i), constant before the first and after the last.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    times: Vec<f64>,
    values: Vec<f64>,
    interp: Interp,
}

impl Piecewise {
    /// Validates: at least one point, equal lengths, finite, times not decreasing, a time at
    /// most twice (twice = a step: the profile jumps there, and takes the later value at the
    /// step's time). Errors name `fields` within the scenario's fault (`fault.rho_times[2]`).
    pub fn new(
        fields: BreakpointFields,
        times: Vec<f64>,
        values: Vec<f64>,
        interp: Interp,
    ) -> Result<Self, CoreError> {
        check_breakpoints(fields, &times, &values).map_err(|e| e.within(IN_SCENARIO))?;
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
        // A NaN t goes here too: partition_point would return 0 for it and the index below
        // would underflow.
        if t.is_nan() || t <= ts[0] {
            return self.values[0];
        }
        // Index of the last breakpoint <= t; profiles are short, so a linear scan is fastest.
        self.on_segment(ts.partition_point(|&ti| ti <= t) - 1, t)
    }

    /// The value at t [s] on segment i (the last breakpoint <= t), t > times[0].
    #[inline]
    fn on_segment(&self, i: usize, t: f64) -> f64 {
        let (ts, vs) = (&self.times, &self.values);
        // Hold and linear agree before the first breakpoint and after the last.
        if i + 1 >= ts.len() {
            return vs[ts.len() - 1];
        }
        match self.interp {
            Interp::Hold => vs[i],
            Interp::Linear => {
                let w = (t - ts[i]) / (ts[i + 1] - ts[i]);
                vs[i] + w * (vs[i + 1] - vs[i])
            }
        }
    }

    /// A reader for times that move little between calls (a run's stage times): the same
    /// values as [`Piecewise::at`], found by walking from the last segment instead of
    /// searching.
    pub fn cursor(&self) -> PiecewiseCursor<'_> {
        PiecewiseCursor {
            profile: self,
            segment: 0,
            steady: (f64::INFINITY, f64::NEG_INFINITY, 0.0),
        }
    }
}

/// [`Piecewise::cursor`]: reads a profile from where it read last.
#[derive(Debug, Clone)]
pub struct PiecewiseCursor<'a> {
    profile: &'a Piecewise,
    segment: usize,
    /// A stretch [from, to) where the profile is constant, and its value.
    steady: (f64, f64, f64),
}

impl PiecewiseCursor<'_> {
    /// The value at t [s], the same as [`Piecewise::at`]; fast when t moves little between
    /// calls, fastest where the profile is constant.
    #[inline]
    pub fn at(&mut self, t: f64) -> f64 {
        let (from, to, value) = self.steady;
        if from <= t && t < to {
            return value;
        }
        let p = self.profile;
        let ts = &p.times;
        if t.is_nan() || t <= ts[0] {
            return p.values[0];
        }
        // Stage times can come back by an ulp (t + dt against the next step's (k + 1) dt).
        while self.segment > 0 && ts[self.segment] > t {
            self.segment -= 1;
        }
        while self.segment + 1 < ts.len() && ts[self.segment + 1] <= t {
            self.segment += 1;
        }
        let value = p.on_segment(self.segment, t);
        // On a flat segment (or past the last breakpoint) every t to the next breakpoint gives
        // these very bits (v + w 0 = v), so they are kept for it.
        let i = self.segment;
        let last = i + 1 >= ts.len();
        if last || p.values[i] == p.values[i + 1] || p.interp == Interp::Hold {
            let to = if last { f64::INFINITY } else { ts[i + 1] };
            self.steady = (ts[i], to, value);
        }
        value
    }

    /// The stretch [from, to) [s] on which the last value read holds, and that value (an
    /// empty stretch when the profile was not flat there).
    pub fn steady(&self) -> (f64, f64, f64) {
        self.steady
    }
}

impl Piecewise {
    /// The first time [s] the profile leaves `rest` (None if it never does): 0 when it starts
    /// away from it; with linear reading, the breakpoint before the first one away from it.
    pub fn leaves(&self, rest: f64) -> Option<f64> {
        let i = self.values.iter().position(|&v| v != rest)?;
        Some(match (i, self.interp) {
            (0, _) => 0.0,
            (_, Interp::Linear) => self.times[i - 1],
            (_, Interp::Hold) => self.times[i],
        })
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

impl Sinusoid {
    /// The argument of its sine at time t [s]: omega t + phase [rad].
    #[inline]
    pub fn phase_at(&self, t: f64) -> f64 {
        self.omega * t + self.phase
    }

    /// Refuses a non-finite amplitude, frequency or phase.
    pub fn validate(&self) -> Result<(), CoreError> {
        finite("amplitude", self.amplitude)?;
        finite("omega", self.omega)?;
        finite("phase", self.phase)?;
        Ok(())
    }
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
        let sines = self.sinusoids.iter().map(|s| libm::sin(s.phase_at(t)));
        self.sum(sines, self.piecewise.as_ref().map_or(0.0, |p| p.at(t)))
    }

    /// The bias [N] from the sines of its sinusoids' phases (in order) and its piecewise
    /// part's value: [`BiasProfile::at`] for callers that have the sines already.
    #[inline]
    pub fn sum(&self, sines: impl IntoIterator<Item = f64>, piecewise: f64) -> f64 {
        let mut f = self.constant;
        for (s, sine) in self.sinusoids.iter().zip(sines) {
            f += s.amplitude * sine;
        }
        if self.piecewise.is_some() {
            f += piecewise;
        }
        f
    }

    /// Named as the fault's fields (`bias_constant`, `bias_sinusoids[1].omega`): the bias is
    /// spelt flat in the fault.
    fn validate(&self) -> Result<(), CoreError> {
        finite("bias_constant", self.constant)?;
        for (i, s) in self.sinusoids.iter().enumerate() {
            s.validate()
                .map_err(|e| e.at_index(i).within("bias_sinusoids"))?;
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
    /// Builds and validates: every rho breakpoint value in (0, 1]. Errors are located in the
    /// scenario's fault (`fault.rho_values[0]`).
    pub fn new(rho: Piecewise, bias: BiasProfile) -> Result<Self, CoreError> {
        let fault = FaultProfile { rho, bias };
        fault.validate().map_err(|e| e.within(IN_SCENARIO))?;
        Ok(fault)
    }

    /// Refuses rho breakpoint values outside (0, 1] and a non-finite bias (the fields are public,
    /// so a profile built by hand is checked again before a run). Errors name the fault's own
    /// fields (`rho_values[0]`); a scenario locates them in `fault`.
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

    /// When the loss of effectiveness starts: the first time rho leaves 1 [s], or None.
    pub fn rho_onset(&self) -> Option<f64> {
        self.rho.leaves(1.0)
    }

    /// When the bias starts: 0 with a constant or a sinusoid, else the first time its piecewise
    /// part leaves 0 [s], or None without a bias.
    pub fn bias_onset(&self) -> Option<f64> {
        let b = &self.bias;
        if b.constant != 0.0 || b.sinusoids.iter().any(|s| s.amplitude != 0.0) {
            return Some(0.0);
        }
        b.piecewise.as_ref().and_then(|p| p.leaves(0.0))
    }

    /// When the fault is complete: the later onset of the parts present, rho's and the bias's
    /// [s]; None without a fault. The paper's fault (bias from 0 s, rho from 10 s) is at 10 s;
    /// a bias-only fault is at its bias's onset. Recovery is measured from here.
    pub fn fault_time(&self) -> Option<f64> {
        match (self.rho_onset(), self.bias_onset()) {
            (Some(r), Some(b)) => Some(r.max(b)),
            (r, b) => r.or(b),
        }
    }

    /// rho(t) and f(t) [N] at time t [s].
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64) {
        (self.rho.at(t), self.bias.at(t))
    }
}

/// The rule of every breakpoint profile: at least one point, as many values as times, all
/// finite, times not decreasing, no time more than twice (two equal times are a step).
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
        if times[i] < times[i - 1] {
            return Err(CoreError::at(
                fields.times,
                i,
                times[i],
                Rule::NotDecreasing {
                    previous: times[i - 1],
                },
            ));
        }
        if i >= 2 && times[i] == times[i - 1] && times[i] == times[i - 2] {
            return Err(CoreError::at(fields.times, i, times[i], Rule::AtMostTwice));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    extern crate std;

    use std::string::{String, ToString};
    use std::vec;

    use super::*;

    fn path(e: &CoreError) -> String {
        e.field_path().to_string()
    }

    /// `e` refuses `field` (its path, index filled in) for breaking `rule`.
    fn refused(e: &CoreError, field: &str, rule: Rule) {
        assert_eq!((path(e).as_str(), e.rule), (field, rule), "{e}");
    }

    /// (1, 2), (3, 6), (4, -2): up, then down.
    fn profile(interp: Interp) -> Piecewise {
        Piecewise::new(
            RHO_FIELDS,
            vec![1.0, 3.0, 4.0],
            vec![2.0, 6.0, -2.0],
            interp,
        )
        .unwrap()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn linear_piecewise_at_between_before_and_after_breakpoints() {
        let p = profile(Interp::Linear);
        let at_breakpoints = [(1.0, 2.0), (3.0, 6.0), (4.0, -2.0)];
        let between = [(2.0, 4.0), (1.5, 3.0), (3.5, 2.0), (3.75, 0.0)];
        let before = [(0.0, 2.0), (-1e9, 2.0), (f64::NEG_INFINITY, 2.0)];
        let after = [(4.5, -2.0), (1e9, -2.0), (f64::INFINITY, -2.0)];
        for &(t, v) in at_breakpoints
            .iter()
            .chain(&between)
            .chain(&before)
            .chain(&after)
        {
            assert!(close(p.at(t), v), "at({t}) = {}, want {v}", p.at(t));
        }
    }

    #[test]
    fn hold_piecewise_at_between_before_and_after_breakpoints() {
        let p = profile(Interp::Hold);
        let at_breakpoints = [(1.0, 2.0), (3.0, 6.0), (4.0, -2.0)];
        let between = [(2.0, 2.0), (2.999, 2.0), (3.5, 6.0)];
        let before = [(0.0, 2.0), (f64::NEG_INFINITY, 2.0)];
        let after = [(10.0, -2.0), (f64::INFINITY, -2.0)];
        for &(t, v) in at_breakpoints
            .iter()
            .chain(&between)
            .chain(&before)
            .chain(&after)
        {
            assert_eq!(p.at(t), v, "at({t})");
        }
    }

    #[test]
    fn nan_time_returns_the_first_value() {
        assert_eq!(profile(Interp::Linear).at(f64::NAN), 2.0);
        assert_eq!(profile(Interp::Hold).at(f64::NAN), 2.0);
    }

    #[test]
    fn constant_profile_is_one_held_breakpoint() {
        let p = Piecewise::constant(0.7);
        assert_eq!(
            (p.times(), p.values(), p.interp()),
            (&[0.0][..], &[0.7][..], Interp::Hold)
        );
        for t in [-5.0, 0.0, 3.0, f64::NAN] {
            assert_eq!(p.at(t), 0.7);
        }
    }

    #[test]
    fn new_refuses_empty_times() {
        let e = Piecewise::new(RHO_FIELDS, vec![], vec![], Interp::Linear).unwrap_err();
        refused(&e, "fault.rho_times", Rule::NotEmpty);
        // Values without times are refused for the missing times.
        let e = Piecewise::new(BIAS_FIELDS, vec![], vec![1.0], Interp::Hold).unwrap_err();
        refused(&e, "fault.bias_times", Rule::NotEmpty);
    }

    #[test]
    fn new_refuses_unequal_lengths() {
        let e = Piecewise::new(RHO_FIELDS, vec![0.0, 1.0], vec![1.0], Interp::Linear).unwrap_err();
        let rule = Rule::SameLength {
            other: "rho_times",
            len: 2,
        };
        refused(&e, "fault.rho_values", rule);
        assert_eq!(e.value, 1.0);
        // The other field is shown where the refused one is.
        assert!(
            e.to_string()
                .contains("as many entries as fault.rho_times (2)"),
            "{e}"
        );
    }

    #[test]
    fn new_refuses_non_finite_entries_by_index() {
        let e = Piecewise::new(
            RHO_FIELDS,
            vec![0.0, 1.0, f64::NAN],
            vec![1.0, 1.0, 1.0],
            Interp::Linear,
        )
        .unwrap_err();
        refused(&e, "fault.rho_times[2]", Rule::Finite);
        assert!(e.value.is_nan());
        let e = Piecewise::new(
            BIAS_FIELDS,
            vec![0.0, 1.0],
            vec![f64::INFINITY, 0.0],
            Interp::Hold,
        )
        .unwrap_err();
        refused(&e, "fault.bias_values[0]", Rule::Finite);
        assert_eq!(e.value, f64::INFINITY);
    }

    #[test]
    fn new_refuses_decreasing_times_and_a_time_thrice() {
        for (times, index, previous) in [
            (vec![0.0, 3.0, 1.0], 2, 3.0),
            (vec![5.0, -1.0, 7.0], 1, 5.0),
        ] {
            let e = Piecewise::new(RHO_FIELDS, times.clone(), vec![1.0; 3], Interp::Linear)
                .unwrap_err();
            let rule = Rule::NotDecreasing { previous };
            refused(&e, &std::format!("fault.rho_times[{index}]"), rule);
            assert_eq!(e.value, times[index]);
        }
        let e = Piecewise::new(
            RHO_FIELDS,
            vec![0.0, 2.0, 2.0, 2.0],
            vec![1.0; 4],
            Interp::Linear,
        )
        .unwrap_err();
        refused(&e, "fault.rho_times[3]", Rule::AtMostTwice);
    }

    #[test]
    fn a_repeated_time_is_an_exact_step() {
        for interp in [Interp::Linear, Interp::Hold] {
            let p = Piecewise::new(
                RHO_FIELDS,
                vec![0.0, 2.0, 2.0, 4.0],
                vec![1.0, 1.0, 0.5, 0.3],
                interp,
            )
            .unwrap();
            // Before the step the old value, from its instant on the new one.
            assert_eq!(p.at(2.0 - 1e-12), 1.0);
            assert_eq!(p.at(2.0), 0.5);
            assert_eq!(p.leaves(1.0), Some(2.0));
        }
    }

    fn rho(values: &[f64]) -> Piecewise {
        let times = (0..values.len()).map(|i| i as f64).collect();
        Piecewise::new(RHO_FIELDS, times, values.to_vec(), Interp::Linear).unwrap()
    }

    #[test]
    fn fault_refuses_rho_outside_unit_interval() {
        for (values, index) in [
            (&[1.0, 0.0][..], 1),
            (&[1.5][..], 0),
            (&[1.0, 0.5, -0.1][..], 2),
            (&[1.0 + 1e-15, 1.0][..], 0),
        ] {
            let e = FaultProfile::new(rho(values), BiasProfile::none()).unwrap_err();
            let field = std::format!("fault.rho_values[{index}]");
            refused(&e, &field, Rule::UnitInterval);
            assert_eq!(e.value, values[index]);
        }
        // The edges of (0, 1].
        assert!(FaultProfile::new(rho(&[1.0, 1e-300]), BiasProfile::none()).is_ok());
    }

    #[test]
    fn validate_checks_a_hand_built_profile_again() {
        let mut fault = FaultProfile::none();
        assert_eq!(fault.validate(), Ok(()));
        fault.rho.values[0] = 0.0;
        let e = fault.validate().unwrap_err();
        refused(&e, "rho_values[0]", Rule::UnitInterval);
        fault.rho.values[0] = f64::NAN;
        let e = fault.validate().unwrap_err();
        refused(&e, "rho_values[0]", Rule::Finite);
    }

    #[test]
    fn validate_names_the_bad_bias_field() {
        let mut fault = FaultProfile::paper();
        fault.bias.sinusoids.push(Sinusoid {
            amplitude: 1.0,
            omega: f64::INFINITY,
            phase: 0.0,
        });
        let e = fault.validate().unwrap_err();
        refused(&e, "bias_sinusoids[1].omega", Rule::Finite);
        assert_eq!(path(&e.within("fault")), "fault.bias_sinusoids[1].omega");
        let mut fault = FaultProfile::none();
        fault.bias.constant = f64::NAN;
        assert_eq!(path(&fault.validate().unwrap_err()), "bias_constant");
        let mut fault = FaultProfile::none();
        fault.bias.piecewise = Some(Piecewise {
            times: vec![0.0, 1.0, 0.5],
            values: vec![1.0, 2.0, 3.0],
            interp: Interp::Hold,
        });
        assert_eq!(path(&fault.validate().unwrap_err()), "bias_times[2]");
    }

    #[test]
    fn a_cursor_reads_what_at_reads_even_an_ulp_back() {
        for interp in [Interp::Linear, Interp::Hold] {
            let p = Piecewise::new(
                RHO_FIELDS,
                vec![0.0, 1.0, 1.0, 1.5, 2.0],
                vec![1.0, 1.0, 0.4, 0.8, 0.2],
                interp,
            )
            .unwrap();
            let mut c = p.cursor();
            for k in 0..=2500 {
                let t = k as f64 * 1e-3;
                for tt in [t, t - 1e-16, t + 5e-4, t + 1e-3] {
                    assert_eq!(c.at(tt).to_bits(), p.at(tt).to_bits(), "{interp:?} t {tt}");
                }
            }
        }
    }

    #[test]
    fn bias_sums_constant_sinusoids_and_piecewise() {
        let bias = BiasProfile {
            constant: 3.0,
            sinusoids: vec![
                Sinusoid {
                    amplitude: 2.0,
                    omega: 5.0,
                    phase: 0.3,
                },
                Sinusoid {
                    amplitude: -1.5,
                    omega: 0.7,
                    phase: -1.0,
                },
            ],
            piecewise: Some(
                Piecewise::new(BIAS_FIELDS, vec![0.0, 2.0], vec![0.0, 10.0], Interp::Linear)
                    .unwrap(),
            ),
        };
        for t in [0.0f64, 1.3, 2.0, 7.25] {
            let ramp = 5.0 * t.min(2.0);
            let want = 3.0 + 2.0 * libm::sin(5.0 * t + 0.3) - 1.5 * libm::sin(0.7 * t - 1.0) + ramp;
            assert!(
                close(bias.at(t), want),
                "at({t}) = {}, want {want}",
                bias.at(t)
            );
        }
        assert_eq!(BiasProfile::none().at(4.0), 0.0);
    }

    #[test]
    fn paper_fault_at_0_10_10_1_10_2_and_15_s() {
        let fault = FaultProfile::paper();
        assert_eq!(fault.validate(), Ok(()));
        for (t, rho) in [
            (0.0, 1.0),
            (10.0, 1.0),
            (10.1, 0.6),
            (10.2, 0.2),
            (15.0, 0.2),
        ] {
            let (r, f) = fault.at(t);
            assert!(close(r, rho), "rho({t}) = {r}, want {rho}");
            let bias = 20.0 * libm::sin(3.0 * t);
            assert!(close(f, bias), "f({t}) = {f}, want {bias}");
        }
        assert_eq!(fault.at(0.0), (1.0, 0.0));
        // 20 sin(30) and 20 sin(45), worked out apart.
        assert!((fault.at(10.0).1 + 19.760632481857236).abs() < 1e-9);
        assert!((fault.at(15.0).1 - 17.01807049068237).abs() < 1e-9);
    }
}

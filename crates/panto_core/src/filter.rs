//! The low-pass filter the standards apply to the contact force before its statistics
//! (EN 50317 / EN 50318 evaluate 0-20 Hz): a 4th-order Butterworth, two biquad sections by the
//! bilinear transform with pre-warping, run causally (so the same rule can run while
//! integrating) from a steady state at the first sample (no start-up transient).
//!
//! The standards name the cut-off, not the filter; a 4th-order Butterworth is the common choice
//! in the literature. The coefficients use libm, like the rest of the core, so the `deterministic`
//! build gives the same bits with and without std (the `biquad` crate's design goes through
//! num-traits, which std switches to the platform's maths).

use crate::error::{CoreError, Rule};

/// Cut-off of the contact-force filter [Hz].
pub const CONTACT_FORCE_CUTOFF_HZ: f64 = 20.0;

/// Q of the two sections of a 4th-order Butterworth: 1 / (2 cos(pi/8)), 1 / (2 cos(3 pi/8)).
const BUTTERWORTH4_Q: [f64; 2] = [0.541_196_100_146_197, 1.306_562_964_876_376_6];

/// One second-order section, transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Section {
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
    s1: f64,
    s2: f64,
}

impl Section {
    /// Low-pass section of quality `q` at the pre-warped frequency k = tan(pi fc / fs).
    fn low_pass(k: f64, q: f64) -> Self {
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Section {
            b0,
            b1: 2.0 * b0,
            b2: b0,
            a1: 2.0 * (k * k - 1.0) * norm,
            a2: (1.0 - k / q + k * k) * norm,
            s1: 0.0,
            s2: 0.0,
        }
    }

    /// The state of a section that has seen `x` forever (unit DC gain: it outputs `x`).
    fn settle(&mut self, x: f64) {
        self.s2 = self.b2 * x - self.a2 * x;
        self.s1 = self.b1 * x - self.a1 * x + self.s2;
    }

    #[inline]
    fn run(&mut self, x: f64) -> f64 {
        let y = self.b0 * x + self.s1;
        self.s1 = self.b1 * x - self.a1 * y + self.s2;
        self.s2 = self.b2 * x - self.a2 * y;
        y
    }
}

/// A 4th-order Butterworth low-pass filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass4 {
    sections: [Section; 2],
    started: bool,
}

impl LowPass4 {
    /// Cut-off `cutoff_hz` for samples every `sample_time` [s]; refuses a cut-off at or above
    /// the Nyquist frequency 1 / (2 sample_time).
    pub fn butterworth(cutoff_hz: f64, sample_time: f64) -> Result<Self, CoreError> {
        if !(sample_time.is_finite() && sample_time > 0.0) {
            return Err(CoreError::new("sample_time", sample_time, Rule::Positive));
        }
        let nyquist = 0.5 / sample_time;
        if !(cutoff_hz > 0.0 && cutoff_hz < nyquist) {
            // The samples are too far apart to resolve the cut-off: the cut-off must lie below
            // the Nyquist frequency, so sample_time below 1 / (2 cutoff), strictly.
            return Err(CoreError::new(
                "sample_time",
                sample_time,
                Rule::Below {
                    limit: 0.5 / cutoff_hz,
                },
            ));
        }
        let k = libm::tan(core::f64::consts::PI * cutoff_hz * sample_time);
        Ok(LowPass4 {
            sections: BUTTERWORTH4_Q.map(|q| Section::low_pass(k, q)),
            started: false,
        })
    }

    /// The next filtered value; the first sample sets the filter's steady state.
    #[inline]
    pub fn run(&mut self, x: f64) -> f64 {
        if !self.started {
            self.sections.iter_mut().for_each(|s| s.settle(x));
            self.started = true;
        }
        self.sections.iter_mut().fold(x, |v, s| s.run(v))
    }

    /// `input` filtered into `output` (same length; the filter starts afresh).
    pub fn apply(mut self, input: &[f64], output: &mut [f64]) {
        self.started = false;
        for (y, x) in output.iter_mut().zip(input) {
            *y = self.run(*x);
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use std::vec;
    use std::vec::Vec;

    use super::*;

    /// Steady-state amplitude of the filter's answer to a unit sine at `f` [Hz], 1 kHz samples.
    fn gain(f: f64) -> f64 {
        let dt = 1e-3;
        let x: Vec<f64> = (0..20_000)
            .map(|i| libm::sin(2.0 * core::f64::consts::PI * f * i as f64 * dt))
            .collect();
        let mut y = vec![0.0; x.len()];
        LowPass4::butterworth(20.0, dt).unwrap().apply(&x, &mut y);
        y[10_000..].iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    #[test]
    fn a_constant_passes_unchanged_from_the_first_sample() {
        let mut y = [0.0; 500];
        LowPass4::butterworth(20.0, 1e-3)
            .unwrap()
            .apply(&[123.0; 500], &mut y);
        assert!(y.iter().all(|v| (v - 123.0).abs() < 1e-9), "{:?}", &y[..5]);
    }

    #[test]
    fn magnitude_is_butterworth_4() {
        // -3 dB at the cut-off (pre-warped); 1 / sqrt(1 + (f / fc)^8) elsewhere, to within the
        // bilinear transform's warping at 1 kHz.
        assert!((gain(20.0) - core::f64::consts::FRAC_1_SQRT_2).abs() < 2e-3);
        assert!((gain(2.0) - 1.0).abs() < 1e-3);
        let analog = |f: f64| 1.0 / libm::sqrt(1.0 + libm::pow(f / 20.0, 8.0));
        assert!((gain(40.0) - analog(40.0)).abs() < 0.01, "{}", gain(40.0));
        assert!(gain(100.0) < 2e-3);
    }

    #[test]
    fn refuses_a_cut_off_the_samples_cannot_resolve() {
        let e = LowPass4::butterworth(20.0, 0.03).unwrap_err();
        assert_eq!(e.field, "sample_time");
        assert!(matches!(e.rule, Rule::Below { .. }));
        assert!(LowPass4::butterworth(20.0, 0.0).is_err());
    }
}

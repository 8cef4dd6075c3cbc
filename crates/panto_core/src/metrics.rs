//! Contact-force statistics in the style of EN 50367 / EN 50318: mean, standard deviation,
//! statistical extremes mean +/- 3 sigma, actual extremes, share of lost contact, and the
//! tracking error against the reference.

use crate::error::{CoreError, Rule, all_finite, at_least, finite};

crate::schema! {
    /// Statistics of the contact force over a time window (EN 50367 / EN 50318 style).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Metrics {
        /// mean of the clipped contact force F_c [N].
        mean: f64 = 0.0 => required,
        /// standard deviation of F_c (population) [N].
        std: f64 = 0.0 => required,
        /// smallest F_c [N].
        min: f64 = 0.0 => required,
        /// largest F_c [N].
        max: f64 = 0.0 => required,
        /// mean + 3 std [N].
        stat_max: f64 = 0.0 => required,
        /// mean - 3 std [N].
        stat_min: f64 = 0.0 => required,
        /// share of samples with C x <= 0 (contact lost in reality) [%].
        loss_of_contact_pct: f64 = 0.0 => required,
        /// RMS of y_r - F_c [N].
        rms_error: f64 = 0.0 => required,
        /// integral of |y_r - F_c| over the window [N s] (rectangle rule on the samples).
        iae: f64 = 0.0 => required,
        /// number of samples in the window.
        samples: usize = 0 => required,
    }
}

/// Statistics of the samples with t_from <= time <= t_to. `time` must be uniformly spaced.
///
/// Refuses non-finite inputs (a diverged run records only its finite part). The mean is taken
/// first and the variance from the deviations about it (two passes: no cancellation), and the
/// mean is clamped to [min, max], which rounding in the sum could otherwise leave by an ulp.
pub fn contact_force_metrics(
    time: &[f64],
    contact_force: &[f64],
    contact_force_raw: &[f64],
    reference: f64,
    t_from: f64,
    t_to: f64,
) -> Result<Metrics, CoreError> {
    finite("reference", reference)?;
    let window = Window { t_from, t_to };
    checked_window(
        time,
        window,
        &[
            ("contact_force", contact_force),
            ("contact_force_raw", contact_force_raw),
        ],
    )?;
    let dt = if time.len() > 1 {
        time[1] - time[0]
    } else {
        0.0
    };
    let in_window = |i: &usize| window.contains(time[*i]);
    let (mut n, mut sum, mut lost, mut err2, mut iae) = (0usize, 0.0, 0usize, 0.0, 0.0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in (0..time.len()).filter(in_window) {
        let f = contact_force[i];
        n += 1;
        sum += f;
        lo = lo.min(f);
        hi = hi.max(f);
        if contact_force_raw[i] <= 0.0 {
            lost += 1;
        }
        let e = reference - f;
        err2 += e * e;
        iae += e.abs() * dt;
    }
    if n == 0 {
        return Err(no_samples(t_from, t_to));
    }
    let nf = n as f64;
    let mean = (sum / nf).clamp(lo, hi);
    let var = (0..time.len())
        .filter(in_window)
        .map(|i| (contact_force[i] - mean) * (contact_force[i] - mean))
        .sum::<f64>();
    Ok(WindowSums {
        n,
        mean,
        squared_deviations: var,
        extremes: (lo, hi),
        lost,
        err2,
        iae,
    }
    .metrics())
}

/// What a window's statistics are made of, however they were gathered (two passes over a
/// recording, or streamed): the sample count, the mean [N] (clamped to the extremes), the sum
/// of squared deviations about it [N^2], the extremes [N], the samples out of contact, the sum
/// of squared tracking errors [N^2] and the IAE [N s].
struct WindowSums {
    n: usize,
    mean: f64,
    squared_deviations: f64,
    extremes: (f64, f64),
    lost: usize,
    err2: f64,
    iae: f64,
}

impl WindowSums {
    /// The statistics: the one place their formulas (population std, mean +/- 3 std, the share
    /// out of contact, the RMS error) live.
    fn metrics(&self) -> Metrics {
        let nf = self.n as f64;
        let (mean, std) = (self.mean, libm::sqrt(self.squared_deviations / nf));
        Metrics {
            mean,
            std,
            min: self.extremes.0,
            max: self.extremes.1,
            stat_max: mean + 3.0 * std,
            stat_min: mean - 3.0 * std,
            loss_of_contact_pct: 100.0 * self.lost as f64 / nf,
            rms_error: libm::sqrt(self.err2 / nf),
            iae: self.iae,
            samples: self.n,
        }
    }
}

/// The refusal of a window [t_from, t_to] [s] that holds no sample.
fn no_samples(t_from: f64, t_to: f64) -> CoreError {
    CoreError::new("t_from", t_from, Rule::SamplesInWindow { t_to })
}

/// The checks both statistics of a recorded window share: the window's ends, one value per
/// sample of `time` in each channel, and finite samples in `time` and every channel.
fn checked_window(
    time: &[f64],
    window: Window,
    channels: &[(&'static str, &[f64])],
) -> Result<(), CoreError> {
    window.validate()?;
    for &(name, values) in channels {
        one_per_sample(time, name, values.len())?;
    }
    all_finite("time", time)?;
    for &(name, values) in channels {
        all_finite(name, values)?;
    }
    Ok(())
}

/// Refuses a channel `name` of `len` values that does not have one value per sample of `time`.
fn one_per_sample(time: &[f64], name: &'static str, len: usize) -> Result<(), CoreError> {
    if len != time.len() {
        return Err(CoreError::new(
            name,
            len as f64,
            Rule::SameLength {
                other: "time",
                len: time.len(),
            },
        ));
    }
    Ok(())
}

crate::schema! {
    /// Control effort over a time window: what the controller asked for and what the actuator
    /// gave.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Effort {
        /// RMS of the commanded uplift u [N].
        u_rms: f64 = 0.0 => required,
        /// largest |u| [N].
        u_peak: f64 = 0.0 => required,
        /// RMS of the delivered force [N].
        delivered_rms: f64 = 0.0 => required,
        /// largest |delivered force| [N].
        delivered_peak: f64 = 0.0 => required,
        /// share of samples in which an actuator limit binds [%] (0 without one).
        limited_pct: f64 = 0.0 => required,
    }
}

/// [`Effort`] of the samples with t_from <= time <= t_to (the window rule of
/// [`contact_force_metrics`], whose checks of `time` and the window it shares).
pub fn effort_metrics(
    time: &[f64],
    u: &[f64],
    delivered: &[f64],
    limited: &[bool],
    t_from: f64,
    t_to: f64,
) -> Result<Effort, CoreError> {
    let window = Window { t_from, t_to };
    checked_window(time, window, &[("u", u), ("delivered", delivered)])?;
    one_per_sample(time, "actuator_limited", limited.len())?;
    let mut sums = EffortSums::default();
    for i in (0..time.len()).filter(|&i| window.contains(time[i])) {
        sums.push(u[i], delivered[i], limited[i]);
    }
    if sums.n == 0 {
        return Err(no_samples(t_from, t_to));
    }
    Ok(sums.effort())
}

/// What a window's [`Effort`] is made of, recorded or streamed: the sample count, the sums of
/// the squared command and delivered force [N^2], their peaks [N] and the samples limited.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct EffortSums {
    n: usize,
    u2: f64,
    a2: f64,
    u_peak: f64,
    a_peak: f64,
    limited: usize,
}

impl EffortSums {
    /// Takes one sample: the command u and the delivered force [N], and whether a limit bound.
    #[inline]
    fn push(&mut self, u: f64, delivered: f64, limited: bool) {
        self.n += 1;
        self.u2 += u * u;
        self.a2 += delivered * delivered;
        self.u_peak = self.u_peak.max(u.abs());
        self.a_peak = self.a_peak.max(delivered.abs());
        self.limited += usize::from(limited);
    }

    /// The effort: RMS and peak of each force, the share limited.
    fn effort(&self) -> Effort {
        let nf = self.n as f64;
        Effort {
            u_rms: libm::sqrt(self.u2 / nf),
            u_peak: self.u_peak,
            delivered_rms: libm::sqrt(self.a2 / nf),
            delivered_peak: self.a_peak,
            limited_pct: 100.0 * self.limited as f64 / nf,
        }
    }
}

/// A time window [t_from, t_to] [s] over which a run's metrics are taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Start [s].
    pub t_from: f64,
    /// End [s] (included).
    pub t_to: f64,
}

impl Window {
    /// Refuses non-finite ends and an end before the start. Errors name the window's own
    /// fields (`t_to`); a run locates them in `window`.
    pub fn validate(&self) -> Result<(), CoreError> {
        finite("t_from", self.t_from)?;
        finite("t_to", self.t_to)?;
        at_least("t_to", self.t_to, self.t_from)
    }

    /// Whether `t` [s] lies in the window.
    #[inline]
    pub fn contains(&self, t: f64) -> bool {
        t >= self.t_from && t <= self.t_to
    }
}

/// The metrics of one window, accumulated sample by sample while a run integrates, so no
/// trace is kept. They are those of [`contact_force_metrics`] and [`effort_metrics`] on the
/// same samples; the variance comes from Welford's running update instead of two passes, so
/// `std` agrees with the recorded run's to rounding (about 1e-13 relative), not bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunningMetrics {
    window: Window,
    reference: f64,
    sample_time: f64,
    n: usize,
    sum: f64,
    mean: f64,
    m2: f64,
    lo: f64,
    hi: f64,
    lost: usize,
    err2: f64,
    iae: f64,
    effort: EffortSums,
}

impl RunningMetrics {
    /// An empty accumulator for `window`, the reference y_r [N] and samples every
    /// `sample_time` [s] (the rectangle rule of the IAE).
    pub fn new(window: Window, reference: f64, sample_time: f64) -> Self {
        RunningMetrics {
            window,
            reference,
            sample_time,
            n: 0,
            sum: 0.0,
            mean: 0.0,
            m2: 0.0,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            lost: 0,
            err2: 0.0,
            iae: 0.0,
            effort: EffortSums::default(),
        }
    }

    /// Takes one sample at time `t` [s] if it lies in the window: the clipped and raw contact
    /// force [N], the commanded and delivered force [N], and whether the actuator limited it.
    #[inline]
    pub fn push(&mut self, t: f64, force: f64, raw: f64, u: f64, delivered: f64, limited: bool) {
        if !self.window.contains(t) {
            return;
        }
        self.n += 1;
        self.sum += force;
        let delta = force - self.mean;
        self.mean += delta / self.n as f64;
        self.m2 += delta * (force - self.mean);
        self.lo = self.lo.min(force);
        self.hi = self.hi.max(force);
        self.lost += usize::from(raw <= 0.0);
        let e = self.reference - force;
        self.err2 += e * e;
        self.iae += e.abs() * self.sample_time;
        self.effort.push(u, delivered, limited);
    }

    /// The window's metrics, or the refusal of an empty window.
    pub fn finish(&self) -> Result<(Metrics, Effort), CoreError> {
        if self.n == 0 {
            return Err(no_samples(self.window.t_from, self.window.t_to));
        }
        let nf = self.n as f64;
        let sums = WindowSums {
            n: self.n,
            mean: (self.sum / nf).clamp(self.lo, self.hi),
            squared_deviations: self.m2.max(0.0),
            extremes: (self.lo, self.hi),
            lost: self.lost,
            err2: self.err2,
            iae: self.iae,
        };
        Ok((sums.metrics(), self.effort.effort()))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use std::string::{String, ToString};

    use super::*;

    fn path(e: &CoreError) -> String {
        e.field_path().to_string()
    }

    const TIME: [f64; 5] = [0.0, 0.1, 0.2, 0.3, 0.4];
    /// Clipped force; the raw one below is negative at 0.2 s and exactly 0 at 0.3 s.
    const FORCE: [f64; 5] = [100.0, 120.0, 0.0, 0.0, 180.0];
    const RAW: [f64; 5] = [100.0, 120.0, -30.0, 0.0, 180.0];

    fn window(t_from: f64, t_to: f64) -> Result<Metrics, CoreError> {
        contact_force_metrics(&TIME, &FORCE, &RAW, 100.0, t_from, t_to)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn statistics_of_a_small_array_by_hand() {
        let m = window(0.0, 0.4).unwrap();
        // Mean 400 / 5 = 80; deviations 20, 40, -80, -80, 100: variance 24800 / 5 = 4960.
        let std = libm::sqrt(4960.0);
        assert_eq!(m.samples, 5);
        assert!(close(m.mean, 80.0));
        assert!(close(m.std, std));
        assert_eq!((m.min, m.max), (0.0, 180.0));
        assert!(close(m.stat_max, 80.0 + 3.0 * std));
        assert!(close(m.stat_min, 80.0 - 3.0 * std));
        // C x <= 0 at 0.2 s and 0.3 s: 2 of 5.
        assert!(close(m.loss_of_contact_pct, 40.0));
        // Errors 0, -20, 100, 100, -80: squares 26800 / 5 = 5360; |e| 300 times dt = 0.1.
        assert!(close(m.rms_error, libm::sqrt(5360.0)));
        assert!(close(m.iae, 30.0));
    }

    #[test]
    fn window_takes_samples_from_t_from_to_t_to_inclusive() {
        // 0.1, 0.2, 0.3: forces 120, 0, 0.
        let m = window(0.1, 0.3).unwrap();
        assert_eq!(m.samples, 3);
        assert!(close(m.mean, 40.0));
        assert_eq!((m.min, m.max), (0.0, 120.0));
        assert!(close(m.loss_of_contact_pct, 200.0 / 3.0));
        // Between samples: only 0.2 s.
        let m = window(0.15, 0.25).unwrap();
        assert_eq!(
            (m.samples, m.mean, m.std, m.min, m.max),
            (1, 0.0, 0.0, 0.0, 0.0)
        );
        assert_eq!(m.loss_of_contact_pct, 100.0);
        // A window of one instant, and one wider than the record.
        assert_eq!(window(0.4, 0.4).unwrap().samples, 1);
        assert_eq!(window(-10.0, 10.0).unwrap(), window(0.0, 0.4).unwrap());
    }

    #[test]
    fn constant_force_keeps_mean_within_min_and_max() {
        // Ten times 0.1 sums to 0.9999999999999999: the unclamped mean falls below the minimum.
        for (value, n) in [(0.1, 10), (0.7, 3), (1e-3, 7), (123.456, 11)] {
            let time: std::vec::Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
            let force = std::vec![value; n];
            let m = contact_force_metrics(&time, &force, &force, 100.0, 0.0, 1.0).unwrap();
            assert!(m.min <= m.mean && m.mean <= m.max, "{value} x {n}: {m:?}");
            assert_eq!((m.mean, m.min, m.max, m.std), (value, value, value, 0.0));
        }
    }

    #[test]
    fn refuses_t_to_before_t_from() {
        let e = window(0.3, 0.2).unwrap_err();
        assert_eq!(path(&e), "t_to");
        assert_eq!(e.value, 0.2);
        assert!(matches!(e.rule, Rule::AtLeast { limit } if limit == 0.3));
    }

    #[test]
    fn refuses_lengths_unlike_time() {
        let e = contact_force_metrics(&TIME, &FORCE[..4], &RAW, 100.0, 0.0, 1.0).unwrap_err();
        assert_eq!(path(&e), "contact_force");
        assert_eq!(e.value, 4.0);
        assert!(matches!(
            e.rule,
            Rule::SameLength {
                other: "time",
                len: 5
            }
        ));
        let e = contact_force_metrics(&TIME[..3], &FORCE[..3], &RAW, 100.0, 0.0, 1.0).unwrap_err();
        assert_eq!(path(&e), "contact_force_raw");
        assert!(matches!(
            e.rule,
            Rule::SameLength {
                other: "time",
                len: 3
            }
        ));
    }

    #[test]
    fn refuses_non_finite_entries_by_index() {
        let mut time = TIME;
        time[2] = f64::NAN;
        let e = contact_force_metrics(&time, &FORCE, &RAW, 100.0, 0.0, 1.0).unwrap_err();
        assert_eq!(path(&e), "time[2]");
        assert!(matches!(e.rule, Rule::Finite));
        let mut force = FORCE;
        force[3] = f64::INFINITY;
        let e = contact_force_metrics(&TIME, &force, &RAW, 100.0, 0.0, 1.0).unwrap_err();
        assert_eq!(path(&e), "contact_force[3]");
        assert_eq!(e.value, f64::INFINITY);
        let mut raw = RAW;
        raw[1] = f64::NEG_INFINITY;
        let e = contact_force_metrics(&TIME, &FORCE, &raw, 100.0, 0.0, 1.0).unwrap_err();
        assert_eq!(path(&e), "contact_force_raw[1]");
        // Outside the window too: a diverged run is refused, not trimmed.
        let e = contact_force_metrics(&TIME, &force, &RAW, 100.0, 0.0, 0.1).unwrap_err();
        assert_eq!(path(&e), "contact_force[3]");
    }

    #[test]
    fn refuses_non_finite_scalars() {
        for (t_from, t_to, reference, field) in [
            (f64::NAN, 1.0, 100.0, "t_from"),
            (0.0, f64::INFINITY, 100.0, "t_to"),
            (0.0, 1.0, f64::NAN, "reference"),
        ] {
            let e =
                contact_force_metrics(&TIME, &FORCE, &RAW, reference, t_from, t_to).unwrap_err();
            assert_eq!(path(&e), field);
            assert!(matches!(e.rule, Rule::Finite));
        }
    }

    #[test]
    fn refuses_a_window_without_samples() {
        for (t_from, t_to) in [(0.5, 0.6), (0.11, 0.19), (-1.0, -0.5)] {
            let e = window(t_from, t_to).unwrap_err();
            assert_eq!(path(&e), "t_from");
            assert_eq!(e.value, t_from);
            assert!(matches!(e.rule, Rule::SamplesInWindow { t_to: to } if to == t_to));
        }
        let e = contact_force_metrics(&[], &[], &[], 100.0, 0.0, 1.0).unwrap_err();
        assert!(matches!(e.rule, Rule::SamplesInWindow { .. }));
    }
}

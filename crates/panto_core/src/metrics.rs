//! Contact-force statistics in the style of EN 50367 / EN 50318: mean, standard deviation,
//! statistical extremes mean +/- 3 sigma, actual extremes, share of lost contact, and the
//! tracking error against the reference.

use crate::error::{CoreError, Rule, all_finite, finite};

/// Statistics of the contact force over a time window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Mean of the clipped contact force [N].
    pub mean: f64,
    /// Standard deviation (population) [N].
    pub std: f64,
    /// Smallest value [N].
    pub min: f64,
    /// Largest value [N].
    pub max: f64,
    /// mean + 3 std [N].
    pub stat_max: f64,
    /// mean - 3 std [N].
    pub stat_min: f64,
    /// Share of samples with C x <= 0 (contact lost in reality) [%].
    pub loss_of_contact_pct: f64,
    /// RMS of y_r - F_c [N].
    pub rms_error: f64,
    /// Integral of |y_r - F_c| over the window [N s] (rectangle rule on the samples).
    pub iae: f64,
    /// Number of samples in the window.
    pub samples: usize,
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
    finite("t_from", t_from)?;
    finite("t_to", t_to)?;
    finite("reference", reference)?;
    if t_to < t_from {
        return Err(CoreError::new(
            "t_to",
            t_to,
            Rule::AtLeast { limit: t_from },
        ));
    }
    for (name, values) in [
        ("contact_force", contact_force),
        ("contact_force_raw", contact_force_raw),
    ] {
        if values.len() != time.len() {
            return Err(CoreError::new(
                name,
                values.len() as f64,
                Rule::SameLength {
                    other: "time",
                    len: time.len(),
                },
            ));
        }
    }
    all_finite("time", time)?;
    all_finite("contact_force", contact_force)?;
    all_finite("contact_force_raw", contact_force_raw)?;
    let dt = if time.len() > 1 {
        time[1] - time[0]
    } else {
        0.0
    };
    let in_window = |i: &usize| time[*i] >= t_from && time[*i] <= t_to;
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
        return Err(CoreError::new(
            "t_from",
            t_from,
            Rule::SamplesInWindow { t_to },
        ));
    }
    let nf = n as f64;
    let mean = (sum / nf).clamp(lo, hi);
    let var = (0..time.len())
        .filter(in_window)
        .map(|i| (contact_force[i] - mean) * (contact_force[i] - mean))
        .sum::<f64>();
    let std = libm::sqrt(var / nf);
    Ok(Metrics {
        mean,
        std,
        min: lo,
        max: hi,
        stat_max: mean + 3.0 * std,
        stat_min: mean - 3.0 * std,
        loss_of_contact_pct: 100.0 * lost as f64 / nf,
        rms_error: libm::sqrt(err2 / nf),
        iae,
        samples: n,
    })
}

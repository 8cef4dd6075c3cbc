//! A passage's EN 50318 figures over stretches of track, taken record by record while it runs:
//! no trace is kept, so a pack of passages needs memory for its state only. The figures are
//! those of the recorded passage evaluated afterwards (`pantors.fe.en50318.statistics`): the
//! core's 20 Hz Butterworth filter started at the first record's force, the metrics'
//! accumulators windowed by position (the variance by Welford's update, so `std` agrees to
//! rounding, about 1e-13, not bit for bit), the loss of contact as the share of records with no
//! contact force, and the largest uplift at each support of the stretch (and over them).

use alloc::vec::Vec;

use super::run::{FeResult, FeSample, FeSink};
use crate::error::{CoreError, Rule, at_least_one, finite};
use crate::filter::{CONTACT_FORCE_CUTOFF_HZ, LowPass4};
use crate::metrics::{Metrics, RunningMetrics, Window};

/// The figures of one stretch.
#[derive(Debug, Clone, PartialEq)]
pub struct StretchStatistics {
    /// Of the 20 Hz low-passed contact force over the stretch's records (`rms_error` and `iae`
    /// against 0 N).
    pub metrics: Metrics,
    /// The largest upward displacement of the contact wire at a support of the stretch [m]
    /// (NaN when no support lies in it).
    pub uplift: f64,
    /// Each support of the stretch: its position [m] and the largest upward displacement of
    /// the contact wire there [m], in order along the line.
    pub supports: Vec<(f64, f64)>,
}

/// A passage's figures over each stretch it was asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct FeStatistics {
    /// The leading pantograph's, one per stretch, in their order.
    pub stretches: Vec<StretchStatistics>,
    /// Each trailing pantograph's, the same way: its force over the records it spends in
    /// each stretch; the uplift is the catenary's, as the leading one's.
    pub trailing: Vec<Vec<StretchStatistics>>,
    /// Steps taken, and steps whose set of slack droppers changed.
    pub steps: usize,
    pub slack_changes: usize,
    /// Time of the first step whose state was not finite [s]: the figures are those of the
    /// records before it.
    pub diverged_at: Option<f64>,
    /// Every m-th record of the passage, when its group asked for a trace of m
    /// ([`super::FeGroup::trace_every`]); None otherwise.
    pub trace: Option<FeResult>,
}

/// Refuses stretches that are not finite or do not end after they start; errors name
/// `stretches` and the entry.
pub(crate) fn check_stretches(stretches: &[(f64, f64)]) -> Result<(), CoreError> {
    if stretches.is_empty() {
        return Err(CoreError::new("stretches", 0.0, Rule::NotEmpty));
    }
    for (i, &(a, b)) in stretches.iter().enumerate() {
        for v in [a, b] {
            finite("stretches", v).map_err(|_| CoreError::at("stretches", i, v, Rule::Finite))?;
        }
        if b <= a {
            return Err(CoreError::at(
                "stretches",
                i,
                b,
                Rule::Increasing { previous: a },
            ));
        }
    }
    Ok(())
}

/// Whether the support at `x` [m] lies in the stretch [a, b], both ends included, to 1e-9 of
/// the stretch's scale (a support placed at an end by arithmetic still counts).
pub fn support_in_stretch(x: f64, (a, b): (f64, f64)) -> bool {
    let tol = 1e-9 * 1.0f64.max(a.abs()).max(b.abs());
    x >= a - tol && x <= b + tol
}

/// One pantograph's filter and windows.
struct Track {
    filter: LowPass4,
    windows: Vec<RunningMetrics>,
}

/// The accumulators of one passage.
pub(crate) struct StretchSink {
    stretches: Vec<(f64, f64)>,
    /// Each pantograph's, the leading one first.
    tracks: Vec<Track>,
    /// The supports in each stretch, by index, and their positions [m].
    supports: Vec<Vec<usize>>,
    support_x: Vec<f64>,
    /// The largest uplift at each support so far, over every record of the passage [m].
    uplift: Vec<f64>,
    /// A trace of every m-th record (m, the records seen so far), when asked for.
    trace: Option<(usize, usize)>,
    pub(crate) out: FeStatistics,
}

impl StretchSink {
    /// For `pantographs` pantographs recorded every `sample_time` [s] and supports at
    /// `support_x` [m]; with `trace_every` = Some(m), also keeping every m-th record.
    pub(crate) fn new(
        stretches: &[(f64, f64)],
        support_x: &[f64],
        sample_time: f64,
        pantographs: usize,
        trace_every: Option<usize>,
    ) -> Result<Self, CoreError> {
        if let Some(every) = trace_every {
            at_least_one("trace_every", every as u64)?;
        }
        let track = || -> Result<Track, CoreError> {
            Ok(Track {
                filter: LowPass4::butterworth(CONTACT_FORCE_CUTOFF_HZ, sample_time)?,
                windows: stretches
                    .iter()
                    .map(|&(a, b)| {
                        RunningMetrics::new(Window { t_from: a, t_to: b }, 0.0, sample_time)
                    })
                    .collect(),
            })
        };
        Ok(StretchSink {
            stretches: stretches.to_vec(),
            tracks: (0..pantographs.max(1))
                .map(|_| track())
                .collect::<Result<_, _>>()?,
            supports: stretches
                .iter()
                .map(|&s| {
                    (0..support_x.len())
                        .filter(|&k| support_in_stretch(support_x[k], s))
                        .collect()
                })
                .collect(),
            support_x: support_x.to_vec(),
            uplift: alloc::vec![f64::NEG_INFINITY; support_x.len()],
            trace: trace_every.map(|m| (m, 0)),
            out: FeStatistics {
                stretches: Vec::new(),
                trailing: Vec::new(),
                steps: 0,
                slack_changes: 0,
                diverged_at: None,
                trace: trace_every.map(|_| FeResult::default()),
            },
        })
    }

    /// The figures, or the refusal of stretch i that no record reached.
    pub(crate) fn finish(mut self) -> Result<FeStatistics, CoreError> {
        let mut each = Vec::with_capacity(self.tracks.len());
        for track in &self.tracks {
            let mut figures = Vec::with_capacity(self.stretches.len());
            for (i, w) in track.windows.iter().enumerate() {
                let (a, b) = self.stretches[i];
                let no_record = CoreError::at("stretches", i, a, Rule::SamplesInWindow { t_to: b });
                let (metrics, _) = w.finish().map_err(|_| no_record)?;
                let supports: Vec<(f64, f64)> = self.supports[i]
                    .iter()
                    .map(|&k| (self.support_x[k], self.uplift[k]))
                    .collect();
                let uplift = supports
                    .iter()
                    .map(|s| s.1)
                    .reduce(f64::max)
                    .unwrap_or(f64::NAN);
                figures.push(StretchStatistics {
                    metrics,
                    uplift,
                    supports,
                });
            }
            each.push(figures);
        }
        let mut each = each.into_iter();
        self.out.stretches = each.next().unwrap_or_default();
        self.out.trailing = each.collect();
        let (steps, changes, diverged) =
            (self.out.steps, self.out.slack_changes, self.out.diverged_at);
        if let Some(t) = &mut self.out.trace {
            (t.steps, t.slack_changes, t.diverged_at) = (steps, changes, diverged);
        }
        Ok(self.out)
    }
}

impl FeSink for StretchSink {
    fn diverge(&mut self, at: f64) {
        self.out.diverged_at = Some(at);
    }

    fn diverged_at(&self) -> Option<f64> {
        self.out.diverged_at
    }

    fn take(&mut self, s: &FeSample<'_>) {
        for (track, p) in self.tracks.iter_mut().zip(&s.pantographs) {
            let f = track.filter.run(p.force);
            for w in &mut track.windows {
                // Windowed by position: the window's "time" is the pantograph's position.
                w.push(p.position, f, p.force, 0.0, 0.0, false);
            }
        }
        for (up, now) in self.uplift.iter_mut().zip(s.support_uplift()) {
            *up = up.max(now);
        }
        if let (Some((every, seen)), Some(trace)) = (&mut self.trace, &mut self.out.trace) {
            if *seen % *every == 0 {
                trace.take(s);
            }
            *seen += 1;
        }
    }
}

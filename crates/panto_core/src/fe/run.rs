//! A run: the passage loop of pantographs (or moving forces) over the catenary, one passage
//! ([`simulate_fe`]) or a pack of them in SIMD lanes ([`simulate_fe_pack`]).
//!
//! Unknowns are displacements from the static state, so gravity and every preload cancel. A
//! dropper whose tension would turn negative goes slack: its stiffness leaves the matrix and
//! its static tension is given back as a constant force, both as a low-rank correction of the
//! all-taut factor (`slack`), which is factored once. Each step settles the active sets
//! (contact, slack droppers) on those corrections. Every passage of a pack takes its step's
//! solve in its own lanes of one substitution chain (`twisted`); its bits do not depend on its
//! pack-mates or the lane width. `passage` holds a passage's state; the loop here records
//! through an `FeSink`.

use alloc::vec::Vec;
use core::sync::atomic::{AtomicBool, Ordering};

use nalgebra::DVector;

use super::CatenarySpec;
use super::pantograph::{FirmwareRecord, Train};
use super::passage::{Catenary, Passage, check_passage};
use super::slack::DropperColumns;
use super::stream::{FeStatistics, StretchSink, check_stretches};
use super::twisted::{BandFactor, LaneRows};
use crate::error::{CoreError, Rule, at_least_one, non_negative, positive};

/// Steps between looks at the stop flag.
const STOP_CHECK_STEPS: usize = 256;
/// The lane widths a pack's solve can take (passages side by side in one chain).
pub const PACK_WIDTHS: [usize; 4] = [1, 2, 4, 8];
/// Most steps a run may take.
pub const MAX_FE_STEPS: f64 = 5.0e7;

crate::schema! {
    /// How a passage goes: speed, step, contact and stretch, SI units.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct FeRun {
        /// train speed [m/s].
        speed: f64 = 250.0 / 3.6 => required,
        /// time step [s].
        dt: f64 = 2e-4 => required,
        /// penalty stiffness of the contact [N/m].
        contact_stiffness: f64 = 50_000.0 => required,
        /// pantograph position at t = 0 [m].
        start: f64 = 0.0 => required,
        /// distance run [m].
        distance: f64 = 100.0 => required,
        /// record every this many steps.
        record_every: usize = 1 => required,
        /// record the catenary's energy and the work done on it (one more pass over the
        /// matrices a record).
        energy: bool = false,
    }
}

impl FeRun {
    /// Checks the run against the catenary it runs on; the steps it takes. Errors name the
    /// run's fields, located in `run`.
    pub(crate) fn validate(&self, spec: &CatenarySpec) -> Result<usize, CoreError> {
        self.check(spec).map_err(|e| e.within("run"))
    }

    fn check(&self, spec: &CatenarySpec) -> Result<usize, CoreError> {
        positive("speed", self.speed)?;
        positive("dt", self.dt)?;
        positive("contact_stiffness", self.contact_stiffness)?;
        non_negative("start", self.start)?;
        positive("distance", self.distance)?;
        if self.start + self.distance > spec.length() {
            return Err(CoreError::new(
                "distance",
                self.distance,
                Rule::AtMost {
                    limit: spec.length() - self.start,
                },
            ));
        }
        at_least_one("record_every", self.record_every as u64)?;
        let steps = self.distance / (self.speed * self.dt);
        if steps > MAX_FE_STEPS {
            return Err(CoreError::new(
                "dt",
                self.dt,
                Rule::AtLeast {
                    limit: self.distance / (self.speed * MAX_FE_STEPS),
                },
            ));
        }
        Ok(libm::round(steps).max(1.0) as usize)
    }
}

crate::recording! {
    /// A run's record.
    #[derive(Debug, Clone, Default, PartialEq)]
    pub struct FeResult {
        /// Time [s].
        time: f64 [1],
        /// Pantograph position [m].
        position: f64 [1],
        /// Contact force [N] (0: no contact; for a moving force, that force).
        contact_force: f64 [1],
        /// Head height [m] (NaN for a moving force).
        head: f64 [1],
        /// Contact-wire height at the contact point [m].
        wire_at_contact: f64 [1],
        /// An active pantograph's command u [N] held over the step to each record (NaN for the
        /// others).
        command: f64 [1],
        /// What its faulty actuator delivered over that step, rho u + f [N] (NaN for the others).
        delivered: f64 [1],
        /// An active pantograph's xbar = [chi, x1', x2', x1, x2] at each record, 5 a record, in
        /// the catenary's frame [N s, m/s, m/s, m, m] (empty for the others).
        states: f64 [5],
        /// Its fault's loss of effectiveness rho over the step to each record (empty for the
        /// others).
        rho: f64 [1],
        /// Its fault's bias f over the step to each record [N] (empty for the others).
        bias: f64 [1],
        /// The aerodynamic forces held over that step, [omega_1 (frame), omega_2 (head)] [N], 2 a
        /// record (empty for the others).
        omega: f64 [2],
        /// An actuator limit bound over that step (empty for the others).
        actuator_limited: bool [1],
        /// Its controller's own states, CONTROLLER_STATES a record (empty for the others).
        controller_states: f64 [crate::control::CONTROLLER_STATES];
        /// Contact-wire displacement from rest at each support [m], supports per record.
        support_uplift: Vec<f64>,
        /// Droppers slack at each record.
        slack_droppers: Vec<u32>,
        /// Kinetic plus strain energy of the catenary's motion [J] (exact while every dropper is
        /// taut); empty unless the run asked for it.
        energy: Vec<f64>,
        /// Work done on the catenary by the pantograph (or the force) so far [J]; empty unless
        /// the run asked for it.
        work: Vec<f64>,
        /// Steps whose set of slack droppers changed (each a new low-rank correction of the
        /// all-taut factor, which is never refactored).
        slack_changes: usize,
        /// Steps taken.
        steps: usize,
        /// Time of the first step whose state was not finite [s].
        diverged_at: Option<f64>,
        /// Each trailing pantograph's own channels at the same records (time, position, contact
        /// force, head, wire at contact, and an active one's firmware channels; the catenary's
        /// channels and counts are the passage's, above, and stay empty here).
        trailing: Vec<FeResult>,
    }
}

/// What the passage loop does with each record.
pub(crate) trait FeSink {
    fn take(&mut self, s: &FeSample<'_>);
    /// The passage diverged at `at` [s]: it stops there.
    fn diverge(&mut self, at: f64);
    fn diverged_at(&self) -> Option<f64>;
}

/// One recorded instant.
pub(crate) struct FeSample<'a> {
    /// [s].
    pub(crate) t: f64,
    /// Each pantograph's state, the leading one first.
    pub(crate) pantographs: Vec<PantographSample>,
    /// Reduced index of the contact wire's height at each support (None: an anchor).
    pub(crate) supports: &'a [Option<usize>],
    /// The catenary's displacements.
    pub(crate) u: &'a DVector<f64>,
    /// Droppers slack.
    pub(crate) slack: u32,
    /// The catenary's energy and the work done on it [J], when the run asked for them.
    pub(crate) energy: Option<Energy>,
}

/// One pantograph (or moving force) at a record.
pub(crate) struct PantographSample {
    /// Its position [m].
    pub(crate) position: f64,
    /// Its contact force [N].
    pub(crate) force: f64,
    /// Head height [m] (NaN for a moving force).
    pub(crate) head: f64,
    /// Contact-wire height at its contact point [m].
    pub(crate) wire: f64,
    /// An active pantograph's firmware (None for the others).
    pub(crate) firmware: Option<FirmwareSample>,
}

/// What an active pantograph's firmware holds, sees and meets at a record: its command and
/// what its actuator delivered [N].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FirmwareSample {
    pub(crate) record: FirmwareRecord,
    pub(crate) command: f64,
    pub(crate) delivered: f64,
    pub(crate) rho: f64,
    pub(crate) bias: f64,
    pub(crate) aero: crate::AeroForces,
    pub(crate) limited: bool,
}

/// The catenary's energy and the work done on it so far [J].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Energy {
    pub(crate) energy: f64,
    pub(crate) work: f64,
}

impl FeSample<'_> {
    /// Contact-wire displacement from rest at each support [m].
    pub(crate) fn support_uplift(&self) -> impl Iterator<Item = f64> + '_ {
        self.supports.iter().map(|s| s.map_or(0.0, |r| self.u[r]))
    }
}

impl FeSink for FeResult {
    fn diverge(&mut self, at: f64) {
        self.diverged_at = Some(at);
    }

    fn diverged_at(&self) -> Option<f64> {
        self.diverged_at
    }

    fn take(&mut self, s: &FeSample<'_>) {
        let mut each = s.pantographs.iter();
        if let Some(p) = each.next() {
            self.take_pantograph(s.t, p);
        }
        if self.trailing.len() < each.len() {
            self.trailing.resize_with(each.len(), FeResult::default);
        }
        for (out, p) in self.trailing.iter_mut().zip(each) {
            out.take_pantograph(s.t, p);
        }
        self.support_uplift.extend(s.support_uplift());
        self.slack_droppers.push(s.slack);
        if let Some(e) = s.energy {
            self.energy.push(e.energy);
            self.work.push(e.work);
        }
    }
}

impl FeResult {
    /// One pantograph's channels at time `t` [s].
    fn take_pantograph(&mut self, t: f64, p: &PantographSample) {
        self.time.push(t);
        self.position.push(p.position);
        self.contact_force.push(p.force);
        self.head.push(p.head);
        self.wire_at_contact.push(p.wire);
        let f = p.firmware.as_ref();
        self.command.push(f.map_or(f64::NAN, |f| f.command));
        self.delivered.push(f.map_or(f64::NAN, |f| f.delivered));
        if let Some(f) = f {
            self.states.extend_from_slice(&f.record.xbar);
            self.rho.push(f.rho);
            self.bias.push(f.bias);
            self.omega.extend_from_slice(&[f.aero.frame, f.aero.head]);
            self.actuator_limited.push(f.limited);
            self.controller_states
                .extend_from_slice(&f.record.controller);
        }
    }
}

/// Whether a step's state is finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stepped {
    Finite,
    Diverged,
}

/// Runs each of `passages` (a pantograph and its run) over `spec`, `lanes` passages side by
/// side in one solve (one of [`PACK_WIDTHS`]; None: [`pack_width`]), each group of `lanes` on
/// one of `workers` threads (0: one per core). One result each, in their order; None when
/// `stop` was raised. Every run takes the same `dt`. A passage's results do not depend on the
/// others, on `lanes`, on `workers` or on its place in the list. Errors in a passage name it
/// as `passages[i]`.
pub fn simulate_fe_pack(
    spec: &CatenarySpec,
    passages: &[(&Train, &FeRun)],
    lanes: Option<usize>,
    workers: usize,
    stop: &AtomicBool,
) -> Result<Option<Vec<FeResult>>, CoreError> {
    run_passages(spec, passages, (lanes, workers), stop, in_passage)
}

/// Runs `train` (one pantograph: `&pantograph.into()`) over `spec` as `run` says. None when
/// `stop` was raised.
pub fn simulate_fe(
    spec: &CatenarySpec,
    train: &Train,
    run: &FeRun,
    stop: &AtomicBool,
) -> Result<Option<FeResult>, CoreError> {
    let out = run_passages(spec, &[(train, run)], (Some(1), 1), stop, |_| |e| e)?;
    Ok(out.map(|mut r| r.remove(0)))
}

/// Places passage i's input error in `passages[i]`.
fn in_passage(i: usize) -> impl Fn(CoreError) -> CoreError {
    move |e| e.at_index(i).within("passages")
}

/// [`simulate_fe_pack`] with (lanes, workers), `locate(i)` placing passage i's input errors.
fn run_passages<L: Fn(CoreError) -> CoreError>(
    spec: &CatenarySpec,
    passages: &[(&Train, &FeRun)],
    (lanes, workers): (Option<usize>, usize),
    stop: &AtomicBool,
    locate: impl Fn(usize) -> L,
) -> Result<Option<Vec<FeResult>>, CoreError> {
    let pack = Pack::new(spec, passages, lanes, &locate)?;
    let sinks = record_sinks(passages, &pack.steps);
    let ran = pack.run(passages, sinks, workers, stop, &locate)?;
    Ok(ran.map(with_changes))
}

/// An empty record for each passage of `steps` steps.
fn record_sinks(passages: &[(&Train, &FeRun)], steps: &[usize]) -> Vec<FeResult> {
    passages
        .iter()
        .zip(steps)
        .map(|((_, r), &n)| {
            let mut out = FeResult {
                steps: n,
                ..FeResult::default()
            };
            out.time.reserve(n / r.record_every + 1);
            out
        })
        .collect()
}

/// The records with their passages' counts of slack-set changes.
fn with_changes(done: Vec<(FeResult, usize)>) -> Vec<FeResult> {
    done.into_iter()
        .map(|(mut r, changes)| {
            r.slack_changes = changes;
            r
        })
        .collect()
}

/// [`simulate_fe_pack`] over several catenaries at once (each `groups[g]` a catenary and its
/// passages, one dt a group): every lane group of every pack runs on one of `workers`, so
/// passages over different catenaries share the threads. A passage's record is that of its
/// pack alone. Records group by group; an error comes with its group's index, located in its
/// `passages[i]`.
pub fn simulate_fe_groups(
    groups: &[(&CatenarySpec, Vec<(&Train, &FeRun)>)],
    lanes: Option<usize>,
    workers: usize,
    stop: &AtomicBool,
) -> Result<Option<Vec<Vec<FeResult>>>, (usize, CoreError)> {
    let mut packs = Vec::with_capacity(groups.len());
    for (g, (spec, passages)) in groups.iter().enumerate() {
        packs.push(Pack::new(spec, passages, lanes, &in_passage).map_err(|e| (g, e))?);
    }
    let jobs = packs
        .iter()
        .zip(groups)
        .map(|(pack, (_, passages))| {
            (
                pack,
                passages.as_slice(),
                record_sinks(passages, &pack.steps),
            )
        })
        .collect();
    let ran = run_packs(jobs, workers, stop, &|i, e| in_passage(i)(e))?;
    Ok(ran.map(|done| done.into_iter().map(with_changes).collect()))
}

/// Each passage's EN 50318 figures over its own `stretches` (`stretches[i]` for passage i) [m
/// from the first support, both ends included], taken while it runs, no trace kept (`stream`);
/// otherwise as [`simulate_fe_pack`]. A stretch that no record of its passage reaches is
/// refused, naming it (`passages[i].stretches[j]`).
pub fn simulate_fe_pack_statistics(
    spec: &CatenarySpec,
    passages: &[(&Train, &FeRun)],
    stretches: &[&[(f64, f64)]],
    lanes: Option<usize>,
    workers: usize,
    stop: &AtomicBool,
) -> Result<Option<Vec<FeStatistics>>, CoreError> {
    let group = FeGroup {
        catenary: spec,
        passages: passages.to_vec(),
        stretches: stretches.to_vec(),
        trace_every: None,
    };
    let out = simulate_fe_groups_statistics(&[group], lanes, workers, stop).map_err(|(_, e)| e)?;
    Ok(out.map(|mut groups| groups.remove(0)))
}

/// One catenary's passages, each with its stretches [m], for
/// [`simulate_fe_groups_statistics`].
#[derive(Debug, Clone)]
pub struct FeGroup<'a> {
    /// The catenary.
    pub catenary: &'a CatenarySpec,
    /// Its passages: a pantograph and its run (one dt in a group).
    pub passages: Vec<(&'a Train, &'a FeRun)>,
    /// Each passage's stretches.
    pub stretches: Vec<&'a [(f64, f64)]>,
    /// Keep every m-th record of each passage besides its figures (None: no trace).
    pub trace_every: Option<usize>,
}

/// [`simulate_fe_pack_statistics`] over several catenaries at once: each group is a pack over
/// its catenary (factored once), and every lane group of every pack runs on one of `workers`,
/// so passages over different catenaries (a sweep of tensions, irregular wires drawn per
/// scenario) share the threads. A passage's figures are those of its pack alone, whatever
/// else runs. Figures group by group; an error comes with its group's index, located in its
/// `passages[i]`.
pub fn simulate_fe_groups_statistics(
    groups: &[FeGroup<'_>],
    lanes: Option<usize>,
    workers: usize,
    stop: &AtomicBool,
) -> Result<Option<Vec<Vec<FeStatistics>>>, (usize, CoreError)> {
    let mut packs = Vec::with_capacity(groups.len());
    let mut all_sinks = Vec::with_capacity(groups.len());
    for (g, group) in groups.iter().enumerate() {
        let (pack, sinks) = stream_pack(group, lanes, &in_passage).map_err(|e| (g, e))?;
        packs.push(pack);
        all_sinks.push(sinks);
    }
    let jobs = packs
        .iter()
        .zip(groups)
        .zip(all_sinks)
        .map(|((pack, group), sinks)| (pack, group.passages.as_slice(), sinks))
        .collect();
    let ran = run_packs(jobs, workers, stop, &|i, e| in_passage(i)(e))?;
    let Some(done) = ran else {
        return Ok(None);
    };
    let mut out = Vec::with_capacity(done.len());
    for (g, (group_done, pack)) in done.into_iter().zip(&packs).enumerate() {
        let mut figures = Vec::with_capacity(group_done.len());
        for (i, ((mut sink, changes), &n)) in group_done.into_iter().zip(&pack.steps).enumerate() {
            (sink.out.steps, sink.out.slack_changes) = (n, changes);
            figures.push(sink.finish().map_err(|e| (g, in_passage(i)(e)))?);
        }
        out.push(figures);
    }
    Ok(Some(out))
}

/// A group's pack and its passages' streaming sinks, its inputs checked.
fn stream_pack<L: Fn(CoreError) -> CoreError>(
    group: &FeGroup<'_>,
    lanes: Option<usize>,
    locate: &impl Fn(usize) -> L,
) -> Result<(Pack, Vec<StretchSink>), CoreError> {
    let (spec, passages, stretches) = (group.catenary, &group.passages, &group.stretches);
    if stretches.len() != passages.len() {
        let n = passages.len() as f64;
        let e = CoreError::new(
            "stretches",
            stretches.len() as f64,
            Rule::Between { low: n, high: n },
        );
        return Err(e);
    }
    for (i, (s, (train, run))) in stretches.iter().zip(passages).enumerate() {
        check_stretches(s).map_err(locate(i))?;
        check_reached(s, train, run).map_err(locate(i))?;
    }
    let pack = Pack::new(spec, passages, lanes, locate)?;
    let support_x: Vec<f64> = spec.support_positions().collect();
    let sinks = passages
        .iter()
        .zip(stretches)
        .enumerate()
        .map(|(i, ((t, r), s))| {
            let sample = r.record_every as f64 * r.dt;
            StretchSink::new(
                s,
                &support_x,
                sample,
                1 + t.trailing.len(),
                group.trace_every,
            )
            .map_err(|e| locate(i)(e.within("run")))
        })
        .collect::<Result<Vec<_>, CoreError>>()?;
    Ok((pack, sinks))
}

/// Refuses a stretch [m] that a trailing pantograph of `train` does not run through whole on
/// `run` (naming `stretches[j]`): its figures would be of part of the track the leading
/// pantograph's are of.
fn check_reached(stretches: &[(f64, f64)], train: &Train, run: &FeRun) -> Result<(), CoreError> {
    for (k, t) in train.trailing.iter().enumerate() {
        let (from_x, to_x) = (run.start - t.spacing, run.start - t.spacing + run.distance);
        for (j, &(a, b)) in stretches.iter().enumerate() {
            let tol = 1e-9 * 1.0f64.max(from_x.abs()).max(to_x.abs());
            if a < from_x - tol || b > to_x + tol {
                let rule = Rule::RunThrough {
                    trailing: k + 1,
                    from_x,
                    to_x,
                };
                return Err(CoreError::at("stretches", j, a, rule));
            }
        }
    }
    Ok(())
}

/// What a pack's passages share, its inputs checked: the catenary, the lane width and each
/// passage's steps.
struct Pack {
    cat: Catenary,
    width: usize,
    steps: Vec<usize>,
}

impl Pack {
    fn new<L: Fn(CoreError) -> CoreError>(
        spec: &CatenarySpec,
        passages: &[(&Train, &FeRun)],
        lanes: Option<usize>,
        locate: &impl Fn(usize) -> L,
    ) -> Result<Self, CoreError> {
        if passages.is_empty() {
            return Err(CoreError::new("passages", 0.0, Rule::NotEmpty));
        }
        let width = match lanes {
            Some(w) if PACK_WIDTHS.contains(&w) => w,
            Some(w) => {
                return Err(CoreError::new(
                    "lanes",
                    w as f64,
                    Rule::AtMost { limit: 8.0 },
                ));
            }
            None => pack_width(passages.len()),
        };
        spec.validate()?;
        let mut steps = Vec::with_capacity(passages.len());
        for (i, (p, r)) in passages.iter().enumerate() {
            steps.push(check_passage(spec, p, r).map_err(locate(i))?);
            if r.dt != passages[0].1.dt {
                let e = CoreError::new(
                    "dt",
                    r.dt,
                    Rule::Between {
                        low: passages[0].1.dt,
                        high: passages[0].1.dt,
                    },
                );
                return Err(locate(i)(e.within("run")));
            }
        }
        Ok(Pack {
            cat: Catenary::new(spec, passages[0].1.dt)?,
            width,
            steps,
        })
    }

    /// Runs the passages into their sinks, each group of `width` on one of `workers`: each
    /// sink with the passage's count of slack-set changes, or None when `stop` was raised.
    fn run<S: FeSink + Send, L: Fn(CoreError) -> CoreError>(
        &self,
        passages: &[(&Train, &FeRun)],
        sinks: Vec<S>,
        workers: usize,
        stop: &AtomicBool,
        locate: &impl Fn(usize) -> L,
    ) -> Result<Option<Vec<(S, usize)>>, CoreError> {
        let jobs = alloc::vec![(self, passages, sinks)];
        let ran = run_packs(jobs, workers, stop, &|i, e| locate(i)(e)).map_err(|(_, e)| e)?;
        Ok(ran.map(|mut done| done.remove(0)))
    }
}

/// One pack's passages and their sinks, for [`run_packs`].
type Job<'p, 'a, S> = (&'p Pack, &'p [(&'a Train, &'a FeRun)], Vec<S>);
/// Each pack's sinks, each with its passage's count of slack-set changes.
type Ran<S> = Vec<Vec<(S, usize)>>;

/// Runs several packs (each its catenary and passages) into their sinks: every group of its
/// `width` passages, of every pack, on one of `workers`, so packs over different catenaries
/// share the threads. Each sink comes back with its passage's count of slack-set changes, pack
/// by pack; None when `stop` was raised. An error comes with its pack's index, `locate(i, e)`
/// placing it at its passage i.
fn run_packs<S: FeSink + Send>(
    jobs: Vec<Job<'_, '_, S>>,
    workers: usize,
    stop: &AtomicBool,
    locate: &impl Fn(usize, CoreError) -> CoreError,
) -> Result<Option<Ran<S>>, (usize, CoreError)> {
    let mut states = Vec::with_capacity(jobs.len());
    let mut all_sinks = Vec::with_capacity(jobs.len());
    let mut packs = Vec::with_capacity(jobs.len());
    for (g, (pack, passages, sinks)) in jobs.into_iter().enumerate() {
        let mut group = Vec::with_capacity(passages.len());
        for (i, ((p, r), &n)) in passages.iter().zip(&pack.steps).enumerate() {
            group.push(Passage::new(&pack.cat, p, r, n).map_err(|e| (g, locate(i, e)))?);
        }
        states.push(group);
        all_sinks.push(sinks);
        packs.push(pack);
    }
    let mut tasks = Vec::new();
    let lanes = packs
        .iter()
        .zip(states.iter_mut())
        .zip(all_sinks.iter_mut());
    for (g, ((pack, group), sinks)) in lanes.enumerate() {
        for (p, o) in group
            .chunks_mut(pack.width)
            .zip(sinks.chunks_mut(pack.width))
        {
            tasks.push((g, &pack.cat, pack.width, p, o));
        }
    }
    let run = |(g, cat, width, p, o)| run_pack(cat, p, o, width, stop).map_err(|e| (g, e));
    let ran: Vec<Result<bool, (usize, CoreError)>> =
        crate::batch::map_on_workers(tasks, workers, run);
    for r in ran {
        if !r? {
            return Ok(None);
        }
    }
    Ok(Some(
        states
            .iter()
            .zip(all_sinks)
            .map(|(group, sinks)| {
                let changes = group.iter().map(|p| p.slack_changes);
                sinks.into_iter().zip(changes).collect()
            })
            .collect(),
    ))
}

/// The lane width that suits this CPU for `count` passages: a chain row of w passages is 2 w
/// doubles, one AVX2 register for w = 2 and one AVX-512 register for w = 4. Wider rows spill
/// the substitution's five-row window out of the registers: measured on an AVX2 CPU, 4
/// passages side by side took 2.5 times as long as one alone, 2 side by side 1.1-1.4 times.
pub fn pack_width(count: usize) -> usize {
    let widest = if crate::cpu::avx512() { 4 } else { 2 };
    PACK_WIDTHS
        .iter()
        .copied()
        .filter(|&w| w <= widest && w <= count)
        .max()
        .unwrap_or(1)
}

/// Records each passage's start, then steps them together to the longest run's end, each
/// recording into its sink every `record_every` steps, a diverged one stopping there. False
/// when `stop` was raised (looked at every [`STOP_CHECK_STEPS`] steps).
fn run_pack<S: FeSink>(
    cat: &Catenary,
    pack: &mut [Passage<'_>],
    sinks: &mut [S],
    width: usize,
    stop: &AtomicBool,
) -> Result<bool, CoreError> {
    for (p, s) in pack.iter().zip(sinks.iter_mut()) {
        s.take(&p.sample(cat));
    }
    let mut columns = DropperColumns::new(cat.sys.droppers.len());
    let mut pad = Pad::new(cat.order(), width);
    let longest = pack.iter().map(|p| p.steps).max().unwrap_or(0);
    for k in 1..=longest {
        if k % STOP_CHECK_STEPS == 0 && stop.load(Ordering::Relaxed) {
            return Ok(false);
        }
        let mut live: Vec<(&mut Passage<'_>, &mut S)> = pack
            .iter_mut()
            .zip(sinks.iter_mut())
            .filter(|(p, s)| p.running() && s.diverged_at().is_none())
            .collect();
        for (p, _) in live.iter_mut() {
            p.prepare(cat);
        }
        for chunk in live.chunks_mut(width) {
            joint_solve(&cat.factor, chunk, width, &mut pad);
        }
        for (p, s) in live {
            if p.finish(cat, &mut columns)? == Stepped::Diverged {
                s.diverge(k as f64 * p.run.dt);
            } else if k % p.run.record_every == 0 {
                s.take(&p.sample(cat));
            }
        }
    }
    Ok(true)
}

/// Zero bases and zero right-hand sides (solved in place to zeros) for the lanes a last chunk
/// leaves empty.
struct Pad {
    zeros: Vec<f64>,
    out: Vec<Vec<f64>>,
    /// The solve's scratch rows.
    rows: LaneRows,
}

impl Pad {
    fn new(n: usize, width: usize) -> Self {
        Pad {
            zeros: alloc::vec![0.0; n],
            out: (0..width).map(|_| alloc::vec![0.0; n]).collect(),
            rows: LaneRows::default(),
        }
    }
}

/// The all-taut solve of the passages of `chunk` (at most `width`), side by side.
fn joint_solve<S>(
    factor: &BandFactor,
    chunk: &mut [(&mut Passage<'_>, &mut S)],
    width: usize,
    pad: &mut Pad,
) {
    let (mut x, mut base) = (Vec::new(), Vec::new());
    for (p, _) in chunk.iter_mut() {
        let (xi, basei) = p.solve_slices();
        x.push(xi);
        base.push(basei);
    }
    // Empty lanes solve zeros to zeros: their storage stays zero.
    let empty = width - x.len();
    for o in pad.out.iter_mut().take(empty) {
        base.push(&pad.zeros);
        x.push(o.as_mut_slice());
    }
    let rows = &mut pad.rows;
    match width {
        1 => factor.solve_lanes::<2>(&mut x, &base, rows),
        2 => factor.solve_lanes::<4>(&mut x, &base, rows),
        4 => factor.solve_lanes::<8>(&mut x, &base, rows),
        _ => factor.solve_lanes::<16>(&mut x, &base, rows),
    }
}

//! The simulation loop: plant, faults, noise and controller integrated together by RK4,
//! decimated recording, divergence detection.

use alloc::vec::Vec;
use core::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{SVector, SimdRealField};

use crate::actuator::{Actuator, Delivered};
use crate::clock::Clock;
use crate::control::adaptive::AdaptiveFtc;
use crate::control::observer::ObserverFeedback;
use crate::control::periodic::SpanFeedforward;
use crate::control::{
    CONTROLLER_STATES, Controller, FixedGain, Measurement, PI, Passive, StateVector,
};
use crate::error::{CoreError, Rule, all_finite, at_least_one, non_negative, positive};
use crate::fault::FaultProfile;
use crate::fused::mul_add;
use crate::integrate::{Fused, Rk4Rhs, Rk4Stage, rk4_stages};
use crate::metrics::{Effort, Metrics, RunningMetrics, Window};
use crate::noise::{AeroForces, Noise, NoiseSource};
use crate::params::PantographParams;
use crate::plant::{Catenary, Plant, PlantCoefficients, PlantInputs, plant_part};
use crate::plausible::{Implausible, Slip, outside};
use crate::sampled::{
    FIRMWARE_BYTES_PER_SAMPLE, FirmwareSampleRef, FirmwareTrace, Sampling, drive_sampled,
};

/// Number of f64 values recorded per sample (time, xbar, forces, u, rho, f, omega, controller).
pub const RECORDED_VALUES_PER_SAMPLE: usize = 1 + 5 + 2 + 2 + 2 + 2 + CONTROLLER_STATES;

/// Bytes one recorded sample takes: the f64 values and the actuator-limited flag.
pub const RECORDED_BYTES_PER_SAMPLE: u64 = 8 * RECORDED_VALUES_PER_SAMPLE as u64 + 1;

/// Most RK4 steps one run may take (a day of simulated time at 1 us).
pub const MAX_STEPS: f64 = 1e11;

/// The loop looks at its stop flag every this many steps (about 1 ms of work).
pub const STOP_CHECK_STEPS: usize = 4096;

/// Default budget of one run's recording [bytes] (2 GiB).
pub const DEFAULT_MAX_OUTPUT_BYTES: u64 = 2 << 30;

/// RK4 step of the paper scenario [s], the one its default design allows. The paper's
/// x(0) = [0, 0, 0, 0, 1] (frame 1 m off) makes the adaptive laws stiff for the first
/// milliseconds: with [`crate::paper::PAPER_P`] RK4 diverges from dt = 8.3e-5 s on (at
/// t = 0.4 ms); 5e-5 s keeps a margin of 1.6 and agrees with 5e-6 s (docs/paper.md). The
/// earlier default design (scale 0.9, Bryson's weights) needed 1e-5 s.
pub const PAPER_DT: f64 = 5e-5;

/// Record every this many steps in the paper scenario (1 kHz at [`PAPER_DT`]).
pub const PAPER_RECORD_EVERY: usize = 20;

/// Binds `$c` to the controller inside a [`ControllerSpec`], whatever its kind, and evaluates
/// `$body` for it: the one dispatch over the controller kinds. Each arm is monomorphised, so
/// the loop it starts has no dynamic dispatch. With `$c, $own => $body`, the constant `$own`
/// is the controller's own state count in each arm, so the body can size a loop's joined state
/// to it (`{ 5 + $own }`: stable Rust cannot compute that from a generic controller).
#[macro_export]
macro_rules! with_controller {
    ($spec:expr, $c:ident => $body:expr) => {
        $crate::with_controller!($spec, $c, _OWN => $body)
    };
    ($spec:expr, $c:ident, $own:ident => $body:expr) => {
        match $spec {
            $crate::sim::ControllerSpec::Passive($c) => {
                const $own: usize = $crate::control::states_of::<$crate::control::Passive>();
                $body
            }
            $crate::sim::ControllerSpec::FixedGain($c) => {
                const $own: usize = $crate::control::states_of::<$crate::control::FixedGain>();
                $body
            }
            $crate::sim::ControllerSpec::PI($c) => {
                const $own: usize = $crate::control::states_of::<$crate::control::PI>();
                $body
            }
            $crate::sim::ControllerSpec::AdaptiveFtc($c) => {
                const $own: usize =
                    $crate::control::states_of::<$crate::control::adaptive::AdaptiveFtc<f64>>();
                $body
            }
            $crate::sim::ControllerSpec::SpanFeedforward($c) => {
                const $own: usize =
                    $crate::control::states_of::<$crate::control::periodic::SpanFeedforward>();
                $body
            }
            $crate::sim::ControllerSpec::ObserverFeedback($c) => {
                const $own: usize =
                    $crate::control::states_of::<$crate::control::observer::ObserverFeedback>();
                $body
            }
        }
    };
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// It reached t_end.
    Finished,
    /// A state stopped being finite, or |x1| or |x2| passed the bound, after the step that
    /// ends at `at` [s].
    Diverged {
        /// The end of the first step whose state was not sane [s].
        at: f64,
    },
    /// The stop flag was set (Ctrl-C), so the run gave up.
    Stopped,
}

impl Outcome {
    /// When the run diverged, if it did [s].
    pub fn diverged_at(self) -> Option<f64> {
        match self {
            Outcome::Diverged { at } => Some(at),
            Outcome::Finished | Outcome::Stopped => None,
        }
    }
}

/// Which controller closes the loop.
// Built once per run and never moved in the loop, so the adaptive variant's size costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerSpec {
    /// Constant uplift.
    Passive(Passive),
    /// u = K xbar + u0.
    FixedGain(FixedGain),
    /// PI on the contact force.
    PI(PI),
    /// The paper's adaptive robust FTC.
    AdaptiveFtc(AdaptiveFtc<f64>),
    /// Span-periodic adaptive feedforward on a fixed state feedback.
    SpanFeedforward(SpanFeedforward),
    /// Observer-based output feedback (LQG).
    ObserverFeedback(ObserverFeedback),
}

impl ControllerSpec {
    /// Checks the controller's configuration (its fields are public, so a spec built by hand is
    /// checked again before a run). Errors name the controller's own fields (`kp`); a scenario
    /// locates them in `controller`.
    pub fn validate(&self) -> Result<(), CoreError> {
        with_controller!(self, c => c.validate())
    }
}

/// Everything one run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Plant parameters.
    pub params: PantographParams,
    /// Actuator faults.
    pub fault: FaultProfile,
    /// Aerodynamic noise.
    pub noise: Noise,
    /// The controller.
    pub controller: ControllerSpec,
    /// The actuator's limits on the delivered force; None = ideal (the paper's).
    pub actuator: Option<Actuator>,
    /// Reference contact force y_r [N].
    pub reference: f64,
    /// Initial augmented state [chi, x1', x2', x1, x2].
    pub x0: [f64; 5],
    /// End time [s]; a whole number of steps.
    pub t_end: f64,
    /// RK4 step [s].
    pub dt: f64,
    /// Record every this many steps (>= 1).
    pub record_every: usize,
    /// A run diverges when |x1| or |x2| exceeds this [m], or any state is not finite.
    pub divergence_bound: f64,
    /// Largest recording allowed [bytes].
    pub max_output_bytes: u64,
    /// The controller as sampled firmware (period, delay, precision, sensors); None runs it
    /// continuously inside the plant's RK4 step, as the paper does.
    pub sampling: Option<Sampling>,
}

impl Scenario {
    /// Section 4's setting around a given controller: paper params, fault and noise (power 100,
    /// Ts = 0.01 s, seed 0), y_r = 100 N, x0 = [0, 0, 0, 0, 1], 20 s at [`PAPER_DT`] = 5e-5 s,
    /// recorded every [`PAPER_RECORD_EVERY`] = 20 steps (1 kHz), as Python's `Scenario.paper`.
    pub fn paper(controller: ControllerSpec) -> Self {
        Scenario {
            params: PantographParams::default(),
            fault: FaultProfile::paper(),
            noise: Noise {
                power: 100.0,
                sample_time: 0.01,
                seed: 0,
            },
            controller,
            actuator: None,
            reference: 100.0,
            x0: [0.0, 0.0, 0.0, 0.0, 1.0],
            t_end: 20.0,
            dt: PAPER_DT,
            record_every: PAPER_RECORD_EVERY,
            divergence_bound: 10.0,
            max_output_bytes: DEFAULT_MAX_OUTPUT_BYTES,
            sampling: None,
        }
    }

    /// Number of RK4 steps.
    pub fn n_steps(&self) -> usize {
        libm::round(self.t_end / self.dt) as usize
    }

    /// Number of recorded samples (steps 0, r, 2r, ... <= n).
    pub fn n_records(&self) -> usize {
        self.n_steps() / self.record_every + 1
    }

    /// Number of firmware samples a sampled run records (steps 0, p, 2p, ... <= n).
    pub fn n_firmware_samples(&self) -> usize {
        self.sampling
            .map_or(0, |s| self.n_steps() / s.period_steps(self.dt).max(1) + 1)
    }

    /// Bytes the recording will take: the plant's samples and the firmware's.
    pub fn output_bytes(&self) -> u64 {
        self.n_records() as u64 * RECORDED_BYTES_PER_SAMPLE
            + self.n_firmware_samples() as u64 * FIRMWARE_BYTES_PER_SAMPLE
    }

    pub(crate) fn steps_per_noise_sample(&self) -> usize {
        (libm::round(self.noise.sample_time / self.dt) as usize).max(1)
    }

    /// Checks every field; the error names the field, located in the scenario
    /// (`controller.gains.gamma1`), and the value. Each part names its own fields and the
    /// scenario adds the part's name. A rule that joins a part to the scenario's step is named
    /// here, at the level that owns both (the noise hold: `noise.sample_time`), or the step is
    /// handed to the part (the actuator's lag).
    pub fn validate(&self) -> Result<(), CoreError> {
        self.params.validate().map_err(|e| e.within("params"))?;
        self.fault.validate().map_err(|e| e.within("fault"))?;
        self.noise.validate().map_err(|e| e.within("noise"))?;
        self.controller
            .validate()
            .map_err(|e| e.within("controller"))?;
        // A contact force pushes; the pantograph cannot pull the wire down.
        non_negative("reference", self.reference)?;
        all_finite("x0", &self.x0)?;
        positive("t_end", self.t_end)?;
        positive("dt", self.dt)?;
        if self.dt > self.t_end {
            return Err(CoreError::new(
                "dt",
                self.dt,
                Rule::AtMost { limit: self.t_end },
            ));
        }
        let steps = self.t_end / self.dt;
        if !steps.is_finite() || steps > MAX_STEPS {
            return Err(CoreError::new(
                "t_end / dt",
                steps,
                Rule::AtMost { limit: MAX_STEPS },
            ));
        }
        if (steps - libm::round(steps)).abs() > 1e-6 * steps.max(1.0) {
            return Err(CoreError::new(
                "t_end",
                self.t_end,
                Rule::WholeSteps { dt: self.dt },
            ));
        }
        at_least_one("record_every", self.record_every as u64)?;
        positive("divergence_bound", self.divergence_bound)?;
        let per_sample = self.noise.sample_time / self.dt;
        let whole = libm::round(per_sample) >= 1.0
            && (per_sample - libm::round(per_sample)).abs() <= 1e-6 * per_sample;
        // Without noise the hold time is never used, so any sample time is accepted.
        if self.noise.power > 0.0 && !whole {
            return Err(CoreError::new(
                "sample_time",
                self.noise.sample_time,
                Rule::WholeSteps { dt: self.dt },
            )
            .within("noise"));
        }
        if let Some(a) = &self.actuator {
            a.check(self.dt).map_err(|e| e.within("actuator"))?;
        }
        if let Some(s) = &self.sampling {
            s.validate(self.dt).map_err(|e| e.within("sampling"))?;
        }
        at_least_one("max_output_bytes", self.max_output_bytes)?;
        let bytes = self.output_bytes();
        if bytes > self.max_output_bytes {
            return Err(CoreError::new(
                "record_every",
                self.record_every as f64,
                Rule::RecordingBudget {
                    bytes,
                    samples: self.n_records() as u64,
                    budget: self.max_output_bytes,
                },
            ));
        }
        Ok(())
    }
}

impl Scenario {
    /// Values a pantograph can have but hardly does ([`crate::plausible`]) at the scenario's
    /// level: a negative passive uplift, and a fault that starts after the run ends (the
    /// parameters have [`PantographParams::implausible`]). Validate first.
    pub fn implausible(&self) -> impl Iterator<Item = Implausible> + '_ {
        let uplift = match &self.controller {
            ControllerSpec::Passive(p) => outside(
                "uplift",
                p.uplift,
                (0.0, f64::INFINITY),
                Slip::NegativeUplift,
            )
            .map(|f| f.within("controller")),
            _ => None,
        };
        // The fault's time against the scenario's end: named here, where both are.
        let late_fault = self.fault.fault_time().and_then(|t| {
            outside("fault_time", t, (0.0, self.t_end), Slip::FaultAfterEnd)
                .map(|f| f.within("fault"))
        });
        uplift.into_iter().chain(late_fault)
    }
}

crate::recording! {
    /// Recorded channels, one entry per recorded sample (matrices flattened row by row).
    #[derive(Debug, Clone, Default, PartialEq)]
    pub struct SimResult {
        /// Time [s].
        time: f64 [1],
        /// xbar = [chi, x1', x2', x1, x2], 5 per sample.
        states: f64 [5],
        /// max(C x, 0) [N].
        contact_force: f64 [1],
        /// C x [N].
        contact_force_raw: f64 [1],
        /// Commanded uplift u [N].
        u: f64 [1],
        /// Force the actuator delivers: rho u + f, after its limits if it has any [N].
        delivered: f64 [1],
        /// A limit of the actuator (saturation or rate) binds.
        actuator_limited: bool [1],
        /// Loss of effectiveness rho.
        rho: f64 [1],
        /// Bias f [N].
        bias: f64 [1],
        /// Held aerodynamic forces [omega_1, omega_2] [N], 2 per sample.
        omega: f64 [2],
        /// The controller's own state, CONTROLLER_STATES per sample (its own first, zeros after).
        controller_states: f64 [CONTROLLER_STATES];
        /// A sampled controller's every sample: what it read and commanded (empty when the
        /// controller runs continuously).
        firmware: FirmwareTrace,
        /// Time of the first step whose state was not finite or out of bounds [s].
        diverged_at: Option<f64>,
    }
}

impl SimResult {
    /// Number of recorded samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

/// What one evaluation of the joined derivative tells the record.
#[derive(Clone, Copy)]
pub(crate) struct Stage<T: SimdRealField + Copy = f64> {
    pub(crate) u: T,
    pub(crate) rho: T,
    pub(crate) f: T,
    pub(crate) delivered: Delivered<T, T::SimdBool>,
}

impl Stage {
    pub(crate) fn demand(&self) -> f64 {
        self.rho * self.u + self.f
    }
}

/// Runs a validated scenario.
pub fn simulate(sc: &Scenario) -> Result<SimResult, CoreError> {
    // A flag nobody sets: the run always finishes, so None cannot come back.
    simulate_until(sc, &AtomicBool::new(false)).map(Option::unwrap_or_default)
}

/// Runs a validated scenario unless `stop` is set: the loop looks at the flag every
/// [`STOP_CHECK_STEPS`] steps and gives up (None) once it is set, from another thread or a
/// signal handler.
pub fn simulate_until(sc: &Scenario, stop: &AtomicBool) -> Result<Option<SimResult>, CoreError> {
    sc.validate()?;
    let mut out = SimResult::with_capacity(sc.n_records());
    out.firmware = FirmwareTrace::with_capacity(sc.n_firmware_samples());
    Ok(match drive_loop(sc, &mut out, stop) {
        Outcome::Stopped => None,
        ended => {
            out.diverged_at = ended.diverged_at();
            Some(out)
        }
    })
}

/// A run's metrics over windows, taken while it integrates, with no trace kept (unless asked
/// for: `trace`).
#[derive(Debug, Clone, PartialEq)]
pub struct RunMetrics {
    /// Per window, its metrics, or why it has none (no sample in it: e.g. the run diverged
    /// before the window).
    pub windows: Vec<Result<(Metrics, Effort), CoreError>>,
    /// Time of the first step whose state was not finite or out of bounds [s].
    pub diverged_at: Option<f64>,
    /// Every `trace_thin`-th recorded sample, when a trace was asked for.
    pub trace: Option<SimResult>,
}

/// Runs a validated scenario and returns only the metrics of `windows` (on the samples the
/// recording would keep: every `record_every` steps), or None once `stop` is set. Memory does
/// not grow with the run's length.
///
/// With `trace_thin = Some(m)` it also keeps every m-th recorded sample (a trace decimated
/// m times more than the recording), for the caller to write away.
pub fn simulate_metrics_until(
    sc: &Scenario,
    windows: &[Window],
    trace_thin: Option<usize>,
    stop: &AtomicBool,
) -> Result<Option<RunMetrics>, CoreError> {
    check_metrics_run(sc, windows, trace_thin)?;
    Ok(metrics_run(sc, windows, trace_thin, stop))
}

/// [`simulate_metrics_until`] of a scenario already checked by [`check_metrics_run`].
pub(crate) fn metrics_run(
    sc: &Scenario,
    windows: &[Window],
    trace_thin: Option<usize>,
    stop: &AtomicBool,
) -> Option<RunMetrics> {
    let mut sink = MetricsSink::new(sc, windows, trace_thin);
    match drive_loop(sc, &mut sink, stop) {
        Outcome::Stopped => None,
        ended => Some(sink.finish(ended.diverged_at())),
    }
}

/// The checks of a metrics-only run: the scenario, the windows and the trace's decimation.
pub(crate) fn check_metrics_run(
    sc: &Scenario,
    windows: &[Window],
    trace_thin: Option<usize>,
) -> Result<(), CoreError> {
    sc.validate()?;
    for w in windows {
        w.validate().map_err(|e| e.within("window"))?;
    }
    if let Some(every) = trace_thin {
        at_least_one("every", every as u64).map_err(|e| e.within("record"))?;
    }
    Ok(())
}

/// What the loop does with each sample it would record.
pub(crate) trait Sink {
    fn take(&mut self, s: &Sample<'_>);
    /// A sampled controller's sample (kept by a full recording only).
    fn take_firmware(&mut self, _s: &FirmwareSampleRef) {}
}

/// One recorded instant.
pub(crate) struct Sample<'a> {
    pub(crate) t: f64,
    /// xbar [chi (N s), x1' (m/s), x2' (m/s), x1 (m), x2 (m)].
    pub(crate) xbar: &'a [f64],
    /// The controller's own states (as many as it has, at most [`CONTROLLER_STATES`]).
    pub(crate) controller: &'a [f64],
    pub(crate) raw: f64,
    pub(crate) stage: &'a Stage,
    pub(crate) aero: AeroForces,
}

impl Sink for SimResult {
    #[inline]
    fn take(&mut self, s: &Sample<'_>) {
        self.time.push(s.t);
        self.states.extend_from_slice(s.xbar);
        self.contact_force.push(s.raw.max(0.0));
        self.contact_force_raw.push(s.raw);
        self.u.push(s.stage.u);
        self.delivered.push(s.stage.delivered.force);
        self.actuator_limited.push(s.stage.delivered.limited);
        self.rho.push(s.stage.rho);
        self.bias.push(s.stage.f);
        self.omega.push(s.aero.frame);
        self.omega.push(s.aero.head);
        // The record's width is the largest controller's: a smaller one's zeros after its own.
        self.controller_states.extend_from_slice(s.controller);
        let pad = CONTROLLER_STATES - s.controller.len();
        self.controller_states
            .extend_from_slice(&[0.0; CONTROLLER_STATES][..pad]);
    }

    fn take_firmware(&mut self, s: &FirmwareSampleRef) {
        self.firmware.push(s);
    }
}

/// Running metrics of a run's windows, and its decimated trace if one was asked for.
pub(crate) struct MetricsSink {
    windows: Vec<RunningMetrics>,
    /// (every, samples seen, the trace), when a trace is kept.
    trace: Option<(usize, usize, SimResult)>,
}

impl MetricsSink {
    /// For a validated scenario and windows, `trace_thin` >= 1 if given.
    pub(crate) fn new(sc: &Scenario, windows: &[Window], trace_thin: Option<usize>) -> Self {
        let sample_time = sc.record_every as f64 * sc.dt;
        MetricsSink {
            windows: windows
                .iter()
                .map(|w| RunningMetrics::new(*w, sc.reference, sample_time))
                .collect(),
            trace: trace_thin.map(|m| {
                (
                    m,
                    0usize,
                    SimResult::with_capacity(sc.n_records().div_ceil(m)),
                )
            }),
        }
    }

    /// The run's metrics, once it ended (diverged at `diverged_at`, or not).
    pub(crate) fn finish(self, diverged_at: Option<f64>) -> RunMetrics {
        let trace = self.trace.map(|(_, _, mut t)| {
            t.diverged_at = diverged_at;
            t
        });
        RunMetrics {
            windows: self.windows.iter().map(RunningMetrics::finish).collect(),
            diverged_at,
            trace,
        }
    }
}

impl Sink for MetricsSink {
    #[inline]
    fn take(&mut self, s: &Sample<'_>) {
        if let Some((every, seen, trace)) = &mut self.trace {
            if *seen % *every == 0 {
                trace.take(s);
            }
            *seen += 1;
        }
        for m in &mut self.windows {
            m.push(
                s.t,
                s.raw.max(0.0),
                s.raw,
                s.stage.u,
                s.stage.delivered.force,
                s.stage.delivered.limited,
            );
        }
    }
}

/// The loop for the scenario's controller and drive.
fn drive_loop<S: Sink>(sc: &Scenario, sink: &mut S, stop: &AtomicBool) -> Outcome {
    if let Some(s) = &sc.sampling {
        return drive_sampled(sc, s, sink, stop);
    }
    with_controller!(&sc.controller, c, OWN => with_drive::<_, _, { 5 + OWN }, { 6 + OWN }>(
        sc, c, sink, stop
    ))
}

/// What carries the demand rho u + f to the frame: the paper's ideal actuator, or an
/// [`Actuator`] with limits. The loop is monomorphised over it, so the ideal case costs nothing.
/// Over f64, or (the ideal one) over lanes of f64.
pub(crate) trait Drive<T: SimdRealField + Copy = f64> {
    /// The states it adds to the loop's joined state (its force, last): 0 or 1.
    const STATES: usize;
    fn deliver(&self, demand: T, state: T) -> Delivered<T, T::SimdBool>;
    fn anti_windup(&self) -> bool;
}

pub(crate) struct Ideal;

impl<T: SimdRealField + Copy> Drive<T> for Ideal {
    const STATES: usize = 0;

    #[inline(always)]
    fn deliver(&self, demand: T, _state: T) -> Delivered<T, T::SimdBool> {
        Delivered {
            force: demand,
            rate: T::zero(),
            limited: T::zero().simd_ne(T::zero()),
        }
    }

    #[inline(always)]
    fn anti_windup(&self) -> bool {
        false
    }
}

impl Drive for Actuator {
    const STATES: usize = 1;

    #[inline(always)]
    fn deliver(&self, demand: f64, state: f64) -> Delivered {
        Actuator::deliver(self, demand, state)
    }

    #[inline(always)]
    fn anti_windup(&self) -> bool {
        self.anti_windup
    }
}

/// The run of `ctrl` with the scenario's drive. A loop's joined state is xbar, then the
/// controller's own state ([`Controller::State`], of its own size), then with an [`Actuator`]
/// the force it delivers (last): IDEAL = 5 + its own values, LIMITED one more. So the ideal
/// actuator's loop carries no extra state, and a PI's carries xbar alone.
fn with_drive<C: Controller, S: Sink, const IDEAL: usize, const LIMITED: usize>(
    sc: &Scenario,
    ctrl: &C,
    sink: &mut S,
    stop: &AtomicBool,
) -> Outcome {
    match &sc.actuator {
        None => run::<C, Ideal, S, IDEAL>(sc, ctrl, &Ideal, sink, stop),
        Some(a) => run::<C, Actuator, S, LIMITED>(sc, ctrl, a, sink, stop),
    }
}

/// What the joined derivative needs of time alone: the catenary, rho, f and the controller's
/// decay. Every loop takes them from the one [`Clock`] (recurrences resynchronised with libm).
#[derive(Debug, Clone, Copy)]
pub(crate) struct TimeTerms<T = f64> {
    pub(crate) catenary: Catenary<T>,
    pub(crate) rho: T,
    pub(crate) f: T,
    pub(crate) decay: T,
}

/// The closed loop's fixed parts: plant, controller, drive and reference, over f64 (one run)
/// or lanes of f64 (a pack). Its [`ClosedLoop::derivative`] is the one joined right-hand side
/// of every loop.
pub(crate) struct ClosedLoop<'a, C, D, T = f64> {
    pub(crate) plant: PlantCoefficients<T>,
    pub(crate) ctrl: &'a C,
    pub(crate) drive: &'a D,
    pub(crate) reference: T,
}

impl<T: SimdRealField + Copy, C: Controller<T>, D: Drive<T>> ClosedLoop<'_, C, D, T> {
    /// Joined derivative at time t [s] for the time-only `terms` at t: the rate and, for
    /// recording, what the stage commanded and delivered.
    #[inline(always)]
    pub(crate) fn derivative<const N: usize>(
        &self,
        t: f64,
        y: &SVector<T, N>,
        terms: &TimeTerms<T>,
        aero: AeroForces<T>,
    ) -> (SVector<T, N>, Stage<T>) {
        // The controller's own states from 5 on, the actuator's force last for the drive that
        // has one (constant indices, folded away).
        let own = <C::State as StateVector<T>>::LEN;
        let has_force = D::STATES == 1;
        let force_at = N - 1;
        // Built element by element (no nalgebra iterators), so that lanes of f64 compile to
        // straight-line SIMD code; the same operations, so f64 gives the same bits.
        let xbar = SVector::<T, 5>::from([y[0], y[1], y[2], y[3], y[4]]);
        let z = C::State::from_fn(|i| y[5 + i]);
        let raw = self.plant.contact_force_raw(&plant_part(&xbar));
        let m = Measurement {
            t,
            xbar,
            reference: self.reference,
            contact_force_raw: raw,
            decay: terms.decay,
        };
        let (u, dz) = self.ctrl.evaluate(&m, &z);
        let (rho, f) = (terms.rho, terms.f);
        let demand = mul_add(rho, u, f);
        let state = if has_force { y[force_at] } else { T::zero() };
        let delivered = self.drive.deliver(demand, state);
        let dxbar = self.plant.augmented_derivative_on(
            &terms.catenary,
            &xbar,
            self.reference,
            &PlantInputs {
                actuator: delivered.force,
                aero,
            },
        );
        let mut d = [T::zero(); N];
        d[..5].copy_from_slice(dxbar.as_slice());
        for i in 0..own {
            d[5 + i] = dz.get(i);
        }
        if has_force {
            d[force_at] = delivered.rate;
        }
        if self.drive.anti_windup() {
            // Conditional integration: hold chi and the controller's own states while a limit
            // binds.
            let hold = delivered.limited;
            d[0] = T::zero().select(hold, d[0]);
            for di in &mut d[5..5 + own] {
                *di = T::zero().select(hold, *di);
            }
        }
        let d = SVector::<T, N>::from(d);
        (
            d,
            Stage {
                u,
                rho,
                f,
                delivered,
            },
        )
    }
}

/// What the one loop ([`drive`]) steps: one run (f64) or a pack of lanes (the lane kernel).
/// Each says how it draws its noise and evaluates the time-only terms, records, and takes a
/// step's new state; the stages, the stop flag and the order are the driver's.
pub(crate) trait Stepped<T: SimdRealField<Element = f64> + Copy, const N: usize> {
    /// Draws the noise due at step k (time t [s]) and returns the time-only terms at t,
    /// t + dt/2 and t + dt.
    fn start_step(&mut self, k: usize, t: f64, dt: f64) -> [TimeTerms<T>; 3];
    /// The joined derivative at t [s] under the step's noise, and what the stage commanded.
    fn derivative(
        &self,
        t: f64,
        y: &SVector<T, N>,
        terms: &TimeTerms<T>,
    ) -> (SVector<T, N>, Stage<T>);
    /// The joined state.
    fn state(&self) -> &SVector<T, N>;
    /// Hands the samples due at step k (time t [s], first stage `stage`) to the sinks.
    fn record(&mut self, k: usize, t: f64, stage: &Stage<T>);
    /// Takes step k's new state; false when nothing is left to integrate (it diverged).
    fn accept(&mut self, k: usize, dt: f64, y: SVector<T, N>) -> bool;
}

/// The one loop: n RK4 steps of dt [s] from t = 0, recording the first stage of each step
/// (and the state after the last), checking the stop flag every [`STOP_CHECK_STEPS`] steps.
/// False if it stopped on the flag. Every loop's arithmetic is [`Fused`] (`crate::fused`'s
/// rule): compiled for AVX-512 and for AVX2 with FMA, picked at run time (libm's `fma`, the
/// same bits, on older CPUs and in no_std builds).
#[cfg_attr(
    feature = "std",
    multiversion::multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))
)]
pub(crate) fn drive<T, const N: usize, L>(l: &mut L, n: usize, dt: f64, stop: &AtomicBool) -> bool
where
    T: SimdRealField<Element = f64> + Copy,
    L: Stepped<T, N>,
{
    let h = T::splat(dt);
    for k in 0..=n {
        if k % STOP_CHECK_STEPS == 0 && stop.load(Ordering::Relaxed) {
            return false;
        }
        let t = k as f64 * dt;
        let terms = l.start_step(k, t, dt);
        // The first RK4 stage is also what the record needs (u, rho, f at t).
        let (k1, stage) = l.derivative(t, l.state(), &terms[0]);
        l.record(k, t, &stage);
        if k == n {
            break;
        }
        let rhs = StageRhs {
            l: &*l,
            times: (t + 0.5 * dt, t + dt),
            terms: &terms,
        };
        let y = rk4_stages::<Fused, T, SVector<T, N>>(h, l.state(), &k1, rhs);
        if !l.accept(k, dt, y) {
            break;
        }
    }
    true
}

/// The later stages of [`drive`]'s step: the loop's derivative at t + dt/2 or t + dt [s].
struct StageRhs<'a, L, T> {
    l: &'a L,
    times: (f64, f64),
    terms: &'a [TimeTerms<T>; 3],
}

impl<T, const N: usize, L> Rk4Rhs<SVector<T, N>> for StageRhs<'_, L, T>
where
    T: SimdRealField<Element = f64> + Copy,
    L: Stepped<T, N>,
{
    #[inline(always)]
    fn eval(&mut self, stage: Rk4Stage, y: &SVector<T, N>) -> SVector<T, N> {
        match stage {
            Rk4Stage::Half => self.l.derivative(self.times.0, y, &self.terms[1]).0,
            Rk4Stage::Full => self.l.derivative(self.times.1, y, &self.terms[2]).0,
        }
    }
}

/// The aerodynamic noise of one run: a new held pair every `per_sample` steps.
pub(crate) struct Aero {
    noise: NoiseSource,
    draw: Every,
    /// The pair held now [N].
    pub(crate) w: AeroForces,
}

impl Aero {
    pub(crate) fn new(sc: &Scenario) -> Self {
        Aero {
            noise: NoiseSource::new(&sc.noise),
            draw: Every::new(sc.steps_per_noise_sample()),
            w: AeroForces::default(),
        }
    }

    /// Draws the pair due at step k, if one is.
    #[inline(always)]
    pub(crate) fn at_step(&mut self, k: usize) {
        if self.draw.due(k) {
            self.w = self.noise.next_pair();
        }
    }
}

/// Steps 0, p, 2p, ... of a loop that asks at every step k in turn: a count, not a division
/// per step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Every {
    period: usize,
    next: usize,
}

impl Every {
    /// Every `period` (>= 1) steps from step 0.
    pub(crate) fn new(period: usize) -> Self {
        Every { period, next: 0 }
    }

    /// Whether step k is one of them; asked for k = 0, 1, 2, ... in turn.
    #[inline(always)]
    pub(crate) fn due(&mut self, k: usize) -> bool {
        let due = k == self.next;
        if due {
            self.next += self.period;
        }
        due
    }
}

/// A state is sane while every entry is finite and |x1|, |x2| (entries 3 and 4) stay within
/// `bound` [m]: the one divergence rule of the scalar loops.
#[inline(always)]
pub(crate) fn sane<const N: usize>(y: &SVector<f64, N>, bound: f64) -> bool {
    // Every entry tested, no early exit: straight-line compares the compiler can pack.
    let finite = y.iter().fold(true, |ok, v| ok & v.is_finite());
    finite & (y[3].abs() <= bound) & (y[4].abs() <= bound)
}

/// What every scalar run carries beside its model and clock: the held aerodynamic noise, the
/// recording cadence, the divergence bound, the sink, the joined state and when it diverged.
pub(crate) struct RunState<'a, S, const N: usize> {
    pub(crate) aero: Aero,
    every: Every,
    bound: f64,
    pub(crate) sink: &'a mut S,
    pub(crate) y: SVector<f64, N>,
    diverged_at: Option<f64>,
}

impl<'a, S: Sink, const N: usize> RunState<'a, S, N> {
    /// A run of `sc` from its x0 (the rest of the joined state zero), recording into `sink`.
    pub(crate) fn new(sc: &Scenario, sink: &'a mut S) -> Self {
        let mut y = SVector::<f64, N>::zeros();
        y.fixed_rows_mut::<5>(0).copy_from_slice(&sc.x0);
        RunState {
            aero: Aero::new(sc),
            every: Every::new(sc.record_every),
            bound: sc.divergence_bound,
            sink,
            y,
            diverged_at: None,
        }
    }

    /// Hands step k's sample (time t [s], first stage `stage`) to the sink when one is due;
    /// `controller` reads the controller's own state (from the joined state, or elsewhere).
    #[inline(always)]
    pub(crate) fn record(
        &mut self,
        (k, t): (usize, f64),
        stage: &Stage,
        plant: &PlantCoefficients<f64>,
        controller: impl FnOnce(&SVector<f64, N>) -> [f64; CONTROLLER_STATES],
    ) {
        if self.every.due(k) {
            let x = plant_part(&self.y.fixed_rows::<5>(0).into_owned());
            self.sink.take(&Sample {
                t,
                xbar: &self.y.as_slice()[..5],
                controller: &controller(&self.y),
                raw: plant.contact_force_raw(&x),
                stage,
                aero: self.aero.w,
            });
        }
    }

    /// Takes step k's new state; false, and when it diverged [s], once it is not sane.
    #[inline(always)]
    pub(crate) fn accept(&mut self, k: usize, dt: f64, y: SVector<f64, N>) -> bool {
        self.y = y;
        let ok = sane(&y, self.bound);
        if !ok {
            self.diverged_at = Some((k + 1) as f64 * dt);
        }
        ok
    }

    /// How the run ended; `drove` is what [`drive`] returned (false: the stop flag).
    pub(crate) fn outcome(&self, drove: bool) -> Outcome {
        match (drove, self.diverged_at) {
            (false, _) => Outcome::Stopped,
            (true, Some(at)) => Outcome::Diverged { at },
            (true, None) => Outcome::Finished,
        }
    }
}

/// One run through the loop: its closed loop, time-only terms (the clock a lane has, at width
/// one) and the run's state.
struct Single<'a, C, D, S, const N: usize> {
    lp: ClosedLoop<'a, C, D>,
    clock: Clock<'a>,
    run: RunState<'a, S, N>,
}

impl<C: Controller, D: Drive, S: Sink, const N: usize> Stepped<f64, N> for Single<'_, C, D, S, N> {
    #[inline(always)]
    fn start_step(&mut self, k: usize, t: f64, dt: f64) -> [TimeTerms; 3] {
        self.run.aero.at_step(k);
        self.clock.step_terms(k, t, dt)
    }

    #[inline(always)]
    fn derivative(
        &self,
        t: f64,
        y: &SVector<f64, N>,
        terms: &TimeTerms,
    ) -> (SVector<f64, N>, Stage) {
        self.lp.derivative(t, y, terms, self.run.aero.w)
    }

    fn state(&self) -> &SVector<f64, N> {
        &self.run.y
    }

    #[inline(always)]
    fn record(&mut self, k: usize, t: f64, stage: &Stage) {
        let own =
            |y: &SVector<f64, N>| crate::control::recorded(&C::State::from_fn(|i| y[5 + i]), |v| v);
        self.run.record((k, t), stage, &self.lp.plant, own);
    }

    #[inline(always)]
    fn accept(&mut self, k: usize, dt: f64, y: SVector<f64, N>) -> bool {
        self.run.accept(k, dt, y)
    }
}

/// One run, monomorphised per controller and drive so the step has no dynamic dispatch.
fn run<C: Controller, D: Drive, S: Sink, const N: usize>(
    sc: &Scenario,
    ctrl: &C,
    drive_: &D,
    sink: &mut S,
    stop: &AtomicBool,
) -> Outcome {
    const { assert!(N == 5 + crate::control::states_of::<C>() + D::STATES) };
    let has_force = D::STATES == 1;
    let plant = Plant::new(&sc.params);
    let mut run = RunState::<S, N>::new(sc, sink);
    let z = ctrl.initial_state();
    for i in 0..crate::control::states_of::<C>() {
        run.y[5 + i] = z.get(i);
    }
    let mut single = Single {
        lp: ClosedLoop {
            plant: *plant.coefficients(),
            ctrl,
            drive: drive_,
            reference: sc.reference,
        },
        clock: Clock::new(&[sc], alloc::vec![ctrl.decay()], sc.dt),
        run,
    };
    // A dynamic actuator starts at what it is asked for at t = 0 (within its limits).
    if let Some(a) = sc.actuator.filter(|a| has_force && a.is_dynamic()) {
        single.clock.resync(0.0);
        let terms = single.clock.terms(0.0);
        let demand = single.derivative(0.0, &single.run.y, &terms).1.demand();
        single.run.y[N - 1] = a.saturate(demand).0;
    }
    let drove = drive(&mut single, sc.n_steps(), sc.dt, stop);
    single.run.outcome(drove)
}

//! The firmware in the loop: the plant integrated at dt while the controller runs its
//! firmware step ([`crate::control::firmware`]) once per control period, on what its sensors
//! read, in f64 or f32; its command is held (zero-order hold) and reaches the actuator after a
//! delay.
//!
//! The sensors are hardware, simulated in f64 at the plant's step: a first-order low-pass
//! (an anti-aliasing filter of a given bandwidth), then a bias, white noise (seeded, its own
//! stream per signal) and an ADC's quantisation, read at each sample.

use alloc::collections::VecDeque;
use core::sync::atomic::AtomicBool;

use nalgebra::SVector;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::clock::Clock;
use crate::control::Controller;
use crate::control::firmware::{
    Firmware, FirmwareFloat, FirmwareState, InPrecision, Readings, SIGNALS,
};
use crate::error::{CoreError, Rule, finite, non_negative, positive};
use crate::noise::{mix, standard_normal};
pub(crate) use crate::plant::truth;
use crate::plant::{PlantCoefficients, PlantInputs};
use crate::sim::{Drive, Ideal, Outcome, RunState, Scenario, Sink, Stage, TimeTerms};
use crate::{Actuator, Plant};

crate::schema! {
    /// One measured signal's sensor: what it does to the true signal before the firmware reads
    /// it, in this order: a first-order low-pass, a bias, white noise, quantisation. The
    /// default is a perfect sensor.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Sensor {
        /// cut-off of the first-order low-pass [Hz], or None for no filter.
        bandwidth: Option<f64> = None,
        /// standard deviation of the white noise added at each sample [the signal's unit: m,
        /// m/s or N]; 0 for none.
        noise: f64 = 0.0,
        /// quantisation step of the ADC [the signal's unit], or None for none.
        quantisation: Option<f64> = None,
        /// constant offset added to the signal [the signal's unit].
        bias: f64 = 0.0,
    }
}

impl Sensor {
    /// Refuses a non-positive bandwidth or step, a negative noise and non-finite values.
    pub fn validate(&self) -> Result<(), CoreError> {
        if let Some(b) = self.bandwidth {
            positive("bandwidth", b)?;
        }
        non_negative("noise", self.noise)?;
        if let Some(q) = self.quantisation {
            positive("quantisation", q)?;
        }
        finite("bias", self.bias).map(|_| ())
    }
}

/// The firmware's sensors, one per signal of [`Readings`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensors {
    /// Head position x1 [m].
    pub head_position: Sensor,
    /// Head velocity x1' [m/s].
    pub head_velocity: Sensor,
    /// Frame position x2 [m].
    pub frame_position: Sensor,
    /// Frame velocity x2' [m/s].
    pub frame_velocity: Sensor,
    /// The head-suspension force C x a load cell reads as the contact force [N].
    pub contact_force: Sensor,
}

impl Sensors {
    /// In [`SIGNALS`]' order.
    pub fn to_array(&self) -> [Sensor; 5] {
        [
            self.head_position,
            self.head_velocity,
            self.frame_position,
            self.frame_velocity,
            self.contact_force,
        ]
    }

    /// Each sensor checked, its errors located by its signal's name.
    pub fn validate(&self) -> Result<(), CoreError> {
        for (name, s) in SIGNALS.iter().zip(self.to_array()) {
            s.validate().map_err(|e| e.within(name))?;
        }
        Ok(())
    }
}

/// The precision the firmware computes in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Precision {
    /// Double precision.
    #[default]
    F64,
    /// Single precision (a microcontroller's FPU).
    F32,
}

/// A sampled controller: its period, delay, precision and sensors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Control period [s]; a whole number of the plant's steps dt.
    pub period: f64,
    /// Computation and transport delay from a sample to its command reaching the actuator
    /// [s]; a whole number of steps, >= 0. Before the first command arrives the drive holds 0 N.
    pub delay: f64,
    /// The firmware's precision.
    pub precision: Precision,
    /// The sensors.
    pub sensors: Sensors,
    /// Seed of the sensors' noise streams (one per signal, apart from the aerodynamic noise's).
    pub seed: u64,
}

impl Sampling {
    /// A sampled controller with perfect sensors and no delay, in f64.
    pub fn every(period: f64) -> Self {
        Sampling {
            period,
            delay: 0.0,
            precision: Precision::F64,
            sensors: Sensors::default(),
            seed: 0,
        }
    }

    /// Checks every field against the plant's step dt [s]; errors name the field
    /// (`period`, `sensors.contact_force.bandwidth`), the scenario locates them in `sampling`.
    pub fn validate(&self, dt: f64) -> Result<(), CoreError> {
        self.check()?;
        whole_steps("period", self.period, dt, 1.0)?;
        whole_steps("delay", self.delay, dt, 0.0)
    }

    /// The checks that need no step: a positive period, a delay >= 0, the sensors.
    pub fn check(&self) -> Result<(), CoreError> {
        positive("period", self.period)?;
        non_negative("delay", self.delay)?;
        self.sensors.validate().map_err(|e| e.within("sensors"))
    }

    /// Plant steps per control period.
    pub fn period_steps(&self, dt: f64) -> usize {
        libm::round(self.period / dt) as usize
    }

    /// Plant steps from a sample to its command acting.
    pub fn delay_steps(&self, dt: f64) -> usize {
        libm::round(self.delay / dt) as usize
    }
}

/// Refuses a time that is not a whole number (>= `least`) of steps dt.
fn whole_steps(field: &'static str, value: f64, dt: f64, least: f64) -> Result<(), CoreError> {
    let steps = value / dt;
    let n = libm::round(steps);
    if !(steps.is_finite() && n >= least && (steps - n).abs() <= 1e-6 * n.max(1.0)) {
        return Err(CoreError::new(field, value, Rule::WholeSteps { dt }));
    }
    Ok(())
}

crate::recording! {
    /// What the firmware read, held and commanded at each of its samples (all of them), for
    /// replaying against the firmware step.
    #[derive(Debug, Clone, Default, PartialEq)]
    pub struct FirmwareTrace {
        /// Sample times [s].
        time: f64 [1],
        /// What it read, 5 per sample in [`SIGNALS`]' order, exact in the firmware's precision.
        readings: f64 [5],
        /// Whether it held chi and its state (a limit bound, anti-windup on).
        hold: bool [1],
        /// Its chi when it read the sample [N s].
        chi: f64 [1],
        /// The command it computed [N].
        command: f64 [1]
    }
}

/// Bytes one firmware sample takes in the recording (time, 5 readings, chi, command, hold).
pub const FIRMWARE_BYTES_PER_SAMPLE: u64 = 8 * 8 + 1;

/// The simulated sensors of one run: the filters' states and the noise streams.
pub(crate) struct SensorChain {
    sensors: [Sensor; 5],
    /// Per signal, 1 - exp(-2 pi f_c dt), the low-pass's gain per plant step (0: none).
    gain: [f64; 5],
    filtered: [f64; 5],
    streams: [Pcg64Mcg; 5],
}

impl SensorChain {
    pub(crate) fn new(s: &Sampling, dt: f64, truth: [f64; 5]) -> Self {
        let sensors = s.sensors.to_array();
        SensorChain {
            gain: sensors.map(|x| {
                x.bandwidth.map_or(0.0, |fc| {
                    1.0 - libm::exp(-2.0 * core::f64::consts::PI * fc * dt)
                })
            }),
            sensors,
            // The filters start settled on the true signal.
            filtered: truth,
            streams: core::array::from_fn(|i| {
                Pcg64Mcg::seed_from_u64(mix(s.seed ^ mix(0x5E45_0000 + i as u64)))
            }),
        }
    }

    /// Whether any sensor filters (else [`SensorChain::advance`] does nothing).
    #[cfg(feature = "std")]
    pub(crate) fn filters(&self) -> bool {
        self.gain.iter().any(|g| *g != 0.0)
    }

    /// Moves the filters one plant step towards the true signals.
    #[inline(always)]
    pub(crate) fn advance(&mut self, truth: [f64; 5]) {
        for ((f, g), x) in self.filtered.iter_mut().zip(self.gain).zip(truth) {
            if g != 0.0 {
                *f += g * (x - *f);
            }
        }
    }

    /// What the firmware reads now, rounded to its precision.
    pub(crate) fn read<F: FirmwareFloat>(&mut self, truth: [f64; 5]) -> Readings<F> {
        Readings::from_array(core::array::from_fn(|i| {
            let s = &self.sensors[i];
            let mut v = if self.gain[i] != 0.0 {
                self.filtered[i]
            } else {
                truth[i]
            };
            v += s.bias;
            if s.noise > 0.0 {
                v += s.noise * standard_normal(&mut self.streams[i]);
            }
            if let Some(q) = s.quantisation {
                v = q * libm::round(v / q);
            }
            F::round_from(v)
        }))
    }
}

/// One scenario's firmware in the loop: the firmware and its state, the sensors, the clock of
/// its samples and the commands on their way. The scalar sampled run has one; a sampled pack
/// of lanes one per lane.
pub(crate) struct FirmwareLoop<F: FirmwareFloat, C: Controller<F>> {
    firmware: Firmware<F, C>,
    /// The firmware's state (RAM).
    pub(crate) state: FirmwareState<F, C::State>,
    sensors: SensorChain,
    period: usize,
    delay: usize,
    next_sample: usize,
    /// Commands on their way: (the step they act from, u [N]).
    pending: VecDeque<(usize, f64)>,
    /// The command the actuator holds now [N] (0 until the first arrives).
    pub(crate) held: f64,
}

impl<F: FirmwareFloat, C: Controller<F>> FirmwareLoop<F, C> {
    /// For a validated scenario with `sampling` and its controller in precision F, the plant
    /// starting at `truth` (the true signals at t = 0).
    pub(crate) fn new(sc: &Scenario, sampling: &Sampling, ctrl: C, truth: [f64; 5]) -> Self {
        Self::at(sc.reference, sc.dt, sampling, ctrl, truth)
    }

    /// For the reference y_r [N] and a plant stepped by dt [s] (the sampling checked against
    /// it).
    pub(crate) fn at(
        reference: f64,
        dt: f64,
        sampling: &Sampling,
        ctrl: C,
        truth: [f64; 5],
    ) -> Self {
        let firmware = Firmware {
            controller: ctrl,
            reference: F::round_from(reference),
            period: F::round_from(sampling.period),
        };
        let (period, delay) = (sampling.period_steps(dt), sampling.delay_steps(dt));
        FirmwareLoop {
            state: firmware.start(),
            firmware,
            sensors: SensorChain::new(sampling, dt, truth),
            period,
            delay,
            next_sample: 0,
            pending: VecDeque::with_capacity(delay / period + 2),
            held: 0.0,
        }
    }

    /// At the start of step k (time t [s]), with the true signals `truth`: takes the sample
    /// due then (with `hold`, asked only then), and applies the commands that arrive by then.
    /// The sample taken, if one was.
    #[inline(always)]
    pub(crate) fn at_step(
        &mut self,
        k: usize,
        t: f64,
        truth: impl FnOnce() -> [f64; 5],
        hold: impl FnOnce(f64) -> bool,
    ) -> Option<FirmwareSampleRef> {
        let taken = (k == self.next_sample).then(|| {
            self.next_sample += self.period;
            let readings = self.sensors.read::<F>(truth());
            let hold = hold(self.held);
            let chi = self.state.chi;
            let u = self.firmware.step(&mut self.state, &readings, hold).widen();
            self.pending.push_back((k + self.delay, u));
            FirmwareSampleRef {
                t,
                readings: readings.to_array().map(FirmwareFloat::widen),
                hold,
                chi: chi.widen(),
                command: u,
            }
        });
        while let Some(&(due, u)) = self.pending.front() {
            if due > k {
                break;
            }
            self.held = u;
            self.pending.pop_front();
        }
        taken
    }

    /// Moves the sensors' filters one plant step on, to the new true signals.
    #[inline(always)]
    pub(crate) fn advance(&mut self, truth: [f64; 5]) {
        self.sensors.advance(truth);
    }

    /// The next step at which it samples or a command arrives: nothing changes before it.
    #[cfg(feature = "std")]
    #[inline(always)]
    pub(crate) fn next_event(&self) -> usize {
        self.pending
            .front()
            .map_or(self.next_sample, |&(due, _)| due.min(self.next_sample))
    }

    /// Whether any of its sensors filters (else [`FirmwareLoop::advance`] does nothing).
    #[cfg(feature = "std")]
    pub(crate) fn filters(&self) -> bool {
        self.sensors.filters()
    }

    /// The controller's state as f64 at the record's width, for the record.
    pub(crate) fn controller_state(&self) -> [f64; crate::control::CONTROLLER_STATES] {
        crate::control::recorded(&self.state.controller, FirmwareFloat::widen)
    }
}

/// A [`FirmwareLoop`] of any controller and precision behind one interface, for a loop that
/// dispatches per step anyway (the FE passage).
#[cfg(feature = "std")]
pub(crate) trait AnyFirmwareLoop: Send {
    /// [`FirmwareLoop::at_step`] with the true signals given and the hold decided.
    fn at_step(&mut self, k: usize, t: f64, truth: [f64; 5], hold: bool);
    /// The command held now [N].
    fn held(&self) -> f64;
    /// Holds `u` [N] until the first command arrives (instead of 0 N).
    fn start_holding(&mut self, u: f64);
    /// [`FirmwareLoop::advance`].
    fn advance(&mut self, truth: [f64; 5]);
    /// [`FirmwareLoop::controller_state`].
    fn controller_state(&self) -> [f64; crate::control::CONTROLLER_STATES];
}

#[cfg(feature = "std")]
impl<F: FirmwareFloat, C: Controller<F> + Send> AnyFirmwareLoop for FirmwareLoop<F, C> {
    fn at_step(&mut self, k: usize, t: f64, truth: [f64; 5], hold: bool) {
        FirmwareLoop::at_step(self, k, t, || truth, |_| hold);
    }
    fn held(&self) -> f64 {
        self.held
    }
    fn start_holding(&mut self, u: f64) {
        self.held = u;
    }
    fn advance(&mut self, truth: [f64; 5]) {
        FirmwareLoop::advance(self, truth);
    }
    fn controller_state(&self) -> [f64; crate::control::CONTROLLER_STATES] {
        FirmwareLoop::controller_state(self)
    }
}

/// The firmware loop of `controller` in the sampling's precision, for y_r `reference` [N]
/// and a plant stepped by dt [s], starting at the true signals `truth`.
#[cfg(feature = "std")]
pub(crate) fn any_firmware_loop(
    controller: &crate::sim::ControllerSpec,
    sampling: &Sampling,
    reference: f64,
    dt: f64,
    truth: [f64; 5],
) -> alloc::boxed::Box<dyn AnyFirmwareLoop> {
    crate::with_controller!(controller, c => match sampling.precision {
        Precision::F64 => alloc::boxed::Box::new(FirmwareLoop::at(
            reference, dt, sampling, c.in_precision::<f64>(), truth,
        )),
        Precision::F32 => alloc::boxed::Box::new(FirmwareLoop::at(
            reference, dt, sampling, c.in_precision::<f32>(), truth,
        )),
    })
}

/// One sampled run: the plant (xbar, and the actuator's force when it has a state) at dt,
/// the firmware at its samples.
struct SampledRun<'a, F: FirmwareFloat, C: Controller<F>, D, S, const N: usize> {
    plant: PlantCoefficients<f64>,
    drive: &'a D,
    reference: f64,
    clock: Clock<'a>,
    run: RunState<'a, S, N>,
    fw: FirmwareLoop<F, C>,
}

/// Where the actuator's force sits in a sampled run's state (after xbar).
const FORCE: usize = 5;

impl<F: FirmwareFloat, C: Controller<F>, D: Drive, S: Sink, const N: usize>
    SampledRun<'_, F, C, D, S, N>
{
    /// The plant's derivative at t under the held command: what the stage delivered, too.
    #[inline(always)]
    fn rate(&self, y: &SVector<f64, N>, terms: &TimeTerms) -> (SVector<f64, N>, Stage) {
        held_rate(
            &self.plant,
            self.drive,
            self.reference,
            self.fw.held,
            self.run.aero.w,
            y,
            terms,
        )
    }

    /// The firmware's part of step k (time t [s]): the sample due, the commands arriving.
    #[inline(always)]
    fn firmware_at(&mut self, k: usize, t: f64, terms: &TimeTerms) {
        let (plant, drive, reference, w, y) = (
            &self.plant,
            self.drive,
            self.reference,
            self.run.aero.w,
            &self.run.y,
        );
        // A limit binding under the command held now stops the firmware's integration.
        let hold = |held: f64| {
            drive.anti_windup()
                && held_rate(plant, drive, reference, held, w, y, terms)
                    .1
                    .delivered
                    .limited
        };
        if let Some(s) = self.fw.at_step(k, t, || truth(plant, y.as_slice()), hold) {
            self.run.sink.take_firmware(&s);
        }
    }
}

/// The plant's derivative under the held command `held` [N] through `drive`: the rate of xbar
/// (and of the actuator's force when it has a state), and what the stage delivered.
#[inline(always)]
fn held_rate<D: Drive, const N: usize>(
    plant: &PlantCoefficients<f64>,
    drive: &D,
    reference: f64,
    held: f64,
    aero: crate::noise::AeroForces,
    y: &SVector<f64, N>,
    terms: &TimeTerms,
) -> (SVector<f64, N>, Stage) {
    let xbar = SVector::<f64, 5>::from([y[0], y[1], y[2], y[3], y[4]]);
    let demand = crate::fused::mul_add(terms.rho, held, terms.f);
    let state = if N > FORCE { y[FORCE] } else { 0.0 };
    let delivered = drive.deliver(demand, state);
    let dxbar = plant.augmented_derivative_on(
        &terms.catenary,
        &xbar,
        reference,
        &PlantInputs {
            actuator: delivered.force,
            aero,
        },
    );
    let mut d = SVector::<f64, N>::zeros();
    d.fixed_rows_mut::<5>(0).copy_from(&dxbar);
    if N > FORCE {
        d[FORCE] = delivered.rate;
    }
    (
        d,
        Stage {
            u: held,
            rho: terms.rho,
            f: terms.f,
            delivered,
        },
    )
}

/// One firmware sample handed to the sink.
pub(crate) struct FirmwareSampleRef {
    pub(crate) t: f64,
    pub(crate) readings: [f64; 5],
    pub(crate) hold: bool,
    pub(crate) chi: f64,
    pub(crate) command: f64,
}

impl FirmwareTrace {
    pub(crate) fn push(&mut self, s: &FirmwareSampleRef) {
        self.time.push(s.t);
        self.readings.extend_from_slice(&s.readings);
        self.hold.push(s.hold);
        self.chi.push(s.chi);
        self.command.push(s.command);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when the run had no sampled controller.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

impl<F: FirmwareFloat, C: Controller<F>, D: Drive, S: Sink, const N: usize>
    crate::sim::Stepped<f64, N> for SampledRun<'_, F, C, D, S, N>
{
    #[inline(always)]
    fn start_step(&mut self, k: usize, t: f64, dt: f64) -> [TimeTerms; 3] {
        self.run.aero.at_step(k);
        let terms = self.clock.step_terms(k, t, dt);
        self.firmware_at(k, t, &terms[0]);
        terms
    }

    #[inline(always)]
    fn derivative(
        &self,
        _t: f64,
        y: &SVector<f64, N>,
        terms: &TimeTerms,
    ) -> (SVector<f64, N>, Stage) {
        self.rate(y, terms)
    }

    fn state(&self) -> &SVector<f64, N> {
        &self.run.y
    }

    #[inline(always)]
    fn record(&mut self, k: usize, t: f64, stage: &Stage) {
        let fw = &self.fw;
        self.run
            .record((k, t), stage, &self.plant, |_| fw.controller_state());
    }

    #[inline(always)]
    fn accept(&mut self, k: usize, dt: f64, y: SVector<f64, N>) -> bool {
        let ok = self.run.accept(k, dt, y);
        if ok {
            self.fw.advance(truth(&self.plant, y.as_slice()));
        }
        ok
    }
}

/// Runs a validated scenario with a sampled controller.
pub(crate) fn drive_sampled<S: Sink>(
    sc: &Scenario,
    sampling: &Sampling,
    sink: &mut S,
    stop: &AtomicBool,
) -> Outcome {
    crate::with_controller!(&sc.controller, c => match sampling.precision {
        Precision::F64 => with_drive(sc, sampling, c.in_precision::<f64>(), sink, stop),
        Precision::F32 => with_drive(sc, sampling, c.in_precision::<f32>(), sink, stop),
    })
}

fn with_drive<F: FirmwareFloat, C: Controller<F>, S: Sink>(
    sc: &Scenario,
    sampling: &Sampling,
    ctrl: C,
    sink: &mut S,
    stop: &AtomicBool,
) -> Outcome {
    match &sc.actuator {
        None => run::<F, C, Ideal, S, 5>(sc, sampling, ctrl, &Ideal, sink, stop),
        Some(a) if a.is_dynamic() => run::<F, C, Actuator, S, 6>(sc, sampling, ctrl, a, sink, stop),
        Some(a) => run::<F, C, Actuator, S, 5>(sc, sampling, ctrl, a, sink, stop),
    }
}

fn run<F: FirmwareFloat, C: Controller<F>, D: Drive, S: Sink, const N: usize>(
    sc: &Scenario,
    sampling: &Sampling,
    ctrl: C,
    drive_: &D,
    sink: &mut S,
    stop: &AtomicBool,
) -> Outcome {
    let plant = Plant::new(&sc.params);
    let coefficients = *plant.coefficients();
    let mut r = SampledRun {
        plant: coefficients,
        drive: drive_,
        reference: sc.reference,
        clock: Clock::new(&[sc], alloc::vec![crate::control::Decay::NONE], sc.dt),
        fw: FirmwareLoop::new(sc, sampling, ctrl, truth(&coefficients, &sc.x0)),
        run: RunState::<S, N>::new(sc, sink),
    };
    // A dynamic actuator starts at the first command, if it acts at t = 0 (within its limits).
    r.clock.resync(0.0);
    let terms = r.clock.terms(0.0);
    r.firmware_at(0, 0.0, &terms);
    if let Some(a) = sc.actuator.filter(|a| N > FORCE && a.is_dynamic()) {
        r.run.y[FORCE] = a
            .saturate(crate::fused::mul_add(terms.rho, r.fw.held, terms.f))
            .0;
    }
    let drove = crate::sim::drive(&mut r, sc.n_steps(), sc.dt, stop);
    r.run.outcome(drove)
}

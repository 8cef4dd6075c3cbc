//! Sampled scenarios in lanes: each lane's plant integrates under the command its actuator
//! holds, in the pack's SIMD lanes, and the firmware steps at the pack's samples (a pack
//! shares its period and delay: [`super::PackKey`]).
//!
//! - In f64 the firmware step itself runs in the lanes ([`LaneFirmware`]: the same
//!   `Firmware::step`, over lanes of f64, its multiply-adds fused as the lane kernel's are),
//!   the sensors lane by lane.
//! - In f32 each lane runs the scalar sampled run's own [`FirmwareLoop`] ([`SampledLanes`]).
//!
//! A lane's samples, commands and sensors are its own, so its bits do not depend on its
//! pack-mates; they agree with the scalar sampled run to the lane kernel's rounding.
//!
//! The held commands reach the loop through [`HeldCommands`], the loop's controller: its
//! output is the held command and its own state (the firmware's controller's size) has zero
//! rates, so the controller slots of the state stay as the firmware last wrote them (its
//! state, for the record).

use alloc::collections::VecDeque;
use alloc::vec::Vec;
use core::cell::Cell;

use nalgebra::{SVector, SimdRealField, SimdValue};

use super::{LaneHook, Pack, Packable, RunArgs, pack_loop, same_kind};
use crate::control::firmware::{
    Firmware, FirmwareFloat, FirmwareMath, FirmwareState, InPrecision, Readings,
};
use crate::control::{CONTROLLER_STATES, Controller, Decay, Measurement, StateVector, gather};
use crate::plant::{Plant, PlantCoefficients};
use crate::sampled::{FirmwareLoop, Precision, SensorChain, truth};
use crate::sim::RunMetrics;
use crate::sim::{ClosedLoop, Ideal, Scenario};

/// The loop's controller in a sampled pack: the command each lane's actuator holds [N], and
/// room for the firmware's S states.
pub(crate) struct HeldCommands<T, const S: usize> {
    u: Cell<T>,
}

impl<T: SimdRealField + Copy, const S: usize> HeldCommands<T, S> {
    /// 0 N in every lane until the first command arrives.
    fn new() -> Self {
        HeldCommands {
            u: Cell::new(T::zero()),
        }
    }
}

impl<T: SimdRealField + Copy, const S: usize> Controller<T> for HeldCommands<T, S> {
    /// Room for the firmware's state: the hook writes it, the loop leaves it (zero rates), the
    /// record reads it.
    type State = SVector<T, S>;

    #[inline(always)]
    fn evaluate(&self, _m: &Measurement<T>, _z: &Self::State) -> (T, Self::State) {
        (self.u.get(), SVector::zeros())
    }
}

/// Each lane's firmware, and the commands it holds.
struct SampledLanes<'a, T, F: FirmwareFloat, C: Controller<F>, const S: usize> {
    held: &'a HeldCommands<T, S>,
    lanes: Vec<FirmwareLoop<F, C>>,
    plants: Vec<PlantCoefficients<f64>>,
    /// Some lane's sensors filter, so the filters move after each step.
    filtering: bool,
    /// The first step at which some lane samples or receives a command.
    next_event: usize,
}

/// What moves after each accepted step to the lane's new true signals: its sensors' filters.
trait FollowsTruth {
    /// `advance` of the sensors (or of the firmware loop that holds them).
    fn follow(&mut self, truth: [f64; 5]);
}

impl<F: FirmwareFloat, C: Controller<F>> FollowsTruth for FirmwareLoop<F, C> {
    #[inline(always)]
    fn follow(&mut self, truth: [f64; 5]) {
        self.advance(truth);
    }
}

impl FollowsTruth for SensorChain {
    #[inline(always)]
    fn follow(&mut self, truth: [f64; 5]) {
        self.advance(truth);
    }
}

/// Moves each live lane's sensors to the lane's new true signals.
#[inline(always)]
fn advance_alive<T: SimdValue<Element = f64>, X: FollowsTruth, const N: usize>(
    items: &mut [X],
    plants: &[PlantCoefficients<f64>],
    y: &SVector<T, N>,
    alive: u64,
) {
    for (l, item) in items.iter_mut().enumerate() {
        if (alive >> l) & 1 == 1 {
            item.follow(truth(&plants[l], &lane_xbar(y, l)));
        }
    }
}

/// Lane l's xbar out of the pack's state.
#[inline(always)]
fn lane_xbar<T: SimdValue<Element = f64>, const N: usize>(y: &SVector<T, N>, l: usize) -> [f64; 5] {
    core::array::from_fn(|i| y[i].extract(l))
}

impl<T, F, C, const S: usize, const N: usize> LaneHook<T, N> for SampledLanes<'_, T, F, C, S>
where
    T: SimdRealField<Element = f64> + Copy,
    F: FirmwareFloat,
    C: Controller<F>,
{
    #[inline(always)]
    fn start_step(&mut self, k: usize, t: f64, y: &mut SVector<T, N>, _: &PlantCoefficients<T>) {
        if k < self.next_event {
            return;
        }
        let mut held = self.held.u.get();
        for (l, fw) in self.lanes.iter_mut().enumerate() {
            let plant = &self.plants[l];
            let sample = fw.at_step(k, t, || truth(plant, &lane_xbar(y, l)), |_| false);
            if sample.is_some() {
                for (i, z) in fw.controller_state().into_iter().take(S).enumerate() {
                    y[5 + i].replace(l, z);
                }
            }
            held.replace(l, fw.held);
        }
        self.held.u.set(held);
        self.next_event = self
            .lanes
            .iter()
            .map(FirmwareLoop::next_event)
            .min()
            .unwrap_or(0);
    }

    #[inline(always)]
    fn accepted(&mut self, y: &SVector<T, N>, alive: u64, _: &PlantCoefficients<T>) {
        if self.filtering {
            advance_alive(&mut self.lanes, &self.plants, y, alive);
        }
    }
}

/// Runs a pack of sampled scenarios with the ideal actuator (every lane of `group` sampled, in
/// one precision: [`super::PackKey`]).
pub(super) fn run<T: FirmwareMath<Element = f64>>(
    group: &[&Scenario],
    args: RunArgs<'_>,
) -> Option<Vec<RunMetrics>> {
    match group[0].sampling.map(|s| s.precision) {
        Some(Precision::F32) => by_controller::<T, f32>(group, args),
        _ => crate::with_controller!(&group[0].controller, first, OWN => {
            let ctrls: Vec<_> = group.iter().map(|s| same_kind(first, &s.controller)).collect();
            firmware_in_lanes::<T, _, OWN, { 5 + OWN }>(group, &ctrls, args)
        }),
    }
}

/// The pack's firmware in its lanes: one `Firmware::step` for every lane at each sample.
struct LaneFirmware<'a, T: SimdRealField + Copy, C: Controller<T>, const S: usize> {
    held: &'a HeldCommands<T, S>,
    firmware: Firmware<T, C>,
    state: FirmwareState<T, C::State>,
    sensors: Vec<SensorChain>,
    plants: Vec<PlantCoefficients<f64>>,
    filtering: bool,
    period: usize,
    delay: usize,
    next_sample: usize,
    /// Commands on their way: (the step they act from, u [N] per lane).
    pending: VecDeque<(usize, T)>,
    next_event: usize,
}

impl<T, C, const S: usize, const N: usize> LaneHook<T, N> for LaneFirmware<'_, T, C, S>
where
    T: FirmwareMath<Element = f64>,
    C: Controller<T>,
{
    #[inline(always)]
    fn start_step(&mut self, k: usize, _t: f64, y: &mut SVector<T, N>, _: &PlantCoefficients<T>) {
        if k < self.next_event {
            return;
        }
        if k == self.next_sample {
            self.next_sample += self.period;
            let read: Vec<[f64; 5]> = (0..T::LANES)
                .map(|l| {
                    let truth = truth(&self.plants[l], &lane_xbar(y, l));
                    self.sensors[l].read::<f64>(truth).to_array()
                })
                .collect();
            let readings = Readings::from_array(core::array::from_fn(|i| gather(|l| read[l][i])));
            let u = self.firmware.step(&mut self.state, &readings, false);
            self.pending.push_back((k + self.delay, u));
            for i in 0..<C::State as StateVector<T>>::LEN {
                y[5 + i] = self.state.controller.get(i);
            }
        }
        while let Some(&(due, u)) = self.pending.front() {
            if due > k {
                break;
            }
            self.held.u.set(u);
            self.pending.pop_front();
        }
        self.next_event = self
            .pending
            .front()
            .map_or(self.next_sample, |&(due, _)| due.min(self.next_sample));
    }

    #[inline(always)]
    fn accepted(&mut self, y: &SVector<T, N>, alive: u64, _: &PlantCoefficients<T>) {
        if self.filtering {
            advance_alive(&mut self.sensors, &self.plants, y, alive);
        }
    }
}

/// A pack of f64 firmware: unused lanes repeat the first scenario (their results dropped); S
/// the controller's own states, N = 5 + S the loop's.
fn firmware_in_lanes<
    T: FirmwareMath<Element = f64>,
    C: Packable,
    const S: usize,
    const N: usize,
>(
    group: &[&Scenario],
    ctrls: &[&C],
    args: RunArgs<'_>,
) -> Option<Vec<RunMetrics>> {
    let lanes = T::LANES;
    let of = |l: usize| if l < group.len() { l } else { 0 };
    let scs: Vec<&Scenario> = (0..lanes).map(|l| group[of(l)]).collect();
    let full: Vec<&C> = (0..lanes).map(|l| ctrls[of(l)]).collect();
    let plants: Vec<Plant> = scs.iter().map(|s| Plant::new(&s.params)).collect();
    let coefficients: Vec<PlantCoefficients<f64>> =
        plants.iter().map(|p| *p.coefficients()).collect();
    let sampling = |l: usize| scs[l].sampling.expect("a sampled pack (PackKey)");
    let dt = scs[0].dt;
    let firmware = Firmware {
        controller: C::pack::<T>(&full),
        reference: gather(|l| scs[l].reference),
        period: gather(|l| sampling(l).period),
    };
    let sensors: Vec<SensorChain> = (0..lanes)
        .map(|l| SensorChain::new(&sampling(l), dt, truth(&coefficients[l], &scs[l].x0)))
        .collect();
    let held = HeldCommands::<T, S>::new();
    let hook = LaneFirmware {
        held: &held,
        state: firmware.start(),
        firmware,
        filtering: sensors.iter().any(SensorChain::filters),
        sensors,
        plants: coefficients,
        period: sampling(0).period_steps(dt),
        delay: sampling(0).delay_steps(dt),
        next_sample: 0,
        pending: VecDeque::with_capacity(4),
        next_event: 0,
    };
    held_pack::<T, _, S, N>(&scs, &plants, group.len(), args, &held, hook)
}

/// Runs the pack of lanes `scs` (plants `plants`) under the commands `held` that its hook
/// sets, and returns the first `live` lanes' metrics.
fn held_pack<T, H, const S: usize, const N: usize>(
    scs: &[&Scenario],
    plants: &[Plant],
    live: usize,
    (windows, trace_thin, stop): RunArgs<'_>,
    held: &HeldCommands<T, S>,
    hook: H,
) -> Option<Vec<RunMetrics>>
where
    T: SimdRealField<Element = f64> + Copy,
    H: LaneHook<T, N>,
{
    const { assert!(N == 5 + S) };
    let lp = ClosedLoop {
        plant: super::gather_plant(plants),
        ctrl: held,
        drive: &Ideal,
        reference: gather(|l| scs[l].reference),
    };
    let starts = alloc::vec![([0.0; CONTROLLER_STATES], Decay::NONE); T::LANES];
    let pack = Pack::new(scs, live, &starts, lp, windows, trace_thin, hook);
    let mut out = pack_loop::<T, _, _, N>(pack, stop)?;
    out.truncate(live);
    Some(out)
}

fn by_controller<T: SimdRealField<Element = f64> + Copy, F: FirmwareFloat>(
    group: &[&Scenario],
    args: RunArgs<'_>,
) -> Option<Vec<RunMetrics>> {
    crate::with_controller!(&group[0].controller, first, OWN => {
        let ctrls: Vec<_> = group.iter().map(|s| same_kind(first, &s.controller)).collect();
        in_lanes::<T, F, _, OWN, { 5 + OWN }>(group, |l| ctrls[l].in_precision::<F>(), args)
    })
}

/// The pack: unused lanes repeat the first scenario (their results are dropped); S the
/// controller's own states, N = 5 + S the loop's.
fn in_lanes<T, F, C, const S: usize, const N: usize>(
    group: &[&Scenario],
    controller: impl Fn(usize) -> C,
    args: RunArgs<'_>,
) -> Option<Vec<RunMetrics>>
where
    T: SimdRealField<Element = f64> + Copy,
    F: FirmwareFloat,
    C: Controller<F>,
{
    let lanes = T::LANES;
    let of = |l: usize| if l < group.len() { l } else { 0 };
    let scs: Vec<&Scenario> = (0..lanes).map(|l| group[of(l)]).collect();
    let plants: Vec<Plant> = scs.iter().map(|s| Plant::new(&s.params)).collect();
    let coefficients: Vec<PlantCoefficients<f64>> =
        plants.iter().map(|p| *p.coefficients()).collect();
    let firmware: Vec<FirmwareLoop<F, C>> = (0..lanes)
        .map(|l| {
            let sc = scs[l];
            let sampling = sc.sampling.as_ref().expect("a sampled pack (PackKey)");
            FirmwareLoop::new(
                sc,
                sampling,
                controller(of(l)),
                truth(&coefficients[l], &sc.x0),
            )
        })
        .collect();
    let held = HeldCommands::<T, S>::new();
    let hook = SampledLanes {
        held: &held,
        filtering: firmware.iter().any(FirmwareLoop::filters),
        next_event: 0,
        lanes: firmware,
        plants: coefficients,
    };
    held_pack::<T, _, S, N>(&scs, &plants, group.len(), args, &held, hook)
}

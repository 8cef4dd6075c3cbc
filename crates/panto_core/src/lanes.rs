//! Scenarios in SIMD lanes: a pack of up to [`LANES`] compatible scenarios (same controller
//! kind, drive, dt and step count) steps together, one scenario per lane of f64.
//!
//! - The pack runs the one joined right-hand side, [`ClosedLoop::derivative`], over
//!   `AutoF64x8` (simba's lane type: 8 f64 that the compiler keeps in one AVX-512 register, or
//!   two AVX2 ones). Parameters, faults, noise streams, controllers and divergence are per lane;
//!   a diverged lane is masked (it stops counting and steps on from rest).
//! - A lane's arithmetic never reads another lane, so its result does not depend on which
//!   scenarios share its pack, on the pack's width or on the worker count: bit for bit (a pack
//!   whose lanes have different numbers of bias sinusoids pads them with zero amplitudes, which
//!   adds +0 N: the same bits, short of the sign of a zero bias).
//! - The time-only terms (the catenary's sine, the bias sinusoids, the adaptive law's
//!   exp(-beta t)) come from recurrences (a rotation, a product) over the lanes, resynchronised
//!   with libm every [`RESYNC_STEPS`] steps; they stay within 1e-12 of libm. rho(t) and the
//!   piecewise bias are read per lane by cursors. So a lane agrees with the scalar loop
//!   ([`crate::sim`]) to rounding, not bit for bit (tests/lanes.rs: 1e-9 relative on every
//!   metric).
//! - The limited [`Actuator`] branches per lane, so its scenarios run as packs of one (f64),
//!   through the same kernel and recurrences.
//! - The kernel is compiled for AVX-512 and AVX2+FMA besides the baseline and picks one at run
//!   time (multiversion), so the wheel runs on any x86-64.

use alloc::vec::Vec;
use core::sync::atomic::{AtomicBool, Ordering};

use multiversion::multiversion;
use nalgebra::{SVector, SimdBool, SimdRealField, SimdValue};
use simba::simd::AutoF64x8;

use crate::actuator::{Actuator, Delivered};
use crate::control::adaptive::AdaptiveFtc;
use crate::control::{CONTROLLER_STATES, Controller, Decay, FixedGain, PI, Passive, gather};
use crate::fault::{FaultProfile, PiecewiseCursor};
use crate::metrics::Window;
use crate::noise::{AeroForces, NoiseSource};
use crate::plant::{Plant, PlantCoefficients, plant_part};
use crate::sim::{
    ClosedLoop, ControllerSpec, Drive, Ideal, JOINED_STATES, MetricsSink, RunMetrics,
    STOP_CHECK_STEPS, Sample, Scenario, Sink, Stage, TimeTerms,
};

/// Scenarios per pack: 8 f64 lanes fill one AVX-512 register or two AVX2 ones.
pub const LANES: usize = 8;

/// The lane type of a pack.
pub type Lanes = AutoF64x8;

/// The recurrences of the time-only terms restart from libm every this many steps: 2048
/// rotations keep the sines within about 5e-13 of libm's.
pub const RESYNC_STEPS: usize = 1024;

/// sin and cos of a phase that advances by a fixed increment (a rotation), lane by lane.
#[derive(Debug, Clone, Copy)]
struct Rotor<T> {
    sin: T,
    cos: T,
    step_sin: T,
    step_cos: T,
}

impl<T: SimdRealField<Element = f64> + Copy> Rotor<T> {
    /// Phases advancing by `increment(l)` [rad] in lane l.
    fn new(increment: impl Fn(usize) -> f64) -> Self {
        Rotor {
            sin: T::zero(),
            cos: T::one(),
            step_sin: gather(|l| libm::sin(increment(l))),
            step_cos: gather(|l| libm::cos(increment(l))),
        }
    }

    /// Restarts lane l at `phase` [rad].
    fn set(&mut self, l: usize, phase: f64) {
        self.sin.replace(l, libm::sin(phase));
        self.cos.replace(l, libm::cos(phase));
    }

    #[inline(always)]
    fn advance(&mut self) {
        let (s, c) = (self.sin, self.cos);
        self.sin = s * self.step_cos + c * self.step_sin;
        self.cos = c * self.step_cos - s * self.step_sin;
    }
}

/// A pack's time-only terms at RK4's stage times t, t + dt/2, t + dt, by recurrences.
struct PackClock<'a, T> {
    plants: Vec<Plant>,
    faults: Vec<&'a FaultProfile>,
    decays: Vec<Decay>,
    coefficients: PlantCoefficients<T>,
    span: Rotor<T>,
    /// Per sinusoid index (padded to the pack's most): amplitudes [N] and phases.
    bias: Vec<(T, Rotor<T>)>,
    bias_constant: T,
    rho: Vec<PiecewiseCursor<'a>>,
    bias_piecewise: Vec<Option<PiecewiseCursor<'a>>>,
    decay_value: T,
    decay_factor: T,
}

impl<'a, T: SimdRealField<Element = f64> + Copy> PackClock<'a, T> {
    /// For lanes `scs` (T::LANES of them) sharing the step `dt` [s]; the phases advance by
    /// half steps.
    fn new(scs: &[&'a Scenario], decays: Vec<Decay>, dt: f64) -> Self {
        let half = 0.5 * dt;
        let plants: Vec<Plant> = scs.iter().map(|s| Plant::new(&s.params)).collect();
        let faults: Vec<&FaultProfile> = scs.iter().map(|s| &s.fault).collect();
        let most = faults
            .iter()
            .map(|f| f.bias.sinusoids.len())
            .max()
            .unwrap_or(0);
        let sinusoid = |l: usize, i: usize| faults[l].bias.sinusoids.get(i).copied();
        let bias = (0..most)
            .map(|i| {
                let amplitude = gather(|l| sinusoid(l, i).map_or(0.0, |s| s.amplitude));
                let rotor = Rotor::new(|l| sinusoid(l, i).map_or(0.0, |s| s.omega * half));
                (amplitude, rotor)
            })
            .collect();
        let coefficients = gather_plant(&plants);
        PackClock {
            span: Rotor::new(|l| plants[l].span_phase(half)),
            bias,
            bias_constant: gather(|l| faults[l].bias.constant),
            rho: faults.iter().map(|f| f.rho.cursor()).collect(),
            bias_piecewise: faults
                .iter()
                .map(|f| f.bias.piecewise.as_ref().map(|p| p.cursor()))
                .collect(),
            decay_value: T::zero(),
            decay_factor: gather(|l| {
                Decay {
                    scale: 1.0,
                    rate: decays[l].rate,
                }
                .at(half)
            }),
            decays,
            coefficients,
            plants,
            faults,
        }
    }

    /// Restarts the recurrences from libm at time t [s].
    fn resync(&mut self, t: f64) {
        for l in 0..T::LANES {
            self.span.set(l, self.plants[l].span_phase(t));
            for (i, (_, r)) in self.bias.iter_mut().enumerate() {
                let phase = self.faults[l]
                    .bias
                    .sinusoids
                    .get(i)
                    .map_or(0.0, |s| s.phase_at(t));
                r.set(l, phase);
            }
            self.decay_value.replace(l, self.decays[l].at(t));
        }
    }

    /// Moves the recurrences on by half a step.
    #[inline(always)]
    fn advance_half(&mut self) {
        self.span.advance();
        for (_, r) in &mut self.bias {
            r.advance();
        }
        self.decay_value *= self.decay_factor;
    }

    /// The terms at time t [s], where the recurrences stand now. The bias adds in
    /// BiasProfile::sum's order: constant, sinusoids, piecewise part.
    #[inline(always)]
    fn terms(&mut self, t: f64) -> TimeTerms<T> {
        let mut f = self.bias_constant;
        for (amplitude, r) in &self.bias {
            f += *amplitude * r.sin;
        }
        let pieces = &mut self.bias_piecewise;
        f += gather::<T>(|l| pieces[l].as_mut().map_or(0.0, |c| c.at(t)));
        let rho = &mut self.rho;
        TimeTerms {
            catenary: self.coefficients.catenary_from_sine(self.span.sin),
            rho: gather(|l| rho[l].at(t)),
            f,
            decay: self.decay_value,
        }
    }
}

fn gather_plant<T: SimdValue<Element = f64>>(plants: &[Plant]) -> PlantCoefficients<T> {
    let c = |f: &dyn Fn(&PlantCoefficients) -> f64| gather::<T>(|l| f(plants[l].coefficients()));
    PlantCoefficients {
        m1: c(&|p| p.m1),
        m2: c(&|p| p.m2),
        k1: c(&|p| p.k1),
        b1: c(&|p| p.b1),
        b2: c(&|p| p.b2),
        kc0: c(&|p| p.kc0),
        kc1: c(&|p| p.kc1),
        bc0: c(&|p| p.bc0),
        bc1: c(&|p| p.bc1),
        deltas: core::array::from_fn(|i| c(&|p| p.deltas[i])),
    }
}

/// A controller that can be packed: its lanes version, one controller per lane.
pub(crate) trait Packable: Controller {
    type Lanes<T: SimdRealField<Element = f64> + Copy>: Controller<T>;
    fn pack<T: SimdRealField<Element = f64> + Copy>(lanes: &[&Self]) -> Self::Lanes<T>;
}

impl Packable for Passive {
    type Lanes<T: SimdRealField<Element = f64> + Copy> = Passive<T>;
    fn pack<T: SimdRealField<Element = f64> + Copy>(lanes: &[&Self]) -> Passive<T> {
        Passive {
            uplift: gather(|l| lanes[l].uplift),
        }
    }
}

impl Packable for FixedGain {
    type Lanes<T: SimdRealField<Element = f64> + Copy> = FixedGain<T>;
    fn pack<T: SimdRealField<Element = f64> + Copy>(lanes: &[&Self]) -> FixedGain<T> {
        FixedGain {
            k: SVector::from_fn(|i, _| gather(|l| lanes[l].k[i])),
            u0: gather(|l| lanes[l].u0),
        }
    }
}

impl Packable for PI {
    type Lanes<T: SimdRealField<Element = f64> + Copy> = PI<T>;
    fn pack<T: SimdRealField<Element = f64> + Copy>(lanes: &[&Self]) -> PI<T> {
        PI {
            kp: gather(|l| lanes[l].kp),
            ki: gather(|l| lanes[l].ki),
            u0: gather(|l| lanes[l].u0),
        }
    }
}

impl Packable for AdaptiveFtc<f64> {
    type Lanes<T: SimdRealField<Element = f64> + Copy> = AdaptiveFtc<T>;
    fn pack<T: SimdRealField<Element = f64> + Copy>(lanes: &[&Self]) -> AdaptiveFtc<T> {
        AdaptiveFtc::from_lanes(lanes)
    }
}

/// What decides whether two scenarios can share a pack.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct PackKey {
    controller: u8,
    /// A limited actuator's scenarios run alone (its force limits branch per lane); the index
    /// keeps each in a pack of its own.
    actuator: Option<usize>,
    dt_bits: u64,
    steps: usize,
}

impl PackKey {
    /// The key of scenario `index`.
    pub(crate) fn of(index: usize, sc: &Scenario) -> Self {
        PackKey {
            controller: match sc.controller {
                ControllerSpec::Passive(_) => 0,
                ControllerSpec::FixedGain(_) => 1,
                ControllerSpec::PI(_) => 2,
                ControllerSpec::AdaptiveFtc(_) => 3,
            },
            actuator: sc.actuator.map(|_| index),
            dt_bits: sc.dt.to_bits(),
            steps: sc.n_steps(),
        }
    }
}

/// Packs of scenario indices, in input order: each scenario joins the first open pack of its
/// [`PackKey`], which closes at [`LANES`]; the open ones close at the end.
pub(crate) fn packs<'a>(
    scenarios: impl IntoIterator<Item = (usize, &'a Scenario)>,
) -> Vec<Vec<usize>> {
    let mut open: Vec<(PackKey, Vec<usize>)> = Vec::new();
    let mut done = Vec::new();
    for (i, sc) in scenarios {
        let key = PackKey::of(i, sc);
        match open.iter_mut().position(|(k, _)| *k == key) {
            Some(p) => {
                open[p].1.push(i);
                if open[p].1.len() == LANES {
                    done.push(open.swap_remove(p).1);
                }
            }
            None => open.push((key, alloc::vec![i])),
        }
    }
    done.extend(open.into_iter().map(|(_, v)| v));
    done
}

/// Runs a pack of 1..=[`LANES`] validated, compatible scenarios (as [`packs`] makes them) and
/// returns each one's metrics, in order, or None once `stop` is set.
pub(crate) fn run_pack(
    pack: &[&Scenario],
    windows: &[Window],
    trace_every: Option<usize>,
    stop: &AtomicBool,
) -> Option<Vec<RunMetrics>> {
    debug_assert!(!pack.is_empty() && pack.len() <= LANES);
    fn pick<'s, C>(
        pack: &[&'s Scenario],
        f: impl Fn(&'s ControllerSpec) -> Option<&'s C>,
    ) -> Vec<&'s C> {
        pack.iter()
            .map(|s| f(&s.controller).expect("a pack has one controller kind"))
            .collect()
    }
    let args = (windows, trace_every, stop);
    match &pack[0].controller {
        ControllerSpec::Passive(_) => with_drive(
            pack,
            &pick(pack, |c| match c {
                ControllerSpec::Passive(c) => Some(c),
                _ => None,
            }),
            args,
        ),
        ControllerSpec::FixedGain(_) => with_drive(
            pack,
            &pick(pack, |c| match c {
                ControllerSpec::FixedGain(c) => Some(c),
                _ => None,
            }),
            args,
        ),
        ControllerSpec::PI(_) => with_drive(
            pack,
            &pick(pack, |c| match c {
                ControllerSpec::PI(c) => Some(c),
                _ => None,
            }),
            args,
        ),
        ControllerSpec::AdaptiveFtc(_) => with_drive(
            pack,
            &pick(pack, |c| match c {
                ControllerSpec::AdaptiveFtc(c) => Some(c),
                _ => None,
            }),
            args,
        ),
    }
}

type RunArgs<'a> = (&'a [Window], Option<usize>, &'a AtomicBool);

fn with_drive<C: Packable>(
    pack: &[&Scenario],
    ctrls: &[&C],
    (windows, trace_every, stop): RunArgs<'_>,
) -> Option<Vec<RunMetrics>> {
    if let Some(a) = &pack[0].actuator {
        debug_assert_eq!(pack.len(), 1);
        let ctrl = C::pack::<f64>(ctrls);
        let lp = ClosedLoop {
            plant: *Plant::new(&pack[0].params).coefficients(),
            ctrl: &ctrl,
            drive: a,
            reference: pack[0].reference,
        };
        return pack_loop::<f64, C, Actuator, { JOINED_STATES + 1 }>(
            pack,
            ctrls,
            &lp,
            windows,
            trace_every,
            stop,
        );
    }
    // Unused lanes repeat the first scenario; their results are dropped.
    let scs: Vec<&Scenario> = (0..LANES)
        .map(|l| *pack.get(l).unwrap_or(&pack[0]))
        .collect();
    let full: Vec<&C> = (0..LANES)
        .map(|l| *ctrls.get(l).unwrap_or(&ctrls[0]))
        .collect();
    let packed = C::pack::<Lanes>(&full);
    let plants: Vec<Plant> = scs.iter().map(|s| Plant::new(&s.params)).collect();
    let lp = ClosedLoop {
        plant: gather_plant(&plants),
        ctrl: &packed,
        drive: &Ideal,
        reference: gather(|l| scs[l].reference),
    };
    let mut out = pack_loop::<Lanes, C, Ideal, { JOINED_STATES }>(
        &scs,
        &full,
        &lp,
        windows,
        trace_every,
        stop,
    )?;
    out.truncate(pack.len());
    Some(out)
}

/// The pack's loop: RK4 (rk4_step_from_k1's order of operations) over the lanes.
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn pack_loop<T, C, D, const N: usize>(
    scs: &[&Scenario],
    ctrls: &[&C],
    lp: &ClosedLoop<'_, C::Lanes<T>, D, T>,
    windows: &[Window],
    trace_every: Option<usize>,
    stop: &AtomicBool,
) -> Option<Vec<RunMetrics>>
where
    T: SimdRealField<Element = f64> + Copy,
    C: Packable,
    D: Drive<T> + Drive,
{
    type Joined<T, const N: usize> = SVector<T, N>;
    let lanes = T::LANES;
    debug_assert_eq!(scs.len(), lanes);
    let has_force = N > JOINED_STATES;
    let mut clock = PackClock::<T>::new(scs, ctrls.iter().map(|c| c.decay()).collect(), scs[0].dt);
    let mut noise: Vec<NoiseSource> = scs.iter().map(|s| NoiseSource::new(&s.noise)).collect();
    let mut sinks: Vec<MetricsSink> = scs
        .iter()
        .map(|s| MetricsSink::new(s, windows, trace_every))
        .collect();
    let per_sample: Vec<usize> = scs.iter().map(|s| s.steps_per_noise_sample()).collect();
    let every: Vec<usize> = scs.iter().map(|s| s.record_every).collect();
    // The next step at which each lane draws its noise and records (no division per step).
    let mut next_draw: Vec<usize> = alloc::vec![0; lanes];
    let mut next_record: Vec<usize> = alloc::vec![0; lanes];
    let bounds: T = gather(|l| scs[l].divergence_bound);
    let n = scs[0].n_steps();
    let dt = scs[0].dt;
    let (half, sixth) = (0.5 * dt, dt / 6.0);
    let (t_half, t_dt, two, t_sixth) =
        (T::splat(half), T::splat(dt), T::splat(2.0), T::splat(sixth));

    let initial: Vec<SVector<f64, CONTROLLER_STATES>> =
        ctrls.iter().map(|c| c.initial_state()).collect();
    let mut y = Joined::<T, N>::from_fn(|i, _| {
        gather(|l| match i {
            0..5 => scs[l].x0[i],
            _ if i < JOINED_STATES => initial[l][i - 5],
            _ => 0.0,
        })
    });
    // A dynamic actuator starts at what it is asked for at t = 0 (within its limits), as in
    // the scalar loop (packs with an actuator have one lane).
    if let Some(a) = scs[0].actuator.filter(|a| has_force && a.is_dynamic()) {
        clock.resync(0.0);
        let terms = clock.terms(0.0);
        let calm = AeroForces {
            frame: T::zero(),
            head: T::zero(),
        };
        let stage = lp.derivative(0.0, &y, &terms, calm).1;
        let demand = stage.rho * stage.u + stage.f;
        y[JOINED_STATES] = T::splat(a.saturate(demand.extract(0)).0);
    }

    let mut alive: Vec<bool> = alloc::vec![true; lanes];
    let mut alive_mask: u64 = if lanes == 64 {
        u64::MAX
    } else {
        (1 << lanes) - 1
    };
    let mut diverged_at: Vec<Option<f64>> = alloc::vec![None; lanes];
    let mut w = AeroForces::<T> {
        frame: T::zero(),
        head: T::zero(),
    };
    for k in 0..=n {
        if k % STOP_CHECK_STEPS == 0 && stop.load(Ordering::Relaxed) {
            return None;
        }
        let t = k as f64 * dt;
        let (t_mid, t_end) = (t + half, t + dt);
        if k % RESYNC_STEPS == 0 {
            clock.resync(t);
        }
        for l in 0..lanes {
            if k == next_draw[l] {
                next_draw[l] += per_sample[l];
                let pair = noise[l].next_pair();
                w.frame.replace(l, pair.frame);
                w.head.replace(l, pair.head);
            }
        }
        let terms0 = clock.terms(t);
        clock.advance_half();
        let terms1 = clock.terms(t_mid);
        clock.advance_half();
        let terms2 = clock.terms(t_end);

        let (k1, stage) = lp.derivative(t, &y, &terms0, w);
        for l in 0..lanes {
            if k == next_record[l] {
                next_record[l] += every[l];
                if alive[l] {
                    record(&mut sinks[l], l, t, &y, &stage, &w, &lp.plant);
                }
            }
        }
        if k == n {
            break;
        }
        let k2 = lp.derivative(t_mid, &axpy(&y, &k1, t_half), &terms1, w).0;
        let k3 = lp.derivative(t_mid, &axpy(&y, &k2, t_half), &terms1, w).0;
        let k4 = lp.derivative(t_end, &axpy(&y, &k3, t_dt), &terms2, w).0;
        for i in 0..N {
            y[i] += (k1[i] + (k2[i] + k3[i]) * two + k4[i]) * t_sixth;
        }
        // Sane lanes: every value finite (v * 0 is NaN otherwise) and |x1|, |x2| in bounds,
        // tested for all lanes at once; only a lane that just failed is looked at.
        let mut probe = T::zero();
        for v in y.iter() {
            probe += *v * T::zero();
        }
        let sane = probe.simd_eq(T::zero())
            & y[3].simd_abs().simd_le(bounds)
            & y[4].simd_abs().simd_le(bounds);
        let sane_mask = sane.bitmask();
        if sane_mask & alive_mask != alive_mask {
            for l in 0..lanes {
                if alive[l] && (sane_mask >> l) & 1 == 0 {
                    // Masked: the lane stops counting and steps on from rest, harmlessly.
                    alive[l] = false;
                    alive_mask &= !(1 << l);
                    diverged_at[l] = Some((k + 1) as f64 * dt);
                    for v in y.iter_mut() {
                        v.replace(l, 0.0);
                    }
                }
            }
        }
        if !alive.iter().any(|&a| a) {
            break;
        }
    }
    Some(
        sinks
            .into_iter()
            .zip(diverged_at)
            .map(|(s, d)| s.finish(d))
            .collect(),
    )
}

/// y + k h, element by element (rk4_step_from_k1's y + k * h).
#[inline(always)]
fn axpy<T: SimdRealField + Copy, const N: usize>(
    y: &SVector<T, N>,
    k: &SVector<T, N>,
    h: T,
) -> SVector<T, N> {
    let mut r = *y;
    for i in 0..N {
        r[i] = y[i] + k[i] * h;
    }
    r
}

/// Hands lane l's sample at time t [s] to its sink.
fn record<T: SimdRealField<Element = f64> + Copy, const N: usize>(
    sink: &mut MetricsSink,
    l: usize,
    t: f64,
    y: &SVector<T, N>,
    stage: &Stage<T>,
    w: &AeroForces<T>,
    plant: &PlantCoefficients<T>,
) {
    let lane: SVector<f64, N> = y.map(|v| v.extract(l));
    let raw = plant
        .contact_force_raw(&plant_part(&y.fixed_rows::<5>(0).into_owned()))
        .extract(l);
    let d = &stage.delivered;
    sink.take(&Sample {
        t,
        y: lane.as_slice(),
        raw,
        stage: &Stage {
            u: stage.u.extract(l),
            rho: stage.rho.extract(l),
            f: stage.f.extract(l),
            delivered: Delivered {
                force: d.force.extract(l),
                rate: d.rate.extract(l),
                limited: (d.limited.bitmask() >> l) & 1 == 1,
            },
        },
        aero: AeroForces {
            frame: w.frame.extract(l),
            head: w.head.extract(l),
        },
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recurrences_stay_within_1e12_of_libm_between_resyncs() {
        // The paper's fastest phases: the span at 380 km/h, a 50 rad/s bias, e_t at beta 2.
        let dt = 5e-5;
        let half = 0.5 * dt;
        for omega in [2.0 * core::f64::consts::PI * 105.6 / 65.0, 50.0, 3.0] {
            let mut r = Rotor::<f64>::new(|_| omega * half);
            let t0 = 1234.0 * dt * RESYNC_STEPS as f64;
            r.set(0, omega * t0);
            let mut worst: f64 = 0.0;
            for j in 1..=2 * RESYNC_STEPS {
                r.advance();
                let t = t0 + j as f64 * half;
                worst = worst.max((r.sin - libm::sin(omega * t)).abs());
            }
            assert!(worst < 1e-12, "omega {omega}: {worst:e}");
        }
        let decay = Decay {
            scale: 2.0,
            rate: 2.0,
        };
        let factor = Decay {
            scale: 1.0,
            rate: decay.rate,
        }
        .at(half);
        let mut v = decay.at(0.0);
        for j in 1..=2 * RESYNC_STEPS {
            v *= factor;
            let exact = decay.at(j as f64 * half);
            assert!((v - exact).abs() <= 1e-12 * exact, "step {j}");
        }
    }
}

//! Scenarios in lanes: a pack of up to [`LANES`] compatible scenarios (same controller kind,
//! drive, dt and step count) steps together, stage by stage, so that the CPU overlaps their
//! independent dependency chains (and the compiler may put them in SIMD registers) where one
//! scenario alone is latency-bound.
//!
//! - Every lane runs the one joined right-hand side, [`ClosedLoop::derivative`], with its own
//!   parameters, faults, noise stream, controller and divergence. A lane's arithmetic never
//!   reads another lane, so its result does not depend on which scenarios share its pack, on
//!   the pack's width or on the worker count: bit for bit.
//! - The time-only terms (the catenary's sine, the bias sinusoids, the adaptive law's
//!   exp(-beta t)) come from recurrences (a rotation, a product) resynchronised with libm every
//!   [`RESYNC_STEPS`] steps, not from libm per lane and stage; they stay within 1e-12 of libm.
//!   rho(t) and the piecewise bias are read by cursors. So a lane agrees with the scalar loop
//!   ([`crate::sim`]) to rounding, not bit for bit (tests/lanes.rs: 1e-9 relative on every
//!   metric of the paper run).
//! - The kernel is compiled for AVX-512 and AVX2+FMA besides the baseline and picks one at run
//!   time (multiversion), so the wheel runs on any x86-64.

use alloc::vec::Vec;
use core::sync::atomic::{AtomicBool, Ordering};

use multiversion::multiversion;
use nalgebra::SVector;

use crate::actuator::Actuator;
use crate::control::{CONTROLLER_STATES, Controller, Decay};
use crate::fault::{FaultProfile, PiecewiseCursor};
use crate::metrics::Window;
use crate::noise::{AeroForces, NoiseSource};
use crate::plant::{Plant, plant_part};
use crate::sim::{
    ClosedLoop, ControllerSpec, Drive, Ideal, JOINED_STATES, MetricsSink, RunMetrics,
    STOP_CHECK_STEPS, Sample, Scenario, Sink, Stage, TimeTerms,
};

/// Scenarios per pack: 8 f64 lanes fill one AVX-512 register or two AVX2 ones.
pub const LANES: usize = 8;

/// The recurrences of the time-only terms restart from libm every this many steps: 2048
/// rotations keep the sines within about 5e-13 of libm's.
pub const RESYNC_STEPS: usize = 1024;

/// sin and cos of a phase that advances by a fixed increment (a rotation).
#[derive(Debug, Clone, Copy)]
struct Rotor {
    sin: f64,
    cos: f64,
    step_sin: f64,
    step_cos: f64,
}

impl Rotor {
    fn new(increment: f64) -> Self {
        Rotor {
            sin: 0.0,
            cos: 1.0,
            step_sin: libm::sin(increment),
            step_cos: libm::cos(increment),
        }
    }

    fn set(&mut self, phase: f64) {
        self.sin = libm::sin(phase);
        self.cos = libm::cos(phase);
    }

    #[inline(always)]
    fn advance(&mut self) {
        let (s, c) = (self.sin, self.cos);
        self.sin = s * self.step_cos + c * self.step_sin;
        self.cos = c * self.step_cos - s * self.step_sin;
    }
}

/// One lane's time-only terms at RK4's stage times t, t + dt/2, t + dt, by recurrences.
struct LaneClock<'a> {
    fault: &'a FaultProfile,
    span: Rotor,
    bias: Vec<Rotor>,
    rho: PiecewiseCursor<'a>,
    bias_piecewise: Option<PiecewiseCursor<'a>>,
    decay: Decay,
    decay_value: f64,
    decay_factor: f64,
}

impl<'a> LaneClock<'a> {
    /// For a run of step `dt` [s]: the phases advance by half steps.
    fn new(plant: &Plant, fault: &'a FaultProfile, decay: Decay, dt: f64) -> Self {
        let half = 0.5 * dt;
        LaneClock {
            fault,
            span: Rotor::new(plant.span_phase(half)),
            bias: fault
                .bias
                .sinusoids
                .iter()
                .map(|s| Rotor::new(s.omega * half))
                .collect(),
            rho: fault.rho.cursor(),
            bias_piecewise: fault.bias.piecewise.as_ref().map(|p| p.cursor()),
            decay,
            decay_value: 0.0,
            decay_factor: Decay {
                scale: 1.0,
                rate: decay.rate,
            }
            .at(half),
        }
    }

    /// Restarts the recurrences from libm at time t [s].
    fn resync(&mut self, plant: &Plant, t: f64) {
        self.span.set(plant.span_phase(t));
        for (r, s) in self.bias.iter_mut().zip(&self.fault.bias.sinusoids) {
            r.set(s.phase_at(t));
        }
        self.decay_value = self.decay.at(t);
    }

    /// Moves the recurrences on by half a step.
    #[inline(always)]
    fn advance_half(&mut self) {
        self.span.advance();
        for r in &mut self.bias {
            r.advance();
        }
        self.decay_value *= self.decay_factor;
    }

    /// The terms at time t [s], where the recurrences stand now.
    #[inline(always)]
    fn terms(&mut self, plant: &Plant, t: f64) -> TimeTerms {
        let piecewise = self.bias_piecewise.as_mut().map_or(0.0, |c| c.at(t));
        TimeTerms {
            catenary: plant.catenary_from_sine(self.span.sin),
            rho: self.rho.at(t),
            f: self
                .fault
                .bias
                .sum(self.bias.iter().map(|r| r.sin), piecewise),
            decay: self.decay_value,
        }
    }
}

/// What decides whether two scenarios can share a pack.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct PackKey {
    controller: u8,
    actuator: bool,
    dt_bits: u64,
    steps: usize,
}

impl PackKey {
    pub(crate) fn of(sc: &Scenario) -> Self {
        PackKey {
            controller: match sc.controller {
                ControllerSpec::Passive(_) => 0,
                ControllerSpec::FixedGain(_) => 1,
                ControllerSpec::PI(_) => 2,
                ControllerSpec::AdaptiveFtc(_) => 3,
            },
            actuator: sc.actuator.is_some(),
            dt_bits: sc.dt.to_bits(),
            steps: sc.n_steps(),
        }
    }
}

/// Runs a pack of 1..=[`LANES`] validated, compatible scenarios (same [`PackKey`]) and
/// returns each one's metrics, in order, or None once `stop` is set.
pub(crate) fn run_pack(
    pack: &[&Scenario],
    windows: &[Window],
    trace_every: Option<usize>,
    stop: &AtomicBool,
) -> Option<Vec<RunMetrics>> {
    debug_assert!(!pack.is_empty() && pack.len() <= LANES);
    debug_assert!(pack.iter().all(|s| PackKey::of(s) == PackKey::of(pack[0])));
    match &pack[0].controller {
        ControllerSpec::Passive(_) => with_drive(pack, windows, trace_every, stop, |s| match s {
            ControllerSpec::Passive(c) => c,
            _ => unreachable!("a pack has one controller kind"),
        }),
        ControllerSpec::FixedGain(_) => with_drive(pack, windows, trace_every, stop, |s| match s {
            ControllerSpec::FixedGain(c) => c,
            _ => unreachable!("a pack has one controller kind"),
        }),
        ControllerSpec::PI(_) => with_drive(pack, windows, trace_every, stop, |s| match s {
            ControllerSpec::PI(c) => c,
            _ => unreachable!("a pack has one controller kind"),
        }),
        ControllerSpec::AdaptiveFtc(_) => {
            with_drive(pack, windows, trace_every, stop, |s| match s {
                ControllerSpec::AdaptiveFtc(c) => c,
                _ => unreachable!("a pack has one controller kind"),
            })
        }
    }
}

fn with_drive<C: Controller>(
    pack: &[&Scenario],
    windows: &[Window],
    trace_every: Option<usize>,
    stop: &AtomicBool,
    controller: impl Fn(&ControllerSpec) -> &C,
) -> Option<Vec<RunMetrics>> {
    // Unused lanes repeat the first scenario; their results are dropped.
    let lane = |l: usize| pack.get(l).copied().unwrap_or(pack[0]);
    let ctrls: [&C; LANES] = core::array::from_fn(|l| controller(&lane(l).controller));
    let scs: [&Scenario; LANES] = core::array::from_fn(lane);
    let mut out = if pack[0].actuator.is_none() {
        let drives = [&Ideal; LANES];
        pack_loop::<C, Ideal, { JOINED_STATES }>(&scs, &ctrls, &drives, windows, trace_every, stop)?
    } else {
        let drives: [&Actuator; LANES] =
            core::array::from_fn(|l| scs[l].actuator.as_ref().expect("a pack has one drive kind"));
        pack_loop::<C, Actuator, { JOINED_STATES + 1 }>(
            &scs,
            &ctrls,
            &drives,
            windows,
            trace_every,
            stop,
        )?
    };
    out.truncate(pack.len());
    Some(out)
}

/// The pack's loop: RK4 stage by stage over the lanes.
#[multiversion(targets("x86_64+avx512f+avx512dq+avx2+fma", "x86_64+avx2+fma"))]
fn pack_loop<C: Controller, D: Drive, const N: usize>(
    scs: &[&Scenario; LANES],
    ctrls: &[&C; LANES],
    drives: &[&D; LANES],
    windows: &[Window],
    trace_every: Option<usize>,
    stop: &AtomicBool,
) -> Option<Vec<RunMetrics>> {
    type Joined<const N: usize> = SVector<f64, N>;
    let has_force = N > JOINED_STATES;
    let loops: [ClosedLoop<'_, C, D>; LANES] = core::array::from_fn(|l| ClosedLoop {
        plant: Plant::new(&scs[l].params),
        ctrl: ctrls[l],
        drive: drives[l],
        reference: scs[l].reference,
    });
    let mut clocks: Vec<LaneClock<'_>> = (0..LANES)
        .map(|l| LaneClock::new(&loops[l].plant, &scs[l].fault, ctrls[l].decay(), scs[l].dt))
        .collect();
    let mut noise: Vec<NoiseSource> = scs.iter().map(|s| NoiseSource::new(&s.noise)).collect();
    let mut sinks: Vec<MetricsSink> = scs
        .iter()
        .map(|s| MetricsSink::new(s, windows, trace_every))
        .collect();
    let per_sample: [usize; LANES] = core::array::from_fn(|l| scs[l].steps_per_noise_sample());
    let every: [usize; LANES] = core::array::from_fn(|l| scs[l].record_every);
    let bound: [f64; LANES] = core::array::from_fn(|l| scs[l].divergence_bound);
    let n = scs[0].n_steps();
    let dt = scs[0].dt;
    let half = 0.5 * dt;
    let sixth = dt / 6.0;

    let mut y: [Joined<N>; LANES] = core::array::from_fn(|l| {
        let mut y = Joined::<N>::zeros();
        for i in 0..5 {
            y[i] = scs[l].x0[i];
        }
        y.fixed_rows_mut::<CONTROLLER_STATES>(5)
            .copy_from(&ctrls[l].initial_state());
        y
    });
    // A dynamic actuator starts at what it is asked for at t = 0 (within its limits), as in
    // the scalar loop.
    for l in 0..LANES {
        if let Some(a) = scs[l].actuator.filter(|a| has_force && a.is_dynamic()) {
            clocks[l].resync(&loops[l].plant, 0.0);
            let terms = clocks[l].terms(&loops[l].plant, 0.0);
            let stage = loops[l]
                .derivative(0.0, &y[l], &terms, AeroForces::default())
                .1;
            y[l][JOINED_STATES] = a.saturate(stage.demand()).0;
        }
    }

    let mut alive = [true; LANES];
    let mut diverged_at: [Option<f64>; LANES] = [None; LANES];
    let mut w = [AeroForces::default(); LANES];
    let mut terms = [[TimeTerms::ZERO; 3]; LANES];
    let mut stages = [Stage::ZERO; LANES];
    let (mut k1, mut k2, mut k3, mut k4) = (
        [Joined::<N>::zeros(); LANES],
        [Joined::<N>::zeros(); LANES],
        [Joined::<N>::zeros(); LANES],
        [Joined::<N>::zeros(); LANES],
    );
    for k in 0..=n {
        if k % STOP_CHECK_STEPS == 0 && stop.load(Ordering::Relaxed) {
            return None;
        }
        let t = k as f64 * dt;
        let (t_mid, t_end) = (t + half, t + dt);
        for l in 0..LANES {
            let (clock, plant) = (&mut clocks[l], &loops[l].plant);
            if k % RESYNC_STEPS == 0 {
                clock.resync(plant, t);
            }
            if k % per_sample[l] == 0 {
                w[l] = noise[l].next_pair();
            }
            terms[l][0] = clock.terms(plant, t);
            clock.advance_half();
            terms[l][1] = clock.terms(plant, t_mid);
            clock.advance_half();
            terms[l][2] = clock.terms(plant, t_end);
        }
        for l in 0..LANES {
            (k1[l], stages[l]) = loops[l].derivative(t, &y[l], &terms[l][0], w[l]);
        }
        for l in 0..LANES {
            if alive[l] && k % every[l] == 0 {
                let x = plant_part(&y[l].fixed_rows::<5>(0).into_owned());
                sinks[l].take(&Sample {
                    t,
                    y: y[l].as_slice(),
                    raw: loops[l].plant.contact_force_raw(&x),
                    stage: &stages[l],
                    aero: w[l],
                });
            }
        }
        if k == n {
            break;
        }
        // The stages of rk4_step_from_k1, lane by lane, in its order of operations.
        for l in 0..LANES {
            k2[l] = loops[l]
                .derivative(t_mid, &(y[l] + k1[l] * half), &terms[l][1], w[l])
                .0;
        }
        for l in 0..LANES {
            k3[l] = loops[l]
                .derivative(t_mid, &(y[l] + k2[l] * half), &terms[l][1], w[l])
                .0;
        }
        for l in 0..LANES {
            k4[l] = loops[l]
                .derivative(t_end, &(y[l] + k3[l] * dt), &terms[l][2], w[l])
                .0;
        }
        for l in 0..LANES {
            y[l] += (k1[l] + (k2[l] + k3[l]) * 2.0 + k4[l]) * sixth;
        }
        for l in 0..LANES {
            if !alive[l] {
                continue;
            }
            let v = &y[l];
            let sane =
                v.iter().all(|x| x.is_finite()) && v[3].abs() <= bound[l] && v[4].abs() <= bound[l];
            if !sane {
                // Masked: the lane stops counting and steps on from rest, harmlessly.
                alive[l] = false;
                diverged_at[l] = Some((k + 1) as f64 * dt);
                y[l] = Joined::<N>::zeros();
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

/// Packs of scenario indices, in input order: each scenario joins the first open pack of its
/// [`PackKey`], which closes at [`LANES`]; the open ones close at the end.
pub(crate) fn packs<'a>(
    scenarios: impl IntoIterator<Item = (usize, &'a Scenario)>,
) -> Vec<Vec<usize>> {
    let mut open: Vec<(PackKey, Vec<usize>)> = Vec::new();
    let mut done = Vec::new();
    for (i, sc) in scenarios {
        let key = PackKey::of(sc);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recurrences_stay_within_1e12_of_libm_between_resyncs() {
        // The paper's fastest phases: the span at 380 km/h, a 50 rad/s bias, e_t at beta 2.
        let dt = 5e-5;
        let half = 0.5 * dt;
        for omega in [2.0 * core::f64::consts::PI * 105.6 / 65.0, 50.0, 3.0] {
            let mut r = Rotor::new(omega * half);
            let t0 = 1234.0 * dt * RESYNC_STEPS as f64;
            r.set(omega * t0);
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

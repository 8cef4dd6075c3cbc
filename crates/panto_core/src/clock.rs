//! The time-only terms of the joined right-hand side (the catenary's stiffness and damping,
//! the fault's rho and bias, the controller's decay) at RK4's stage times, for one run or a
//! pack of lanes alike: the sines of the span and of the bias sinusoids by rotations over half
//! steps, exp(-beta t) by a product, restarted from libm every [`RESYNC_STEPS`] steps (they
//! stay within 1e-12 of libm, tested below); rho(t) and the piecewise bias by cursors, which
//! give `Piecewise::at`'s bits. One clock for every loop, so a run gives the same time terms
//! whether it runs alone (`crate::sim`) or in a lane (`crate::lanes`).

use alloc::vec::Vec;

use nalgebra::{SimdBool, SimdRealField, SimdValue};

use crate::control::{Decay, gather};
use crate::fault::{FaultProfile, PiecewiseCursor};
use crate::plant::{Catenary, Plant, PlantCoefficients};
use crate::sim::{Scenario, TimeTerms};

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

/// A piecewise profile per lane (None: zero), read for all lanes at once: while every lane
/// sits on a flat stretch, one vector test answers; otherwise each lane's cursor.
struct LanePiecewise<'a, T> {
    cursors: Vec<Option<PiecewiseCursor<'a>>>,
    from: T,
    to: T,
    value: T,
}

impl<'a, T: SimdRealField<Element = f64> + Copy> LanePiecewise<'a, T> {
    fn new(cursors: Vec<Option<PiecewiseCursor<'a>>>) -> Self {
        LanePiecewise {
            cursors,
            // Empty stretches, so the first read asks every cursor.
            from: T::splat(f64::INFINITY),
            to: T::splat(f64::NEG_INFINITY),
            value: T::zero(),
        }
    }

    #[inline(always)]
    fn at(&mut self, t: f64) -> T {
        let tv = T::splat(t);
        if (self.from.simd_le(tv) & tv.simd_lt(self.to)).all() {
            return self.value;
        }
        for (l, c) in self.cursors.iter_mut().enumerate() {
            let (from, to, value) = match c {
                Some(c) => {
                    let v = c.at(t);
                    let (from, to, _) = c.steady();
                    (from, to, v)
                }
                None => (f64::NEG_INFINITY, f64::INFINITY, 0.0),
            };
            self.from.replace(l, from);
            self.to.replace(l, to);
            self.value.replace(l, value);
        }
        self.value
    }
}

/// The time-only terms of one run (T = f64) or of a pack of lanes at RK4's stage times t,
/// t + dt/2, t + dt, by recurrences.
pub(crate) struct Clock<'a, T = f64> {
    plants: Vec<Plant>,
    faults: Vec<&'a FaultProfile>,
    decays: Vec<Decay>,
    coefficients: PlantCoefficients<T>,
    span: Rotor<T>,
    /// Per sinusoid index (padded to the pack's most): amplitudes [N] and phases.
    bias: Vec<(T, Rotor<T>)>,
    bias_constant: T,
    rho: LanePiecewise<'a, T>,
    bias_piecewise: LanePiecewise<'a, T>,
    decay_value: T,
    decay_factor: T,
    /// The last step's end time [s] and terms: the next step starts there, unless it
    /// resynchronises or its time differs by an ulp (rho's ramp reads t).
    last_end: (f64, TimeTerms<T>),
}

impl<'a, T: SimdRealField<Element = f64> + Copy> Clock<'a, T> {
    /// For lanes `scs` (T::LANES of them) sharing the step `dt` [s]; the phases advance by
    /// half steps.
    pub(crate) fn new(scs: &[&'a Scenario], decays: Vec<Decay>, dt: f64) -> Self {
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
        Clock {
            span: Rotor::new(|l| plants[l].span_phase(half)),
            bias,
            bias_constant: gather(|l| faults[l].bias.constant),
            rho: LanePiecewise::new(faults.iter().map(|f| Some(f.rho.cursor())).collect()),
            bias_piecewise: LanePiecewise::new(
                faults
                    .iter()
                    .map(|f| f.bias.piecewise.as_ref().map(|p| p.cursor()))
                    .collect(),
            ),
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
            // Never read: step 0 resynchronises.
            last_end: (
                f64::NAN,
                TimeTerms {
                    catenary: Catenary {
                        stiffness: T::zero(),
                        damping: T::zero(),
                    },
                    rho: T::zero(),
                    f: T::zero(),
                    decay: T::zero(),
                },
            ),
        }
    }

    /// Restarts the recurrences from libm at time t [s].
    pub(crate) fn resync(&mut self, t: f64) {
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

    /// The terms at t, t + dt/2 and t + dt [s] for step k (t = k dt), restarting the
    /// recurrences from libm when k is a multiple of [`RESYNC_STEPS`]: every loop's one way
    /// of moving its clock on.
    #[inline(always)]
    pub(crate) fn step_terms(&mut self, k: usize, t: f64, dt: f64) -> [TimeTerms<T>; 3] {
        let now = if k % RESYNC_STEPS == 0 {
            self.resync(t);
            self.terms(t)
        } else if t == self.last_end.0 {
            self.last_end.1
        } else {
            self.terms(t)
        };
        self.advance_half();
        let half = self.terms(t + 0.5 * dt);
        self.advance_half();
        let end = self.terms(t + dt);
        self.last_end = (t + dt, end);
        [now, half, end]
    }

    /// The terms at time t [s], where the recurrences stand now. The bias adds in
    /// BiasProfile::sum's order: constant, sinusoids, piecewise part.
    #[inline(always)]
    pub(crate) fn terms(&mut self, t: f64) -> TimeTerms<T> {
        let mut f = self.bias_constant;
        for (amplitude, r) in &self.bias {
            f += *amplitude * r.sin;
        }
        f += self.bias_piecewise.at(t);
        TimeTerms {
            catenary: self.coefficients.catenary_from_sine(self.span.sin),
            rho: self.rho.at(t),
            f,
            decay: self.decay_value,
        }
    }
}

pub(crate) fn gather_plant<T: SimdValue<Element = f64>>(plants: &[Plant]) -> PlantCoefficients<T> {
    let c = |f: &dyn Fn(&PlantCoefficients) -> f64| gather::<T>(|l| f(plants[l].coefficients()));
    PlantCoefficients {
        inv_m1: c(&|p| p.inv_m1),
        inv_m2: c(&|p| p.inv_m2),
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

//! The controller as firmware runs it: once per control period, on the sensors' readings,
//! in f64 or f32. This is the code that ships; the sampled simulation loop
//! ([`crate::sim::Sampling`]) calls this same step, so what a sampled run shows is what the
//! firmware does.
//!
//! Each period [`Firmware::step`]:
//! 1. builds xbar = [chi, x1', x2', x1, x2] from its own chi and the readings (positions and
//!    speeds of head and frame, and the head-suspension force a load cell reads as the
//!    contact force);
//! 2. evaluates the controller for the command u;
//! 3. advances the controller's own state (the adaptive estimates) over the period by one RK4
//!    step with xbar held, and chi by the rectangle rule: chi += T (y_r - F_read).
//!
//! chi is the firmware's own sum of the sampled error, not the plant's exact integral.
//! `no_std`, allocation-free, generic over [`FirmwareFloat`] (f64, f32).

#[cfg(feature = "std")]
use nalgebra::SimdValue;
use nalgebra::{RealField, SVector, SimdRealField};

use super::adaptive::{AdaptiveFtc, AdaptiveGains, AdaptiveState};
use super::observer::ObserverFeedback;
use super::periodic::SpanFeedforward;
use super::{Controller, FixedGain, Measurement, PI, Passive};
use crate::error::{CoreError, non_negative, positive};
use crate::integrate::{Plain, Rk4Rhs, Rk4Stage, rk4_stages};

/// A float the firmware can run in: f64 or f32. Its exp is libm's in every build, so a run's
/// bits do not depend on the platform's maths.
pub trait FirmwareFloat: RealField + Copy {
    /// The value rounded to this precision.
    fn round_from(v: f64) -> Self;
    /// The value as f64 (exact).
    fn widen(self) -> f64;
    /// e^self, by libm.
    fn exp_libm(self) -> Self;
}

/// What the firmware step needs of its numbers: f64 and f32 (one value, [`FirmwareFloat`]),
/// or lanes of f64 (the lane kernel's sampled packs, one scenario's firmware per lane).
pub trait FirmwareMath: SimdRealField + Copy {
    /// `v` in every lane, rounded to this precision.
    fn splat_f64(v: f64) -> Self;
    /// e^self lane by lane, by libm.
    fn exp_lanes(self) -> Self;
    /// Every lane is zero.
    fn all_zero(self) -> bool;
    /// The first lane as f64 (the value itself for one value).
    fn first(self) -> f64;
}

impl<T: FirmwareFloat> FirmwareMath for T {
    #[inline(always)]
    fn splat_f64(v: f64) -> Self {
        T::round_from(v)
    }
    #[inline(always)]
    fn exp_lanes(self) -> Self {
        self.exp_libm()
    }
    #[inline(always)]
    fn all_zero(self) -> bool {
        self == T::zero()
    }
    #[inline(always)]
    fn first(self) -> f64 {
        self.widen()
    }
}

/// Lanes of f64 run the firmware of one scenario per lane.
#[cfg(feature = "std")]
macro_rules! lanes_of_f64 {
    ($($t:ty),*) => {$(
        impl FirmwareMath for $t {
            #[inline(always)]
            fn splat_f64(v: f64) -> Self {
                <$t>::splat(v)
            }
            #[inline(always)]
            fn exp_lanes(self) -> Self {
                let mut r = self;
                for l in 0..<$t as SimdValue>::LANES {
                    r.replace(l, libm::exp(self.extract(l)));
                }
                r
            }
            #[inline(always)]
            fn all_zero(self) -> bool {
                (0..<$t as SimdValue>::LANES).all(|l| self.extract(l) == 0.0)
            }
            #[inline(always)]
            fn first(self) -> f64 {
                self.extract(0)
            }
        }
    )*};
}

#[cfg(feature = "std")]
lanes_of_f64!(
    simba::simd::AutoF64x2,
    simba::simd::AutoF64x4,
    simba::simd::AutoF64x8
);

impl FirmwareFloat for f64 {
    #[inline(always)]
    fn round_from(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn widen(self) -> f64 {
        self
    }
    #[inline(always)]
    fn exp_libm(self) -> Self {
        libm::exp(self)
    }
}

impl FirmwareFloat for f32 {
    #[inline(always)]
    fn round_from(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn widen(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn exp_libm(self) -> Self {
        libm::expf(self)
    }
}

/// What the firmware reads at one sample, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readings<T> {
    /// Head position x1 [m].
    pub head_position: T,
    /// Head velocity x1' [m/s].
    pub head_velocity: T,
    /// Frame position x2 [m].
    pub frame_position: T,
    /// Frame velocity x2' [m/s].
    pub frame_velocity: T,
    /// Contact force as the head-suspension load cell reads it, C x [N].
    pub contact_force: T,
}

/// The measured signals in [`Readings`]' order: their names, as `Sensors` and Python spell them.
pub const SIGNALS: [&str; 5] = [
    "head_position",
    "head_velocity",
    "frame_position",
    "frame_velocity",
    "contact_force",
];

impl<T: Copy> Readings<T> {
    /// In [`SIGNALS`]' order.
    pub fn to_array(&self) -> [T; 5] {
        [
            self.head_position,
            self.head_velocity,
            self.frame_position,
            self.frame_velocity,
            self.contact_force,
        ]
    }

    /// Each signal through `f` (to the firmware's precision, for one).
    pub fn map<U: Copy>(self, f: impl FnMut(T) -> U) -> Readings<U> {
        Readings::from_array(self.to_array().map(f))
    }

    /// From [`SIGNALS`]' order.
    pub fn from_array(v: [T; 5]) -> Self {
        Readings {
            head_position: v[0],
            head_velocity: v[1],
            frame_position: v[2],
            frame_velocity: v[3],
            contact_force: v[4],
        }
    }
}

/// The firmware's configuration (flash): its controller, reference and control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Firmware<T, C> {
    /// The controller, in the firmware's precision.
    pub controller: C,
    /// Reference contact force y_r [N].
    pub reference: T,
    /// Control period [s].
    pub period: T,
}

/// The firmware's state (RAM): chi, the controller's own state Z (its
/// [`Controller::State`], of the controller's own size) and the samples taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirmwareState<T, Z> {
    /// The sum of the sampled error, T sum (y_r - F_read) [N s].
    pub chi: T,
    /// The controller's own state (the adaptive estimates; nothing for a PI).
    pub controller: Z,
    /// Samples taken so far; the next one is at `samples * period` [s].
    pub samples: u64,
}

impl<T: FirmwareMath, C: Controller<T>> Firmware<T, C> {
    /// The state at power-on: chi = 0, the controller's initial state.
    pub fn start(&self) -> FirmwareState<T, C::State> {
        FirmwareState {
            chi: T::zero(),
            controller: self.controller.initial_state(),
            samples: 0,
        }
    }

    /// One control period on `readings`: the command u [N], to hold until the next call. With
    /// `hold` (the drive reports a limit binding, and anti-windup is on) chi and the
    /// controller's state stay as they are.
    #[inline(always)]
    pub fn step(
        &self,
        st: &mut FirmwareState<T, C::State>,
        readings: &Readings<T>,
        hold: bool,
    ) -> T {
        let t = T::splat_f64(st.samples as f64) * self.period;
        let r = readings;
        let xbar = SVector::<T, 5>::from([
            st.chi,
            r.head_velocity,
            r.frame_velocity,
            r.head_position,
            r.frame_position,
        ]);
        // The controller's time-only term at the period's start, middle and end, once each.
        let d = self.controller.decay();
        let decay = |tt: T| {
            if d.scale.all_zero() {
                T::zero()
            } else {
                d.scale * (-d.rate * tt).exp_lanes()
            }
        };
        let (half, full) = (t + T::splat_f64(0.5) * self.period, t + self.period);
        let rhs = StageRates {
            firmware: self,
            xbar,
            contact_force: r.contact_force,
            half: (half, decay(half)),
            full: (full, decay(full)),
        };
        let (u, k1) = rhs.at(t, decay(t), &st.controller);
        if !hold {
            st.controller = rk4_stages::<Plain, T, C::State>(self.period, &st.controller, &k1, rhs);
            st.chi += self.period * (self.reference - r.contact_force);
        }
        st.samples += 1;
        u
    }
}

/// Refuses a negative reference y_r [N] and a non-positive or non-finite period [s]: the
/// checks of a firmware's settings (a sampled scenario checks its period against dt, too).
pub fn check_settings(reference: f64, period: f64) -> Result<(), CoreError> {
    non_negative("reference", reference)?;
    positive("period", period).map(|_| ())
}

/// The controller's command and state rates within one period, the readings held: a struct,
/// not a closure, so that the lane kernel's AVX-512 / AVX2 clones inline it
/// ([`crate::integrate::Rk4Rhs`]).
struct StageRates<'a, T: SimdRealField + Copy, C> {
    firmware: &'a Firmware<T, C>,
    xbar: SVector<T, 5>,
    contact_force: T,
    /// The period's middle and end [s], and the controller's time-only term there.
    half: (T, T),
    full: (T, T),
}

impl<T: FirmwareMath, C: Controller<T>> StageRates<'_, T, C> {
    /// The command and the state's rate at time tt [s], where the time-only term is `decay`,
    /// from state z.
    #[inline(always)]
    fn at(&self, tt: T, decay: T, z: &C::State) -> (T, C::State) {
        let m = Measurement {
            t: tt.first(),
            xbar: self.xbar,
            reference: self.firmware.reference,
            contact_force_raw: self.contact_force,
            decay,
        };
        self.firmware.controller.evaluate(&m, z)
    }
}

impl<T: FirmwareMath, C: Controller<T>> Rk4Rhs<C::State> for StageRates<'_, T, C> {
    #[inline(always)]
    fn eval(&mut self, stage: Rk4Stage, z: &C::State) -> C::State {
        let (tt, decay) = match stage {
            Rk4Stage::Half => self.half,
            Rk4Stage::Full => self.full,
        };
        self.at(tt, decay, z).1
    }
}

/// A controller the firmware can run in another precision: the same law, its constants
/// rounded to `F`.
pub trait InPrecision {
    /// The controller in precision `F`.
    type At<F: FirmwareFloat>: Controller<F>;
    /// Its constants rounded to `F`.
    fn in_precision<F: FirmwareFloat>(&self) -> Self::At<F>;
}

/// A constant of a controller rounded to a firmware precision: a float, or each entry of a
/// vector, matrix or array of them.
trait Rounded {
    /// The same constant in precision `F`.
    type In<F: FirmwareFloat>;
    /// It rounded to `F`.
    fn rounded<F: FirmwareFloat>(&self) -> Self::In<F>;
}

impl Rounded for f64 {
    type In<F: FirmwareFloat> = F;
    fn rounded<F: FirmwareFloat>(&self) -> F {
        F::round_from(*self)
    }
}

impl<const R: usize, const C: usize> Rounded for nalgebra::SMatrix<f64, R, C> {
    type In<F: FirmwareFloat> = nalgebra::SMatrix<F, R, C>;
    fn rounded<F: FirmwareFloat>(&self) -> Self::In<F> {
        self.map(F::round_from)
    }
}

impl<const N: usize> Rounded for [f64; N] {
    type In<F: FirmwareFloat> = [F; N];
    fn rounded<F: FirmwareFloat>(&self) -> [F; N] {
        self.map(F::round_from)
    }
}

/// [`Rounded`] for a struct of constants: each field rounded.
macro_rules! rounded_by_field {
    ($($record:ident { $($field:ident),* })*) => {$(
        impl Rounded for $record<f64> {
            type In<F: FirmwareFloat> = $record<F>;
            fn rounded<F: FirmwareFloat>(&self) -> $record<F> {
                $record { $($field: self.$field.rounded()),* }
            }
        }
    )*};
}

rounded_by_field! {
    Passive { uplift }
    FixedGain { k, u0 }
    PI { kp, ki, u0 }
    SpanFeedforward { k, u0, omega, phase, harmonics, gains, lags, amplitudes, leakage, head_mass }
    ObserverFeedback { a, b, c, l, k, k_chi, u0, y0, u_op, u_min, u_max }
    AdaptiveGains { gamma, gamma1, gamma2, eta, rho0, epsilon, beta }
    AdaptiveState { k1_hat, k4_hat, k5_hat }
}

/// [`InPrecision`] for a controller that is its constants.
macro_rules! in_precision_by_rounding {
    ($($controller:ident)*) => {$(
        impl InPrecision for $controller {
            type At<F: FirmwareFloat> = $controller<F>;
            fn in_precision<F: FirmwareFloat>(&self) -> $controller<F> {
                self.rounded()
            }
        }
    )*};
}

in_precision_by_rounding! { Passive FixedGain PI SpanFeedforward ObserverFeedback }

impl InPrecision for AdaptiveFtc<f64> {
    type At<F: FirmwareFloat> = AdaptiveFtc<F>;
    fn in_precision<F: FirmwareFloat>(&self) -> AdaptiveFtc<F> {
        AdaptiveFtc::from_parts(
            self.gains().rounded(),
            self.p_b1().rounded(),
            self.initial().rounded(),
        )
    }
}

/// Test support: what a controller sees at t [s] of xbar, a reference y_r [N] and C x [N], with
/// no time-only term.
#[cfg(test)]
pub(crate) fn measured(
    t: f64,
    xbar: [f64; 5],
    reference: f64,
    contact_force_raw: f64,
) -> super::Measurement<f64> {
    super::Measurement {
        t,
        xbar: SVector::from(xbar),
        reference,
        contact_force_raw,
        decay: 0.0,
    }
}

/// Test support: readings that swing at 0.02 rad per sample around a frame at `frame` [m] and a
/// force of `force` [N] (the head at 2 cm).
#[cfg(test)]
pub(crate) fn swinging(k: usize, force: f64, frame: f64) -> Readings<f64> {
    let s = libm::sin(k as f64 * 0.02);
    Readings {
        head_position: 0.02 + 2e-3 * s,
        head_velocity: 0.04 * s,
        frame_position: frame - 1e-3 * s,
        frame_velocity: -0.02 * s,
        contact_force: force + 40.0 * s,
    }
}

/// Test support: a controller stepped at 1 kHz as f64 and as f32 firmware side by side on the
/// same readings (`readings(k)` at sample k, rounded to f32 for the f32 one), their commands
/// agreeing to `tol` relative (of 1 + |u|) at every sample; the f64 firmware's state at the end.
#[cfg(test)]
pub(crate) fn f32_follows_f64<C: InPrecision + Controller<f64> + Copy>(
    controller: C,
    reference: f64,
    samples: usize,
    readings: impl Fn(usize) -> Readings<f64>,
    tol: f64,
) -> FirmwareState<f64, C::State> {
    let fw64 = Firmware {
        controller,
        reference,
        period: 1e-3,
    };
    let fw32 = Firmware {
        controller: controller.in_precision::<f32>(),
        reference: reference as f32,
        period: 1e-3f32,
    };
    let (mut a, mut b) = (fw64.start(), fw32.start());
    for k in 0..samples {
        let r = readings(k);
        let r32 = Readings::from_array(r.to_array().map(|v| v as f32));
        let (u64_, u32_) = (fw64.step(&mut a, &r, false), fw32.step(&mut b, &r32, false));
        assert!(
            (u64_ - u32_ as f64).abs() <= tol * (1.0 + u64_.abs()),
            "{k}: {u64_} {u32_}"
        );
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::paper_adaptive;

    fn readings(k: usize) -> Readings<f64> {
        let s = libm::sin(k as f64 * 0.01);
        Readings {
            head_position: 0.0143 + 1e-3 * s,
            head_velocity: 0.01 * s,
            frame_position: 0.0454 - 1e-3 * s,
            frame_velocity: -0.02 * s,
            contact_force: 100.0 + 20.0 * s,
        }
    }

    #[test]
    fn chi_is_the_rectangle_sum_of_the_sampled_error() {
        let fw = Firmware {
            controller: PI {
                kp: 0.5,
                ki: 2.0,
                u0: 10.0,
            },
            reference: 100.0,
            period: 1e-3,
        };
        let mut st = fw.start();
        let mut chi = 0.0;
        for k in 0..50 {
            let r = readings(k);
            let u = fw.step(&mut st, &r, false);
            assert_eq!(u, 10.0 + 0.5 * (100.0 - r.contact_force) + 2.0 * chi);
            chi += 1e-3 * (100.0 - r.contact_force);
            assert_eq!(st.chi, chi);
        }
        assert_eq!(st.samples, 50);
    }

    #[test]
    fn hold_keeps_chi_and_the_estimates() {
        let fw = Firmware {
            controller: paper_adaptive(),
            reference: 100.0,
            period: 1e-3,
        };
        let mut st = fw.start();
        fw.step(&mut st, &readings(1), false);
        let before = st;
        fw.step(&mut st, &readings(2), true);
        assert_eq!((st.chi, st.controller), (before.chi, before.controller));
        assert_eq!(st.samples, before.samples + 1);
    }

    #[test]
    fn f32_firmware_follows_the_f64_one() {
        f32_follows_f64(paper_adaptive(), 100.0, 200, readings, 1e-3);
    }
}

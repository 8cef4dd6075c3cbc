//! Aerodynamic forces as band-limited white noise (the Simulink / Modelica convention):
//! each sample ~ N(0, power / Ts), held for Ts. Two independent streams from one seed:
//! omega_1 (on the frame, beside the uplift) and omega_2 (on the head).

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::error::{CoreError, Rule, non_negative, positive};

/// The aerodynamic forces held over one noise sample [N] (f64, or lanes of f64).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroForces<T = f64> {
    /// omega_1, on the frame beside the uplift [N].
    pub frame: T,
    /// omega_2, on the head [N].
    pub head: T,
}

crate::schema! {
    /// Two independent streams, omega_1 on the frame (beside the uplift) and omega_2 on the
    /// head. Each held sample ~ N(0, power / sample_time), held for sample_time, as Simulink's
    /// and Modelica's band-limited white noise blocks do. The default is the paper's.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Noise {
        /// noise power [N^2 s]; the paper's "power 100". 0 turns the noise off.
        power: f64 = 100.0,
        /// hold time Ts [s]; must be a whole number of integration steps.
        sample_time: f64 = 0.01,
        /// seed of both streams (same seed, same numbers, bit for bit).
        seed: u64 = 0,
    }
}

impl Noise {
    /// No noise.
    pub fn off() -> Self {
        Noise {
            power: 0.0,
            sample_time: 0.01,
            seed: 0,
        }
    }

    /// Refuses negative or non-finite power, a non-positive sample time and a sample variance
    /// power / sample_time that overflows. Errors name the noise's own fields (`power`); a
    /// scenario locates them in `noise`.
    pub fn validate(&self) -> Result<(), CoreError> {
        non_negative("power", self.power)?;
        positive("sample_time", self.sample_time)?;
        // 1e300 / 1e-10 overflows: every held sample would be infinite.
        let variance = self.power / self.sample_time;
        if !variance.is_finite() {
            return Err(CoreError::new(
                "power / sample_time",
                variance,
                Rule::Finite,
            ));
        }
        Ok(())
    }

    /// Standard deviation of each held sample [N].
    pub fn sample_std(&self) -> f64 {
        libm::sqrt(self.power / self.sample_time)
    }
}

/// SplitMix64 finaliser: decorrelates the seeds of the two streams.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Draws the held samples of both streams.
#[derive(Debug, Clone)]
pub struct NoiseSource {
    frame: Pcg64Mcg,
    head: Pcg64Mcg,
    std: f64,
}

impl NoiseSource {
    /// Both streams, seeded from `config.seed` (stream 1 and stream 2 get different seeds).
    pub fn new(config: &Noise) -> Self {
        NoiseSource {
            frame: Pcg64Mcg::seed_from_u64(mix(config.seed)),
            head: Pcg64Mcg::seed_from_u64(mix(config.seed ^ 0xA5A5_A5A5_5A5A_5A5A)),
            std: config.sample_std(),
        }
    }

    /// The next held pair (omega_1, omega_2) [N]; zero without drawing when the power is 0.
    #[inline]
    pub fn next_pair(&mut self) -> AeroForces {
        if self.std == 0.0 {
            return AeroForces::default();
        }
        let a = standard_normal(&mut self.frame);
        let b = standard_normal(&mut self.head);
        AeroForces {
            frame: self.std * a,
            head: self.std * b,
        }
    }
}

/// One N(0, 1) draw: rand_distr's ziggurat (its tails use the platform's exp and ln when std
/// is on, libm's without).
#[cfg(not(feature = "deterministic"))]
#[inline]
pub(crate) fn standard_normal(rng: &mut Pcg64Mcg) -> f64 {
    use rand_distr::{Distribution, StandardNormal};
    StandardNormal.sample(rng)
}

/// One N(0, 1) draw under `deterministic`: Marsaglia's polar method on libm's `log` and `sqrt`
/// (the second variate is dropped), so std and no_std builds draw the same bits. rand_distr's
/// ziggurat cannot promise that: its tails follow num-traits, which std switches to the
/// platform's maths. This stream differs from the default build's.
#[cfg(feature = "deterministic")]
#[inline]
pub(crate) fn standard_normal(rng: &mut Pcg64Mcg) -> f64 {
    use rand_distr::{Distribution, StandardUniform};
    loop {
        let (a, b): (f64, f64) = (StandardUniform.sample(rng), StandardUniform.sample(rng));
        let (u, v) = (2.0 * a - 1.0, 2.0 * b - 1.0);
        let s = u * u + v * v;
        if s > 0.0 && s < 1.0 {
            return u * libm::sqrt(-2.0 * libm::log(s) / s);
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use std::string::{String, ToString};
    use std::vec::Vec;

    use super::*;

    fn path(e: &CoreError) -> String {
        e.field_path().to_string()
    }

    fn noise(power: f64, sample_time: f64, seed: u64) -> Noise {
        Noise {
            power,
            sample_time,
            seed,
        }
    }

    fn draws(config: &Noise, n: usize) -> Vec<AeroForces> {
        let mut source = NoiseSource::new(config);
        (0..n).map(|_| source.next_pair()).collect()
    }

    #[test]
    fn same_seed_gives_the_same_stream() {
        let config = noise(0.5, 0.01, 42);
        assert_eq!(draws(&config, 200), draws(&config, 200));
    }

    #[test]
    fn different_seeds_give_different_streams() {
        for (s1, s2) in [(0, 1), (1, 2), (42, 43), (7, u64::MAX)] {
            let a = draws(&noise(0.5, 0.01, s1), 100);
            let b = draws(&noise(0.5, 0.01, s2), 100);
            for (x, y) in a.iter().zip(&b) {
                assert!(x.frame != y.frame && x.head != y.head, "seeds {s1}, {s2}");
            }
        }
    }

    #[test]
    fn frame_and_head_streams_differ_and_are_uncorrelated() {
        let pairs = draws(&noise(0.5, 0.01, 3), 20_000);
        assert!(pairs.iter().all(|p| p.frame != p.head));
        let n = pairs.len() as f64;
        let (sf, sh) = (
            pairs.iter().map(|p| p.frame * p.frame).sum::<f64>(),
            pairs.iter().map(|p| p.head * p.head).sum::<f64>(),
        );
        let cross = pairs.iter().map(|p| p.frame * p.head).sum::<f64>();
        // About N(0, 1 / sqrt(n)) = 0.007 for independent streams.
        let corr = cross / libm::sqrt(sf * sh);
        assert!(corr.abs() < 0.03, "correlation {corr} over {n} draws");
    }

    #[test]
    fn each_stream_draws_from_its_own_generator() {
        // The frames are the first draws of the frame generator alone, the heads of the head
        // generator alone: the pairs do not interleave one stream.
        let config = noise(0.5, 0.01, 11);
        let pairs = draws(&config, 50);
        let mut source = NoiseSource::new(&config);
        for p in &pairs {
            assert_eq!(p.frame, source.std * standard_normal(&mut source.frame));
        }
        for p in &pairs {
            assert_eq!(p.head, source.std * standard_normal(&mut source.head));
        }
    }

    #[test]
    fn sample_variance_is_power_over_sample_time() {
        // Variance 0.5 / 0.01 = 50 N^2.
        let config = noise(0.5, 0.01, 2024);
        let pairs = draws(&config, 20_000);
        let n = pairs.len() as f64;
        for (name, xs) in [
            ("frame", pairs.iter().map(|p| p.frame).collect::<Vec<_>>()),
            ("head", pairs.iter().map(|p| p.head).collect::<Vec<_>>()),
        ] {
            let mean = xs.iter().sum::<f64>() / n;
            let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
            // Standard errors: sqrt(50 / n) = 0.05 N on the mean, sqrt(2 / n) = 1 % on the variance.
            assert!(mean.abs() < 0.2, "{name}: mean {mean}");
            assert!((var / 50.0 - 1.0).abs() < 0.04, "{name}: variance {var}");
        }
    }

    #[test]
    fn draws_scale_with_the_sample_std() {
        // The same standard normals times sqrt(power / Ts): 20 and 10 here.
        assert_eq!(noise(4.0, 0.01, 9).sample_std(), 20.0);
        let big = draws(&noise(4.0, 0.01, 9), 50);
        let small = draws(&noise(1.0, 0.01, 9), 50);
        for (b, s) in big.iter().zip(&small) {
            assert_eq!((b.frame, b.head), (2.0 * s.frame, 2.0 * s.head));
        }
    }

    #[test]
    fn zero_power_gives_zero_forces_without_drawing() {
        let mut off = NoiseSource::new(&noise(0.0, 0.01, 7));
        for _ in 0..5 {
            assert_eq!(off.next_pair(), AeroForces::default());
        }
        // Had it drawn, its streams would now be 5 pairs ahead of a fresh source's.
        off.std = 1.0;
        let mut fresh = NoiseSource::new(&noise(0.01, 0.01, 7));
        assert_eq!(fresh.std, 1.0);
        assert_eq!(off.next_pair(), fresh.next_pair());
        assert_eq!(Noise::off().sample_std(), 0.0);
        assert_eq!(Noise::off().validate(), Ok(()));
    }

    #[test]
    fn validate_refuses_negative_or_non_finite_power() {
        for power in [-1e-9, -1.0, f64::NAN, f64::INFINITY] {
            let e = noise(power, 0.01, 0).validate().unwrap_err();
            assert_eq!(path(&e), "power");
            assert!(matches!(e.rule, Rule::NonNegative), "{power}");
        }
    }

    #[test]
    fn validate_refuses_a_non_positive_sample_time() {
        for ts in [0.0, -0.01, f64::NAN] {
            let e = noise(0.5, ts, 0).validate().unwrap_err();
            assert_eq!(path(&e), "sample_time");
            assert!(matches!(e.rule, Rule::Positive), "{ts}");
        }
    }

    #[test]
    fn validate_refuses_an_overflowing_variance() {
        let e = noise(1e300, 1e-10, 0).validate().unwrap_err();
        assert_eq!(path(&e), "power / sample_time");
        // A scenario's location goes before both fields.
        assert_eq!(path(&e.within("noise")), "noise.power / noise.sample_time");
        assert_eq!(e.value, f64::INFINITY);
        assert!(matches!(e.rule, Rule::Finite));
        assert_eq!(noise(1e300, 1.0, 0).validate(), Ok(()));
    }
}

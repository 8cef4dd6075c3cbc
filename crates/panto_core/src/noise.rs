//! Aerodynamic forces as band-limited white noise (the Simulink / Modelica convention):
//! each sample ~ N(0, power / Ts), held for Ts. Two independent streams from one seed:
//! omega_1 (on the frame, beside the uplift) and omega_2 (on the head).

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::error::{CoreError, Rule, non_negative, positive};

/// The aerodynamic forces held over one noise sample [N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroForces {
    /// omega_1, on the frame beside the uplift [N].
    pub frame: f64,
    /// omega_2, on the head [N].
    pub head: f64,
}

/// Noise settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Noise power [N^2 s]; the held samples have variance power / sample_time. 0 = off.
    pub power: f64,
    /// Hold time Ts [s]; must be a whole number of integration steps.
    pub sample_time: f64,
    /// Seed of both streams.
    pub seed: u64,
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
    /// power / sample_time that overflows.
    pub fn validate(&self) -> Result<(), CoreError> {
        non_negative("noise.power", self.power)?;
        positive("noise.sample_time", self.sample_time)?;
        // 1e300 / 1e-10 overflows: every held sample would be infinite.
        let variance = self.power / self.sample_time;
        if !variance.is_finite() {
            return Err(CoreError::new(
                "noise.power / noise.sample_time",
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
fn mix(mut z: u64) -> u64 {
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
fn standard_normal(rng: &mut Pcg64Mcg) -> f64 {
    use rand_distr::{Distribution, StandardNormal};
    StandardNormal.sample(rng)
}

/// One N(0, 1) draw under `deterministic`: Marsaglia's polar method on libm's `log` and `sqrt`
/// (the second variate is dropped), so std and no_std builds draw the same bits. rand_distr's
/// ziggurat cannot promise that: its tails follow num-traits, which std switches to the
/// platform's maths. This stream differs from the default build's.
#[cfg(feature = "deterministic")]
#[inline]
fn standard_normal(rng: &mut Pcg64Mcg) -> f64 {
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

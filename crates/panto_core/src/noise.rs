//! Aerodynamic forces as band-limited white noise (the Simulink / Modelica convention):
//! each sample ~ N(0, power / Ts), held for Ts. Two independent streams from one seed:
//! omega_1 (on the frame, beside the uplift) and omega_2 (on the head).

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64Mcg;

use crate::error::{CoreError, non_negative, positive};

/// Noise settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseConfig {
    /// Noise power [N^2 s]; the held samples have variance power / sample_time. 0 = off.
    pub power: f64,
    /// Hold time Ts [s]; must be a whole number of integration steps.
    pub sample_time: f64,
    /// Seed of both streams.
    pub seed: u64,
}

impl NoiseConfig {
    /// No noise.
    pub fn off() -> Self {
        NoiseConfig {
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
            return Err(CoreError::value(
                "noise.power / noise.sample_time",
                variance,
                "finite (the sample variance)",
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
    pub fn new(config: &NoiseConfig) -> Self {
        NoiseSource {
            frame: Pcg64Mcg::seed_from_u64(mix(config.seed)),
            head: Pcg64Mcg::seed_from_u64(mix(config.seed ^ 0xA5A5_A5A5_5A5A_5A5A)),
            std: config.sample_std(),
        }
    }

    /// The next held pair (omega_1, omega_2) [N]; (0, 0) without drawing when the power is 0.
    #[inline]
    pub fn next_pair(&mut self) -> (f64, f64) {
        if self.std == 0.0 {
            return (0.0, 0.0);
        }
        let a: f64 = StandardNormal.sample(&mut self.frame);
        let b: f64 = StandardNormal.sample(&mut self.head);
        (self.std * a, self.std * b)
    }
}

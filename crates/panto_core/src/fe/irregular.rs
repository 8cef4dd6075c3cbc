//! Installation irregularities of a catenary, drawn from a seed: a contact-wire height deviation
//! at the droppers, and dropper-length errors.
//!
//! - **Height deviation.** A stationary Gaussian profile delta(x) over the track, by the spectral
//!   representation: `HARMONICS` cosines at evenly spaced spatial frequencies between
//!   1 / `wavelength_max` and 1 / `wavelength_min`, amplitudes from a one-sided power spectral
//!   density S(f) proportional to f^-`psd_exponent`, scaled so the profile's rms is
//!   `height_rms`, and phases uniform from the seed. The static solve then prescribes the
//!   contact wire's height at each dropper as the pre-sag plus delta there, and finds the
//!   dropper lengths that hold it (as the droppers of a real line are cut to hold its measured
//!   geometry). The supports keep their height (the steady arms' registration). The droppers
//!   hold the wire only at their points, so a shorter wavelength than twice the longest dropper
//!   interval cannot be held and is refused.
//! - **Dropper-length errors.** After the lengths that hold the geometry are found, each is
//!   changed by an independent normal error of std `dropper_length_std` (a dropper cut or
//!   crimped wrong), and the catenary settles to its new rest: with every dropper taut the
//!   catenary is linear, so one solve of the wires' and droppers' stiffness (the supports
//!   holding both wires' heights, as in the design rest) against the tensions and weights the
//!   errors change gives the new rest exactly. A dropper that would go slack at rest is refused.

use alloc::vec::Vec;

use rand::SeedableRng;
use rand_distr::{Distribution, StandardUniform};
use rand_pcg::Pcg64Mcg;

use super::CatenarySpec;
use crate::error::{CoreError, Rule, at_least, finite, non_negative};

/// Cosines in a height profile.
pub const HARMONICS: usize = 128;

crate::schema! {
    /// Installation irregularities of the catenary, drawn from `seed` (none by default).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Irregularity {
        /// contact-wire height deviation at the droppers, rms [m] (0: none).
        height_rms: f64 = 0.0,
        /// shortest wavelength of the height deviation [m] (0: twice the longest dropper interval, the shortest the droppers can hold).
        wavelength_min: f64 = 0.0,
        /// longest wavelength of the height deviation [m] (0: the model's length).
        wavelength_max: f64 = 0.0,
        /// exponent n of the deviation's one-sided power spectral density, S(f) proportional to f^-n over the band (0: white).
        psd_exponent: f64 = 2.0,
        /// standard deviation of each dropper's length error [m] (0: none).
        dropper_length_std: f64 = 0.0,
        /// seed of the draw (the height profile and the length errors are separate streams of it).
        seed: u64 = 0,
    }
}

impl Irregularity {
    /// Whether it changes anything.
    pub fn is_none(&self) -> bool {
        self.height_rms == 0.0 && self.dropper_length_std == 0.0
    }

    /// Checks every field against the catenary it sits on; errors name its own fields.
    pub(crate) fn validate(&self, spec: &CatenarySpec) -> Result<(), CoreError> {
        non_negative("height_rms", self.height_rms)?;
        non_negative("dropper_length_std", self.dropper_length_std)?;
        non_negative("wavelength_min", self.wavelength_min)?;
        non_negative("wavelength_max", self.wavelength_max)?;
        finite("psd_exponent", self.psd_exponent)?;
        if self.height_rms > 0.0 {
            let (shortest, longest) = self.band(spec);
            let held = 2.0 * longest_interval(spec);
            at_least("wavelength_min", shortest, held)?;
            if longest <= shortest {
                return Err(CoreError::new(
                    "wavelength_max",
                    longest,
                    Rule::AtLeast { limit: shortest },
                ));
            }
        }
        Ok(())
    }

    /// The height deviation's band of wavelengths [m], the defaults filled in.
    fn band(&self, spec: &CatenarySpec) -> (f64, f64) {
        let shortest = if self.wavelength_min > 0.0 {
            self.wavelength_min
        } else {
            2.0 * longest_interval(spec)
        };
        let longest = if self.wavelength_max > 0.0 {
            self.wavelength_max
        } else {
            spec.length()
        };
        (shortest, longest)
    }

    /// The height deviation's profile (all zeros without one).
    pub fn profile(&self, spec: &CatenarySpec) -> HeightProfile {
        let mut cosines = Vec::new();
        if self.height_rms > 0.0 {
            let (shortest, longest) = self.band(spec);
            let (f_low, f_high) = (1.0 / longest, 1.0 / shortest);
            let step = (f_high - f_low) / HARMONICS as f64;
            // Midpoint frequencies; weights S(f) df, normalised so the variance is rms^2.
            let freqs: Vec<f64> = (0..HARMONICS)
                .map(|k| f_low + (k as f64 + 0.5) * step)
                .collect();
            let weights: Vec<f64> = freqs
                .iter()
                .map(|&f| libm::pow(f, -self.psd_exponent))
                .collect();
            let total: f64 = weights.iter().sum();
            let mut rng = Pcg64Mcg::seed_from_u64(crate::noise::mix(self.seed));
            for (&f, &w) in freqs.iter().zip(&weights) {
                let u: f64 = StandardUniform.sample(&mut rng);
                // A cosine of amplitude a has variance a^2 / 2.
                let amplitude = self.height_rms * libm::sqrt(2.0 * w / total);
                cosines.push((
                    amplitude,
                    2.0 * core::f64::consts::PI * f,
                    2.0 * core::f64::consts::PI * u,
                ));
            }
        }
        HeightProfile { cosines }
    }

    /// The dropper-length errors [m], one per dropper (all zeros without them).
    pub fn length_errors(&self, droppers: usize) -> Vec<f64> {
        if self.dropper_length_std == 0.0 {
            return alloc::vec![0.0; droppers];
        }
        let mut rng = Pcg64Mcg::seed_from_u64(crate::noise::mix(self.seed ^ 0x5EED_D40B_BE12_0001));
        (0..droppers)
            .map(|_| self.dropper_length_std * crate::noise::standard_normal(&mut rng))
            .collect()
    }
}

/// The longest interval between droppers, or between a support and its nearest dropper [m].
fn longest_interval(spec: &CatenarySpec) -> f64 {
    let mut previous = 0.0;
    let mut longest: f64 = 0.0;
    for &p in spec
        .dropper_positions
        .iter()
        .chain(core::iter::once(&spec.span_length))
    {
        longest = longest.max(p - previous);
        previous = p;
    }
    longest
}

/// A drawn height deviation: delta(x) = sum of a cos(k x + phi).
#[derive(Debug, Clone, PartialEq)]
pub struct HeightProfile {
    /// (amplitude [m], wavenumber [rad/m], phase [rad]) of each cosine.
    cosines: Vec<(f64, f64, f64)>,
}

impl HeightProfile {
    /// Its (amplitude [m], wavenumber [rad/m], phase [rad]) cosines.
    pub fn cosines(&self) -> &[(f64, f64, f64)] {
        &self.cosines
    }

    /// The deviation at x [m], upward positive.
    pub fn at(&self, x: f64) -> f64 {
        self.cosines
            .iter()
            .map(|&(a, k, phi)| a * libm::cos(k * x + phi))
            .sum()
    }
}

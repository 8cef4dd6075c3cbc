//! A finite-element catenary (issue 12): messenger and contact wire as tensioned
//! Euler-Bernoulli beams in the vertical plane, tension-only droppers, clamp masses, steady
//! arms and messenger supports, pre-sag, Rayleigh damping; its static state (the dropper
//! lengths that give the contact wire its pre-sag); and a moving pantograph on it through a
//! penalty contact, integrated by Newmark's average acceleration (unconditionally stable, no
//! numerical damping), with one banded factor of the all-taut matrix a run: slack droppers and
//! the contact are low-rank corrections of it, so passages of one catenary can share it.
//!
//! Coordinates: x along the track from the first support [m], heights upward [m] with the
//! contact wire's support height at 0. The dynamics are written for displacements from the
//! static state, so gravity and the preloads of supports and droppers cancel; a dropper that
//! goes slack gives its static tension back ([`run`]).
//!
//! Rooms, one job each:
//! - [`mesh`]: nodes, degrees of freedom, element matrices, the sparse assembler;
//! - [`statics`]: the catenary at rest (dropper lengths, tensions) and its elasticity;
//! - [`irregular`]: installation irregularities (a height deviation, dropper-length errors);
//! - `assembly`: the catenary's stiffness and mass on one pattern, and products over it;
//! - `factor`: the statics' linear solver (sparse Cholesky);
//! - `band`: a run's matrices as bands, and their product with a vector;
//! - `twisted`: a run's factor and solve (a twisted L D L^T, two chains at once, and several
//!   passages' right-hand sides side by side in SIMD lanes);
//! - `slack`: slack droppers as a Woodbury correction on cached columns of the factor;
//! - [`pantograph`]: what runs on the wire (a force, a chain of masses, the paper's active
//!   pantograph and its firmware);
//! - `contact`: the penalty contact, solved by Sherman-Morrison;
//! - `newmark`: the integrator;
//! - `passage`: one passage's state and step (prepare, the shared solve, finish), and what the
//!   passages over one catenary share;
//! - [`stream`]: a passage's EN 50318 figures over stretches, taken while it runs;
//! - [`run`]: the passage loop of one passage ([`simulate_fe`]) or a pack of them
//!   ([`simulate_fe_pack`]), recording through a sink.

mod assembly;
mod band;
mod contact;
mod factor;
pub mod irregular;
pub mod mesh;
mod newmark;
pub mod pantograph;
mod passage;
pub mod run;
mod slack;
pub mod statics;
pub mod stream;
mod twisted;

use crate::error::{CoreError, Rule, above, at_least_one, non_negative, positive};

pub use irregular::Irregularity;
pub use pantograph::{ActivePantograph, Pantograph, Trailing, Train};
pub use passage::check_passage;
pub use run::{
    FeGroup, FeResult, FeRun, MAX_FE_STEPS, PACK_WIDTHS, pack_width, simulate_fe,
    simulate_fe_groups, simulate_fe_groups_statistics, simulate_fe_pack,
    simulate_fe_pack_statistics,
};
pub use statics::{StaticState, elasticity, static_state, static_state_holding};
pub use stream::{FeStatistics, StretchStatistics};

crate::schema! {
    /// A wire as a tensioned beam.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct WireSpec {
        /// mass per length [kg/m].
        mass_per_length: f64 = 1.35 => required,
        /// tension [N].
        tension: f64 = 22000.0 => required,
        /// bending stiffness EI [N m^2] (0: a string).
        bending_stiffness: f64 = 0.0 => required,
    }
}

impl WireSpec {
    /// Refuses a non-positive mass or tension and a negative bending stiffness; errors name
    /// the wire's own fields, the catenary locates them (`catenary.contact_wire.tension`).
    pub fn validate(&self) -> Result<(), CoreError> {
        positive("mass_per_length", self.mass_per_length)?;
        positive("tension", self.tension)?;
        non_negative("bending_stiffness", self.bending_stiffness)?;
        Ok(())
    }
}

/// How stiff a dropper is along its length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DropperStiffness {
    /// EA [N]: the stiffness is EA / L for its unstretched length L.
    Axial(f64),
    /// A stiffness [N/m] whatever the length.
    Fixed(f64),
}

/// The droppers, all alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropperSpec {
    /// Mass per length [kg/m], lumped half at each end.
    pub mass_per_length: f64,
    /// Stiffness when taut (slack: none).
    pub stiffness: DropperStiffness,
}

crate::schema! {
    /// The steady arm at each inner support, on the contact wire.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct SteadyArm {
        /// mass lumped on the contact wire [kg].
        mass: f64 = 1.0 => required,
        /// vertical stiffness [N/m]; its preload holds the contact wire at height 0 at rest.
        stiffness: f64 = 0.0 => required,
    }
}

impl SteadyArm {
    /// Refuses a negative mass or stiffness (named as the arm's own fields).
    pub fn validate(&self) -> Result<(), CoreError> {
        non_negative("mass", self.mass)?;
        non_negative("stiffness", self.stiffness).map(|_| ())
    }
}

crate::schema! {
    /// A hinged steady arm: a uniform bar on a hinge at the registration arm, its far end
    /// clamping the contact wire, which pulls it along its length (the stagger's pull, about
    /// 4 a T / L for a stagger of +/- a, a contact-wire tension T and spans of L).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct HingedSteadyArm {
        /// length from the hinge to the clamp [m].
        length: f64 = 1.0 => required,
        /// mass of the arm, uniform along it [kg].
        mass: f64 = 1.0 => required,
        /// pull along the arm, from the hinge towards the clamp [N].
        pull: f64 = 290.0 => required,
        /// mass at the clamp (its fitting) [kg].
        clamp_mass: f64 = 0.0 => required,
    }
}

impl HingedSteadyArm {
    /// Refuses a length that is not positive, and a negative mass, pull or clamp mass.
    pub fn validate(&self) -> Result<(), CoreError> {
        positive("length", self.length)?;
        non_negative("mass", self.mass)?;
        non_negative("pull", self.pull)?;
        non_negative("clamp_mass", self.clamp_mass).map(|_| ())
    }

    /// The mass and vertical stiffness the contact wire meets at the clamp, for small
    /// rotations: rising by w turns the arm by w / L, so its moment of inertia about the hinge,
    /// m L^2 / 3, moves as a mass m / 3 at the clamp (plus the clamp's own), and the pull P
    /// along it gains the moment arm w, a restoring force P w / L: a stiffness P / L. (The
    /// arm's weight is part of the preload that holds the wire at its height at rest.)
    pub fn steady_arm(&self) -> Result<SteadyArm, CoreError> {
        self.validate()?;
        Ok(SteadyArm {
            mass: self.mass / 3.0 + self.clamp_mass,
            stiffness: self.pull / self.length,
        })
    }
}

/// Rayleigh damping C = alpha M + beta K (K of the taut droppers: a slack one neither stiffens
/// nor damps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// alpha [1/s] and beta [s] given.
    Rayleigh {
        /// Mass-proportional coefficient [1/s].
        alpha: f64,
        /// Stiffness-proportional coefficient [s].
        beta: f64,
    },
    /// The damping ratio `ratio` at the two frequencies `f_low` and `f_high` [Hz].
    Ratio {
        /// Damping ratio (0.005 = 0.5 %).
        ratio: f64,
        /// Lower frequency [Hz].
        f_low: f64,
        /// Upper frequency [Hz].
        f_high: f64,
    },
}

impl DropperSpec {
    /// Refuses a negative mass per length and a non-positive stiffness (the dropper's own
    /// names: `mass_per_length`, `axial_stiffness` or `stiffness`).
    pub fn validate(&self) -> Result<(), CoreError> {
        non_negative("mass_per_length", self.mass_per_length)?;
        match self.stiffness {
            DropperStiffness::Axial(ea) => positive("axial_stiffness", ea),
            DropperStiffness::Fixed(k) => positive("stiffness", k),
        }
        .map(|_| ())
    }
}

impl Damping {
    /// Refuses negative coefficients or ratio, non-positive frequencies and f_high <= f_low
    /// (named as the damping table's own fields: `ratio`, `f_high`).
    pub fn validate(&self) -> Result<(), CoreError> {
        match *self {
            Damping::Rayleigh { alpha, beta } => {
                non_negative("alpha", alpha)?;
                non_negative("beta", beta).map(|_| ())
            }
            Damping::Ratio {
                ratio,
                f_low,
                f_high,
            } => {
                non_negative("ratio", ratio)?;
                positive("f_low", f_low)?;
                positive("f_high", f_high)?;
                above("f_high", f_high, f_low)
            }
        }
    }

    /// (alpha [1/s], beta [s]).
    pub fn coefficients(&self) -> (f64, f64) {
        match *self {
            Damping::Rayleigh { alpha, beta } => (alpha, beta),
            Damping::Ratio {
                ratio,
                f_low,
                f_high,
            } => {
                let (w1, w2) = (
                    2.0 * core::f64::consts::PI * f_low,
                    2.0 * core::f64::consts::PI * f_high,
                );
                // zeta(w) = alpha / (2 w) + beta w / 2 equals `ratio` at w1 and w2.
                (2.0 * ratio * w1 * w2 / (w1 + w2), 2.0 * ratio / (w1 + w2))
            }
        }
    }
}

/// A simple catenary of `n_spans` equal spans between anchors at both ends.
#[derive(Debug, Clone, PartialEq)]
pub struct CatenarySpec {
    /// Span length [m].
    pub span_length: f64,
    /// Number of spans (>= 1).
    pub n_spans: usize,
    /// Messenger height above the contact wire at the supports [m].
    pub encumbrance: f64,
    /// Contact-wire sag at mid-span below its support height [m], on a parabola through the
    /// supports (the droppers hold it there at rest).
    pub presag: f64,
    /// Dropper positions within a span, from its first support [m], increasing.
    pub dropper_positions: Vec<f64>,
    /// The contact wire.
    pub contact_wire: WireSpec,
    /// The messenger wire.
    pub messenger: WireSpec,
    /// The droppers.
    pub dropper: DropperSpec,
    /// Clamp at each dropper's messenger end [kg].
    pub clamp_mass_messenger: f64,
    /// Clamp at each dropper's contact-wire end [kg].
    pub clamp_mass_contact: f64,
    /// Vertical stiffness of each inner messenger support [N/m].
    pub messenger_support_stiffness: f64,
    /// The steady arms.
    pub steady_arm: SteadyArm,
    /// The damping.
    pub damping: Damping,
    /// Largest element length [m]; nodes also sit at every support and dropper.
    pub element_length: f64,
    /// Gravity [m/s^2].
    pub gravity: f64,
    /// Installation irregularities, drawn from their seed (none by default).
    pub irregularity: Irregularity,
}

/// Most elements a model may have (each wire), so a typo cannot ask for gigabytes.
pub const MAX_ELEMENTS: f64 = 200_000.0;

impl CatenarySpec {
    /// Length of the whole model [m].
    pub fn length(&self) -> f64 {
        self.span_length * self.n_spans as f64
    }

    /// Support positions [m] (n_spans + 1; the first and last are the anchors).
    pub fn support_positions(&self) -> impl Iterator<Item = f64> + '_ {
        (0..=self.n_spans).map(|i| i as f64 * self.span_length)
    }

    /// Dropper positions along the model [m].
    pub fn dropper_x(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.n_spans).flat_map(move |s| {
            self.dropper_positions
                .iter()
                .map(move |p| s as f64 * self.span_length + p)
        })
    }

    /// The static contact-wire height the droppers hold at x [m]: the pre-sag parabola.
    pub fn presag_height(&self, x: f64) -> f64 {
        let l = self.span_length;
        let xi = x - libm::floor(x / l) * l;
        -4.0 * self.presag * xi * (l - xi) / (l * l)
    }

    /// Checks every field; the error names it, located in `catenary`.
    pub fn validate(&self) -> Result<(), CoreError> {
        self.check().map_err(|e| e.within("catenary"))
    }

    /// [`CatenarySpec::validate`] with the errors naming the catenary's own fields.
    fn check(&self) -> Result<(), CoreError> {
        positive("span_length", self.span_length)?;
        at_least_one("n_spans", self.n_spans as u64)?;
        positive("encumbrance", self.encumbrance)?;
        non_negative("presag", self.presag)?;
        if self.presag >= self.encumbrance {
            return Err(CoreError::new(
                "presag",
                self.presag,
                Rule::Between {
                    low: 0.0,
                    high: self.encumbrance,
                },
            ));
        }
        let mut previous = 0.0;
        for (i, &p) in self.dropper_positions.iter().enumerate() {
            if !(p > 0.0 && p < self.span_length) {
                return Err(CoreError::at(
                    "dropper_positions",
                    i,
                    p,
                    Rule::Between {
                        low: 0.0,
                        high: self.span_length,
                    },
                ));
            }
            if i > 0 && p <= previous {
                return Err(CoreError::at(
                    "dropper_positions",
                    i,
                    p,
                    Rule::Increasing { previous },
                ));
            }
            previous = p;
        }
        for (name, w) in [
            ("contact_wire", &self.contact_wire),
            ("messenger", &self.messenger),
        ] {
            w.validate().map_err(|e| e.within(name))?;
        }
        self.dropper.validate().map_err(|e| e.within("dropper"))?;
        non_negative("clamp_mass_messenger", self.clamp_mass_messenger)?;
        non_negative("clamp_mass_contact", self.clamp_mass_contact)?;
        non_negative(
            "messenger_support_stiffness",
            self.messenger_support_stiffness,
        )?;
        self.steady_arm
            .validate()
            .map_err(|e| e.within("steady_arm"))?;
        self.damping.validate().map_err(|e| e.within("damping"))?;
        positive("element_length", self.element_length)?;
        let elements = self.length() / self.element_length;
        if elements > MAX_ELEMENTS {
            return Err(CoreError::new(
                "element_length",
                self.element_length,
                Rule::AtLeast {
                    limit: self.length() / MAX_ELEMENTS,
                },
            ));
        }
        non_negative("gravity", self.gravity)?;
        self.irregularity
            .validate(self)
            .map_err(|e| e.within("irregularity"))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rayleigh_from_a_ratio_gives_that_ratio_at_both_frequencies() {
        let d = Damping::Ratio {
            ratio: 0.005,
            f_low: 1.0,
            f_high: 20.0,
        };
        let (a, b) = d.coefficients();
        for f in [1.0, 20.0] {
            let w = 2.0 * core::f64::consts::PI * f;
            assert!((a / (2.0 * w) + b * w / 2.0 - 0.005).abs() < 1e-15);
        }
    }

    #[test]
    fn a_hinged_arm_swings_as_its_mass_and_stiffness_at_the_clamp_do() {
        // The bar itself, a small swing about its hinge, J theta'' = -P L sin(theta) with the
        // pull P horizontal at the clamp, integrated; its period against the clamp's
        // 2 pi sqrt(mass / stiffness).
        let arm = HingedSteadyArm {
            length: 1.2,
            mass: 1.5,
            pull: 300.0,
            clamp_mass: 0.0,
        };
        let at_clamp = arm.steady_arm().unwrap();
        let j = arm.mass * arm.length * arm.length / 3.0;
        let dt = 1e-5;
        let mut y = nalgebra::Vector2::new(1e-3, 0.0);
        let mut crossings = alloc::vec::Vec::new();
        for k in 0..200_000 {
            let next = crate::integrate::rk4_step(0.0, dt, &y, |_, y| {
                nalgebra::Vector2::new(y[1], -arm.pull * arm.length * libm::sin(y[0]) / j)
            });
            if y[0] > 0.0 && next[0] <= 0.0 {
                // Linear interpolation of the downward zero crossing.
                crossings.push((k as f64 + y[0] / (y[0] - next[0])) * dt);
            }
            y = next;
        }
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let expected = 2.0 * core::f64::consts::PI * libm::sqrt(at_clamp.mass / at_clamp.stiffness);
        assert!(
            (period / expected - 1.0).abs() < 1e-6,
            "{period} vs {expected}"
        );
        assert_eq!(at_clamp.stiffness, 250.0);
        let bad = HingedSteadyArm { length: 0.0, ..arm }
            .steady_arm()
            .unwrap_err();
        assert!(
            bad.to_string().starts_with("length must be finite and > 0"),
            "{bad}"
        );
    }
}

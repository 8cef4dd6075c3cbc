//! Plausibility: values a pantograph can have but hardly ever does, usually a slip of unit
//! (360 m/s meant as km/h, 7 N/m meant as kN/m, 12000 kg meant as g). The core refuses what is
//! impossible (validate); what is only implausible it names here, and the caller warns.
//! Allocation-free: each finding is a static field, the value and the range it fell out of. As
//! with [`crate::CoreError`], the part that finds a value names its own field (`speed`) and the
//! caller adds where it keeps the part ([`Implausible::within`]: `params.speed`).

use core::fmt;

use crate::error::{Location, Segment};

/// What a value probably meant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slip {
    /// A speed in km/h given in m/s.
    SpeedInKmh,
    /// A stiffness in kN/m given in N/m.
    StiffnessInKiloNewton,
    /// A mass in g given in kg.
    MassInGrams,
    /// The catenary's stiffness or damping swings below zero once a span.
    NegativeCatenary,
    /// A negative static uplift pulls the head off the wire.
    NegativeUplift,
    /// The fault starts after the run ends.
    FaultAfterEnd,
}

/// One implausible value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Implausible {
    /// The field, as the part that found it names it, e.g. `speed` of the params.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
    /// The range a pantograph's value lies in.
    pub usual: (f64, f64),
    /// The likely slip.
    pub slip: Slip,
    location: Location,
}

impl Implausible {
    /// The same finding, one part further out: the caller keeps the part in its field `part`
    /// (`speed` within `params` is `params.speed`).
    pub const fn within(mut self, part: &'static str) -> Self {
        self.location = self.location.step(Segment::Field(part));
        self
    }

    /// The dotted path, as the user spells it (`params.speed`), as [`fmt::Display`].
    pub fn field_path(&self) -> impl fmt::Display + '_ {
        struct Path<'a>(&'a Implausible);
        impl fmt::Display for Path<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.location.write_in(f, self.0.field)
            }
        }
        Path(self)
    }
}

impl fmt::Display for Implausible {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (v, (lo, hi)) = (self.value, self.usual);
        write!(
            f,
            "{} = {v} is outside the usual {lo}..{hi}: ",
            self.field_path()
        )?;
        match self.slip {
            Slip::SpeedInKmh => write!(
                f,
                "speed is in m/s, {v} m/s = {} km/h; did you mean speed_kmh={v}?",
                v * 3.6
            ),
            Slip::StiffnessInKiloNewton => write!(
                f,
                "stiffness is in N/m; did you mean {v} kN/m = {} N/m?",
                v * 1e3
            ),
            Slip::MassInGrams => write!(f, "mass is in kg; did you mean {v} g = {} kg?", v / 1e3),
            Slip::NegativeCatenary => write!(
                f,
                "the catenary's stiffness (damping) kc0 + kc1 sin (bc0 + bc1 sin) goes below \
                 zero once a span"
            ),
            Slip::NegativeUplift => write!(f, "a negative uplift pulls the head off the wire"),
            Slip::FaultAfterEnd => write!(f, "the fault starts after t_end; the run never sees it"),
        }
    }
}

/// Train speeds of this world's high-speed lines, up to the 574.8 km/h record [m/s].
pub const USUAL_SPEED: (f64, f64) = (0.0, 160.0);
/// Catenary stiffness at the contact point [N/m].
pub const USUAL_CATENARY_STIFFNESS: (f64, f64) = (500.0, 1e5);
/// Masses of a pantograph's head and frame [kg].
pub const USUAL_MASS: (f64, f64) = (0.5, 200.0);

/// `value` outside `usual`, as a finding.
pub(crate) fn outside(
    field: &'static str,
    value: f64,
    usual: (f64, f64),
    slip: Slip,
) -> Option<Implausible> {
    (value < usual.0 || value > usual.1).then_some(Implausible {
        field,
        value,
        usual,
        slip,
        location: Location::TOP,
    })
}

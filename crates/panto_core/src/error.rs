//! The one error type of the core: every refusal names the field, the offending value and the
//! rule it broke.
//!
//! Allocation-free: the field and the parts around it are `&'static str`s (the parts added by
//! the callers as the error travels up, a fixed array of them) and the index of an array entry
//! travels beside them, so checking never formats. Text is made only when the error is
//! displayed (at the boundary: the Python binding, a firmware log).

use core::fmt;

/// What a refused value had to satisfy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// A finite number.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and >= 0.
    NonNegative,
    /// In (0, 1] (a loss of effectiveness).
    UnitInterval,
    /// Finite and <= `limit`.
    AtMost {
        /// The largest value allowed.
        limit: f64,
    },
    /// Finite and < `limit` (strictly).
    Below {
        /// The bound it must stay under.
        limit: f64,
    },
    /// A whole number in [0, `max`].
    WholeNumber {
        /// The largest value allowed.
        max: f64,
    },
    /// Finite and >= `limit`.
    AtLeast {
        /// The smallest value allowed.
        limit: f64,
    },
    /// A whole number of integration steps `dt` [s].
    WholeSteps {
        /// The step [s].
        dt: f64,
    },
    /// Breakpoint times that do not decrease: at least the one before.
    NotDecreasing {
        /// The time before it [s].
        previous: f64,
    },
    /// A breakpoint time given twice is a step; three times is one too many.
    AtMostTwice,
    /// Exactly `expected` entries (the value is the count given).
    Length {
        /// Entries needed.
        expected: usize,
    },
    /// As many entries as `other` has (the value is the count given).
    SameLength {
        /// The field whose length it must match: a field of the same part (shown with the
        /// location, as the refused field is).
        other: &'static str,
        /// That field's length.
        len: usize,
    },
    /// At least one entry.
    NotEmpty,
    /// A symmetric matrix: entries (row, col) and (col, row) differ by the value.
    Symmetric {
        /// Row of the worst pair.
        row: usize,
        /// Column of the worst pair.
        col: usize,
    },
    /// A positive definite matrix (its Cholesky factorisation failed).
    PositiveDefinite,
    /// The recording fits the budget; the value is the record_every that broke it.
    RecordingBudget {
        /// Bytes the recording would take.
        bytes: u64,
        /// Samples it would hold.
        samples: u64,
        /// The budget [bytes].
        budget: u64,
    },
    /// Strictly more than the entry before (`previous`).
    Increasing {
        /// The entry before it.
        previous: f64,
    },
    /// Strictly between `low` and `high`.
    Between {
        /// The bound below.
        low: f64,
        /// The bound above.
        high: f64,
    },
    /// A dropper that holds the contact wire at rest: the pre-sag asked for would need it to
    /// push (the value is the tension it would need [N]).
    TautAtRest,
    /// A dropper whose drawn length error leaves it slack at rest (its index, the error [m]).
    SlackAtRest { dropper: f64, error: f64 },
    /// A drawn height deviation that a dropper would have to push to hold (its index, the
    /// tension it would need [N]).
    HeightNotHeld { dropper: f64, tension: f64 },
    /// A window holding at least one sample; the value is the window's start [s].
    SamplesInWindow {
        /// The window's end [s].
        t_to: f64,
    },
    /// A stretch that every pantograph of the train runs through whole; the value is the
    /// stretch's start [m].
    RunThrough {
        /// The trailing pantograph that does not (counted from 1), and the track it runs
        /// over [m].
        trailing: usize,
        from_x: f64,
        to_x: f64,
    },
}

/// Most parts a field can sit in ([`CoreError::within`], [`CoreError::at_index`] steps), e.g.
/// `fault`, `bias_sinusoids`, `[1]` of `fault.bias_sinusoids[1].omega`. Deeper locations keep
/// their innermost parts and show `…` for the rest.
pub const MAX_DEPTH: usize = 3;

/// One step of a location: a field of a struct, or an entry of a list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// The field of that name (e.g. `controller`).
    Field(&'static str),
    /// The entry of that index (e.g. the `[1]` of `bias_sinusoids[1]`).
    Entry(usize),
}

/// Where a refused field sits: the parts around it, added by the callers as the error travels
/// up. Allocation-free (a fixed array of static segments). Also where a plausibility finding
/// sits ([`crate::plausible::Implausible`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Location {
    /// Innermost first: `within` pushes, so a step costs no shift.
    steps: [Segment; MAX_DEPTH],
    /// Steps added (more than `MAX_DEPTH` when the outermost were dropped).
    depth: u8,
    /// Index of the offending entry of the field itself, or `NO_INDEX` (kept here, in the
    /// array's padding, so that the error stays within clippy's 128 bytes).
    index: u32,
}

const NO_INDEX: u32 = u32::MAX;

impl Location {
    /// At the top: no parts, no index.
    pub(crate) const TOP: Location = Location {
        steps: [Segment::Field(""); MAX_DEPTH],
        depth: 0,
        index: NO_INDEX,
    };

    /// One part further out.
    pub(crate) const fn step(mut self, s: Segment) -> Self {
        let d = self.depth as usize;
        if d < MAX_DEPTH {
            self.steps[d] = s;
        }
        self.depth = self.depth.saturating_add(1);
        self
    }

    /// The parts kept, outermost first.
    fn parts(&self) -> impl DoubleEndedIterator<Item = Segment> + '_ {
        let kept = (self.depth as usize).min(MAX_DEPTH);
        self.steps[..kept].iter().rev().copied()
    }

    /// `name`, a field of the innermost part, with the parts before it.
    pub(crate) fn write_in(&self, out: &mut impl fmt::Write, name: &str) -> fmt::Result {
        let mut first = true;
        if self.depth as usize > MAX_DEPTH {
            out.write_str("…")?;
            first = false;
        }
        for s in self.parts() {
            match s {
                Segment::Field(f) => {
                    if !first {
                        out.write_char('.')?;
                    }
                    out.write_str(f)?;
                }
                Segment::Entry(i) => write!(out, "[{i}]")?,
            }
            first = false;
        }
        if !first {
            out.write_char('.')?;
        }
        out.write_str(name)
    }
}

/// Why the core refused an input.
///
/// The part that checks a value names only its own field (`gamma1`, `rho_values` with an
/// index); each caller adds the place it keeps the part as the error travels up
/// ([`CoreError::within`], [`CoreError::at_index`]), as pydantic-core's
/// `with_prefix_location` does. The path the user sees is written only when the error is
/// shown: `controller.gains.gamma1`, `fault.rho_values[2]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreError {
    /// The field, as the part that checked it names it, e.g. `m1` of the params. `a / b` names
    /// a quotient of two of the part's fields (the location is written before each). A field
    /// may also be a whole dotted path, as one segment (the FE module's still are).
    pub field: &'static str,
    /// The offending value (a count for length rules, NaN where no number applies).
    pub value: f64,
    /// The rule the value broke.
    pub rule: Rule,
    location: Location,
}

impl CoreError {
    /// `field` broke `rule` with `value`.
    pub const fn new(field: &'static str, value: f64, rule: Rule) -> Self {
        CoreError {
            field,
            value,
            rule,
            location: Location::TOP,
        }
    }

    /// Entry `index` of array `field` broke `rule` with `value`.
    pub const fn at(field: &'static str, index: usize, value: f64, rule: Rule) -> Self {
        let mut e = CoreError::new(field, value, rule);
        // An index past u32 would need a 32 GB array of f64; it is shown saturated.
        e.location.index = if index < NO_INDEX as usize {
            index as u32
        } else {
            NO_INDEX - 1
        };
        e
    }

    /// The same error, one part further out: the caller keeps the part that refused in its
    /// field `part` (`gamma1` within `gains` is `gains.gamma1`).
    pub const fn within(mut self, part: &'static str) -> Self {
        self.location = self.location.step(Segment::Field(part));
        self
    }

    /// The same error, one part further out: the part that refused is entry `index` of the
    /// caller's list (then [`CoreError::within`] the list's name: `bias_sinusoids[1].omega`).
    pub const fn at_index(mut self, index: usize) -> Self {
        self.location = self.location.step(Segment::Entry(index));
        self
    }

    /// Index of the offending entry, if the field is an array.
    pub const fn index(&self) -> Option<usize> {
        match self.location.index {
            NO_INDEX => None,
            i => Some(i as usize),
        }
    }

    /// The parts around the field, outermost first (`controller`, `gains` for
    /// `controller.gains.gamma1`; empty for a scenario's own `dt`).
    pub fn location(&self) -> impl DoubleEndedIterator<Item = Segment> + '_ {
        self.location.parts()
    }

    /// `name`, a field of the part that refused, with the location before it.
    fn write_in(&self, out: &mut impl fmt::Write, name: &str) -> fmt::Result {
        self.location.write_in(out, name)
    }

    /// The field path with the index filled in, written to `out` (e.g. `fault.rho_values[2]`).
    pub fn write_field(&self, out: &mut impl fmt::Write) -> fmt::Result {
        for (k, name) in self.field.split(" / ").enumerate() {
            if k > 0 {
                out.write_str(" / ")?;
            }
            self.write_in(out, name)?;
        }
        match self.index() {
            Some(i) => write!(out, "[{i}]"),
            None => Ok(()),
        }
    }

    /// The path with the index filled in, as [`fmt::Display`].
    pub fn field_path(&self) -> impl fmt::Display + '_ {
        struct Path<'a>(&'a CoreError);
        impl fmt::Display for Path<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.write_field(f)
            }
        }
        Path(self)
    }

    /// A sibling field (e.g. the `other` of [`Rule::SameLength`]) with the location, as
    /// [`fmt::Display`].
    fn sibling(&self, name: &'static str) -> impl fmt::Display + '_ {
        struct Sibling<'a>(&'a CoreError, &'static str);
        impl fmt::Display for Sibling<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.write_in(f, self.1)
            }
        }
        Sibling(self, name)
    }
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write_field(f)?;
        let v = self.value;
        match self.rule {
            Rule::Finite => write!(f, " must be finite, got {v:?}"),
            Rule::Positive => write!(f, " must be finite and > 0, got {v:?}"),
            Rule::NonNegative => write!(f, " must be finite and >= 0, got {v:?}"),
            Rule::UnitInterval => write!(f, " must be in (0, 1], got {v:?}"),
            Rule::AtMost { limit } => write!(f, " must be <= {limit:?}, got {v:?}"),
            Rule::Below { limit } => write!(f, " must be < {limit:?}, got {v:?}"),
            Rule::AtLeast { limit } => write!(f, " must be >= {limit:?}, got {v:?}"),
            Rule::WholeNumber { max } => {
                write!(f, " must be a whole number from 0 to {max:?}, got {v:?}")
            }
            Rule::WholeSteps { dt } => {
                write!(f, " must be a whole number of steps dt = {dt:?}, got {v:?}")
            }
            Rule::NotDecreasing { previous } => {
                write!(f, " must not decrease, got {v:?} after {previous:?}")
            }
            Rule::AtMostTwice => write!(
                f,
                " must not give a time more than twice (twice makes a step), got {v:?} a third \
                 time"
            ),
            Rule::Length { expected } => write!(f, " must have {expected} entries, got {v}"),
            Rule::SameLength { other, len } => write!(
                f,
                " must have as many entries as {} ({len}), got {v}",
                self.sibling(other)
            ),
            Rule::NotEmpty => write!(f, " must have at least one entry, got {v}"),
            Rule::Symmetric { row, col } => write!(
                f,
                " must be symmetric, but entries ({row},{col}) and ({col},{row}) differ by {v:e}"
            ),
            Rule::PositiveDefinite => write!(f, " must be positive definite (Cholesky failed)"),
            Rule::RecordingBudget {
                bytes,
                samples,
                budget,
            } => write!(
                f,
                ": the recording would take {bytes} bytes ({samples} samples), over the budget \
                 of {budget} bytes; raise record_every (now {v}) or shorten t_end"
            ),
            Rule::Increasing { previous } => {
                write!(f, " must increase, got {v:?} after {previous:?}")
            }
            Rule::Between { low, high } => {
                write!(
                    f,
                    " must lie strictly between {low:?} and {high:?}, got {v:?}"
                )
            }
            Rule::TautAtRest => write!(
                f,
                ": at rest this dropper would have to push ({v:?} N of tension): the pre-sag \
                 or the masses asked for cannot hang from it"
            ),
            Rule::SlackAtRest { dropper, error } => write!(
                f,
                " = {v:?} drew a length error of {error:?} m for dropper {dropper} (counted from \
                 0 along the line), which leaves it slack at rest: give a smaller spread or \
                 another seed"
            ),
            Rule::HeightNotHeld { dropper, tension } => write!(
                f,
                " = {v:?} m drew a deviation that dropper {dropper} (counted from 0 along the \
                 line) would have to push to hold at rest ({tension:?} N of tension): it bends \
                 the wire between droppers more than their tension holds; give a smaller rms, \
                 longer wavelengths or another seed"
            ),
            Rule::SamplesInWindow { t_to } => {
                write!(f, ": no samples between t_from = {v:?} and t_to = {t_to:?}")
            }
            Rule::RunThrough {
                trailing,
                from_x,
                to_x,
            } => write!(
                f,
                " (from {v:?} m) is not run through whole by trailing pantograph {trailing}, \
                 which runs from {from_x:?} m to {to_x:?} m: choose a stretch every pantograph \
                 runs through"
            ),
        }
    }
}

impl core::error::Error for CoreError {}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::new(field, value, Rule::Finite))
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::new(field, value, Rule::Positive))
    }
}

/// Checks that `value` is finite and >= 0.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(CoreError::new(field, value, Rule::NonNegative))
    }
}

/// Checks that `value` is at least `limit` (a window's end, a time constant the step holds).
pub(crate) fn at_least(field: &'static str, value: f64, limit: f64) -> Result<(), CoreError> {
    if value >= limit {
        Ok(())
    } else {
        Err(CoreError::new(field, value, Rule::AtLeast { limit }))
    }
}

/// Checks that `value` is above `previous` (the upper end of a band).
#[cfg(feature = "std")]
pub(crate) fn above(field: &'static str, value: f64, previous: f64) -> Result<(), CoreError> {
    if value > previous {
        Ok(())
    } else {
        Err(CoreError::new(field, value, Rule::Increasing { previous }))
    }
}

/// Checks that a count is at least one (a cadence, a number of spans, a byte budget).
#[cfg(feature = "alloc")]
pub(crate) fn at_least_one(field: &'static str, count: u64) -> Result<(), CoreError> {
    if count >= 1 {
        Ok(())
    } else {
        Err(CoreError::new(
            field,
            count as f64,
            Rule::AtLeast { limit: 1.0 },
        ))
    }
}

/// Checks that every entry of `values` is finite; the error names the first bad index.
pub(crate) fn all_finite(field: &'static str, values: &[f64]) -> Result<(), CoreError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(CoreError::at(field, i, values[i], Rule::Finite)),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use std::string::{String, ToString};

    use super::*;

    fn path(e: &CoreError) -> String {
        e.field_path().to_string()
    }

    #[test]
    fn callers_prefix_the_location_as_the_error_travels_up() {
        let e = CoreError::new("gamma1", 0.0, Rule::Positive);
        assert_eq!(path(&e), "gamma1");
        let e = e.within("gains").within("controller");
        assert_eq!(path(&e), "controller.gains.gamma1");
        assert_eq!(
            e.location().collect::<std::vec::Vec<_>>(),
            [Segment::Field("controller"), Segment::Field("gains")]
        );
        assert_eq!(e.field, "gamma1");
        assert_eq!(
            e.to_string(),
            "controller.gains.gamma1 must be finite and > 0, got 0.0"
        );
    }

    #[test]
    fn an_index_goes_on_the_leaf_or_on_a_list_entry() {
        let e = CoreError::at("rho_values", 2, 1.5, Rule::UnitInterval).within("fault");
        assert_eq!(
            (path(&e), e.index()),
            ("fault.rho_values[2]".into(), Some(2))
        );
        let e = CoreError::new("omega", f64::INFINITY, Rule::Finite)
            .at_index(1)
            .within("bias_sinusoids")
            .within("fault");
        assert_eq!(path(&e), "fault.bias_sinusoids[1].omega");
        assert_eq!(e.index(), None);
        assert_eq!(path(&CoreError::at("x0", 3, 0.0, Rule::Finite)), "x0[3]");
    }

    #[test]
    fn a_quotient_and_a_sibling_field_get_the_location_too() {
        let e = CoreError::new("power / sample_time", f64::INFINITY, Rule::Finite);
        assert_eq!(path(&e), "power / sample_time");
        assert_eq!(path(&e.within("noise")), "noise.power / noise.sample_time");
        let e = CoreError::new(
            "rho_values",
            1.0,
            Rule::SameLength {
                other: "rho_times",
                len: 2,
            },
        )
        .within("fault");
        assert_eq!(
            e.to_string(),
            "fault.rho_values must have as many entries as fault.rho_times (2), got 1"
        );
    }

    #[test]
    fn a_whole_dotted_path_is_one_segment() {
        let e = CoreError::at("pantograph.stiffness", 0, 0.0, Rule::Positive);
        assert_eq!(path(&e), "pantograph.stiffness[0]");
    }

    #[test]
    fn a_location_deeper_than_the_array_keeps_its_innermost_parts() {
        let mut e = CoreError::new("a", 0.0, Rule::Finite);
        for part in ["b", "c", "d", "e"] {
            e = e.within(part);
        }
        assert_eq!(path(&e), "….d.c.b.a");
    }

    #[test]
    fn the_error_stays_small() {
        // Under clippy's result_large_err threshold (128 bytes): it is returned everywhere.
        assert!(core::mem::size_of::<CoreError>() < 128);
    }
}

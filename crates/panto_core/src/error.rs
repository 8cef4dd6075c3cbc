//! The one error type of the core: every refusal names the field, the offending value and the
//! rule it broke.
//!
//! Allocation-free: the field is a `&'static str` and the index of an array entry travels
//! beside it, so checking never formats. Text is made only when the error is displayed (at the
//! boundary: the Python binding, a firmware log).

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
        /// The field whose length it must match.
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
    /// A window holding at least one sample; the value is the window's start [s].
    SamplesInWindow {
        /// The window's end [s].
        t_to: f64,
    },
}

/// Why the core refused an input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreError {
    /// Dotted field path as the user spells it, e.g. `params.m1`. Where an entry of an array is
    /// meant, `index` gives it: it replaces a `[]` in the path, or is appended as `[i]`.
    pub field: &'static str,
    /// Index of the offending entry, if the field is an array.
    pub index: Option<usize>,
    /// The offending value (a count for length rules, NaN where no number applies).
    pub value: f64,
    /// The rule the value broke.
    pub rule: Rule,
}

impl CoreError {
    /// `field` broke `rule` with `value`.
    pub const fn new(field: &'static str, value: f64, rule: Rule) -> Self {
        CoreError {
            field,
            index: None,
            value,
            rule,
        }
    }

    /// Entry `index` of array `field` broke `rule` with `value`.
    pub const fn at(field: &'static str, index: usize, value: f64, rule: Rule) -> Self {
        CoreError {
            field,
            index: Some(index),
            value,
            rule,
        }
    }

    /// The field path with the index filled in, written to `out` (e.g. `fault.rho_values[2]`).
    pub fn write_field(&self, out: &mut impl fmt::Write) -> fmt::Result {
        match (self.index, self.field.split_once("[]")) {
            (Some(i), Some((head, tail))) => write!(out, "{head}[{i}]{tail}"),
            (Some(i), None) => write!(out, "{}[{i}]", self.field),
            (None, _) => out.write_str(self.field),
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
            Rule::WholeSteps { dt } => {
                write!(f, " must be a whole number of steps dt = {dt:?}, got {v:?}")
            }
            Rule::NotDecreasing { previous } => {
                write!(f, " must not decrease, got {v:?} after {previous:?}")
            }
            Rule::AtMostTwice => write!(
                f,
                " = {v:?} repeats a time twice already (one repeat makes a step), got a third"
            ),
            Rule::Length { expected } => write!(f, " must have {expected} entries, got {v}"),
            Rule::SameLength { other, len } => {
                write!(f, " must have as many entries as {other} ({len}), got {v}")
            }
            Rule::NotEmpty => write!(f, " needs at least one entry, got {v}"),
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
            Rule::SamplesInWindow { t_to } => {
                write!(f, ": no samples between t_from = {v:?} and t_to = {t_to:?}")
            }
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

/// Checks that every entry of `values` is finite; the error names the first bad index.
pub(crate) fn all_finite(field: &'static str, values: &[f64]) -> Result<(), CoreError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(CoreError::at(field, i, values[i], Rule::Finite)),
        None => Ok(()),
    }
}

//! The one error type of the core: every refusal names the field and the offending value.

use alloc::string::String;
use core::fmt;

/// Why the core refused an input.
#[derive(Debug, Clone, PartialEq)]
pub enum CoreError {
    /// A field has a value outside its domain.
    InvalidValue {
        /// Dotted field name as the user sees it, e.g. `params.m1` or `fault.rho_values[2]`.
        field: String,
        /// The offending value.
        value: f64,
        /// What the value must satisfy.
        expected: &'static str,
    },
    /// A structural problem (array lengths, ordering) described in words.
    Invalid {
        /// Dotted field name.
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl CoreError {
    pub(crate) fn value(field: impl Into<String>, value: f64, expected: &'static str) -> Self {
        CoreError::InvalidValue {
            field: field.into(),
            value,
            expected,
        }
    }

    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        CoreError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The field the error is about.
    pub fn field(&self) -> &str {
        match self {
            CoreError::InvalidValue { field, .. } | CoreError::Invalid { field, .. } => field,
        }
    }
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CoreError::InvalidValue {
                field,
                value,
                expected,
            } => {
                write!(f, "{field} must be {expected}, got {value:?}")
            }
            CoreError::Invalid { field, message } => write!(f, "{field}: {message}"),
        }
    }
}

impl core::error::Error for CoreError {}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::value(field, value, "finite"))
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::value(field, value, "finite and > 0"))
    }
}

/// Checks that `value` is finite and >= 0.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(CoreError::value(field, value, "finite and >= 0"))
    }
}

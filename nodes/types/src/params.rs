//! The interface between a node library's parameter struct and the ROS 2 plumbing.
//!
//! Each node library defines one parameter struct (serde, `#[serde(deny_unknown_fields,
//! default)]`, `Default` as the only place defaults are written) and implements
//! [`NodeParameters`]. The ROS plumbing (`folla_ros`) merges defaults, parameter files and
//! `-p` overrides into it, calls [`NodeParameters::validate`], and serves the result to
//! `ros2 param`; the headless runner does the same merge without DDS.

use serde::{de::DeserializeOwned, Serialize};
use thiserror::Error;

/// A parameter value that is well-typed but unacceptable (out of range, inconsistent).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("parameter `{name}`: {reason}")]
pub struct ParamError {
    /// Parameter name as it appears in the YAML file (nested names joined with `.`).
    pub name: String,
    /// Why the value is refused, e.g. "must be > 0 (got -1.0)".
    pub reason: String,
}

impl ParamError {
    pub fn new(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            reason: reason.into(),
        }
    }
}

/// A node's typed parameters.
pub trait NodeParameters: Serialize + DeserializeOwned + Default + Clone {
    /// Checks ranges and consistency; the first problem found is returned.
    fn validate(&self) -> Result<(), ParamError>;
}

/// Helper for `validate()`: refuses a value that is not finite or not within `[lo, hi]`.
pub fn check_range(name: &str, value: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            format!("must be within [{lo}, {hi}] (got {value})"),
        ))
    }
}

/// Helper for `validate()`: refuses a value that is not finite and strictly positive.
pub fn check_positive(name: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            format!("must be a finite number > 0 (got {value})"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_helpers_name_the_parameter() {
        assert!(check_range("tau", 0.2, 0.01, 1.0).is_ok());
        let e = check_range("tau", f64::NAN, 0.01, 1.0).unwrap_err();
        assert_eq!(e.name, "tau");
        let e = check_positive("v_max", -1.0).unwrap_err();
        assert!(e.to_string().contains("v_max") && e.to_string().contains("-1"));
    }
}

//! Errors of the model and kinematics layer. Each names the offending item.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    #[error("cannot read {path}: {reason}")]
    Io { path: String, reason: String },
    #[error("malformed URDF {path}: {reason}")]
    MalformedUrdf { path: String, reason: String },
    #[error("malformed robot file {path}: {reason}")]
    MalformedRobot { path: String, reason: String },
    #[error("model {0} was loaded from its URDF alone: load its robot file (models/<robot>/robot.toml) for its legs, soles and sensors")]
    NoRobotFile(String),
    #[error("malformed posture file {path}: {reason}")]
    MalformedPosture { path: String, reason: String },
    #[error("unknown frame '{0}'")]
    UnknownFrame(String),
    #[error("unknown joint '{0}'")]
    UnknownJoint(String),
    #[error("{what} has length {got}, expected {expected}")]
    WrongLength { what: String, got: usize, expected: usize },
    #[error("{what} has a non-finite value ({value}) at index {index}")]
    NonFinite { what: String, index: usize, value: f64 },
    #[error("{what}: the base quaternion has zero norm")]
    ZeroQuaternion { what: String },
}

/// A TOML error with the line it is on and the table that line is in, so
/// that the message names the key.
pub(crate) fn describe_toml(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().trim().replace('\n', "; ");
    let Some(span) = e.span() else { return message };
    let line_no = line_of(text, span.start);
    let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
    let table = text
        .lines()
        .take(line_no)
        .filter(|l| l.trim_start().starts_with('['))
        .last()
        .map(|l| format!(" in {}", l.trim()));
    format!("{message} (line {line_no}{}: `{line}`)", table.unwrap_or_default())
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Checks that `v` has `expected` entries, all finite.
pub fn check_vector(what: &str, v: &[f64], expected: usize) -> Result<(), ModelError> {
    if v.len() != expected {
        return Err(ModelError::WrongLength {
            what: what.to_string(),
            got: v.len(),
            expected,
        });
    }
    if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(ModelError::NonFinite {
            what: what.to_string(),
            index,
            value,
        });
    }
    Ok(())
}

/// A setting's value in [lo, hi], or the error naming `table.key`.
pub(crate) fn check(table: &str, key: &str, v: f64, lo: f64, hi: f64) -> Result<(), String> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(format!("{table}.{key} = {v} must be in [{lo}, {hi}]"))
    }
}

/// A setting's value in (0, hi], or the error naming `table.key`.
pub(crate) fn check_positive(table: &str, key: &str, v: f64, hi: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err(format!("{table}.{key} = {v} must be in (0, {hi}]"))
    }
}

/// A filter's time constant, s, in [dt, hi] for the 5 ms control period dt:
/// each filter takes one explicit step per period, which overshoots below
/// one period and diverges below half of one.
pub(crate) fn check_time_constant(table: &str, key: &str, v: f64, hi: f64) -> Result<(), String> {
    let dt = crate::gait::CONTROL_PERIOD;
    if v.is_finite() && (dt..=hi).contains(&v) {
        Ok(())
    } else {
        Err(format!("{table}.{key} = {v} s must be in [{dt}, {hi}]: a filter stepped once per {dt} s control period overshoots below one period"))
    }
}

//! Errors of the core: invalid parameters (bad input) and numerical failures.

use thiserror::Error;

/// A parameter outside its allowed range, named by its path (`aircraft.mass_kg`).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid parameter `{field}` = {value}: allowed {allowed}")]
pub struct ParamError {
    /// Dotted path of the field, e.g. `wind.mean_speed_m_s`.
    pub field: String,
    /// The offending value, formatted.
    pub value: String,
    /// What is allowed, e.g. `(0, 100] kg`.
    pub allowed: String,
}

impl ParamError {
    pub fn new(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Every error the core can return.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The state became non-finite; the simulation refuses to go on rather than emit NaN.
    #[error("simulation diverged at t = {t_s} s: {what}")]
    Diverged { t_s: f64, what: String },
}

/// Checks that `value` is finite and lies in `[lo, hi]`; names `field` otherwise.
pub fn check_range(
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<(), ParamError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            value,
            format!("a finite value in [{lo}, {hi}] {unit}"),
        ))
    }
}

/// Checks that `value` is finite and strictly positive, at most `hi`.
pub fn check_positive(field: &str, value: f64, hi: f64, unit: &str) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 && value <= hi {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            value,
            format!("a finite value in (0, {hi}] {unit}"),
        ))
    }
}

/// Checks that `value` is finite and strictly negative, at least `lo`.
pub fn check_negative(field: &str, value: f64, lo: f64, unit: &str) -> Result<(), ParamError> {
    if value.is_finite() && value < 0.0 && value >= lo {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            value,
            format!("a finite value in [{lo}, 0) {unit}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_error_names_field_value_and_range() {
        let e = check_range("aircraft.mass_kg", -1.0, 0.1, 20.0, "kg")
            .expect_err("-1 kg is out of range");
        assert_eq!(e.field, "aircraft.mass_kg");
        let msg = e.to_string();
        assert!(
            msg.contains("aircraft.mass_kg") && msg.contains("-1") && msg.contains("[0.1, 20] kg"),
            "{msg}"
        );
        assert!(check_range("x", f64::NAN, 0.0, 1.0, "m").is_err());
        assert!(check_positive("x", 0.0, 1.0, "m").is_err());
        assert!(check_negative("x", -0.5, -1.0, "1/s").is_ok());
    }
}

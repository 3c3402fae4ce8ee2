//! Errors of the core: invalid parameters (bad input) and numerical failures.

use thiserror::Error;

/// A parameter outside its allowed range, named by its path (`aircraft.mass_kg`).
///
/// A derived check (one that relates several fields, e.g. the stall speed against the launch
/// speed) names the other fields it read in `inputs`, so that the message names every field
/// the user may have to change.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "invalid parameter `{field}` = {value}: allowed {allowed}{}",
    Self::inputs_text(inputs)
)]
pub struct ParamError {
    /// Dotted path of the field, e.g. `wind.mean_speed_m_s`.
    pub field: String,
    /// The offending value, formatted.
    pub value: String,
    /// What is allowed, e.g. `(0, 100] kg`.
    pub allowed: String,
    /// The other fields a derived check read: (dotted path, value), in the same frame as
    /// `field` (both are prefixed by [`ParamError::within`]).
    pub inputs: Vec<(String, String)>,
}

impl ParamError {
    pub fn new(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
            inputs: Vec::new(),
        }
    }

    /// The error of a derived check on `field` that also read the fields `inputs` (dotted
    /// path, value).
    pub fn derived<P: AsRef<str>, V: ToString>(
        field: impl Into<String>,
        value: impl ToString,
        allowed: impl Into<String>,
        inputs: &[(P, V)],
    ) -> Self {
        Self {
            inputs: inputs
                .iter()
                .map(|(path, v)| (path.as_ref().to_owned(), v.to_string()))
                .collect(),
            ..Self::new(field, value, allowed)
        }
    }

    /// The error with one more field its check read (dotted path, value; see `inputs`).
    #[must_use]
    pub fn with_input(mut self, path: impl Into<String>, value: impl ToString) -> Self {
        self.inputs.push((path.into(), value.to_string()));
        self
    }

    /// The same error seen from the struct that holds the failing one as `prefix`: every path
    /// gains `prefix.` in front (`slide.mass_kg` within `ground_station` is
    /// `ground_station.slide.mass_kg`).
    #[must_use]
    pub fn within(mut self, prefix: &str) -> Self {
        self.field = format!("{prefix}.{}", self.field);
        for (path, _) in &mut self.inputs {
            *path = format!("{prefix}.{path}");
        }
        self
    }

    /// The same error with a leading `from.` of every path replaced by `to.` (the options call
    /// the task's `mission` `params`).
    #[must_use]
    pub fn renamed_prefix(mut self, from: &str, to: &str) -> Self {
        let rename = |path: &mut String| {
            if let Some(rest) = path.strip_prefix(from).and_then(|r| r.strip_prefix('.')) {
                *path = format!("{to}.{rest}");
            }
        };
        rename(&mut self.field);
        for (path, _) in &mut self.inputs {
            rename(path);
        }
        self
    }

    fn inputs_text(inputs: &[(String, String)]) -> String {
        if inputs.is_empty() {
            return String::new();
        }
        let named: Vec<String> = inputs
            .iter()
            .map(|(path, v)| format!("`{path}` = {v}"))
            .collect();
        format!(" (derived from {})", named.join(", "))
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
        let e = check_range("aircraft.mass_kg", -1.0, 0.1, 20.0, "kg").expect_err("out of range");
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

    #[test]
    fn a_derived_error_names_its_inputs_and_every_path_takes_the_prefix() {
        let e = ParamError::derived(
            "slide.target_speed_m_s",
            9.0,
            "at least the stall speed",
            &[("aircraft.airframe.mass_kg", 2.4)],
        )
        .within("sim");
        assert_eq!(e.field, "sim.slide.target_speed_m_s");
        let msg = e.to_string();
        assert!(
            msg.contains("`sim.slide.target_speed_m_s` = 9")
                && msg.contains("derived from `sim.aircraft.airframe.mass_kg` = 2.4"),
            "{msg}"
        );
        let e = e.within("mission").renamed_prefix("mission", "params");
        assert_eq!(e.field, "params.sim.slide.target_speed_m_s");
        assert_eq!(e.inputs[0].0, "params.sim.aircraft.airframe.mass_kg");
        let plain = ParamError::new("dt_s", 1, "x").renamed_prefix("mission", "params");
        assert_eq!(plain.field, "dt_s");
    }
}

//! The servomotor shared by the winch and the slide drive: torque limits with an I²t thermal
//! foldback, and the rated-speed limiter.
//!
//! Paper Table I gives both motors as 13 N m continuous, 26 N m peak, 208 rad/s rated speed. A
//! drive may deliver the peak torque only for a while: it tracks the filtered mean square torque
//! (the I²t model, with torque proportional to current) and folds the limit back to the
//! continuous torque when its root exceeds the continuous rating, as servo drives do to protect
//! the winding. The foldback is released once the RMS torque has fallen below
//! [`FOLDBACK_RELEASE_FRACTION`] of the continuous torque; the hysteresis keeps a motor that
//! runs saturated at the continuous limit from chattering between the two limits.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_positive};

/// The foldback releases below this fraction of the continuous torque (RMS) [EST].
pub const FOLDBACK_RELEASE_FRACTION: f64 = 0.9;

/// Ratings of one servomotor and its drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorParams {
    /// Maximum continuous torque (N m), the thermal (RMS) limit. Default 13 [PAPER Table I].
    pub continuous_torque_n_m: f64,
    /// Peak torque (N m), the current limit of the drive. Default 26 [PAPER Table I].
    pub peak_torque_n_m: f64,
    /// Rated speed (rad/s): the drive does not drive the motor beyond it. Default 208
    /// [PAPER Table I].
    pub rated_speed_rad_s: f64,
    /// Time constant of the first-order filter on the squared torque (s), i.e. the I²t window:
    /// from cold, the peak torque lasts `-tau ln(1 - (cont/peak)^2)` = 0.29 tau before the
    /// foldback. Default 5.0 [EST: typical servo-drive I²t window of seconds; long enough for
    /// the sub-second launch at near-peak torque].
    pub thermal_time_constant_s: f64,
}

impl Default for MotorParams {
    fn default() -> Self {
        Self {
            continuous_torque_n_m: 13.0,
            peak_torque_n_m: 26.0,
            rated_speed_rad_s: 208.0,
            thermal_time_constant_s: 5.0,
        }
    }
}

impl MotorParams {
    /// Checks every field; `prefix` is the dotted path of this struct (`winch.motor`).
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check_positive(
            &format!("{prefix}.continuous_torque_n_m"),
            self.continuous_torque_n_m,
            1000.0,
            "N m",
        )?;
        check_positive(
            &format!("{prefix}.peak_torque_n_m"),
            self.peak_torque_n_m,
            1000.0,
            "N m",
        )?;
        if self.peak_torque_n_m < self.continuous_torque_n_m {
            return Err(ParamError::derived(
                format!("{prefix}.peak_torque_n_m"),
                self.peak_torque_n_m,
                "at least the continuous torque",
                &[(
                    format!("{prefix}.continuous_torque_n_m"),
                    self.continuous_torque_n_m,
                )],
            ));
        }
        check_positive(
            &format!("{prefix}.rated_speed_rad_s"),
            self.rated_speed_rad_s,
            10_000.0,
            "rad/s",
        )?;
        check_positive(
            &format!("{prefix}.thermal_time_constant_s"),
            self.thermal_time_constant_s,
            1.0e4,
            "s",
        )
    }
}

/// Thermal state of a motor: the filtered mean square torque and the foldback flag.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct MotorThermal {
    mean_square_torque_n2_m2: f64,
    folded_back: bool,
    /// The filter's gain 1 - exp(-dt / tau_th) for the step `gain_dt_s` (the steps are
    /// equal in use: the exponential is taken once).
    gain_dt_s: f64,
    gain: f64,
}

impl MotorThermal {
    /// The torque limit that applies now (N m): peak, or continuous while folded back.
    pub(crate) fn torque_limit_n_m(&self, p: &MotorParams) -> f64 {
        if self.folded_back {
            p.continuous_torque_n_m
        } else {
            p.peak_torque_n_m
        }
    }

    pub(crate) fn rms_torque_n_m(&self) -> f64 {
        self.mean_square_torque_n2_m2.sqrt()
    }

    pub(crate) fn folded_back(&self) -> bool {
        self.folded_back
    }

    /// Advances the I²t filter by `dt_s` with the torque applied over the step. The exact
    /// discretisation of the first-order filter keeps it stable for any step.
    pub(crate) fn update(&mut self, p: &MotorParams, torque_n_m: f64, dt_s: f64) {
        if dt_s != self.gain_dt_s {
            self.gain_dt_s = dt_s;
            self.gain = 1.0 - (-dt_s / p.thermal_time_constant_s).exp();
        }
        self.mean_square_torque_n2_m2 +=
            self.gain * (torque_n_m * torque_n_m - self.mean_square_torque_n2_m2);
        let rms = self.rms_torque_n_m();
        if rms > p.continuous_torque_n_m {
            self.folded_back = true;
        } else if rms < FOLDBACK_RELEASE_FRACTION * p.continuous_torque_n_m {
            self.folded_back = false;
        }
    }
}

/// Applies the rated-speed limit to a torque already clamped to `±limit_n_m`.
///
/// The drive does not push the motor beyond its rated speed: if the step would end above
/// `speed_max` (in either direction), the torque is reduced to the one that ends the step exactly
/// at the limit, provided that torque is available (at least `-limit_n_m`); otherwise the drive
/// brakes with its full torque and the load overspeeds it, as a real drive would. `inertia` and
/// `other_torque` are the generalised inertia and the sum of the other torques on the same
/// coordinate (for the slide: effective mass times r_s², forces times r_s).
pub(crate) fn speed_limited_torque(
    torque_n_m: f64,
    limit_n_m: f64,
    speed_rad_s: f64,
    speed_max_rad_s: f64,
    inertia_kg_m2: f64,
    other_torque_n_m: f64,
    dt_s: f64,
) -> f64 {
    let next = speed_rad_s + dt_s * (torque_n_m + other_torque_n_m) / inertia_kg_m2;
    if next > speed_max_rad_s {
        let hold = inertia_kg_m2 * (speed_max_rad_s - speed_rad_s) / dt_s - other_torque_n_m;
        hold.clamp(-limit_n_m, torque_n_m.max(-limit_n_m))
    } else if next < -speed_max_rad_s {
        let hold = inertia_kg_m2 * (-speed_max_rad_s - speed_rad_s) / dt_s - other_torque_n_m;
        hold.clamp(torque_n_m.min(limit_n_m), limit_n_m)
    } else {
        torque_n_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foldback_engages_after_the_i2t_time_and_holds_while_saturated() {
        let p = MotorParams::default();
        let mut th = MotorThermal::default();
        let dt = 1e-3;
        // From cold at the peak torque, the RMS crosses 13 N m at t = -tau ln(1 - 1/4).
        let t_expected = -p.thermal_time_constant_s * (1.0 - 0.25f64).ln();
        let mut t = 0.0;
        while !th.folded_back() && t < 10.0 {
            th.update(&p, 26.0, dt);
            t += dt;
        }
        assert!(
            (t - t_expected).abs() < 2e-3,
            "t = {t}, expected {t_expected}"
        );
        assert_eq!(th.torque_limit_n_m(&p), 13.0);
        // Running at the continuous limit keeps the RMS near 13: stays folded back.
        for _ in 0..100_000 {
            th.update(&p, th.torque_limit_n_m(&p), dt);
            assert!(th.folded_back());
        }
        // Zero torque cools it down and releases.
        for _ in 0..20_000 {
            th.update(&p, 0.0, dt);
        }
        assert!(!th.folded_back());
    }

    #[test]
    fn speed_limiter_ends_the_step_at_the_limit_when_torque_allows() {
        // J = 0.01, at 207.9 rad/s, 26 N m would end at 210.5: reduced to reach exactly 208.
        let tau = speed_limited_torque(26.0, 26.0, 207.9, 208.0, 0.01, 0.0, 1e-3);
        assert!((tau - 1.0).abs() < 1e-9, "{tau}");
        // A load torque of 30 N m beyond the 26 N m limit: full braking, overspeed allowed.
        let tau = speed_limited_torque(0.0, 26.0, 208.0, 208.0, 0.01, 30.0, 1e-3);
        assert_eq!(tau, -26.0);
        // Below the limit, untouched; symmetric in reverse.
        assert_eq!(
            speed_limited_torque(5.0, 26.0, 0.0, 208.0, 0.01, 0.0, 1e-3),
            5.0
        );
        let tau = speed_limited_torque(-26.0, 26.0, -207.9, 208.0, 0.01, 0.0, 1e-3);
        assert!((tau + 1.0).abs() < 1e-9, "{tau}");
    }
}

//! The touchdown box: when a landing counts as a success, a hard landing or a missed one
//! (issue 17; docs/tasks.md, "Landing"). The limits are engineering estimates for a 1.2 kg
//! glider on a narrow cradle (no published limits for rail landings of small tethered aircraft
//! were found: issue 17's research notes, sec. 2.3); each carries its reason.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_positive};
use crate::touchdown::TouchdownState;

/// The touchdown box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TouchdownBox {
    /// Largest sink speed at the first contact (m/s). [EST: skid and belly landings of foam RC
    /// gliders; 0.5 m/s is a soft one] (default: 1.0)
    pub max_sink_m_s: f64,
    /// Largest |roll| at the first contact (rad). [EST: 10 degrees; the wing tip then clears
    /// the 1 m high rails' deck by 0.84 m sin(10 deg) = 0.15 m less] (default: 0.175)
    pub max_roll_rad: f64,
    /// Pitch range at the first contact (rad). [EST: nose first below -3 degrees, tail strike
    /// and stall above 15] (default: [-0.05, 0.26])
    pub pitch_range_rad: [f64; 2],
    /// Largest |heading error| to the approach course at the first contact (rad). [EST: the
    /// crab of a 10 m/s aircraft in the paper's side wind near the ground (about 1.8 m/s at
    /// 1.25 m) is 10 degrees; the latch's guide aligns 15] (default: 0.26)
    pub max_heading_error_rad: f64,
    /// Largest speed relative to the slide at the first contact (m/s). [EST: what the catch
    /// can still match before the rails end] (default: 6.0)
    pub max_relative_speed_m_s: f64,
    /// Largest normal force of the deck over the landing (N). [EST: 5 g on 1.2 kg, a foam
    /// fuselage's limit] (default: 60)
    pub max_normal_force_n: f64,
}

impl Default for TouchdownBox {
    fn default() -> Self {
        Self {
            max_sink_m_s: 1.0,
            max_roll_rad: 0.175,
            pitch_range_rad: [-0.05, 0.26],
            max_heading_error_rad: 0.26,
            max_relative_speed_m_s: 6.0,
            max_normal_force_n: 60.0,
        }
    }
}

impl TouchdownBox {
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("touchdown_box.max_sink_m_s", self.max_sink_m_s, 20.0, "m/s")?;
        check_positive("touchdown_box.max_roll_rad", self.max_roll_rad, 1.5, "rad")?;
        let [lo, hi] = self.pitch_range_rad;
        if !(lo.is_finite() && hi.is_finite() && lo < hi && lo > -1.5 && hi < 1.5) {
            return Err(ParamError::new(
                "touchdown_box.pitch_range_rad",
                format!("{:?}", self.pitch_range_rad),
                "[low, high] with -1.5 < low < high < 1.5 rad",
            ));
        }
        check_positive(
            "touchdown_box.max_heading_error_rad",
            self.max_heading_error_rad,
            3.2,
            "rad",
        )?;
        check_positive(
            "touchdown_box.max_relative_speed_m_s",
            self.max_relative_speed_m_s,
            50.0,
            "m/s",
        )?;
        check_positive(
            "touchdown_box.max_normal_force_n",
            self.max_normal_force_n,
            1.0e4,
            "N",
        )
    }

    /// The first limit the touchdown `td` (with the landing's peak normal force) breaks, by
    /// name; `None` within the box.
    pub fn violation(&self, td: &TouchdownState, peak_normal_n: f64) -> Option<&'static str> {
        let [lo, hi] = self.pitch_range_rad;
        if td.sink_speed_m_s > self.max_sink_m_s {
            Some("sink_speed")
        } else if td.roll_rad.abs() > self.max_roll_rad {
            Some("roll")
        } else if !(lo..=hi).contains(&td.pitch_rad) {
            Some("pitch")
        } else if td.heading_error_rad.abs() > self.max_heading_error_rad {
            Some("heading")
        } else if td.speed_relative_to_slide_m_s > self.max_relative_speed_m_s {
            Some("relative_speed")
        } else if peak_normal_n > self.max_normal_force_n {
            Some("normal_force")
        } else {
            None
        }
    }
}

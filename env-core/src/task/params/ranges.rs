//! The action ranges (guidance and surfaces) and the flight envelope of a task.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_positive, check_range};

/// Physical ranges of the normalised guidance actions: -1 maps to the first value, +1 to the
/// second, linearly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceRanges {
    /// Roll reference phi_ref (rad). (default: [-1.0, 1.0]: the paper's eq. 25 allows
    /// |p'|^2 / (g R_min) = 0.86 rad at 13 m/s ground speed, and the reference controller
    /// commands up to 0.96 rad in calm air; a narrower range would clip it)
    pub roll_ref_rad: [f64; 2],
    /// Pitch reference theta_ref (rad). (default: [-0.35, 0.7]: covers the climb's 0.69 rad of
    /// eq. 19 and eq. 30's law for altitude errors down to -45 m at 13 m/s)
    pub pitch_ref_rad: [f64; 2],
    /// Airspeed reference v_a,ref (m/s). (default: [9, 16]: from about the lift-off speed to
    /// the climb's full-thrust reference of eq. 18; cruise is 13)
    pub airspeed_ref_m_s: [f64; 2],
}

impl Default for GuidanceRanges {
    fn default() -> Self {
        Self {
            roll_ref_rad: [-1.0, 1.0],
            pitch_ref_rad: [-0.35, 0.7],
            airspeed_ref_m_s: [9.0, 16.0],
        }
    }
}

/// Physical ranges of the normalised surface actions (default: Table II's saturations).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurfaceRanges {
    /// Aileron u_phi (rad), positive rolls right wing down. (default: [-0.34, 0.34])
    pub aileron_rad: [f64; 2],
    /// Elevator u_theta (rad), positive pitches nose up. (default: [-0.34, 0.34])
    pub elevator_rad: [f64; 2],
    /// Thrust u_m (N). (default: [0, 20])
    pub thrust_n: [f64; 2],
}

impl Default for SurfaceRanges {
    fn default() -> Self {
        Self {
            aileron_rad: [-0.34, 0.34],
            elevator_rad: [-0.34, 0.34],
            thrust_n: [0.0, 20.0],
        }
    }
}

fn check_interval(
    field: &str,
    r: [f64; 2],
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<(), ParamError> {
    check_range(&format!("{field}[0]"), r[0], lo, hi, unit)?;
    check_range(&format!("{field}[1]"), r[1], lo, hi, unit)?;
    if r[1] > r[0] {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            format!("{r:?}"),
            "an interval [min, max] with max > min",
        ))
    }
}

impl GuidanceRanges {
    pub fn validate(&self) -> Result<(), ParamError> {
        check_interval("guidance.roll_ref_rad", self.roll_ref_rad, -1.5, 1.5, "rad")?;
        check_interval(
            "guidance.pitch_ref_rad",
            self.pitch_ref_rad,
            -1.5,
            1.5,
            "rad",
        )?;
        check_interval(
            "guidance.airspeed_ref_m_s",
            self.airspeed_ref_m_s,
            0.0,
            50.0,
            "m/s",
        )
    }
}

impl SurfaceRanges {
    pub fn validate(&self) -> Result<(), ParamError> {
        check_interval("surfaces.aileron_rad", self.aileron_rad, -1.0, 1.0, "rad")?;
        check_interval("surfaces.elevator_rad", self.elevator_rad, -1.0, 1.0, "rad")?;
        check_interval("surfaces.thrust_n", self.thrust_n, 0.0, 100.0, "N")
    }
}

/// The flight envelope: leaving it terminates the episode with cause `"envelope"` (stall has
/// its own cause). Checked at every 50 Hz control tick on the true state, in flight only (not
/// on the slide).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Envelope {
    /// Highest altitude Z (m). (default: 150: three times the 50 m pattern altitude)
    pub max_altitude_m: f64,
    /// Largest straight distance from the ground station (m). (default: 145: 5 m short of the
    /// 150 m of line on the drum, so that the envelope ends the episode before the tether limit)
    pub max_distance_m: f64,
    /// Largest |roll| (rad). (default: 85 deg = 1.4835 rad: past that the wing no longer holds
    /// the aircraft up)
    pub max_abs_roll_rad: f64,
    /// Largest |pitch| (rad). (default: 75 deg = 1.309 rad; the climb flies 0.69 rad)
    pub max_abs_pitch_rad: f64,
    /// Lowest pitot airspeed in flight (m/s). (default: 5: well below the 6-DOF glider's stall
    /// at about 8 m/s; the only low-speed limit of the simplified plant, which has no stall)
    pub min_airspeed_m_s: f64,
    /// A stall (6-DOF plant: stall blend above 1/2, as [`crate::sim::Events::stall_s`])
    /// terminates once it has lasted this long without interruption (s), sampled at 50 Hz; 0
    /// terminates at the first stalled sample. (default: 0.5: the reference controller brushes
    /// the stall for a few samples in strong downwind turns and recovers)
    pub max_stall_s: f64,
    /// Largest |tether twist| (turns, [`crate::metrics::TwistCounter`]): reaching it terminates
    /// with cause `"twist_limit"`; checked at every tick, on the slide too. (default: 2.5: the
    /// reference stays within 1.35 turns over the 112 paper flights, a policy that circles at
    /// 0.4 rad of bank reaches 2.5 turns in about 40 s; docs/model.md, "Tether twist")
    pub max_twist_turns: f64,
}

impl Default for Envelope {
    fn default() -> Self {
        Self {
            max_altitude_m: 150.0,
            max_distance_m: 145.0,
            max_abs_roll_rad: 85f64.to_radians(),
            max_abs_pitch_rad: 75f64.to_radians(),
            min_airspeed_m_s: 5.0,
            max_stall_s: 0.5,
            max_twist_turns: 2.5,
        }
    }
}

impl Envelope {
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("envelope.max_altitude_m", self.max_altitude_m, 1.0e4, "m")?;
        check_positive("envelope.max_distance_m", self.max_distance_m, 1.0e4, "m")?;
        check_positive(
            "envelope.max_abs_roll_rad",
            self.max_abs_roll_rad,
            3.15,
            "rad",
        )?;
        check_positive(
            "envelope.max_abs_pitch_rad",
            self.max_abs_pitch_rad,
            1.58,
            "rad",
        )?;
        check_range(
            "envelope.min_airspeed_m_s",
            self.min_airspeed_m_s,
            0.0,
            50.0,
            "m/s",
        )?;
        check_range("envelope.max_stall_s", self.max_stall_s, 0.0, 60.0, "s")?;
        check_positive(
            "envelope.max_twist_turns",
            self.max_twist_turns,
            1.0e6,
            "turns",
        )
    }
}

//! The launcher's cradle: where the aircraft rides on the slide, and when it leaves.
//!
//! The aircraft rides on the slide's cradle (position, velocity, attitude imposed, acceleration
//! shared with the slide) until the cradle would have to pull it back along the rail (the slide
//! brakes harder than the aircraft decelerates) or hold it down (lift and the line carry its
//! weight): then it flies free. Before the launch the cradle also holds it along the rail (the
//! aircraft is latched to the slide until the ground station starts it). After lift-off,
//! touching the ground is a crash (`crash_height_m`). See `docs/model.md`, "Launcher and ground
//! contact".

use serde::{Deserialize, Serialize};

use super::{GroundStation, SlideLoad};
use crate::error::{ParamError, check_range};
use crate::frames::{G_M_S2, Vec3};

/// Geometry of the cradle on the slide, and the crash criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LauncherParams {
    /// Height of the rails and of the slide pulley above ground (m). [EST] (default: 1.0)
    pub rail_height_m: f64,
    /// Position of the aircraft's centre of gravity on the cradle relative to the slide pulley:
    /// forward along the rails and up (m). [EST] (default: [0.1, 0.25])
    pub cradle_offset_m: [f64; 2],
    /// Pitch of the aircraft on the cradle (rad): its incidence at lift-off; 0.1 rad gives
    /// CL = 0.8 at 9 m/s, what the 1.2 kg glider needs there (docs/model.md, "Launcher and
    /// ground contact"). [EST] (default: 0.1)
    pub cradle_pitch_rad: f64,
    /// After lift-off, a centre of gravity below this height (m) is ground contact: a crash.
    /// [EST: half the fuselage depth] (default: 0.1)
    pub crash_height_m: f64,
}

impl Default for LauncherParams {
    fn default() -> Self {
        Self {
            rail_height_m: 1.0,
            cradle_offset_m: [0.1, 0.25],
            cradle_pitch_rad: 0.1,
            crash_height_m: 0.1,
        }
    }
}

impl LauncherParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("launcher.rail_height_m", self.rail_height_m, 0.2, 5.0, "m")?;
        check_range(
            "launcher.cradle_offset_m[0]",
            self.cradle_offset_m[0],
            -1.0,
            1.0,
            "m",
        )?;
        check_range(
            "launcher.cradle_offset_m[1]",
            self.cradle_offset_m[1],
            0.05,
            1.0,
            "m",
        )?;
        check_range(
            "launcher.cradle_pitch_rad",
            self.cradle_pitch_rad,
            -0.2,
            0.4,
            "rad",
        )?;
        check_range(
            "launcher.crash_height_m",
            self.crash_height_m,
            0.0,
            self.rail_height_m,
            "m (at most the rail height)",
        )?;
        Ok(())
    }
}

/// Where the cradle leaves the aircraft after a step of the ground station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cradle {
    /// The aircraft left the cradle in this step: it flies free from now on.
    Released,
    /// Still on the cradle, which imposes this position and velocity (NED) and the slide's
    /// acceleration along the rails (m/s^2).
    Holds {
        position_ned_m: Vec3,
        velocity_ned_m_s: Vec3,
        accel_m_s2: f64,
    },
}

/// The rails and the cradle on the slide, for a take-off course.
#[derive(Debug, Clone, PartialEq)]
pub struct Launcher {
    params: LauncherParams,
    /// Direction of the rails (cos gamma_to, sin gamma_to, 0) in NED.
    rail_dir_ned: Vec3,
    takeoff_course_rad: f64,
}

impl Launcher {
    /// Rails along `takeoff_course_rad` (gamma_to, from X toward Y).
    pub fn new(params: &LauncherParams, takeoff_course_rad: f64) -> Self {
        Self {
            params: params.clone(),
            rail_dir_ned: Vec3::new(takeoff_course_rad.cos(), takeoff_course_rad.sin(), 0.0),
            takeoff_course_rad,
        }
    }

    pub fn params(&self) -> &LauncherParams {
        &self.params
    }

    /// Unit vector along the rails (NED).
    pub fn rail_dir_ned(&self) -> Vec3 {
        self.rail_dir_ned
    }

    /// The aircraft's yaw on the cradle: the rails' course (rad).
    pub fn cradle_yaw_rad(&self) -> f64 {
        self.takeoff_course_rad
    }

    /// The slide pulley, where the free tether leaves the station, at slide travel `s` (NED, m).
    pub fn pulley_ned_m(&self, slide_position_m: f64) -> Vec3 {
        self.rail_dir_ned * slide_position_m - Vec3::z() * self.params.rail_height_m
    }

    /// The aircraft's centre of gravity on the cradle, given the slide pulley (NED, m).
    pub fn cradle_position_ned_m(&self, pulley_ned_m: Vec3) -> Vec3 {
        let l = &self.params;
        pulley_ned_m + self.rail_dir_ned * l.cradle_offset_m[0] - Vec3::z() * l.cradle_offset_m[1]
    }

    /// The load the aircraft puts on the slide while it rides on the cradle, and its external
    /// force with its weight (NED, N): mass `mass_kg`, the non-gravitational force
    /// `force_ned_n` (aero, thrust and tether), the tether's tension `tension_n` leaving the
    /// pulley along the unit vector `tether_dir_ned` toward the aircraft. The line arrives at
    /// the slide pulley from behind along the rails: both strands pull on the slide.
    pub fn slide_load(
        &self,
        mass_kg: f64,
        force_ned_n: &Vec3,
        tension_n: f64,
        tether_dir_ned: &Vec3,
    ) -> (Vec3, SlideLoad) {
        let r = self.rail_dir_ned;
        let f_ext = force_ned_n + Vec3::new(0.0, 0.0, mass_kg * G_M_S2);
        let pulley_pull = tension_n * (tether_dir_ned.dot(&r) - 1.0);
        let load = SlideLoad {
            mass_kg,
            force_along_rail_n: f_ext.dot(&r) + pulley_pull,
        };
        (f_ext, load)
    }

    /// Whether the cradle still holds the aircraft after the ground station's step (which
    /// moved the slide with `accel_m_s2`; `launched_before`: the launch had started before
    /// that step, until when the aircraft is latched to the slide), given its external force
    /// `f_ext_ned_n` with its weight.
    pub fn cradle(
        &self,
        gs: &GroundStation,
        mass_kg: f64,
        f_ext_ned_n: &Vec3,
        accel_m_s2: f64,
        launched_before: bool,
    ) -> Cradle {
        let r = self.rail_dir_ned;
        let push_along_rail = mass_kg * accel_m_s2 - f_ext_ned_n.dot(&r);
        // Vertical equilibrium on the cradle: N + (f_ext up) = 0, with up = -z in NED.
        let normal = f_ext_ned_n.z;
        if normal <= 0.0 || (launched_before && push_along_rail < 0.0) {
            return Cradle::Released;
        }
        self.holding(gs, accel_m_s2)
    }

    /// The cradle holding the aircraft where the slide is, with its acceleration `accel_m_s2`:
    /// what [`Launcher::cradle`] gives while it holds, and the latched landing always.
    pub fn holding(&self, gs: &GroundStation, accel_m_s2: f64) -> Cradle {
        Cradle::Holds {
            position_ned_m: self.cradle_position_ned_m(self.pulley_ned_m(gs.slide_position_m())),
            velocity_ned_m_s: self.rail_dir_ned * gs.slide_speed_m_s(),
            accel_m_s2,
        }
    }
}

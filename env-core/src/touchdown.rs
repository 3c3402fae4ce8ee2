//! The simulation's landing state (issue 17): from the landing order on, the deck's contact acts
//! on the aircraft ([`crate::ground_station::Deck`]), its first contact is recorded as the
//! touchdown, and the latch's closing hands the aircraft back to the cradle. Before the order the
//! deck does not exist for the physics: the numbers of every flight without a landing are those
//! of the model without it.

mod link;

pub(crate) use link::LandingLink;

use serde::{Deserialize, Serialize};

use crate::frames::{Vec3, wrap_pi};
use crate::ground_station::{Deck, DeckContact, DeckPosition, GroundStation, Launcher};
use crate::measurements::OnboardMeasurements;

/// The aircraft's state relative to the deck at one instant of the landing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TouchdownState {
    /// Simulated time (s).
    pub t_s: f64,
    /// Along the rails from the cradle's holding point (m), positive in the rails' direction:
    /// the longitudinal error.
    pub along_m: f64,
    /// Across the rails from their axis (m): the lateral error.
    pub across_m: f64,
    /// Sink speed, positive downward (m/s).
    pub sink_speed_m_s: f64,
    /// Speed relative to the surface under the aircraft (the slide on the cradle, else the
    /// rails) (m/s).
    pub relative_speed_m_s: f64,
    /// Speed relative to the slide, wherever the aircraft is (m/s).
    pub speed_relative_to_slide_m_s: f64,
    /// Roll (rad).
    pub roll_rad: f64,
    /// Pitch (rad).
    pub pitch_rad: f64,
    /// Yaw less the approach heading, the final's course
    /// ([`crate::ground_station::RailsApproach::final_course_rad`]) (rad), wrapped to [-pi, pi).
    pub heading_error_rad: f64,
    /// On the cradle's length (else on the fixed rails).
    pub on_cradle: bool,
}

/// What happened in the landing: the first occurrence of each event.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LandingEvents {
    /// The landing order (s).
    pub order_s: Option<f64>,
    /// First contact with the deck.
    pub touchdown: Option<TouchdownState>,
    /// The latch closed.
    pub latch: Option<TouchdownState>,
    /// Largest normal force of the deck on the aircraft (N).
    pub peak_normal_n: f64,
    /// The aircraft came onto the deck's footprint from the side (or back onto it after
    /// sliding off an end), already below its surface deeper than [`SIDE_STRIKE_DEPTH_M`] (s):
    /// it hit the cradle or the rails from the side.
    pub side_strike_s: Option<f64>,
}

/// The depth below the deck's surface at which an aircraft entering its footprint sideways (or
/// past an end) counts as hitting it from the side rather than landing on it (m): more than
/// the contact's static sag (6 mm) and what one 1 ms step at the touchdown sink can reach.
pub const SIDE_STRIKE_DEPTH_M: f64 = 0.02;

/// The landing state the simulation keeps from the order on.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Landing {
    pub(crate) deck: Deck,
    /// The approach heading: the final's course (rad).
    approach_yaw_rad: f64,
    pub(crate) events: LandingEvents,
    pub(crate) latched: bool,
    /// Where the aircraft was at the start of the step (for the contact and the latch).
    at: DeckPosition,
    /// The landing link's report, from the first step after the order.
    pub(crate) link: Option<LandingLink>,
}

impl Landing {
    /// The landing ordered at `t_s`, the final flown on the course `final_course_rad`.
    pub(crate) fn new(deck: Deck, final_course_rad: f64, t_s: f64) -> Self {
        Self {
            deck,
            approach_yaw_rad: wrap_pi(final_course_rad),
            events: LandingEvents {
                order_s: Some(t_s),
                ..LandingEvents::default()
            },
            latched: false,
            at: DeckPosition::default(),
            link: None,
        }
    }

    /// The approach heading (rad): the latched aircraft's yaw on the cradle.
    pub(crate) fn approach_yaw_rad(&self) -> f64 {
        self.approach_yaw_rad
    }

    /// The deck's force on the aircraft at `position`, `velocity` (NED) in the step from `t_s`.
    pub(crate) fn contact(
        &mut self,
        t_s: f64,
        launcher: &Launcher,
        gs: &GroundStation,
        position_ned_m: &Vec3,
        velocity_ned_m_s: &Vec3,
    ) -> DeckContact {
        let before = self.at;
        self.at = self.deck.locate(
            launcher,
            gs.slide_position_m(),
            gs.slide_speed_m_s(),
            position_ned_m,
            velocity_ned_m_s,
        );
        let entered_low =
            self.at.over_deck && !before.over_deck && self.at.height_m < -SIDE_STRIKE_DEPTH_M;
        if entered_low && self.events.side_strike_s.is_none() {
            self.events.side_strike_s = Some(t_s);
        }
        if self.events.side_strike_s.is_some() {
            // A strike, not a landing: the deck does not catch it (the verdict is a miss).
            return DeckContact::default();
        }
        let c = self.deck.contact(launcher, &self.at);
        self.events.peak_normal_n = self.events.peak_normal_n.max(c.normal_n);
        c
    }

    /// The state at `t_s` relative to the deck, with the attitude of `meas`.
    fn state(
        &self,
        t_s: f64,
        at: &DeckPosition,
        meas: &OnboardMeasurements,
        slide_velocity_ned_m_s: &Vec3,
        velocity_ned_m_s: &Vec3,
    ) -> TouchdownState {
        TouchdownState {
            t_s,
            along_m: at.along_m,
            across_m: at.across_m,
            sink_speed_m_s: velocity_ned_m_s.z,
            relative_speed_m_s: at.relative_velocity_ned_m_s.norm(),
            speed_relative_to_slide_m_s: (velocity_ned_m_s - slide_velocity_ned_m_s).norm(),
            roll_rad: meas.roll_rad,
            pitch_rad: meas.pitch_rad,
            heading_error_rad: wrap_pi(meas.yaw_rad - self.approach_yaw_rad),
            on_cradle: at.over_cradle,
        }
    }

    /// After the step that ended at `t_s`: records the touchdown on the first contact, and
    /// returns true when the latch closes (at most once). `touching`: the deck pushed in this
    /// step.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn after_step(
        &mut self,
        t_s: f64,
        touching: bool,
        launcher: &Launcher,
        gs: &GroundStation,
        position_ned_m: &Vec3,
        velocity_ned_m_s: &Vec3,
        meas: impl Fn() -> OnboardMeasurements,
    ) -> bool {
        if self.latched {
            return false;
        }
        let slide_velocity = launcher.rail_dir_ned() * gs.slide_speed_m_s();
        if touching && self.events.touchdown.is_none() {
            self.events.touchdown =
                Some(self.state(t_s, &self.at, &meas(), &slide_velocity, velocity_ned_m_s));
        }
        let at = self.deck.locate(
            launcher,
            gs.slide_position_m(),
            gs.slide_speed_m_s(),
            position_ned_m,
            velocity_ned_m_s,
        );
        // A strike is a miss: the cradle does not catch what hit it from the side or below.
        if self.events.side_strike_s.is_none() && self.deck.latches(&at) {
            self.latched = true;
            self.events.latch =
                Some(self.state(t_s, &at, &meas(), &slide_velocity, velocity_ned_m_s));
            if self.events.touchdown.is_none() {
                self.events.touchdown = self.events.latch;
            }
            return true;
        }
        false
    }
}

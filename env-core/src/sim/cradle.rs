//! The aircraft on the slide: the cradle's hold and lift-off, and the landing's deck and latch
//! (docs/model.md, "Landing deck and latch").

use super::{Contact, Simulation};
use crate::frames::Vec3;
use crate::ground_station::{Cradle, Deck, DeckPosition};
use crate::touchdown::{Landing, LandingEvents};

impl Simulation {
    /// The landing order: from the next step the deck's contact acts on the aircraft and the
    /// ground station runs its landing mode (docs/model.md, "Landing deck and latch"). Only the
    /// 6-DOF aircraft feels the deck (the paper's model has no external force but the line's);
    /// a second call does nothing.
    pub fn begin_landing(&mut self) {
        if self.landing.is_none() {
            let deck = Deck::new(
                &self.p.deck,
                &self.launcher,
                self.p.ground_station.slide.rail_length_m,
            );
            let course = (self.p.ground_station.landing.approach)
                .final_course_rad(self.p.takeoff_course_rad);
            self.landing = Some(Landing::new(deck, course, self.time_s()));
            self.gs.begin_landing(self.time_s());
        }
    }

    /// The landing's events; `None` before the landing order.
    pub fn landing_events(&self) -> Option<&LandingEvents> {
        self.landing.as_ref().map(|l| &l.events)
    }

    /// The deck, from the landing order on.
    pub fn deck(&self) -> Option<&Deck> {
        self.landing.as_ref().map(|l| &l.deck)
    }

    /// Where the aircraft is relative to the deck and the cradle now, from the landing order
    /// on.
    pub fn deck_position(&self) -> Option<DeckPosition> {
        let l = self.landing.as_ref()?;
        let gs = &self.gs;
        Some(l.deck.locate(
            &self.launcher,
            gs.slide_position_m(),
            gs.slide_speed_m_s(),
            &self.plant.position_ned_m(),
            &self.plant.velocity_ned_m_s(),
        ))
    }

    /// True once the cradle's latch has captured the landing aircraft.
    pub fn latched(&self) -> bool {
        self.landing.as_ref().is_some_and(|l| l.latched)
    }

    /// Applies the cradle's verdict of this step: lift-off, or held on the slide.
    pub(super) fn ride_cradle(&mut self, t: f64, cradle: Cradle, wind: &Vec3) {
        match cradle {
            Cradle::Released => {
                self.contact = Contact::Flying;
                self.events.liftoff_s = Some(t);
                self.events.liftoff_slide_travel_m = Some(self.gs.slide_position_m());
            }
            Cradle::Holds {
                position_ned_m,
                velocity_ned_m_s,
                accel_m_s2,
            } => {
                let yaw_rad = match &self.landing {
                    Some(l) if l.latched => l.approach_yaw_rad(),
                    _ => self.launcher.cradle_yaw_rad(),
                };
                self.plant.hold(
                    position_ned_m,
                    velocity_ned_m_s,
                    &self.launcher.rail_dir_ned(),
                    accel_m_s2,
                    self.p.launcher.cradle_pitch_rad,
                    yaw_rad,
                    wind,
                )
            }
        }
    }

    /// Records the touchdown and closes the latch when the landing aircraft is in its box: the
    /// cradle holds it from the next step on.
    pub(super) fn check_latch(&mut self, t: f64, touching: bool) {
        let Some(landing) = &mut self.landing else {
            return;
        };
        let plant = &self.plant;
        let wind = self.last_wind_ned_m_s;
        if landing.after_step(
            t,
            touching,
            &self.launcher,
            &self.gs,
            &plant.position_ned_m(),
            &plant.velocity_ned_m_s(),
            || plant.true_measurements(&wind),
        ) {
            self.contact = Contact::OnSlide;
            self.gs.close_latch();
        }
    }
}

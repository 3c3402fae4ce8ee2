//! [`LandingJudge`]: a landing's verdict and the approach's line statistics, by the rules of
//! docs/tasks.md "Landing", from what the simulation reports of the landing (its events, the
//! deck, the latch). One definition for the cycle ([`super::Cycle`], which knows its guidance's
//! phase) and the landing tasks (`task::TaskEnv`, whose agent has none): the caller says
//! whether the aircraft is on its short final and in its final.

use super::{
    AT_REST_M_S, LandingOutcome, LandingReport, OVERRUN_M, TouchdownBox, UNLATCHED_REST_S,
};
use crate::controller::CONTROL_PERIOD_S;
use crate::ground_station::RailsApproach;
use crate::metrics::shape::percentile;
use crate::sim::{Contact, Simulation};

/// Where the aircraft is for the verdict, as its caller knows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JudgedState {
    /// Along the rails from the cradle's holding point (m), the true position.
    pub along_m: f64,
    /// On the short final: an aircraft past the rails' far end by [`OVERRUN_M`] has overrun.
    pub short_final: bool,
    /// In the final: the final's slack is taken.
    pub in_final: bool,
}

/// The verdict of one landing and the approach's line statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct LandingJudge {
    touchdown_box: TouchdownBox,
    outcome: Option<LandingOutcome>,
    cause: Option<&'static str>,
    tensions_n: Vec<f64>,
    slack_max_m: f64,
    final_slack_max_m: f64,
    unlatched_rest_s: f64,
}

impl LandingJudge {
    pub fn new(touchdown_box: TouchdownBox) -> Self {
        Self {
            touchdown_box,
            outcome: None,
            cause: None,
            tensions_n: Vec::new(),
            slack_max_m: 0.0,
            final_slack_max_m: 0.0,
            unlatched_rest_s: 0.0,
        }
    }

    pub fn outcome(&self) -> Option<LandingOutcome> {
        self.outcome
    }

    /// What decided a hard or missed landing (a touchdown-box limit, `ground_contact`,
    /// `side_strike`, `overrun`, `unlatched_rest`).
    pub fn cause(&self) -> Option<&'static str> {
        self.cause
    }

    /// Judges the landing after a 50 Hz sample; returns the outcome once decided. Nothing
    /// before the order.
    pub fn judge(&mut self, sim: &Simulation, at: &JudgedState) -> Option<LandingOutcome> {
        if self.outcome.is_some() {
            return self.outcome;
        }
        let ev = *sim.landing_events()?;
        let slack = (sim.ground_station().free_length_m() - sim.tether().distance_m).max(0.0);
        if ev.touchdown.is_none() {
            self.tensions_n.push(sim.tether().tension_n);
            self.slack_max_m = self.slack_max_m.max(slack);
            if at.in_final {
                self.final_slack_max_m = self.final_slack_max_m.max(slack);
            }
        }
        use LandingOutcome::{HardLanding, Landed, MissedLanding};
        let decided = if ev.side_strike_s.is_some() {
            Some((MissedLanding, Some("side_strike")))
        } else if let Some(td) = ev.touchdown
            && let Some(limit) = self.touchdown_box.violation(&td, ev.peak_normal_n)
        {
            Some((HardLanding, Some(limit)))
        } else if sim.contact() == Contact::Crashed {
            Some((MissedLanding, Some("ground_contact")))
        } else if sim.latched() {
            (sim.ground_station().slide_speed_m_s().abs() < AT_REST_M_S).then_some((Landed, None))
        } else {
            let resting = ev.touchdown.is_some() && sim.plant().velocity_ned_m_s().norm() < 0.5;
            self.unlatched_rest_s = if resting {
                self.unlatched_rest_s + CONTROL_PERIOD_S
            } else {
                0.0
            };
            // How far the aircraft is past the far end of the rails (the start, one slide
            // travel behind the cradle, for a final over the rails' end; the end otherwise).
            let gs = &sim.params().ground_station;
            let s = sim.ground_station().slide_position_m();
            let past_m = match gs.landing.approach {
                RailsApproach::RailsEnd => -s - at.along_m,
                RailsApproach::TakeoffCourse => at.along_m - (gs.slide.rail_length_m - s),
            };
            if at.short_final && past_m > OVERRUN_M {
                Some((MissedLanding, Some("overrun")))
            } else if self.unlatched_rest_s >= UNLATCHED_REST_S {
                Some((MissedLanding, Some("unlatched_rest")))
            } else {
                None
            }
        };
        if let Some((o, cause)) = decided {
            self.outcome = Some(o);
            self.cause = cause;
        }
        self.outcome
    }

    /// The landing's figures so far (`sim`: the landing's simulation).
    pub fn report(&self, sim: &Simulation) -> LandingReport {
        let ordered = sim.landing_events().is_some();
        let ev = sim.landing_events().copied().unwrap_or_default();
        LandingReport {
            outcome: self.outcome,
            cause: self.cause.map(str::to_owned),
            events: ev,
            time_to_land_s: ev.latch.zip(ev.order_s).map(|(l, o)| l.t_s - o),
            approach_tension_p50_n: percentile(self.tensions_n.clone(), 0.5),
            approach_tension_p95_n: percentile(self.tensions_n.clone(), 0.95),
            approach_tension_max_n: self.tensions_n.iter().copied().reduce(f64::max),
            approach_slack_max_m: ordered.then_some(self.slack_max_m),
            final_slack_max_m: ordered.then_some(self.final_slack_max_m),
        }
    }
}

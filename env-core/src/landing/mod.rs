//! The whole cycle with a landing (issue 17): take-off and the figure-of-eight flown by the
//! paper's controller, then, at the landing order, the landing guidance
//! ([`crate::controller::LandingGuidance`]) on the paper's low level, the ground station in its
//! landing mode, and the aircraft on the deck until the cradle's latch holds it and the slide
//! is at rest. [`Cycle`] samples it at 50 Hz like [`crate::mission::ClosedLoop`];
//! [`run_cycle`] records it like [`crate::mission::run_mission`], with a [`LandingReport`].
//!
//! The order comes at the first switch to p^I (eq. 29) after `landing_order_after_s`: the
//! aircraft has just passed p^II and heads out along the rails' direction, where the outbound
//! leg goes ("exit the eight at the right point").

mod criteria;

pub use criteria::TouchdownBox;

use serde::{Deserialize, Serialize};

use crate::controller::{
    CONTROL_PERIOD_S, ControllerParams, LandingGuidance, LandingParams, LowLevelController, Phase,
    ReferenceController, Target,
};
use crate::error::{Error, ParamError, check_range};
use crate::ground_station::RailsApproach;
use crate::measurements::OnboardMeasurements;
use crate::metrics::shape::percentile;
use crate::mission::{MissionEvents, MissionLog, MissionParams, SampledSystem};
use crate::sim::{Contact, PlantKind, Simulation};
use crate::telemetry::{Guidance, Record, line_points};
use crate::tether::TetherModel;
use crate::touchdown::LandingEvents;

/// How far beyond the rails' start (along the approach) the aircraft may be before the landing
/// counts as missed (m): it overflew or overran the station.
pub const OVERRUN_M: f64 = 2.0;
/// How long the aircraft may rest on the deck unlatched before the landing counts as missed
/// (s): it stopped short of the cradle, or beside it.
pub const UNLATCHED_REST_S: f64 = 2.0;
/// Slide speed below which the latched slide counts as at rest (m/s).
pub const AT_REST_M_S: f64 = 0.05;

/// A mission with a landing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CycleParams {
    /// The system, the paper's controller and the longest duration (s).
    pub mission: MissionParams,
    /// The landing guidance; `None` takes [`LandingParams::for_station`] of the mission's
    /// station. (default: None)
    pub landing: Option<LandingParams>,
    /// Earliest landing order (s): the figure-of-eight is flown so long first. (default: 60)
    pub landing_order_after_s: f64,
    /// The touchdown box.
    pub touchdown_box: TouchdownBox,
}

impl Default for CycleParams {
    fn default() -> Self {
        Self {
            mission: MissionParams {
                duration_s: 180.0,
                ..MissionParams::default()
            },
            landing: None,
            landing_order_after_s: 60.0,
            touchdown_box: TouchdownBox::default(),
        }
    }
}

impl CycleParams {
    /// The cycle in a named wind preset (as [`MissionParams::preset`]).
    pub fn preset(wind: &str) -> Result<Self, ParamError> {
        let d = Self::default();
        Ok(Self {
            mission: MissionParams {
                duration_s: d.mission.duration_s,
                ..MissionParams::preset(wind)?
            },
            ..d
        })
    }

    /// The landing guidance's parameters in use.
    pub fn landing_params(&self) -> LandingParams {
        self.landing
            .unwrap_or_else(|| LandingParams::for_station(&self.mission.sim))
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        self.mission.validate()?;
        if self.mission.sim.plant != PlantKind::SixDof {
            return Err(ParamError::new(
                "mission.sim.plant",
                self.mission.sim.plant.name(),
                "six_dof: the paper's control-design model has no external force but the line's, \
                 so it cannot feel the landing deck",
            ));
        }
        check_range(
            "landing_order_after_s",
            self.landing_order_after_s,
            0.0,
            self.mission.duration_s,
            "s (within mission.duration_s)",
        )?;
        self.landing_params().validate()?;
        self.touchdown_box.validate()
    }
}

/// How a landing ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LandingOutcome {
    /// Latched on the cradle within the touchdown box, the slide at rest.
    Landed,
    /// The first contact broke the touchdown box (the report names the limit).
    HardLanding,
    /// Ground contact off the deck, a strike on the deck's side, an overrun past the rails'
    /// start, or a rest on the deck without the latch.
    MissedLanding,
}

impl LandingOutcome {
    pub fn name(self) -> &'static str {
        match self {
            LandingOutcome::Landed => "landed",
            LandingOutcome::HardLanding => "hard_landing",
            LandingOutcome::MissedLanding => "missed_landing",
        }
    }
}

/// The landing's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LandingReport {
    /// `None` while the landing is under way (or was never ordered).
    pub outcome: Option<LandingOutcome>,
    /// What decided a hard or missed landing (a touchdown-box limit, `ground_contact`,
    /// `side_strike`, `overrun`, `unlatched_rest`).
    pub cause: Option<String>,
    pub events: LandingEvents,
    /// From the order to the latch (s).
    pub time_to_land_s: Option<f64>,
    /// Line tension at the station from the order to the first contact: median, p95, max (N).
    pub approach_tension_p50_n: Option<f64>,
    pub approach_tension_p95_n: Option<f64>,
    pub approach_tension_max_n: Option<f64>,
    /// Largest slack (free line less the distance) from the order to the first contact (m).
    pub approach_slack_max_m: Option<f64>,
    /// Largest slack in the final and the flare (m).
    pub final_slack_max_m: Option<f64>,
}

/// The cycle, sampled at 50 Hz.
#[derive(Debug, Clone)]
pub struct Cycle {
    system: SampledSystem,
    paper: ReferenceController,
    guidance: LandingGuidance,
    low: LowLevelController,
    order_after_s: f64,
    touchdown_box: TouchdownBox,
    landing: bool,
    last: Guidance,
    events: MissionEvents,
    outcome: Option<LandingOutcome>,
    cause: Option<String>,
    tensions_n: Vec<f64>,
    slack_max_m: f64,
    final_slack_max_m: f64,
    unlatched_rest_s: f64,
}

impl Cycle {
    pub fn new(p: &CycleParams, seed: u64) -> Result<Self, ParamError> {
        p.validate()?;
        let sim = Simulation::new(&p.mission.sim, seed)?;
        Self::from_system(SampledSystem::new(sim), p)
    }

    /// The cycle continuing from `system` (e.g. a task's reset in the figure-of-eight), the
    /// paper's controller in `paper`'s state.
    pub fn resume(
        system: SampledSystem,
        paper: ReferenceController,
        p: &CycleParams,
    ) -> Result<Self, ParamError> {
        let mut c = Self::from_system(system, p)?;
        c.paper = paper;
        Ok(c)
    }

    fn from_system(system: SampledSystem, p: &CycleParams) -> Result<Self, ParamError> {
        let c: &ControllerParams = &p.mission.controller;
        Ok(Self {
            system,
            paper: ReferenceController::new(c)?,
            guidance: LandingGuidance::new(&p.landing_params(), &c.low)?,
            low: LowLevelController::new(&c.low)?,
            order_after_s: p.landing_order_after_s,
            touchdown_box: p.touchdown_box,
            landing: false,
            last: Guidance::default(),
            events: MissionEvents::default(),
            outcome: None,
            cause: None,
            tensions_n: Vec::new(),
            slack_max_m: 0.0,
            final_slack_max_m: 0.0,
            unlatched_rest_s: 0.0,
        })
    }

    pub fn sim(&self) -> &Simulation {
        self.system.sim()
    }

    /// The landing has been ordered.
    pub fn landing(&self) -> bool {
        self.landing
    }

    pub fn outcome(&self) -> Option<LandingOutcome> {
        self.outcome
    }

    /// The guidance of the last sample (for records).
    pub fn guidance(&self) -> &Guidance {
        &self.last
    }

    pub fn events(&self) -> &MissionEvents {
        &self.events
    }

    /// Orders the landing now: the station's landing mode, the landing guidance from the
    /// aircraft's position `meas`.
    pub fn order_landing(&mut self, meas: &OnboardMeasurements) {
        if !self.landing {
            self.landing = true;
            self.system.begin_landing();
            self.guidance.begin(meas);
        }
    }

    /// One controller sample: measure, decide the order, compute, hold for `CONTROL_PERIOD_S`,
    /// then judge the landing.
    pub fn sample(&mut self) -> Result<(), Error> {
        let meas = self.system.measure();
        let inputs = if self.landing {
            self.landing_inputs(&meas)
        } else {
            let before = self.paper.high().state().active_target;
            let (inputs, out) = self.paper.update(&meas, CONTROL_PERIOD_S);
            self.note_phase(out.phase);
            self.last = Guidance::from(&out);
            let switched_to_p1 =
                before == Some(Target::P2) && out.active_target == Some(Target::P1);
            if switched_to_p1 && self.sim().time_s() >= self.order_after_s {
                self.order_landing(&meas);
                self.landing_inputs(&meas)
            } else {
                inputs
            }
        };
        self.system.hold(inputs)?;
        self.events.plant = *self.sim().events();
        if self.landing && self.outcome.is_none() {
            self.judge();
        }
        Ok(())
    }

    fn landing_inputs(&mut self, meas: &OnboardMeasurements) -> crate::measurements::ControlInputs {
        let out = self.guidance.update(meas);
        self.last = Guidance {
            refs: out.refs,
            course_ref_rad: out.course_ref_rad,
            altitude_ref_m: out.altitude_ref_m,
            phase: out.phase,
            active_target: None,
        };
        self.low.update(&out.refs, meas, CONTROL_PERIOD_S)
    }

    fn note_phase(&mut self, phase: Phase) {
        let t = self.sim().time_s();
        if phase != Phase::WaitingOnSlide {
            self.events.takeoff_detected_s.get_or_insert(t);
        }
        if matches!(phase, Phase::Transition | Phase::FigureEight) {
            self.events.safe_altitude_s.get_or_insert(t);
        }
        if phase == Phase::FigureEight {
            self.events.figure_eight_s.get_or_insert(t);
        }
    }

    /// The landing's verdict after a sample, and the approach's line statistics.
    fn judge(&mut self) {
        let sim = self.system.sim();
        let Some(ev) = sim.landing_events().copied() else {
            return;
        };
        let slack = (sim.ground_station().free_length_m() - sim.tether().distance_m).max(0.0);
        if ev.touchdown.is_none() {
            self.tensions_n.push(sim.tether().tension_n);
            self.slack_max_m = self.slack_max_m.max(slack);
            if matches!(self.last.phase, Phase::LandingFinal | Phase::LandingFlare) {
                self.final_slack_max_m = self.final_slack_max_m.max(slack);
            }
        }
        let verdict = |o: LandingOutcome, cause: &str| Some((o, Some(cause.to_string())));
        let decided = if ev.side_strike_s.is_some() {
            verdict(LandingOutcome::MissedLanding, "side_strike")
        } else if let Some(td) = ev.touchdown
            && let Some(limit) = self.touchdown_box.violation(&td, ev.peak_normal_n)
        {
            verdict(LandingOutcome::HardLanding, limit)
        } else if sim.contact() == Contact::Crashed {
            verdict(LandingOutcome::MissedLanding, "ground_contact")
        } else if sim.latched() {
            (sim.ground_station().slide_speed_m_s().abs() < AT_REST_M_S)
                .then_some((LandingOutcome::Landed, None))
        } else {
            let along = sim.deck_position().unwrap_or_default();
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
                RailsApproach::RailsEnd => -s - along.along_m,
                RailsApproach::TakeoffCourse => along.along_m - (gs.slide.rail_length_m - s),
            };
            let short_final = matches!(
                self.last.phase,
                Phase::LandingFinal | Phase::LandingFlare | Phase::LandingRollout
            );
            if short_final && past_m > OVERRUN_M {
                verdict(LandingOutcome::MissedLanding, "overrun")
            } else if self.unlatched_rest_s >= UNLATCHED_REST_S {
                verdict(LandingOutcome::MissedLanding, "unlatched_rest")
            } else {
                None
            }
        };
        if let Some((o, cause)) = decided {
            self.outcome = Some(o);
            self.cause = cause;
        }
    }

    /// The landing's figures so far.
    pub fn report(&self) -> LandingReport {
        let ev = self.sim().landing_events().copied().unwrap_or_default();
        let ordered = self.landing;
        LandingReport {
            outcome: self.outcome,
            cause: self.cause.clone(),
            events: ev,
            time_to_land_s: ev.latch.zip(ev.order_s).map(|(l, o)| l.t_s - o),
            approach_tension_p50_n: percentile(self.tensions_n.clone(), 0.5),
            approach_tension_p95_n: percentile(self.tensions_n.clone(), 0.95),
            approach_tension_max_n: self.tensions_n.iter().copied().reduce(f64::max),
            approach_slack_max_m: ordered.then_some(self.slack_max_m),
            final_slack_max_m: ordered.then_some(self.final_slack_max_m),
        }
    }

    /// The current state as a log record.
    pub fn record(&self) -> Record {
        Record::capture(self.sim(), &self.last)
    }
}

/// The recorded cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleLog {
    pub log: MissionLog,
    pub landing: LandingReport,
}

/// Flies the cycle for at most `params.mission.duration_s`, recording at 50 Hz; stops one
/// second after the landing's outcome (or at a crash).
pub fn run_cycle(params: &CycleParams, seed: u64) -> Result<CycleLog, Error> {
    let mut c = Cycle::new(params, seed)?;
    let samples = (params.mission.duration_s / CONTROL_PERIOD_S).round() as usize;
    let mut records = Vec::with_capacity(samples + 1);
    let lumped = params.mission.sim.tether.model == TetherModel::Lumped;
    let mut lines = Vec::new();
    let mut record = |c: &Cycle| {
        records.push(c.record());
        if lumped {
            lines.push(line_points(c.sim()));
        }
    };
    record(&c);
    let mut after = None;
    for _ in 0..samples {
        c.sample()?;
        record(&c);
        if c.outcome().is_some() {
            let t = c.sim().time_s();
            if t - *after.get_or_insert(t) >= 1.0 {
                break;
            }
        }
        if c.sim().contact() == Contact::Crashed {
            break;
        }
    }
    Ok(CycleLog {
        landing: c.report(),
        log: MissionLog {
            records,
            lines,
            events: *c.events(),
            params: params.mission.clone(),
            seed,
        },
    })
}

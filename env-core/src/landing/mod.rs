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
mod judge;

pub use criteria::TouchdownBox;
pub use judge::{JudgedState, LandingJudge};

use serde::{Deserialize, Serialize};

use crate::controller::{
    CONTROL_PERIOD_S, ControllerParams, LandingGuidance, LandingParams, LowLevelController, Phase,
    ReferenceController, Target,
};
use crate::error::{Error, ParamError, check_range};
use crate::measurements::OnboardMeasurements;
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

/// The landing order's rule: at a switch from p^II to p^I (eq. 29; `before`, `after`: the
/// active target before and after the sample) at or after `order_after_s` (s; `t_s` now).
pub fn landing_order_due(
    before: Option<Target>,
    after: Option<Target>,
    t_s: f64,
    order_after_s: f64,
) -> bool {
    before == Some(Target::P2) && after == Some(Target::P1) && t_s >= order_after_s
}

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
    landing: bool,
    last: Guidance,
    events: MissionEvents,
    judge: LandingJudge,
    /// The last sample's measurements.
    measured: OnboardMeasurements,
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
            landing: false,
            last: Guidance::default(),
            events: MissionEvents::default(),
            judge: LandingJudge::new(p.touchdown_box),
            measured: OnboardMeasurements::default(),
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
        self.judge.outcome()
    }

    /// The guidance of the last sample (for records).
    pub fn guidance(&self) -> &Guidance {
        &self.last
    }

    pub fn events(&self) -> &MissionEvents {
        &self.events
    }

    /// The last sample's measurements, as the sensors gave them.
    pub fn measured(&self) -> &OnboardMeasurements {
        &self.measured
    }

    /// The landing guidance (its phase, its navigation filter's estimate).
    pub fn landing_guidance(&self) -> &LandingGuidance {
        &self.guidance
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
        self.measured = meas;
        let inputs = if self.landing {
            self.landing_inputs(&meas)
        } else {
            let before = self.paper.high().state().active_target;
            let (inputs, out) = self.paper.update(&meas, CONTROL_PERIOD_S);
            self.note_phase(out.phase);
            self.last = Guidance::from(&out);
            let t = self.sim().time_s();
            if landing_order_due(before, out.active_target, t, self.order_after_s) {
                self.order_landing(&meas);
                self.landing_inputs(&meas)
            } else {
                inputs
            }
        };
        self.system.hold(inputs)?;
        self.events.plant = *self.sim().events();
        if self.landing {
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
        let mut inputs = self.low.update(&out.refs, meas, CONTROL_PERIOD_S);
        inputs.spoiler = self
            .guidance
            .params()
            .spoiler(out.refs.airspeed_m_s, meas.airspeed_m_s);
        inputs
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

    /// The landing's verdict after a sample ([`LandingJudge`]): the short final and the final
    /// are the guidance's phases.
    fn judge(&mut self) {
        let sim = self.system.sim();
        let at = JudgedState {
            along_m: sim.deck_position().unwrap_or_default().along_m,
            short_final: matches!(
                self.last.phase,
                Phase::LandingFinal | Phase::LandingFlare | Phase::LandingRollout
            ),
            in_final: matches!(self.last.phase, Phase::LandingFinal | Phase::LandingFlare),
        };
        self.judge.judge(sim, &at);
    }

    /// The landing's figures so far.
    pub fn report(&self) -> LandingReport {
        self.judge.report(self.sim())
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

#[cfg(test)]
mod tests;

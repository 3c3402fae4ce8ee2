//! The mission runner: the whole system from standstill on the slide, flown by the paper's
//! controller at 50 Hz, the ground station launching on its own; records at 50 Hz every
//! declared signal ([`crate::telemetry`]), which include all the paper plots (Figs. 5, 10-13).

use crate::controller::{
    CONTROL_PERIOD_S, ControllerParams, HighLevelOutput, Phase, ReferenceController,
};
use crate::error::{Error, ParamError, check_range};
use crate::measurements::{ControlInputs, OnboardMeasurements};
use crate::sim::{Contact, Events, SimParams, Simulation};
use crate::telemetry::{Guidance, Record, line_points};
use crate::tether::TetherModel;
use serde::{Deserialize, Serialize};

/// A mission: the system, the controller and how long to fly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionParams {
    pub sim: SimParams,
    pub controller: ControllerParams,
    /// Simulated duration (s). (default: 120)
    pub duration_s: f64,
}

impl Default for MissionParams {
    fn default() -> Self {
        Self {
            sim: SimParams::default(),
            controller: ControllerParams::default(),
            duration_s: 120.0,
        }
    }
}

impl MissionParams {
    /// The paper's mission in a named wind preset: the controller's take-off course is the
    /// rails' direction, as the aircraft estimates it on the slide.
    pub fn preset(wind: &str) -> Result<Self, ParamError> {
        let mut p = Self::default();
        p.sim.wind = crate::wind::WindParams::preset(wind, p.sim.takeoff_course_rad)?;
        Ok(p)
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("duration_s", self.duration_s, 0.0, 36_000.0, "s")?;
        self.sim.validate().map_err(|e| e.within("sim"))?;
        self.controller.validate()?;
        crate::feasibility::check(self)
    }
}

/// Mission events (simulated time, s): the plant's and the controller's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MissionEvents {
    pub plant: Events,
    /// Take-off detected on board (eq. 17).
    pub takeoff_detected_s: Option<f64>,
    /// Safe altitude reached (eq. 26): the transition starts.
    pub safe_altitude_s: Option<f64>,
    /// First target switch: the figure-of-eight starts.
    pub figure_eight_s: Option<f64>,
}

/// The recorded mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissionLog {
    /// Every declared signal ([`crate::telemetry::SIGNALS`]) at 50 Hz, from t = 0.
    pub records: Vec<Record>,
    /// The line at each record ([`crate::telemetry::LINE_SIGNAL`]) when the tether is the
    /// lumped line; empty otherwise.
    #[serde(default)]
    pub lines: Vec<Vec<[f64; 3]>>,
    pub events: MissionEvents,
    pub params: MissionParams,
    pub seed: u64,
}

/// The simulation sampled at the on-board controller's rate, `CONTROL_PERIOD_S` (50 Hz), with a
/// zero-order hold in between: what every controller drives, the paper's ([`ClosedLoop`]), a
/// task's low level or an agent's held surface commands (`task::TaskEnv`).
#[derive(Debug, Clone)]
pub struct SampledSystem {
    sim: Simulation,
    steps_per_sample: u64,
}

impl SampledSystem {
    pub fn new(sim: Simulation) -> Self {
        let steps_per_sample = (CONTROL_PERIOD_S / sim.params().dt_s).round().max(1.0) as u64;
        Self {
            sim,
            steps_per_sample,
        }
    }

    /// The simulation (read access: state, events, signals).
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// Sets or clears the winch's external reel-speed reference (m/s at the line), held until
    /// the next call: [`crate::ground_station::GroundStation::set_reel_speed_command`].
    pub fn set_reel_speed_command(
        &mut self,
        reel_speed_m_s: Option<f64>,
    ) -> Result<(), ParamError> {
        self.sim.set_reel_speed_command(reel_speed_m_s)
    }

    /// The landing order to the plant and the ground station ([`Simulation::begin_landing`]).
    pub fn begin_landing(&mut self) {
        self.sim.begin_landing();
    }

    /// Physics steps per sample.
    pub fn steps_per_sample(&self) -> u64 {
        self.steps_per_sample
    }

    /// The on-board sensors' sample now (draws the sensor noise: once per sample).
    pub fn measure(&mut self) -> OnboardMeasurements {
        self.sim.sample_measurements()
    }

    /// Holds `inputs` for one sample period. Until the ground station starts the launch the
    /// aircraft is latched on the cradle with its motor and servos disarmed (the paper's passive
    /// wait, Sec. III-B-3): the simulated slide is free along the rails before the launch, so
    /// thrust would push it off at zero speed; the inputs are zero then, whatever the caller's.
    pub fn hold(&mut self, inputs: ControlInputs) -> Result<(), Error> {
        let latched =
            self.sim.contact() == Contact::OnSlide && !self.sim.ground_station().launched();
        self.sim.set_inputs(if latched {
            ControlInputs::default()
        } else {
            inputs
        });
        for _ in 0..self.steps_per_sample {
            self.sim.step()?;
        }
        Ok(())
    }
}

/// The paper's mission loop: the [`ReferenceController`] flies the [`SampledSystem`], sampled
/// every `CONTROL_PERIOD_S`; records the controller's events.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    system: SampledSystem,
    controller: ReferenceController,
    last_output: Option<HighLevelOutput>,
    events: MissionEvents,
}

impl ClosedLoop {
    pub fn new(params: &MissionParams, seed: u64) -> Result<Self, ParamError> {
        params.validate()?;
        let sim = Simulation::new(&params.sim, seed)?;
        Ok(Self::with_controller(
            sim,
            ReferenceController::new(&params.controller)?,
        ))
    }

    /// The mission of `sim` flown by `controller` from their present states (a reset's
    /// parts built once and copied: [`crate::sim::SimTemplate`]); nothing is validated.
    pub fn with_controller(sim: Simulation, controller: ReferenceController) -> Self {
        Self {
            system: SampledSystem::new(sim),
            controller,
            last_output: None,
            events: MissionEvents::default(),
        }
    }

    /// The simulation (read access).
    pub fn sim(&self) -> &Simulation {
        self.system.sim()
    }

    /// The controller (read access: phase, state, gains).
    pub fn controller(&self) -> &ReferenceController {
        &self.controller
    }

    /// The sampled system and the controller, e.g. to hand the system over to another
    /// controller mid-mission.
    pub fn into_parts(self) -> (SampledSystem, ReferenceController) {
        (self.system, self.controller)
    }

    /// One controller sample: measure, compute, hold for `CONTROL_PERIOD_S`.
    pub fn sample(&mut self) -> Result<(), Error> {
        let (_, inputs) = self.decide();
        self.hold(inputs)
    }

    /// The first half of [`Self::sample`]: measure and compute (the controller's state
    /// advances), without holding: a caller may hand the system over at this sample instead
    /// (the landing task's reset at the landing order).
    pub fn decide(&mut self) -> (OnboardMeasurements, ControlInputs) {
        let meas = self.system.measure();
        let (inputs, out) = self.controller.update(&meas, CONTROL_PERIOD_S);
        self.note_phase(&out);
        self.last_output = Some(out);
        (meas, inputs)
    }

    /// The second half of [`Self::sample`]: holds `inputs` for `CONTROL_PERIOD_S`.
    pub fn hold(&mut self, inputs: ControlInputs) -> Result<(), Error> {
        self.system.hold(inputs)?;
        self.events.plant = *self.sim().events();
        Ok(())
    }

    fn note_phase(&mut self, out: &HighLevelOutput) {
        let t = self.sim().time_s();
        if out.phase != Phase::WaitingOnSlide {
            self.events.takeoff_detected_s.get_or_insert(t);
        }
        if matches!(out.phase, Phase::Transition | Phase::FigureEight) {
            self.events.safe_altitude_s.get_or_insert(t);
        }
        if out.phase == Phase::FigureEight {
            self.events.figure_eight_s.get_or_insert(t);
        }
    }

    pub fn last_output(&self) -> Option<&HighLevelOutput> {
        self.last_output.as_ref()
    }

    pub fn events(&self) -> &MissionEvents {
        &self.events
    }

    /// The current state as a log record.
    pub fn record(&self) -> Record {
        let guidance = self
            .last_output
            .as_ref()
            .map(Guidance::from)
            .unwrap_or_default();
        Record::capture(self.sim(), &guidance)
    }
}

/// Flies the mission for `params.duration_s` and records it at the controller's 50 Hz. The run
/// stops early at a crash (the last record shows it).
pub fn run_mission(params: &MissionParams, seed: u64) -> Result<MissionLog, Error> {
    let mut cl = ClosedLoop::new(params, seed)?;
    let samples = (params.duration_s / CONTROL_PERIOD_S).round() as usize;
    let mut records = Vec::with_capacity(samples + 1);
    let lumped = params.sim.tether.model == TetherModel::Lumped;
    let mut lines = Vec::new();
    let mut record = |cl: &ClosedLoop| {
        records.push(cl.record());
        if lumped {
            lines.push(line_points(cl.sim()));
        }
    };
    record(&cl);
    for _ in 0..samples {
        cl.sample()?;
        record(&cl);
        if cl.sim().contact() == Contact::Crashed {
            break;
        }
    }
    Ok(MissionLog {
        records,
        lines,
        events: *cl.events(),
        params: params.clone(),
        seed,
    })
}

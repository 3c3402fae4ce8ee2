//! Parameters of a task: which environment, how the agent acts, the wind, the decision period,
//! the episode length, the reward weights, the action ranges and the flight envelope.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::env::MAX_TAKEOFF_S;
use super::landing::LandingTaskParams;
use super::reward::RewardParams;
use crate::controller::{CONTROL_PERIOD_S, CoordinatedWinchParams, Phase};
use crate::error::{ParamError, check_range};
use crate::mission::MissionParams;
use crate::sensors::SensorParams;
use crate::sim::PlantKind;

/// Registered id of the guidance task that starts at the safe altitude.
pub const FIGURE_EIGHT_ID: &str = "tetherfly/FigureEight-v1";
/// Registered id of the whole mission from standstill on the slide.
pub const TAKEOFF_FIGURE_EIGHT_ID: &str = "tetherfly/TakeoffFigureEight-v1";
/// Registered id of the figure-of-eight with the winch's reel speed in the agent's action and the
/// ground station's state in its observation (`coordinated`: issue 17, the paper's "coordinated
/// control of the aircraft and of the ground station").
pub const COORDINATED_FIGURE_EIGHT_ID: &str = "tetherfly/CoordinatedFigureEight-v1";
/// Registered id of the landing from the landing order after the paper's figure-of-eight
/// (issue 17).
pub const LANDING_ID: &str = "tetherfly/Landing-v1";
/// Registered id of the whole cycle: take-off, figure-of-eight, landing (issue 17).
pub const TAKEOFF_FLY_LAND_ID: &str = "tetherfly/TakeoffFlyLand-v1";
/// Every registered id, in registration order.
pub const TASK_IDS: [&str; 5] = [
    FIGURE_EIGHT_ID,
    TAKEOFF_FIGURE_EIGHT_ID,
    COORDINATED_FIGURE_EIGHT_ID,
    LANDING_ID,
    TAKEOFF_FLY_LAND_ID,
];

mod ranges;
mod wind_spec;

pub use ranges::{Envelope, GuidanceRanges, SurfaceRanges};
pub use wind_spec::WindSpec;

/// Tolerance on "a multiple of the control period" (s).
const PERIOD_MULTIPLE_TOL_S: f64 = 1e-9;

/// Which episode the task flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskKind {
    /// The reference controller takes off and climbs to the safe altitude (eq. 26); the agent
    /// flies from there (where the paper's transition begins).
    #[default]
    FigureEight,
    /// From standstill on the slide; the ground station launches on its own.
    TakeoffFigureEight,
    /// The reference controller takes off and flies the figure-of-eight until the landing
    /// order ([`LandingTaskParams::order_after_s`]); the agent lands from there.
    Landing,
    /// From standstill on the slide: take-off, figure-of-eight, and after the landing order
    /// the landing.
    TakeoffFlyLand,
}

impl TaskKind {
    /// The phase an episode of the kind starts in: the transition (FigureEight, after the
    /// reference take-off) or waiting on the slide.
    pub fn reset_phase(self) -> Phase {
        match self {
            TaskKind::FigureEight => Phase::Transition,
            TaskKind::TakeoffFigureEight | TaskKind::TakeoffFlyLand => Phase::WaitingOnSlide,
            TaskKind::Landing => Phase::LandingOutbound,
        }
    }

    /// Default decision period (s) of the kind: 0.1 s for the figure-of-eight tasks; 0.02 s,
    /// the on-board controller's own period, for the landing tasks: the deck is 0.4 s of
    /// flight long (4.8 m at 12 m/s), and the reference landing guidance, designed at 50 Hz
    /// (its lateral and vertical state feedback), misses when its references are held longer
    /// (docs/tasks.md "Landing" has the measurement).
    pub fn default_decision_period_s(self) -> f64 {
        if self.lands() { CONTROL_PERIOD_S } else { 0.1 }
    }

    /// The kinds with a landing.
    pub fn lands(self) -> bool {
        matches!(self, TaskKind::Landing | TaskKind::TakeoffFlyLand)
    }

    /// The kinds whose agent flies the take-off from standstill.
    pub fn from_standstill(self) -> bool {
        matches!(
            self,
            TaskKind::TakeoffFigureEight | TaskKind::TakeoffFlyLand
        )
    }

    /// Default episode length (s) of the kind: 120 s of pattern flight, or 150 s from
    /// standstill (the paper's take-off and climb take about 4 s, the first switch about 15 s);
    /// 90 s from the landing order (the reference lands in 30-40 s), 180 s for the cycle (the
    /// cycle's `landing::CycleParams` duration: the order at 60-80 s, then the landing).
    pub fn default_episode_duration_s(self) -> f64 {
        match self {
            TaskKind::FigureEight => 120.0,
            TaskKind::TakeoffFigureEight => 150.0,
            TaskKind::Landing => 90.0,
            TaskKind::TakeoffFlyLand => 180.0,
        }
    }
}

/// What the three action components command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionMode {
    /// Roll, pitch and airspeed references, tracked by the paper's low-level loops (eqs. 10-15)
    /// at 50 Hz.
    #[default]
    Guidance,
    /// Aileron, elevator and thrust commands, held for the decision period.
    Surfaces,
}

impl ActionMode {
    pub const NAMES: [&'static str; 2] = ["guidance", "surfaces"];
}

/// What a coordinated task does with the action's reel-speed component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReelSpeedAction {
    /// The winch's speed loop tracks it (the coordinated system).
    #[default]
    Commanded,
    /// The station's own spring-zone law sets the winch's reference and the component is
    /// ignored: the paper's decoupled system in the coordinated task's spaces, for comparison.
    Ignored,
}

impl ReelSpeedAction {
    pub const NAMES: [&'static str; 2] = ["commanded", "ignored"];
}

/// Everything that defines a task. The pattern (targets p^I, p^II, switching tolerance
/// delta_X, safe altitude) is the reference controller's, `mission.controller.high`, so that
/// the task and its reference policy share one definition.
///
/// `plant`, `wind` and `sensors` are the task's: they replace `mission.sim.plant`,
/// `mission.sim.wind` and `mission.sim.sensors` (which [`TaskParams::normalized`] overwrites).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskParams {
    /// Which episode. (default: figure_eight)
    pub kind: TaskKind,
    /// What the actions command. (default: guidance)
    pub action_mode: ActionMode,
    /// The aircraft model. (default: 6dof)
    pub plant: PlantKind,
    /// The wind of each episode. (default: random)
    pub wind: WindSpec,
    /// Time between two agent decisions (s): a multiple of the 0.02 s control period, in
    /// [0.02, 1.0]. (default: 0.1; 0.02 for the landing tasks,
    /// [`TaskKind::default_decision_period_s`])
    pub decision_period_s: f64,
    /// Append the ground station's tether length, tether speed and spring compression to the
    /// observation. (default: false, the paper's decoupled design; implied by `coordinated`)
    pub observe_ground_station: bool,
    /// The coordinated system: a fourth action component, the winch's reel-speed reference
    /// (-1 .. 1 onto the winch's range, [`TaskParams::reel_speed_range_m_s`]), and the ground
    /// station's state in the observation (its tether length, speed and spring compression, the
    /// tension at the station, the slide's travel and speed). (default: false; true for
    /// CoordinatedFigureEight-v1)
    pub coordinated: bool,
    /// With `coordinated`: whether the winch tracks the reel-speed component (`commanded`) or
    /// the station's spring-zone law runs and the component is ignored (`ignored`: the paper's
    /// decoupled system in the same spaces). (default: commanded)
    pub reel_speed_action: ReelSpeedAction,
    /// The coordinated reference law's gains (the reference policy's reel speed with
    /// `coordinated`; docs/controller.md, "Coordinated ground station").
    pub coordinated_law: CoordinatedWinchParams,
    /// Episode length (s), counted from the agent's first decision; the episode is truncated
    /// after ceil(episode_duration_s / decision_period_s) steps. (default: 120 for figure_eight,
    /// 150 for takeoff_figure_eight)
    pub episode_duration_s: f64,
    /// On-board sensor noise. (default: ideal)
    pub sensors: SensorParams,
    /// The system and the reference controller.
    pub mission: MissionParams,
    /// Reward weights.
    pub reward: RewardParams,
    /// Ranges of the guidance actions.
    pub guidance: GuidanceRanges,
    /// Ranges of the surface actions.
    pub surfaces: SurfaceRanges,
    /// Termination limits.
    pub envelope: Envelope,
    /// The landing tasks' options (ignored by the others).
    pub landing: LandingTaskParams,
}

impl Default for TaskParams {
    fn default() -> Self {
        Self::new(TaskKind::FigureEight)
    }
}

impl TaskParams {
    /// The defaults of a task kind.
    pub fn new(kind: TaskKind) -> Self {
        Self {
            kind,
            action_mode: ActionMode::Guidance,
            plant: PlantKind::SixDof,
            wind: WindSpec::Random,
            decision_period_s: kind.default_decision_period_s(),
            observe_ground_station: false,
            coordinated: false,
            reel_speed_action: ReelSpeedAction::Commanded,
            coordinated_law: CoordinatedWinchParams::default(),
            episode_duration_s: kind.default_episode_duration_s(),
            sensors: SensorParams::default(),
            mission: MissionParams::default(),
            reward: RewardParams::default(),
            guidance: GuidanceRanges::default(),
            surfaces: SurfaceRanges::default(),
            envelope: Envelope::default(),
            landing: LandingTaskParams::default(),
        }
    }

    /// The defaults of a registered id ([`TASK_IDS`]).
    pub fn for_id(id: &str) -> Result<Self, ParamError> {
        match id {
            FIGURE_EIGHT_ID => Ok(Self::new(TaskKind::FigureEight)),
            TAKEOFF_FIGURE_EIGHT_ID => Ok(Self::new(TaskKind::TakeoffFigureEight)),
            COORDINATED_FIGURE_EIGHT_ID => Ok(Self {
                coordinated: true,
                ..Self::new(TaskKind::FigureEight)
            }),
            LANDING_ID => Ok(Self::new(TaskKind::Landing)),
            TAKEOFF_FLY_LAND_ID => Ok(Self::new(TaskKind::TakeoffFlyLand)),
            other => Err(ParamError::new(
                "task_id",
                format!("{other:?}"),
                format!("one of {TASK_IDS:?}"),
            )),
        }
    }

    /// The range the reel-speed action component maps onto (m/s at the line, positive paying
    /// out): the winch's, +- its rated speed times the drum radius.
    pub fn reel_speed_range_m_s(&self) -> [f64; 2] {
        self.mission.sim.ground_station.winch.reel_speed_range_m_s()
    }

    /// Whether the agent's reel-speed component drives the winch.
    pub fn commands_reel_speed(&self) -> bool {
        self.coordinated && self.reel_speed_action == ReelSpeedAction::Commanded
    }

    /// Control ticks (50 Hz samples) per decision.
    pub fn ticks_per_decision(&self) -> u32 {
        (self.decision_period_s / CONTROL_PERIOD_S).round().max(1.0) as u32
    }

    /// Decisions per episode before truncation.
    pub fn max_episode_steps(&self) -> u64 {
        (self.episode_duration_s / self.decision_period_s - 1e-9)
            .ceil()
            .max(1.0) as u64
    }

    /// The mission the episode simulates: `mission` with the task's plant and sensors (the
    /// wind is set per episode); `observe_ground_station` set when `coordinated`.
    pub fn normalized(mut self) -> Self {
        // The coordinated observation extends the ground station's; the landing's extends the
        // coordinated one.
        self.observe_ground_station |= self.coordinated || self.kind.lands();
        self.mission.sim.plant = self.plant;
        self.mission.sim.sensors = self.sensors.clone();
        self
    }

    /// The parameters an env runs with: the single sources checked
    /// ([`TaskParams::check_single_sources`]), normalized ([`TaskParams::normalized`]) and
    /// validated ([`TaskParams::validate`]).
    pub fn checked(&self) -> Result<Self, ParamError> {
        self.check_single_sources()?;
        let p = self.clone().normalized();
        p.validate()?;
        Ok(p)
    }

    /// The first `limit` mission fields (`mission.<path> = value`) that differ from the
    /// paper's (`MissionParams::default()`), the episode's wind aside: what a failed take-off
    /// reports, since a combination of them, each valid alone, can keep the reference
    /// controller from flying.
    pub fn mission_changes(&self, limit: usize) -> Vec<String> {
        let mut value = json(&self.mission);
        let mut default = json(&MissionParams::default());
        for v in [&mut value, &mut default] {
            if let Some(sim) = v.get_mut("sim").and_then(Value::as_object_mut) {
                sim.remove("wind");
            }
        }
        let mut out = Vec::new();
        differences(&value, &default, "mission", limit, &mut out);
        out.into_iter().map(|(p, v)| format!("{p} = {v}")).collect()
    }

    /// Refuses the mission's own settings that the task replaces, naming them with a pointer
    /// to the task's (one place for each setting): `mission.sim.wind` (the task's `wind` sets
    /// every episode's), `mission.duration_s` (the task's `episode_duration_s`), and a
    /// `mission.sim.plant` or `mission.sim.sensors` other than the default that differs from
    /// the task's `plant` / `sensors` ([`TaskParams::normalized`] copies those). A field that
    /// differs is named down to its leaf (`mission.sim.wind.mean_speed_m_s`).
    pub fn check_single_sources(&self) -> Result<(), ParamError> {
        let defaults = MissionParams::default();
        let sim = &self.mission.sim;
        let own = |name: &str, option: &str, value: Value, default: Value| {
            first_difference(&value, &default, &format!("mission.{name}")).map(|(path, v)| {
                ParamError::new(
                    path,
                    v,
                    format!(
                        "unset: the task sets it from its `{option}` option (give the value \
                         there)"
                    ),
                )
            })
        };
        let d = &defaults.sim;
        let checks = [
            ("sim.wind", "wind", true, json(&sim.wind), json(&d.wind)),
            (
                "duration_s",
                "episode_duration_s",
                true,
                json(&self.mission.duration_s),
                json(&defaults.duration_s),
            ),
            (
                "sim.plant",
                "plant",
                sim.plant != self.plant,
                json(&sim.plant),
                json(&d.plant),
            ),
            (
                "sim.sensors",
                "sensors",
                sim.sensors != self.sensors,
                json(&sim.sensors),
                json(&d.sensors),
            ),
        ];
        for (name, option, applies, value, default) in checks {
            if let Some(e) = applies.then(|| own(name, option, value, default)).flatten() {
                return Err(e);
            }
        }
        Ok(())
    }

    /// Checks every field; the error names it (`decision_period_s`, `reward.progress_per_m`,
    /// `mission.sim.aircraft.airframe.mass_kg`).
    pub fn validate(&self) -> Result<(), ParamError> {
        let p = self.decision_period_s;
        check_range("decision_period_s", p, 0.02, 1.0, "s")?;
        let k = (p / CONTROL_PERIOD_S).round();
        if (p - k * CONTROL_PERIOD_S).abs() > PERIOD_MULTIPLE_TOL_S {
            return Err(ParamError::new(
                "decision_period_s",
                p,
                format!("a multiple of the control period {CONTROL_PERIOD_S} s, in [0.02, 1.0] s"),
            ));
        }
        check_range(
            "episode_duration_s",
            self.episode_duration_s,
            p,
            36_000.0,
            "s (at least one decision period)",
        )?;
        self.wind.validate(self.mission.sim.takeoff_course_rad)?;
        self.sensors.validate()?;
        self.mission.validate().map_err(|e| e.within("mission"))?;
        self.reward.validate()?;
        self.guidance.validate()?;
        self.surfaces.validate()?;
        self.envelope.validate()?;
        self.coordinated_law.validate("coordinated_law")?;
        if self.kind.lands() {
            self.landing.validate(&self.mission.sim)?;
            if self.coordinated {
                return Err(ParamError::new(
                    "coordinated",
                    "true",
                    "false with a landing task: the ground station's landing mode drives the \
                     winch (reel-in) and the slide (the catch)",
                ));
            }
            if self.plant != PlantKind::SixDof {
                return Err(ParamError::new(
                    "plant",
                    format!("{:?}", self.plant.name()),
                    "\"6dof\" with a landing task: the paper's control-design model has no \
                     external force but the line's, so it cannot feel the landing deck",
                ));
            }
        }
        if !self.coordinated && self.reel_speed_action != ReelSpeedAction::Commanded {
            return Err(ParamError::new(
                "reel_speed_action",
                "\"ignored\"",
                "\"commanded\" (the default) unless `coordinated` is true: without it the \
                 action has no reel-speed component",
            ));
        }
        self.check_episode_fits()
    }

    /// The episode the task flies must be possible: the FigureEight reset's take-off starts in
    /// time to reach the safe altitude within [`MAX_TAKEOFF_S`] (the climb takes about 3 s
    /// after the launch; 10 s are allowed), a TakeoffFigureEight episode lasts beyond the
    /// launch, and the pattern's targets lie within the flight envelope.
    fn check_episode_fits(&self) -> Result<(), ParamError> {
        let launch_s = self.mission.sim.ground_station.launch_time_s;
        let field = "mission.sim.ground_station.launch_time_s";
        match self.kind {
            TaskKind::FigureEight | TaskKind::Landing if launch_s > MAX_TAKEOFF_S - 10.0 => {
                return Err(ParamError::new(
                    field,
                    launch_s,
                    format!(
                        "at most {} s: the reset's reference take-off must reach the safe \
                         altitude within {MAX_TAKEOFF_S} s",
                        MAX_TAKEOFF_S - 10.0
                    ),
                ));
            }
            TaskKind::TakeoffFigureEight | TaskKind::TakeoffFlyLand
                if launch_s >= self.episode_duration_s =>
            {
                return Err(ParamError::derived(
                    field,
                    launch_s,
                    "before the end of the episode",
                    &[("episode_duration_s", self.episode_duration_s)],
                ));
            }
            _ => {}
        }
        let high = &self.mission.controller.high;
        let env = &self.envelope;
        for (name, t) in [
            ("target_1_xyz_m", high.target_1_xyz_m),
            ("target_2_xyz_m", high.target_2_xyz_m),
        ] {
            let distance = t.iter().map(|c| c * c).sum::<f64>().sqrt();
            if distance >= env.max_distance_m || t[2] >= env.max_altitude_m {
                return Err(ParamError::derived(
                    format!("mission.controller.high.{name}"),
                    format!("{t:?}"),
                    "a target within the flight envelope (closer than envelope.max_distance_m, \
                     lower than envelope.max_altitude_m)",
                    &[
                        ("envelope.max_distance_m", env.max_distance_m),
                        ("envelope.max_altitude_m", env.max_altitude_m),
                    ],
                ));
            }
        }
        Ok(())
    }
}

/// The path and value of the first leaf where `value` differs from `default` (both serde
/// forms), under `path`; `None` if they are equal.
fn first_difference(value: &Value, default: &Value, path: &str) -> Option<(String, Value)> {
    let mut found = Vec::new();
    differences(value, default, path, 1, &mut found);
    found.pop()
}

/// The paths and values of the leaves where `value` differs from `default`, in order, until
/// `out` holds `limit` of them.
fn differences(
    value: &Value,
    default: &Value,
    path: &str,
    limit: usize,
    out: &mut Vec<(String, Value)>,
) {
    if out.len() >= limit {
        return;
    }
    match (value, default) {
        (Value::Object(v), Value::Object(d)) => {
            for (k, x) in v {
                let sub = format!("{path}.{k}");
                match d.get(k) {
                    Some(y) => differences(x, y, &sub, limit, out),
                    None if out.len() < limit => out.push((sub, x.clone())),
                    None => {}
                }
            }
        }
        _ if value == default => {}
        _ => out.push((path.to_owned(), value.clone())),
    }
}

/// The serde form of a setting [`TaskParams::check_single_sources`] compares.
fn json<T: Serialize>(value: &T) -> Value {
    serde_json::to_value(value).unwrap_or(Value::Null)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::sim_rng;
    use crate::wind::WindParams;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn decision_period_must_be_a_multiple_of_the_control_period_in_range() {
        let mut p = TaskParams::default();
        for ok in [0.02, 0.04, 0.1, 0.3, 1.0, 0.1 + 5e-10] {
            p.decision_period_s = ok;
            assert!(p.validate().is_ok(), "{ok}");
        }
        for bad in [0.01, 0.03, 0.105, 1.02, 0.0, -0.1, f64::NAN] {
            p.decision_period_s = bad;
            let e = p.validate().expect_err("bad period");
            assert_eq!(e.field, "decision_period_s", "{bad}");
        }
    }

    #[test]
    fn ids_give_their_kind_and_duration() {
        let a = TaskParams::for_id(FIGURE_EIGHT_ID).unwrap();
        assert_eq!(
            (a.kind, a.episode_duration_s),
            (TaskKind::FigureEight, 120.0)
        );
        assert_eq!(a.max_episode_steps(), 1200);
        let b = TaskParams::for_id(TAKEOFF_FIGURE_EIGHT_ID).unwrap();
        assert_eq!(
            (b.kind, b.episode_duration_s),
            (TaskKind::TakeoffFigureEight, 150.0)
        );
        let e = TaskParams::for_id("tetherfly/Nope-v0").unwrap_err();
        assert!(e.to_string().contains("FigureEight-v1"), "{e}");
    }

    #[test]
    fn wind_spec_round_trips_as_string_or_object() {
        for (spec, json) in [
            (WindSpec::Random, "\"random\""),
            (WindSpec::Preset("side".into()), "\"side\""),
        ] {
            assert_eq!(serde_json::to_string(&spec).unwrap(), json);
            assert_eq!(serde_json::from_str::<WindSpec>(json).unwrap(), spec);
        }
        let custom: WindSpec = serde_json::from_str(r#"{"mean_speed_m_s": 2.0}"#).unwrap();
        let WindSpec::Custom(w) = &custom else {
            panic!("custom expected")
        };
        assert_eq!(w.mean_speed_m_s, 2.0);
        let back: WindSpec =
            serde_json::from_str(&serde_json::to_string(&custom).unwrap()).unwrap();
        assert_eq!(back, custom);
        let e = serde_json::from_str::<WindSpec>("\"hurricane\"").unwrap_err();
        assert!(e.to_string().contains("calm"), "{e}");
        let e = serde_json::from_str::<WindSpec>(r#"{"mean_speed": 2.0}"#).unwrap_err();
        assert!(e.to_string().contains("mean_speed"), "{e}");
    }

    #[test]
    fn random_wind_covers_the_papers_conditions_within_their_ranges() {
        let mut rng = sim_rng(3);
        let mut seen = [0usize; 4];
        for _ in 0..400 {
            let w = WindSpec::Random.draw(&mut rng, 0.0).unwrap();
            w.validate().unwrap();
            let u = w.mean_speed_at_m_s(50.0);
            if u == 0.0 {
                seen[0] += 1;
            } else if w == WindParams::gusty(0.0) {
                seen[3] += 1;
            } else if w.direction_from_rad.abs() < 1e-12 {
                assert!((3.0..=4.0).contains(&u), "front {u}");
                seen[1] += 1;
            } else {
                assert!((3.0..=4.0).contains(&u), "side {u}");
                assert!((w.direction_from_rad.abs() - FRAC_PI_2).abs() < 1e-12);
                seen[2] += 1;
            }
        }
        assert!(seen.iter().all(|&n| n > 60), "{seen:?}");
    }

    #[test]
    fn params_round_trip_and_reject_unknown_fields() {
        let p = TaskParams::for_id(TAKEOFF_FIGURE_EIGHT_ID).unwrap();
        let s = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<TaskParams>(&s).unwrap(), p);
        assert!(serde_json::from_str::<TaskParams>(r#"{"decision_period": 0.1}"#).is_err());
    }
}

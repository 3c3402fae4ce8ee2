//! Parameters of a task: which environment, how the agent acts, the wind, the decision period,
//! the episode length, the reward weights, the action ranges and the flight envelope.

use std::f64::consts::FRAC_PI_2;

use rand::Rng;
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;

use super::env::MAX_TAKEOFF_S;
use super::reward::RewardParams;
use crate::controller::{CONTROL_PERIOD_S, CoordinatedWinchParams, Phase};
use crate::error::{ParamError, check_positive, check_range};
use crate::mission::MissionParams;
use crate::rng::SimRng;
use crate::sensors::SensorParams;
use crate::sim::PlantKind;
use crate::wind::{PRESET_NAMES, WindParams};

/// Registered id of the guidance task that starts at the safe altitude.
pub const FIGURE_EIGHT_ID: &str = "tetherfly/FigureEight-v1";
/// Registered id of the whole mission from standstill on the slide.
pub const TAKEOFF_FIGURE_EIGHT_ID: &str = "tetherfly/TakeoffFigureEight-v1";
/// Registered id of the figure-of-eight with the winch's reel speed in the agent's action and the
/// ground station's state in its observation (`coordinated`: issue 17, the paper's "coordinated
/// control of the aircraft and of the ground station").
pub const COORDINATED_FIGURE_EIGHT_ID: &str = "tetherfly/CoordinatedFigureEight-v1";
/// Every registered id, in registration order.
pub const TASK_IDS: [&str; 3] = [
    FIGURE_EIGHT_ID,
    TAKEOFF_FIGURE_EIGHT_ID,
    COORDINATED_FIGURE_EIGHT_ID,
];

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
}

impl TaskKind {
    /// The phase an episode of the kind starts in: the transition (FigureEight, after the
    /// reference take-off) or waiting on the slide.
    pub fn reset_phase(self) -> Phase {
        match self {
            TaskKind::FigureEight => Phase::Transition,
            TaskKind::TakeoffFigureEight => Phase::WaitingOnSlide,
        }
    }

    /// Default episode length (s) of the kind: 120 s of pattern flight, or 150 s from
    /// standstill (the paper's take-off and climb take about 4 s, the first switch about 15 s).
    pub fn default_episode_duration_s(self) -> f64 {
        match self {
            TaskKind::FigureEight => 120.0,
            TaskKind::TakeoffFigureEight => 150.0,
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

/// The wind of an episode.
///
/// Serde form: a string (`"random"` or a preset name of [`PRESET_NAMES`]) or an object of
/// [`WindParams`] fields (a custom wind).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum WindSpec {
    /// Each episode draws, uniformly, one of the paper's conditions from the episode RNG:
    /// calm; front wind with a mean speed at 50 m uniform in [3, 4] m/s (the pilots' "3-4
    /// m/s" aloft); side wind likewise, from the right or the left of the take-off course
    /// (equally likely); the gusty preset. Front, side and gusty carry MIL-F-8785C turbulence
    /// and the paper's gusts (amplitudes drawn in 3-4 m/s at 50 m).
    #[default]
    Random,
    /// A named preset ([`WindParams::preset`]) at every episode.
    Preset(String),
    /// The same custom wind at every episode.
    Custom(WindParams),
}

impl WindSpec {
    /// `"random"` or a preset name; anything else fails, naming the allowed names.
    pub fn from_name(name: &str) -> Result<Self, ParamError> {
        if name == "random" {
            Ok(WindSpec::Random)
        } else if PRESET_NAMES.contains(&name) {
            Ok(WindSpec::Preset(name.to_owned()))
        } else {
            Err(ParamError::new(
                "wind",
                format!("{name:?}"),
                format!("\"random\", one of {PRESET_NAMES:?}, or an object of WindParams fields"),
            ))
        }
    }

    pub fn validate(&self, takeoff_course_rad: f64) -> Result<(), ParamError> {
        match self {
            WindSpec::Random => Ok(()),
            WindSpec::Preset(name) => WindParams::preset(name, takeoff_course_rad).map(|_| ()),
            WindSpec::Custom(p) => p.validate(),
        }
    }

    /// The wind of one episode. Draw order (Random only): one uniform integer for the
    /// condition, then for front one uniform speed, for side one uniform speed and one
    /// uniform side; calm and gusty draw nothing more.
    pub fn draw(
        &self,
        rng: &mut SimRng,
        takeoff_course_rad: f64,
    ) -> Result<WindParams, ParamError> {
        match self {
            WindSpec::Preset(name) => WindParams::preset(name, takeoff_course_rad),
            WindSpec::Custom(p) => Ok(p.clone()),
            WindSpec::Random => Ok(match rng.random_range(0..4u32) {
                0 => WindParams::calm(),
                1 => WindParams {
                    mean_speed_m_s: rng.random_range(3.0..=4.0),
                    ..WindParams::front(takeoff_course_rad)
                },
                2 => {
                    let speed = rng.random_range(3.0..=4.0);
                    let mut w = WindParams::side(takeoff_course_rad);
                    w.mean_speed_m_s = speed;
                    if rng.random_bool(0.5) {
                        // From the left instead of the right of the take-off course.
                        w.direction_from_rad =
                            crate::frames::wrap_pi(takeoff_course_rad - FRAC_PI_2);
                    }
                    w
                }
                _ => WindParams::gusty(takeoff_course_rad),
            }),
        }
    }
}

impl Serialize for WindSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            WindSpec::Random => s.serialize_str("random"),
            WindSpec::Preset(name) => s.serialize_str(name),
            WindSpec::Custom(p) => p.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for WindSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // A hand-written visitor rather than `#[serde(untagged)]`, so that an unknown key of a
        // custom wind is reported by name instead of "did not match any variant".
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = WindSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(
                    f,
                    "\"random\", one of {PRESET_NAMES:?}, or an object of WindParams fields"
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<WindSpec, E> {
                WindSpec::from_name(v).map_err(E::custom)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<WindSpec, A::Error> {
                WindParams::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(WindSpec::Custom)
            }
        }
        d.deserialize_any(V)
    }
}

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
    /// [0.02, 1.0]. (default: 0.1)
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
            decision_period_s: 0.1,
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
        // The coordinated observation extends the ground station's.
        self.observe_ground_station |= self.coordinated;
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
            TaskKind::FigureEight if launch_s > MAX_TAKEOFF_S - 10.0 => {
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
            TaskKind::TakeoffFigureEight if launch_s >= self.episode_duration_s => {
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

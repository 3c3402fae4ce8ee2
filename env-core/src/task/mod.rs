//! The reinforcement-learning tasks: observation, action mapping, reward, termination and
//! reset, in Rust, so that every front end (Python single env, batched env) shares one
//! definition. `docs/tasks.md` is the user-facing description.
//!
//! - [`TaskParams`]: which task ([`TaskKind`]), the action mode, plant, wind ([`WindSpec`]),
//!   decision period, episode length, sensors, the mission (system and reference controller,
//!   whose targets define the pattern), reward weights ([`RewardParams`]), action ranges and the
//!   flight [`Envelope`]. [`task_config`] applies the Python keyword options.
//! - [`TaskEnv`]: one environment; `reset(seed)`, `step(action)`, `observation()`.
//! - [`ReferencePolicy`]: the paper's controller acting on the observation only.
//! - [`TaskSpec`]: the spaces and limits of a configuration, without building an env.
//!
//! ```
//! use tetherfly_core::task::{TaskEnv, task_config};
//! let params = task_config("tetherfly/FigureEight-v1", r#"{"wind": "calm"}"#).unwrap();
//! let mut env = TaskEnv::new(&params, 0).unwrap();
//! env.reset(Some(42)).unwrap();
//! let out = env.step(&[0.0, 0.3, 0.1]).unwrap();
//! assert!(out.reward.is_finite() && env.observation().len() == env.obs_dim());
//! ```

mod action;
mod env;
mod landing;
mod observation;
mod options;
mod params;
mod policy;
mod reward;
mod spec;

use thiserror::Error;

use crate::error::{Error as CoreError, ParamError};

pub use action::{
    ACTION_DIM, ActionValue, Command, IDX_REEL_SPEED, MAX_ACTION_DIM, action_dim, action_names,
    check_action, normalized_to_range, range_to_normalized, reel_speed_of_action,
};
pub use env::{
    EpisodeLog, MAX_RESET_ATTEMPTS, MAX_TAKEOFF_S, StepOutcome, TaskEnv, TaskEnvSnapshot,
};
pub use landing::{
    CradleFrame, CradleSignals, LANDING_METRIC_NAMES, LandingMetrics, LandingTaskParams,
    OVERRUN_HEIGHT_M,
};
pub use observation::{
    IDX_CRADLE_ALONG, IDX_LANDING_ORDERED, IDX_SLIDE_POSITION, IDX_SLIDE_SPEED,
    IDX_STATION_TENSION, IDX_TARGET_1, IDX_TARGET_2, IDX_TETHER_LENGTH, IDX_TWIST, IDX_ZONE,
    MAX_OBS_DIM, MAX_OBSERVED_TWIST_TURNS, OBS_DIM_COORDINATED, OBS_DIM_LANDING, OBS_DIM_ONBOARD,
    OBS_DIM_WITH_GROUND, ObservationLayout, StationLink, link_signals_from_observation,
    measurements_from_observation, obs_dim, observation_high, observation_low, observation_names,
};
pub use options::{
    EPISODE_OPTION_KEYS, MISSION_OPTION_KEYS, TASK_OPTION_KEYS, episode_config, mission_config,
    task_config,
};
pub use params::{
    ActionMode, COORDINATED_FIGURE_EIGHT_ID, Envelope, FIGURE_EIGHT_ID, GuidanceRanges, LANDING_ID,
    ReelSpeedAction, SurfaceRanges, TAKEOFF_FIGURE_EIGHT_ID, TAKEOFF_FLY_LAND_ID, TASK_IDS,
    TaskKind, TaskParams, WindSpec,
};
pub use policy::{
    POLICY_STATE_DIM, PolicyAction, PolicyState, ReferencePolicy, decode_state, encode_state,
};
pub use reward::{REWARD_TERM_NAMES, RewardParams, RewardTerms};
pub use spec::{ObservationComponent, TaskSpec};

/// Why an episode terminated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TerminationCause {
    /// Ground contact after lift-off.
    Crash,
    /// A stall that lasted `envelope.max_stall_s`.
    Stall,
    /// All the line paid out (`mission.sim.tether.max_length_m`).
    TetherLimit,
    /// Out of the flight envelope ([`Envelope`]).
    Envelope,
    /// The state became non-finite.
    Numerical,
    /// The tether twisted `envelope.max_twist_turns` ([`crate::metrics::TwistCounter`]).
    TwistLimit,
    /// The landing's first contact broke the touchdown box ([`crate::landing::TouchdownBox`]).
    HardLanding,
    /// A landing off the deck, a strike on its side, an overrun or a rest unlatched.
    MissedLanding,
}

impl TerminationCause {
    /// Stable names: "crash", "stall", "tether_limit", "envelope", "numerical", "twist_limit",
    /// "hard_landing", "missed_landing" (a new cause is appended, so that the codes of the
    /// others stay).
    pub const NAMES: [&'static str; 8] = [
        "crash",
        "stall",
        "tether_limit",
        "envelope",
        "numerical",
        "twist_limit",
        "hard_landing",
        "missed_landing",
    ];

    /// The code of an optional cause in batch outputs: the index in [`Self::NAMES`], -1 for
    /// none.
    pub fn code(cause: Option<Self>) -> i8 {
        cause.map_or(-1, |c| c as i8)
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Crash => "crash",
            Self::Stall => "stall",
            Self::TetherLimit => "tether_limit",
            Self::Envelope => "envelope",
            Self::Numerical => "numerical",
            Self::TwistLimit => "twist_limit",
            Self::HardLanding => "hard_landing",
            Self::MissedLanding => "missed_landing",
        }
    }
}

/// Errors of the task API.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TaskError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Simulation(#[from] CoreError),
    /// A NaN or infinite action component; `action` quotes the caller's values.
    #[error(
        "expected a finite action, got {action} (component {index} is not finite); finite \
         values outside [-1, 1] are clipped"
    )]
    InvalidAction { index: usize, action: String },
    #[error("step() before the first reset(): call reset() first")]
    NotReset,
    #[error("the episode has ended (terminated or truncated): call reset() before step()")]
    EpisodeOver,
    /// The FigureEight reset's reference take-off failed for every seed tried.
    #[error("reset failed after {attempts} attempts: {cause}")]
    ResetFailed { attempts: u32, cause: String },
    #[error("policy state component {index} = {value}: allowed {allowed}")]
    InvalidPolicyState {
        index: usize,
        value: f64,
        allowed: &'static str,
    },
    #[error("expected {what} of length {expected}, got {got}")]
    Shape {
        what: &'static str,
        expected: usize,
        got: usize,
    },
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_coordinated;

//! [`TaskSpec`]: what a front end needs to declare a task's spaces and limits, from its
//! parameters alone (no environment is built): the observation's components with their units
//! and bounds, the action's per mode, the episode's length in steps and seconds, and the names
//! of the reward terms, termination causes and phases.

use super::action::action_names;
use super::observation::{
    ObservationLayout, obs_dim, observation_high, observation_low, observation_names,
};
use super::params::{ActionMode, TaskKind, TaskParams};
use super::reward::REWARD_TERM_NAMES;
use super::{TaskError, TerminationCause};
use crate::controller::{CONTROL_PERIOD_S, PHASE_COUNT, Phase};

/// One observation component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservationComponent {
    pub name: &'static str,
    pub unit: &'static str,
    pub low: f32,
    pub high: f32,
}

/// The declared spaces and limits of a task configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSpec {
    pub kind: TaskKind,
    pub action_mode: ActionMode,
    /// The observation, in order (float32, finite bounds).
    pub observation: Vec<ObservationComponent>,
    /// (name, unit) of the action's components in this task's mode (three, four with
    /// `coordinated`): the physical values that -1 .. 1 map to. Every action component lies
    /// in [-1, 1] (float32).
    pub action: Vec<(&'static str, &'static str)>,
    /// Decisions per episode before truncation: ceil(episode_duration_s / decision_period_s).
    pub max_episode_steps: u64,
    pub decision_period_s: f64,
    pub episode_duration_s: f64,
    /// The on-board controller's period (s): the decision period is a multiple of it.
    pub control_period_s: f64,
    /// The reward terms, in summation order.
    pub reward_terms: &'static [&'static str],
    /// The largest |reward| of one step with these weights ([`RewardParams::step_bound`]).
    ///
    /// [`RewardParams::step_bound`]: super::RewardParams::step_bound
    pub reward_bound: f64,
    pub termination_causes: &'static [&'static str],
    /// Phase names by code.
    pub phase_names: [&'static str; PHASE_COUNT],
    /// The phase a reset leaves the task in.
    pub reset_phase: Phase,
    /// p^I, p^II (X, Y, Z) (m).
    pub targets_xyz_m: [[f64; 3]; 2],
}

impl TaskSpec {
    /// The spec of validated task parameters (the same normalisation and checks as
    /// `TaskEnv::new`).
    pub fn new(params: &TaskParams) -> Result<Self, TaskError> {
        let p = params.checked()?;
        let g = ObservationLayout::of(&p);
        let (names, low, high) = (
            observation_names(g),
            observation_low(g),
            observation_high(g),
        );
        let observation = (0..obs_dim(g))
            .map(|i| ObservationComponent {
                name: names[i].0,
                unit: names[i].1,
                low: low[i],
                high: high[i],
            })
            .collect();
        let high_level = &p.mission.controller.high;
        Ok(Self {
            kind: p.kind,
            action_mode: p.action_mode,
            observation,
            action: action_names(p.action_mode, p.coordinated),
            max_episode_steps: p.max_episode_steps(),
            decision_period_s: p.decision_period_s,
            episode_duration_s: p.episode_duration_s,
            control_period_s: CONTROL_PERIOD_S,
            reward_terms: &REWARD_TERM_NAMES,
            reward_bound: p.reward.step_bound(
                p.ticks_per_decision(),
                CONTROL_PERIOD_S,
                p.kind.lands(),
            ),
            termination_causes: &TerminationCause::NAMES,
            phase_names: Phase::ALL.map(Phase::name),
            reset_phase: p.kind.reset_phase(),
            targets_xyz_m: [high_level.target_1_xyz_m, high_level.target_2_xyz_m],
        })
    }

    pub fn obs_dim(&self) -> usize {
        self.observation.len()
    }

    pub fn action_dim(&self) -> usize {
        self.action.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{
        COORDINATED_FIGURE_EIGHT_ID, FIGURE_EIGHT_ID, LANDING_ID, TAKEOFF_FIGURE_EIGHT_ID,
        TAKEOFF_FLY_LAND_ID, TaskEnv, task_config,
    };

    #[test]
    fn the_spec_is_what_an_env_of_the_same_parameters_has() {
        for (id, opts) in [
            (FIGURE_EIGHT_ID, "{}"),
            (
                TAKEOFF_FIGURE_EIGHT_ID,
                r#"{"observe_ground_station": true, "action_mode": "surfaces",
                    "decision_period_s": 0.04, "episode_duration_s": 30}"#,
            ),
            (COORDINATED_FIGURE_EIGHT_ID, "{}"),
            (TAKEOFF_FIGURE_EIGHT_ID, r#"{"coordinated": true}"#),
            (LANDING_ID, r#"{"action_mode": "surfaces"}"#),
            (TAKEOFF_FLY_LAND_ID, "{}"),
        ] {
            let p = task_config(id, opts).unwrap();
            let spec = TaskSpec::new(&p).unwrap();
            let env = TaskEnv::new(&p, 0).unwrap();
            assert_eq!(spec.obs_dim(), env.obs_dim());
            assert_eq!(spec.max_episode_steps, env.params().max_episode_steps());
            assert_eq!(spec.action, action_names(p.action_mode, p.coordinated));
            assert_eq!(spec.action_dim(), env.action_dim());
            assert!(spec.observation.iter().all(|c| c.low < c.high));
        }
        let p = task_config(TAKEOFF_FIGURE_EIGHT_ID, r#"{"decision_period_s": 0.04}"#).unwrap();
        let s = TaskSpec::new(&p).unwrap();
        assert_eq!(
            (s.max_episode_steps, s.phase_names[3]),
            (3750, "figure_eight")
        );
        let mut bad = p.clone();
        bad.decision_period_s = 0.03;
        assert!(TaskSpec::new(&bad).is_err());
    }
}

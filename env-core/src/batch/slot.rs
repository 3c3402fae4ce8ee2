//! One sub-environment of the batch ([`Slot`]) and its part of a step ([`step_slot`]), run in
//! the worker pool.

use super::EpisodeSummary;
use super::outputs::Record;
use crate::controller::Target;
use crate::task::{LandingMetrics, StepOutcome, TaskEnv, TaskError, TerminationCause};

/// Where a sub-env stands between calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Status {
    NotReset,
    /// Its last reset (or autoreset) failed: no episode until a reset succeeds.
    ResetFailed,
    Running,
    /// Its episode ended: NEXT_STEP resets it at the next step, DISABLED refuses to step it.
    Ended,
}

/// One sub-env and what its last call produced (written to the caller's buffers after the
/// parallel part, so that the parallel part only touches this slot and its rows).
#[derive(Debug, Clone)]
pub(super) struct Slot {
    pub(super) env: TaskEnv,
    pub(super) status: Status,
    pub(super) record: Record,
    /// The error of the last call, if it failed for this sub-env (kept here rather than
    /// collected, so that a step allocates nothing).
    pub(super) error: Option<TaskError>,
    /// Why its last reset failed, while it has no episode because of it (reported by
    /// [`BatchEnv::reset_errors`] after the call that failed).
    pub(super) reset_error: Option<TaskError>,
    /// Whether `reset_error` is new in the last call.
    pub(super) reset_failed_now: bool,
    /// The seed of the reset that started the episode in progress, if one was given.
    pub(super) reset_seed: Option<u64>,
    /// The episode's return so far.
    pub(super) episode_return: f64,
    /// Its ended episodes since the last [`BatchEnv::take_episodes`] (when recording).
    pub(super) episodes: Vec<EpisodeSummary>,
    /// A landing task's metrics of the episode that ended in the last step (taken before the
    /// SAME_STEP autoreset).
    pub(super) ended_landing: Option<LandingMetrics>,
}

impl Slot {
    /// Resets the sub-env with `seed` (`None`: its seed sequence) and writes its first
    /// observation into `row`; a failed reset leaves it without an episode (its row is then
    /// its last observation) and keeps the error for [`BatchEnv::reset_errors`]. True if the
    /// reset succeeded.
    pub(super) fn reset(&mut self, seed: Option<u64>, row: &mut [f32]) -> bool {
        self.reset_failed_now = false;
        match self.env.reset(seed) {
            Ok(obs) => {
                row.copy_from_slice(obs);
                self.status = Status::Running;
                self.reset_seed = seed;
                self.episode_return = 0.0;
                self.reset_error = None;
                true
            }
            Err(e) => {
                row.copy_from_slice(self.env.observation());
                self.status = Status::ResetFailed;
                self.reset_error = Some(e);
                self.reset_failed_now = true;
                false
            }
        }
    }

    /// The summary of the episode that just ended, when recording.
    pub(super) fn log_episode(&mut self, index: usize, out: &StepOutcome, truncated: bool) {
        if let Some(metrics) = self.env.episode_metrics() {
            self.episodes.push(EpisodeSummary {
                env_index: index,
                reset_seed: self.reset_seed,
                episode_seed: self.env.episode_seed().unwrap_or_default(),
                steps: self.env.steps(),
                episode_return: self.episode_return,
                terminated: out.terminated,
                truncated,
                termination: out.termination,
                start_s: self.env.episode_start_s().unwrap_or_default(),
                end_s: out.t_s,
                metrics,
                landing: self.ended_landing.clone(),
            });
        }
    }
}

impl Record {
    pub(super) fn of_step(out: &StepOutcome, truncated: bool) -> Self {
        Self {
            rewards: out.reward,
            terminated: out.terminated,
            truncated,
            reward_terms: out.terms.as_array(),
            termination: TerminationCause::code(out.termination),
            t_s: out.t_s,
            twist_turns: out.twist_turns,
            phase: out.phase.code(),
            active_target: Target::code(Some(out.active_target)),
            autoreset: false,
            reset_failed: false,
        }
    }

    /// A NEXT_STEP reset step: reward 0, flags false, no termination, the reset's state (or,
    /// if the reset failed, `reset_failed` and no state: time 0, target -1).
    pub(super) fn of_reset(env: &TaskEnv, failed: bool) -> Self {
        Self {
            termination: -1,
            t_s: env.time_s(),
            twist_turns: env.twist_turns().unwrap_or_default(),
            phase: env.phase().map_or(0, |p| p.code()),
            active_target: Target::code(env.active_target()),
            autoreset: true,
            reset_failed: failed,
            ..Self::default()
        }
    }
}

/// One sub-env's part of [`BatchEnv::step`]: writes its observation row (and its final row in
/// SAME_STEP), its record and, when an episode ends and the batch records, its summary. An
/// autoreset that fails sets the record's `reset_failed` (see [`BatchEnv::step`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn step_slot(
    index: usize,
    slot: &mut Slot,
    action: &[f32],
    reset_seed: Option<u64>,
    max_steps: u64,
    same_step: bool,
    row: &mut [f32],
    final_row: &mut [f32],
) -> Result<(), TaskError> {
    slot.reset_failed_now = false;
    slot.ended_landing = None;
    if slot.status == Status::Ended {
        // NEXT_STEP: the pending reset replaces this step (the action is ignored).
        let failed = !slot.reset(reset_seed, row);
        slot.record = Record::of_reset(&slot.env, failed);
        return Ok(());
    }
    let outcome = slot.env.step(action)?;
    slot.episode_return += outcome.reward;
    // The batch's time limit can come before the task's, and a step that reaches it is
    // truncated even when it also terminates (Gymnasium's TimeLimit semantics: what
    // SyncVectorEnv over `gym.make` reports).
    let truncated = outcome.truncated || slot.env.steps() >= max_steps;
    slot.record = Record::of_step(&outcome, truncated);
    if !(outcome.terminated || truncated) {
        row.copy_from_slice(slot.env.observation());
        return Ok(());
    }
    slot.ended_landing = slot.env.landing_metrics();
    // The summary's truncation is the time limit's alone (no termination).
    slot.log_episode(index, &outcome, truncated && !outcome.terminated);
    slot.status = Status::Ended;
    if same_step {
        final_row.copy_from_slice(slot.env.observation());
        slot.record.autoreset = true;
        slot.record.reset_failed = !slot.reset(reset_seed, row);
    } else {
        row.copy_from_slice(slot.env.observation());
    }
    Ok(())
}

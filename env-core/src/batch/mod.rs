//! [`BatchEnv`]: N task environments stepped in one call on a dedicated thread pool, with
//! Gymnasium's three autoreset modes, writing into caller-provided buffers.
//!
//! Each sub-environment is an independent [`TaskEnv`] with its own seed sequence (sub-env i
//! starts from `seed + i`), so its trajectory depends only on its own seed and actions: the
//! results are bitwise the same for any thread count and any batch size (tested in
//! `tests/batch_*.rs`). The pool is a private `rayon::ThreadPool` (never the global one, so
//! the caller's own rayon work does not compete with it), built lazily and rebuilt in a forked
//! child (see [`WorkerPool`]). Batches too small to amortise the dispatch run serially
//! ([`SERIAL_TICKS_THRESHOLD`]).
//!
//! Autoreset ([`AutoresetMode`], Gymnasium's semantics):
//! - `NextStep`: the step that ends an episode returns its true last observation; the next
//!   step of that sub-env ignores its action, resets it and returns the reset observation with
//!   reward 0, both flags false and `autoreset[i]` set.
//! - `SameStep`: the ending step resets at once: `obs` holds the new episode's first
//!   observation, `final_obs` the last one, `autoreset[i]` is set; the reward, flags and infos
//!   are the ending step's.
//! - `Disabled`: the caller resets finished sub-envs with a mask; stepping one is an error
//!   naming it.
//!
//! ```
//! use tetherfly_core::batch::{AutoresetMode, BatchBuffers, BatchEnv, BatchOptions};
//! use tetherfly_core::task::task_config;
//! let params = task_config("tetherfly/FigureEight-v1", r#"{"plant": "simplified"}"#).unwrap();
//! let opts = BatchOptions { num_threads: Some(2), ..BatchOptions::default() };
//! let mut batch = BatchEnv::new(&params, 4, 0, &opts).unwrap();
//! let mut buf = BatchBuffers::new(4, batch.obs_dim());
//! batch.reset(Some(0), None, &mut buf.obs).unwrap();
//! batch.step(&[0.0; 12], None, &mut buf.view()).unwrap();
//! assert!(buf.rewards.iter().all(|r| r.is_finite()));
//! ```

mod episodes;
mod outputs;
mod pool;
mod slot;

use thiserror::Error;

pub use episodes::EpisodeSummary;
pub use outputs::{BATCH_OUTPUTS, BatchBuffers, BatchOut, NUM_REWARD_TERMS, OutputSpec, Width};
pub use pool::{CALLER_SPIN_S, WorkerPool};

use crate::error::ParamError;
use crate::task::PolicyState;
use crate::task::{
    ActionValue, LandingMetrics, MAX_ACTION_DIM, ReferencePolicy, TaskEnv, TaskEnvSnapshot,
    TaskError, TaskParams, check_action,
};
use outputs::Record;
use slot::{Slot, Status, step_slot};

/// Below this many 50 Hz control ticks per batch call (sub-envs x ticks per decision) the batch
/// steps serially: waking a sleeping worker costs about as much as a few env steps, so a small
/// batch in an RL loop (the worker asleep between calls) loses with two threads and a large one
/// gains. The measured crossover, on the reference machine with and without other work between
/// calls, is in docs/performance.md ("Threads").
pub const SERIAL_TICKS_THRESHOLD: u64 = 40;

/// The most sub-envs one batch holds. Each costs about 9 kB before its first reset and more
/// with its episode (docs/performance.md, "Memory"); the bound refuses a mistyped count (10**8
/// would ask for 870 GB) before anything is allocated, and stays far above what one process
/// steps usefully (the throughput saturates at a few hundred sub-envs per core).
pub const MAX_NUM_ENVS: usize = 65_536;

/// Below this many observations [`BatchEnv::predict_reference`] runs serially: one policy
/// evaluation costs far less than a dispatch to the workers.
pub const SERIAL_POLICY_THRESHOLD: usize = 256;

/// Gymnasium's autoreset modes (`gymnasium.vector.AutoresetMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AutoresetMode {
    #[default]
    NextStep,
    SameStep,
    Disabled,
}

impl AutoresetMode {
    /// Gymnasium's values: "NextStep", "SameStep", "Disabled".
    pub const NAMES: [&'static str; 3] = ["NextStep", "SameStep", "Disabled"];

    pub fn name(self) -> &'static str {
        match self {
            Self::NextStep => "NextStep",
            Self::SameStep => "SameStep",
            Self::Disabled => "Disabled",
        }
    }

    /// Parses one of [`AutoresetMode::NAMES`] (Gymnasium's `AutoresetMode(...).value`).
    pub fn from_name(name: &str) -> Result<Self, ParamError> {
        match name {
            "NextStep" => Ok(Self::NextStep),
            "SameStep" => Ok(Self::SameStep),
            "Disabled" => Ok(Self::Disabled),
            other => Err(ParamError::new(
                "autoreset_mode",
                format!("{other:?}"),
                "\"NextStep\", \"SameStep\" or \"Disabled\"",
            )),
        }
    }
}

/// Errors of the batch API.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BatchError {
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A sub-environment's error, with its index.
    #[error("sub-env {index}: {source}")]
    Env {
        index: usize,
        #[source]
        source: TaskError,
    },
    #[error("expected {what} of length {expected}, got {got}")]
    Shape {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("cannot start the thread pool: {0}")]
    ThreadPool(String),
    /// A step of a sub-env whose last reset failed (checked before anything is stepped).
    #[error(
        "sub-env {index} has no episode: its last reset failed ({cause}); reset it (a reset \
         with a mask) before stepping"
    )]
    NoEpisode { index: usize, cause: String },
}

fn index_error(i: usize, n: usize) -> BatchError {
    ParamError::new("index", i, format!("a sub-env index in [0, {n})")).into()
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), BatchError> {
    if expected == got {
        Ok(())
    } else {
        Err(BatchError::Shape {
            what,
            expected,
            got,
        })
    }
}

/// Construction options of a [`BatchEnv`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BatchOptions {
    /// Worker threads (>= 1); `None`: the machine's available parallelism.
    pub num_threads: Option<usize>,
    pub autoreset: AutoresetMode,
    /// Truncate after this many steps if that comes before the task's own
    /// `max_episode_steps` (Gymnasium's `TimeLimit`, which `make_vec` passes as
    /// `max_episode_steps=`). `None`: the task's.
    pub max_episode_steps: Option<u64>,
    /// Keep an [`EpisodeSummary`] (with its flight metrics) of every episode that ends, for
    /// [`BatchEnv::take_episodes`]. Off by default: recording costs a telemetry record per
    /// sub-env and control tick.
    pub record_episodes: bool,
}

/// N task environments stepped together. See the module documentation.
#[derive(Debug)]
pub struct BatchEnv {
    slots: Vec<Slot>,
    pool: WorkerPool,
    mode: AutoresetMode,
    /// The truncation step: the task's, or the earlier `BatchOptions::max_episode_steps`.
    max_steps: u64,
    dim: usize,
    ticks_per_decision: u64,
    policy: ReferencePolicy,
    /// The action's width (the task's: 3, or 4 with `coordinated`).
    action_dim: usize,
    /// The checked actions of the step in progress, reused.
    actions: Vec<[f32; MAX_ACTION_DIM]>,
}

impl BatchEnv {
    /// `num_envs` in [1, [`MAX_NUM_ENVS`]] sub-envs of `params`, sub-env i seeded `seed + i`
    /// (wrapping modulo 2^64). No episode yet: call [`BatchEnv::reset`]. `opts.num_threads`
    /// is capped at the useful count ([`WorkerPool::new`]).
    pub fn new(
        params: &TaskParams,
        num_envs: usize,
        seed: u64,
        opts: &BatchOptions,
    ) -> Result<Self, BatchError> {
        if !(1..=MAX_NUM_ENVS).contains(&num_envs) {
            return Err(ParamError::new(
                "num_envs",
                num_envs,
                format!("an integer in [1, {MAX_NUM_ENVS}]"),
            )
            .into());
        }
        if opts.max_episode_steps == Some(0) {
            return Err(ParamError::new("max_episode_steps", 0, "an integer >= 1").into());
        }
        let pool = WorkerPool::new(opts.num_threads, num_envs)?;
        let mut first =
            TaskEnv::new(params, seed).map_err(|source| BatchError::Env { index: 0, source })?;
        first.set_recording(opts.record_episodes);
        let task_max = first.params().max_episode_steps();
        let policy = ReferencePolicy::new(first.params())
            .map_err(|source| BatchError::Env { index: 0, source })?;
        let slot = |env: TaskEnv| Slot {
            env,
            status: Status::NotReset,
            record: Record::default(),
            error: None,
            reset_error: None,
            reset_failed_now: false,
            reset_seed: None,
            episode_return: 0.0,
            episodes: Vec::new(),
            ended_landing: None,
        };
        let mut slots = Vec::with_capacity(num_envs);
        // The parameters are validated once; the other sub-envs are copies with their own
        // seed sequence, sharing the first one's episode start until their own options differ.
        for i in 1..num_envs {
            slots.push(slot(first.copy_with_seed(seed.wrapping_add(i as u64))));
        }
        let dim = first.obs_dim();
        let action_dim = first.action_dim();
        let ticks_per_decision = u64::from(first.params().ticks_per_decision());
        slots.insert(0, slot(first));
        Ok(Self {
            slots,
            pool,
            mode: opts.autoreset,
            max_steps: opts.max_episode_steps.map_or(task_max, |m| m.min(task_max)),
            dim,
            ticks_per_decision,
            policy,
            action_dim,
            actions: vec![[0.0; MAX_ACTION_DIM]; num_envs],
        })
    }

    /// The action's width per sub-env.
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }

    pub fn num_envs(&self) -> usize {
        self.slots.len()
    }

    pub fn obs_dim(&self) -> usize {
        self.dim
    }

    pub fn num_threads(&self) -> usize {
        self.pool.num_threads()
    }

    pub fn autoreset_mode(&self) -> AutoresetMode {
        self.mode
    }

    /// The truncation step (see [`BatchOptions::max_episode_steps`]).
    pub fn max_episode_steps(&self) -> u64 {
        self.max_steps
    }

    /// The validated task parameters (shared by all sub-envs).
    pub fn params(&self) -> &TaskParams {
        self.slots[0].env.params()
    }

    /// Sub-env `i` (read access: telemetry, episode seed, for viewers and tests).
    pub fn env(&self, i: usize) -> Option<&TaskEnv> {
        self.slots.get(i).map(|s| &s.env)
    }

    /// A landing task's metrics of the episode that sub-env `i` ended in the last step (`None`
    /// if it did not end one, or the task does not land).
    pub fn ended_landing(&self, i: usize) -> Option<&LandingMetrics> {
        self.slots.get(i)?.ended_landing.as_ref()
    }

    /// Whether `n` sub-envs are worth the pool's threads (a 1-thread pool stays serial anyway).
    fn parallel(&self, n: usize) -> bool {
        n as u64 * self.ticks_per_decision >= SERIAL_TICKS_THRESHOLD
    }

    /// Resets the sub-envs where `mask` is true (all if `None`), sub-env i with `seed + i`, or
    /// continuing its own seed sequence if `seed` is `None`; writes their first observations
    /// into their rows of `obs` (the other rows are left as they were).
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        mask: Option<&[bool]>,
        obs: &mut [f32],
    ) -> Result<(), BatchError> {
        let seeds: Vec<Option<u64>> = (0..self.slots.len())
            .map(|i| seed.map(|s| s.wrapping_add(i as u64)))
            .collect();
        self.reset_with_seeds(&seeds, mask, obs)
    }

    /// As [`BatchEnv::reset`] with one seed per sub-env (`None`: continue its sequence). An
    /// episode in progress is dropped (it is not logged).
    ///
    /// Every masked sub-env is reset, whatever the others do; if some resets failed (the
    /// FigureEight take-off failing for every seed tried), the error names the lowest failing
    /// sub-env, each failing one is left without an episode ([`BatchEnv::without_episode`])
    /// and [`BatchEnv::reset_errors`] lists them all.
    pub fn reset_with_seeds(
        &mut self,
        seeds: &[Option<u64>],
        mask: Option<&[bool]>,
        obs: &mut [f32],
    ) -> Result<(), BatchError> {
        let n = self.slots.len();
        check_len("seeds", n, seeds.len())?;
        check_len("observations", n * self.dim, obs.len())?;
        if let Some(m) = mask {
            check_len("mask", n, m.len())?;
        }
        let dim = self.dim;
        let job = |(i, (slot, row)): (usize, (&mut Slot, &mut [f32]))| {
            slot.reset_failed_now = false;
            if mask.is_some_and(|m| !m[i]) {
                return;
            }
            if !slot.reset(seeds[i], row) {
                slot.error = slot.reset_error.clone();
            }
        };
        let count = mask.map_or(n, |m| m.iter().filter(|x| **x).count());
        // A reset runs the reference take-off (FigureEight): many ticks, worth a thread each.
        let parallel = self.parallel(count);
        let items = self.slots.iter_mut().zip(obs.chunks_mut(dim)).enumerate();
        self.pool.for_each(parallel, items, job)?;
        self.first_error()
    }

    /// The error of the lowest failing sub-env of the last call, whatever the scheduling.
    fn first_error(&mut self) -> Result<(), BatchError> {
        match self
            .slots
            .iter_mut()
            .enumerate()
            .find_map(|(i, s)| s.error.take().map(|e| (i, e)))
        {
            None => Ok(()),
            Some((index, source)) => {
                for s in &mut self.slots {
                    s.error = None;
                }
                Err(BatchError::Env { index, source })
            }
        }
    }

    /// Steps every sub-env with its row of `actions` (n x 3, f32 or f64, finite; finite values
    /// outside [-1, 1] are clipped: [`check_action`]) and writes the results into `out`.
    ///
    /// `reset_seeds` (n), if given, seeds the autoresets of this step (sub-env i with
    /// `reset_seeds[i]`); otherwise an autoreset continues the sub-env's seed sequence.
    ///
    /// Errors, checked before anything is stepped (so an error changes nothing): wrong buffer
    /// lengths, a non-finite action (naming the sub-env), a sub-env never reset or whose last
    /// reset failed, and in DISABLED mode a sub-env whose episode has ended.
    ///
    /// An autoreset that fails (the FigureEight reference take-off failing for every seed
    /// tried) is not an error of the step: every sub-env's results are written, the failing
    /// sub-env's `reset_failed` is set (NEXT_STEP: a reset step with reward 0 and both flags
    /// false; SAME_STEP: the ending step's results, its obs row the final observation), it
    /// has no episode until a reset succeeds, and [`BatchEnv::reset_errors`] says why.
    pub fn step<T: ActionValue>(
        &mut self,
        actions: &[T],
        reset_seeds: Option<&[u64]>,
        out: &mut BatchOut<'_>,
    ) -> Result<(), BatchError> {
        let n = self.slots.len();
        let (dim, width) = (self.dim, self.action_dim);
        check_len("actions", n * width, actions.len())?;
        if let Some(s) = reset_seeds {
            check_len("reset_seeds", n, s.len())?;
        }
        out.check(n, dim)?;
        for (i, (slot, a)) in self
            .slots
            .iter()
            .zip(actions.chunks_exact(width))
            .enumerate()
        {
            let env_err = |source| Err(BatchError::Env { index: i, source });
            match check_action(a, width) {
                Ok(checked) => self.actions[i] = checked,
                Err(e) => return env_err(e),
            }
            match (slot.status, self.mode) {
                (Status::NotReset, _) => return env_err(TaskError::NotReset),
                (Status::ResetFailed, _) => {
                    return Err(BatchError::NoEpisode {
                        index: i,
                        cause: slot
                            .reset_error
                            .as_ref()
                            .map_or_else(String::new, ToString::to_string),
                    });
                }
                (Status::Ended, AutoresetMode::Disabled) => {
                    return env_err(TaskError::EpisodeOver);
                }
                _ => {}
            }
        }

        let max_steps = self.max_steps;
        let same_step = self.mode == AutoresetMode::SameStep;
        let job = |(i, ((slot, a), (row, final_row))): StepItem<'_>| {
            let seed = reset_seeds.map(|s| s[i]);
            slot.error = step_slot(i, slot, a, seed, max_steps, same_step, row, final_row).err();
        };
        let parallel = self.parallel(n);
        let items = self
            .slots
            .iter_mut()
            .zip(self.actions.iter().map(|a| &a[..width]))
            .zip(out.obs.chunks_mut(dim).zip(out.final_obs.chunks_mut(dim)))
            .enumerate();
        self.pool.for_each(parallel, items, job)?;
        for (i, slot) in self.slots.iter().enumerate() {
            slot.record.write(i, out);
        }
        self.first_error()
    }

    /// The resets that failed in the last call ([`BatchEnv::reset`] or an autoreset of
    /// [`BatchEnv::step`]): (sub-env, why), by sub-env.
    pub fn reset_errors(&self) -> Vec<(usize, &TaskError)> {
        self.slots
            .iter()
            .enumerate()
            .filter(|(_, s)| s.reset_failed_now)
            .filter_map(|(i, s)| s.reset_error.as_ref().map(|e| (i, e)))
            .collect()
    }

    /// Whether sub-env `i` has no episode: never reset, or its last reset failed.
    pub fn without_episode(&self, i: usize) -> bool {
        self.slots
            .get(i)
            .is_some_and(|s| matches!(s.status, Status::NotReset | Status::ResetFailed))
    }

    /// Every sub-env's state ([`TaskEnv::snapshot`]): with the constructor arguments, what a
    /// copy needs to continue the batch (seed sequences, per-episode options, episodes).
    pub fn snapshots(&self) -> Vec<TaskEnvSnapshot> {
        self.slots.iter().map(|s| s.env.snapshot()).collect()
    }

    /// Takes over the states of [`BatchEnv::snapshots`], one per sub-env (each as
    /// [`BatchEnv::restore_one`]); on an error, the sub-envs before the failing one are
    /// restored.
    pub fn restore(&mut self, snapshots: &[TaskEnvSnapshot]) -> Result<(), BatchError> {
        check_len("snapshots", self.slots.len(), snapshots.len())?;
        for (i, snap) in snapshots.iter().enumerate() {
            self.restore_one(i, snap)?;
        }
        Ok(())
    }

    /// Sub-env `i`'s state ([`TaskEnv::snapshot`]).
    pub fn snapshot_one(&self, i: usize) -> Result<TaskEnvSnapshot, BatchError> {
        Ok(self.slot(i)?.env.snapshot())
    }

    /// Sets sub-env `i`'s state back ([`TaskEnv::restore`]: exact, refused for another
    /// configuration); the sub-env then runs, has ended (NEXT_STEP resets it at its next
    /// step) or has no episode, as the snapshot's.
    pub fn restore_one(&mut self, i: usize, snapshot: &TaskEnvSnapshot) -> Result<(), BatchError> {
        let slot = self.slot_mut(i)?;
        slot.env
            .restore(snapshot)
            .map_err(|source| BatchError::Env { index: i, source })?;
        slot.status = if !snapshot.has_episode() {
            Status::NotReset
        } else if slot.env.is_done() {
            Status::Ended
        } else {
            Status::Running
        };
        slot.episode_return = slot.env.episode_return();
        slot.reset_error = None;
        slot.reset_failed_now = false;
        Ok(())
    }

    /// Sets sub-env `i`'s per-episode options for its next resets, the autoresets included
    /// ([`TaskEnv::set_episode_options`]).
    pub fn set_episode_options(&mut self, i: usize, options_json: &str) -> Result<(), BatchError> {
        self.slot_mut(i)?
            .env
            .set_episode_options(options_json)
            .map_err(|source| BatchError::Env { index: i, source })
    }

    fn slot(&self, i: usize) -> Result<&Slot, BatchError> {
        let n = self.slots.len();
        self.slots.get(i).ok_or_else(|| index_error(i, n))
    }

    fn slot_mut(&mut self, i: usize) -> Result<&mut Slot, BatchError> {
        let n = self.slots.len();
        self.slots.get_mut(i).ok_or_else(|| index_error(i, n))
    }

    /// The summaries of the episodes that ended since the last call, sub-env by sub-env
    /// (each in the order they ended); empty unless [`BatchOptions::record_episodes`].
    pub fn take_episodes(&mut self) -> Vec<EpisodeSummary> {
        self.slots
            .iter_mut()
            .flat_map(|s| s.episodes.drain(..))
            .collect()
    }

    /// The reference policy (the paper's controller on the observation) for n observations
    /// (n x d, row-major), on the batch's pool: see [`ReferencePolicy::predict`]. The
    /// policy is the one of the batch's task parameters.
    pub fn predict_reference(
        &mut self,
        obs: &[f32],
        states: &mut [PolicyState],
        episode_start: Option<&[bool]>,
        actions: &mut [f32],
    ) -> Result<(), BatchError> {
        let n = states.len();
        let dim = self.dim;
        let width = self.action_dim;
        check_len("observations", n * dim, obs.len())?;
        check_len("actions", n * width, actions.len())?;
        if let Some(s) = episode_start {
            check_len("episode_start", n, s.len())?;
        }
        let policy = &self.policy;
        let job = |(i, ((o, state), a)): PolicyItem<'_>| {
            if episode_start.is_some_and(|s| s[i]) {
                *state = policy.initial_state(o);
            }
            a.copy_from_slice(&policy.act(o, state));
        };
        let items = obs
            .chunks_exact(dim)
            .zip(states.iter_mut())
            .zip(actions.chunks_exact_mut(width))
            .enumerate();
        self.pool
            .for_each(n >= SERIAL_POLICY_THRESHOLD, items, job)?;
        Ok(())
    }
}

/// What one sub-env's part of a step gets: (index, ((slot, action), (obs row, final obs row))).
type StepItem<'a> = (
    usize,
    ((&'a mut Slot, &'a [f32]), (&'a mut [f32], &'a mut [f32])),
);
/// What one observation's part of a policy call gets: (index, ((obs, state), action)).
type PolicyItem<'a> = (usize, ((&'a [f32], &'a mut PolicyState), &'a mut [f32]));

//! [`TaskEnvSnapshot`]: the state of a [`TaskEnv`] (its seed sequence, its per-episode
//! options and the episode in progress), taken by [`TaskEnv::snapshot`] and set back by
//! [`TaskEnv::restore`], exactly: the continuation after a restore is the original's, bit for
//! bit.
//!
//! One snapshot, two forms. In process it carries a copy of the episode (the simulation, the
//! low-level loops, the sensors' and the wind's RNGs: everything derives `Clone`), so a
//! restore is a copy. Serialised (serde: pickles, files) it carries the episode's log instead:
//! the seed sequence before the reset that started it, the per-episode options of that reset
//! and the checked actions since, which [`TaskEnv::restore`] replays (the core is bitwise
//! deterministic: the replay is the episode). A log costs 12 bytes per step; the replay costs
//! what the episode cost to simulate (docs/performance.md has the figures). Serialising the
//! full state instead would put serde on every physics struct for a form that only this
//! version could read anyway (a model change moves the numbers), so the log it is; a snapshot
//! names its model version and refuses another.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::{Episode, TaskEnv, TaskError};
use crate::MODEL_VERSION;
use crate::error::ParamError;
use crate::rng::SimRng;
use crate::task::MAX_OBS_DIM;
use crate::task::action::MAX_ACTION_DIM;
use crate::task::params::TaskParams;
use rand::SeedableRng;

/// A [`TaskEnv`]'s state (see the module documentation). `format` numbers the serde layout:
/// 1 had the seed sequence only (still read: no episode); 2 adds the model version, the
/// configuration's fingerprint, the per-episode options and the episode's log.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskEnvSnapshot {
    pub format: u32,
    /// The PCG64 seed sequence (its 128-bit state and increment).
    pub seed_sequence: SimRng,
    /// The [`MODEL_VERSION`] the episode was simulated with (a log replays only there).
    #[serde(default)]
    pub model_version: u32,
    /// [`fingerprint`] of the constructor's parameters: a snapshot restores only into an env
    /// of the same configuration.
    #[serde(default)]
    pub config_fingerprint: u64,
    /// The per-episode options in effect for the next resets.
    #[serde(default = "empty_object")]
    pub episode_options: Value,
    /// The episode in progress, if any, as its log.
    #[serde(default)]
    pub episode: Option<EpisodeLog>,
    /// The episode itself, in process (not serialised): restored by copy, without a replay.
    #[serde(skip)]
    live: Option<Box<Live>>,
}

/// What replays an episode: the seed sequence before its reset, the per-episode options of
/// that reset and the checked actions taken (clipped to [-1, 1], f32 as the step used them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeLog {
    pub seed_sequence: SimRng,
    pub options: Value,
    pub actions: Vec<[f32; MAX_ACTION_DIM]>,
}

impl Default for EpisodeLog {
    fn default() -> Self {
        Self {
            seed_sequence: SimRng::seed_from_u64(0),
            options: empty_object(),
            actions: Vec::new(),
        }
    }
}

/// The episode in progress as a restore copies it back.
#[derive(Debug, Clone)]
struct Live {
    episode: Episode,
    obs: [f32; MAX_OBS_DIM],
    params: TaskParams,
}

fn empty_object() -> Value {
    Value::Object(Default::default())
}

impl TaskEnvSnapshot {
    /// The format this version writes.
    pub const FORMAT: u32 = 2;

    /// Whether the snapshot has an episode in progress.
    pub fn has_episode(&self) -> bool {
        self.episode.is_some()
    }

    /// The snapshot as a serialisation reads it back (the episode as its log only): what a
    /// restore from a pickle does, for tests and cost measurements.
    pub fn without_copy(&self) -> Self {
        Self {
            live: None,
            ..self.clone()
        }
    }
}

/// FNV-1a (64 bit) of the parameters' JSON: stable across processes and versions of the
/// same layout, cheap, and enough to tell two configurations apart.
pub(super) fn fingerprint(params: &TaskParams) -> u64 {
    let json = serde_json::to_string(params).unwrap_or_default();
    json.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn refused(field: &str, value: impl ToString, allowed: String) -> TaskError {
    ParamError::new(format!("state.{field}"), value, allowed).into()
}

impl TaskEnv {
    /// The state now (see the module documentation): the seed sequence, the per-episode
    /// options and, if an episode is in progress or has just ended, the episode (a copy and
    /// its log). [`TaskEnv::restore`] sets it back into this env or another of the same
    /// configuration.
    pub fn snapshot(&self) -> TaskEnvSnapshot {
        TaskEnvSnapshot {
            format: TaskEnvSnapshot::FORMAT,
            seed_sequence: self.seed_seq.clone(),
            model_version: MODEL_VERSION,
            config_fingerprint: self.fingerprint,
            episode_options: self.episode_options.clone(),
            episode: self.episode.as_ref().map(|e| e.log.clone()),
            live: self.episode.as_ref().map(|e| {
                Box::new(Live {
                    episode: e.clone(),
                    obs: self.obs,
                    params: self.episode_params.clone(),
                })
            }),
        }
    }

    /// Sets the state of a [`TaskEnv::snapshot`] back: what follows is bit for bit what
    /// followed the snapshot in the original (observations, rewards, infos, the seedless
    /// resets' episodes). A snapshot without an episode leaves this env without one (reset
    /// it). Refused, with this env unchanged: another format, another model version, another
    /// configuration (the constructor's parameters differ), per-episode options this env's
    /// configuration refuses. The flight metrics follow this env's recording setting: a
    /// replayed episode records if it does, a copied one keeps what the original recorded.
    pub fn restore(&mut self, snapshot: &TaskEnvSnapshot) -> Result<(), TaskError> {
        match snapshot.format {
            1 => {
                self.seed_seq = snapshot.seed_sequence.clone();
                self.episode = None;
                self.obs = [0.0; MAX_OBS_DIM];
                return Ok(());
            }
            TaskEnvSnapshot::FORMAT => {}
            other => {
                return Err(refused(
                    "format",
                    other,
                    format!("1 or {} (this version's)", TaskEnvSnapshot::FORMAT),
                ));
            }
        }
        if snapshot.model_version != MODEL_VERSION {
            return Err(refused(
                "model_version",
                snapshot.model_version,
                format!(
                    "{MODEL_VERSION}: a state replays only on the model version it was \
                     simulated with"
                ),
            ));
        }
        if snapshot.config_fingerprint != self.fingerprint {
            return Err(refused(
                "config_fingerprint",
                format!("{:#018x}", snapshot.config_fingerprint),
                format!(
                    "{:#018x}: the state of an env of this configuration (the constructor's \
                     options differ; build the env with the same options)",
                    self.fingerprint
                ),
            ));
        }
        // Work on a copy, so that a refused snapshot leaves this env as it was.
        let mut env = self.clone();
        match (&snapshot.live, &snapshot.episode) {
            (Some(live), _) => {
                let mut episode = live.episode.clone();
                if !env.recording {
                    episode.recorder = None;
                }
                env.episode = Some(episode);
                env.obs = live.obs;
                env.set_episode_params(live.params.clone())?;
            }
            (None, Some(log)) => env.replay(log)?,
            (None, None) => {
                env.episode = None;
                env.obs = [0.0; MAX_OBS_DIM];
            }
        }
        env.seed_seq = snapshot.seed_sequence.clone();
        // The options of the resets to come (the replay set the episode's own).
        env.set_episode_options_value(snapshot.episode_options.clone())?;
        *self = env;
        Ok(())
    }

    /// Replays an episode's log: its reset (seed sequence and options), then its actions.
    fn replay(&mut self, log: &EpisodeLog) -> Result<(), TaskError> {
        let failed = |what: String| {
            refused(
                "episode",
                what,
                "a log this configuration replays (a state of this model version and \
                 configuration always does)"
                    .to_owned(),
            )
        };
        self.set_episode_options_value(log.options.clone())?;
        self.seed_seq = log.seed_sequence.clone();
        self.reset(None)
            .map_err(|e| failed(format!("its reset failed: {e}")))?;
        for (k, action) in log.actions.iter().enumerate() {
            self.step(&action[..self.action_dim])
                .map_err(|e| failed(format!("its step {k} failed: {e}")))?;
        }
        Ok(())
    }
}

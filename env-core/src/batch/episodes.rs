//! [`EpisodeSummary`]: what the batch keeps of every episode that ends when it records
//! ([`super::BatchOptions::record_episodes`]), like PufferLib's native episode logs: the
//! episode's identity, length, return and end, and its flight metrics ([`crate::metrics`]),
//! accumulated as the batch steps, so that no caller polls the state every step.

use crate::metrics::FlightMetrics;
use crate::task::{LandingMetrics, TerminationCause};

/// One ended episode of a sub-env.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSummary {
    /// The sub-env.
    pub env_index: usize,
    /// The seed of the reset that started it (`reset`'s seed for this sub-env, or the
    /// autoreset's `reset_seeds` entry); `None` when it continued the sub-env's seed sequence.
    pub reset_seed: Option<u64>,
    /// The episode seed drawn from the sub-env's seed sequence (`TaskEnv::episode_seed`).
    pub episode_seed: u64,
    /// Decisions taken.
    pub steps: u64,
    /// Sum of the rewards.
    pub episode_return: f64,
    pub terminated: bool,
    /// Ended at the time limit (the task's or the batch's) without terminating.
    pub truncated: bool,
    pub termination: Option<TerminationCause>,
    /// Simulated time of the first observation and of the end (s, since standstill).
    pub start_s: f64,
    pub end_s: f64,
    pub metrics: FlightMetrics,
    /// The landing tasks' figures ([`crate::task::TaskEnv::landing_metrics`]).
    pub landing: Option<LandingMetrics>,
}

impl EpisodeSummary {
    /// The benchmark's success: the episode ran to its time limit without terminating; in a
    /// landing task, it landed.
    pub fn success(&self) -> bool {
        match &self.landing {
            Some(l) => l.landed == Some(1.0),
            None => !self.terminated,
        }
    }
}

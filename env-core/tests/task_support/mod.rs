//! Shared driver of the `task_*` tests: one episode of a `TaskEnv`, flown by the reference
//! policy or by uniform random actions.

// Helpers outside #[test] functions are not covered by clippy.toml's allow-unwrap-in-tests.
#![allow(clippy::unwrap_used, dead_code)]

use rand::Rng;
use tetherfly_core::metrics::FlightMetrics;
use tetherfly_core::rng::sim_rng;
use tetherfly_core::task::{ReferencePolicy, TaskEnv, TaskParams};

/// What one episode gave.
#[derive(Debug, Clone)]
pub struct Episode {
    pub ret: f64,
    pub steps: u64,
    pub terminated: bool,
    pub termination: Option<&'static str>,
    /// The episode's flight metrics, when recorded.
    pub metrics: Option<FlightMetrics>,
}

/// One episode of `p` reset with `seed`: the reference policy's actions (`reference`) or
/// uniform random ones seeded `seed`; `record` records its flight metrics.
pub fn fly(p: &TaskParams, seed: u64, reference: bool, record: bool) -> Episode {
    let policy = ReferencePolicy::new(p).unwrap();
    let mut env = TaskEnv::new(p, seed).unwrap();
    env.set_recording(record);
    let obs = env.reset(Some(seed)).unwrap().to_vec();
    let mut state = policy.initial_state(&obs);
    let mut rng = sim_rng(seed);
    let mut ret = 0.0;
    loop {
        let a = if reference {
            policy.act(env.observation(), &mut state).to_vec()
        } else {
            (0..env.action_dim())
                .map(|_| rng.random_range(-1.0f32..=1.0))
                .collect()
        };
        let out = env.step(&a).unwrap();
        ret += out.reward;
        if out.terminated || out.truncated {
            return Episode {
                ret,
                steps: env.steps(),
                terminated: out.terminated,
                termination: out.termination.map(|c| c.name()),
                metrics: env.episode_metrics(),
            };
        }
    }
}

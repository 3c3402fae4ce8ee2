//! The cost of the task layer and of the batch against the plant alone, measured in one run so
//! that their ratios hold on a shared machine (`examples/overhead.rs`, `tetherfly bench`).
//!
//! The plant reference of an episode is [`plant_cost`]: the paper's mission with the episode's
//! wind and simulation seed flies the same reference take-off (so it reaches the episode's
//! first state bitwise, checked), then its closed loop flies on for the episode's simulated
//! time and the plant alone replays that stretch, timed. Task and plant take turns episode by
//! episode, and every ratio is a median of per-episode (or per-round) ratios.

pub mod plant_cost;

use std::time::Instant;

use thiserror::Error;

use crate::batch::{AutoresetMode, BatchBuffers, BatchEnv, BatchError, BatchOptions};
use crate::task::PolicyState;
use crate::task::{ACTION_DIM, ReferencePolicy, TaskEnv, TaskError, TaskParams};

/// Repetitions of each timed reset and of its plant reference (the fastest counts).
const RESET_REPEATS: usize = 3;

/// Errors of a benchmark run: those of the task, the batch or the mission it drives.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BenchError {
    #[error(transparent)]
    Task(#[from] TaskError),
    #[error(transparent)]
    Batch(#[from] BatchError),
    #[error(transparent)]
    Core(#[from] crate::Error),
    #[error("benchmark option `{field}` = {value}: allowed {allowed}")]
    Option {
        field: &'static str,
        value: usize,
        allowed: &'static str,
    },
}

/// What [`measure_overhead`] runs.
#[derive(Debug, Clone, PartialEq)]
pub struct OverheadOptions {
    /// Episodes of the reference policy, each against its plant reference (seeds 0, 1, ...).
    pub episodes: usize,
    /// Batch sizes timed on 1 and on 2 threads.
    pub batch_envs: Vec<usize>,
    /// Timed rounds per batch size (1 and 2 threads take turns within a round).
    pub rounds: usize,
    /// Sub-env steps per timed round (at least one call).
    pub env_steps_per_round: usize,
}

impl Default for OverheadOptions {
    fn default() -> Self {
        Self {
            episodes: 7,
            batch_envs: vec![64, HEADLINE_ENVS],
            rounds: 5,
            env_steps_per_round: 8192,
        }
    }
}

/// One episode of the task against its plant reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeCost {
    /// Simulated seconds the agent flew (from the first observation to the last step).
    pub sim_s: f64,
    /// Wall seconds in `TaskEnv::step` over them.
    pub task_s: f64,
    /// Wall seconds of the plant alone over the same simulated seconds of the same episode.
    pub plant_s: f64,
    /// Simulated seconds the reset flew (the FigureEight's reference take-off; 0 otherwise).
    pub reset_sim_s: f64,
    /// Wall seconds of `TaskEnv::reset` (the fastest of a few identical ones).
    pub reset_s: f64,
    /// Wall seconds of the plant alone over the take-off the reset flew (the fastest of a
    /// few).
    pub reset_plant_s: f64,
    /// The reference's flight started bitwise where the episode did.
    pub same_start: bool,
    /// Lowest altitude of the episode at its decisions, and of the reference's flight (m).
    pub min_altitude_m: [f64; 2],
}

/// Steps per second of a batch size on 1 and 2 threads, one entry per round.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchRates {
    pub num_envs: usize,
    /// Sub-env steps per second, (1 thread, 2 threads) per round.
    pub steps_per_s: Vec<(f64, f64)>,
}

impl BatchRates {
    /// Median over the rounds of the 1-thread rate.
    pub fn one_thread(&self) -> f64 {
        median(self.steps_per_s.iter().map(|r| r.0))
    }

    /// Median over the rounds of the 2-thread rate.
    pub fn two_threads(&self) -> f64 {
        median(self.steps_per_s.iter().map(|r| r.1))
    }

    /// Median over the rounds of 2 threads over 1 thread (same round).
    pub fn scaling(&self) -> f64 {
        median(self.steps_per_s.iter().map(|r| r.1 / r.0))
    }
}

/// The measurements of one run and their ratios.
#[derive(Debug, Clone, PartialEq)]
pub struct Overhead {
    pub decision_period_s: f64,
    pub episodes: Vec<EpisodeCost>,
    pub batches: Vec<BatchRates>,
}

impl Overhead {
    /// Median over the episodes of the task step's time over the plant's, same simulated time.
    pub fn task_over_plant(&self) -> f64 {
        median(self.episodes.iter().map(|e| e.task_s / e.plant_s))
    }

    /// Median over the episodes of the reset's time over the plant's for its take-off.
    pub fn reset_over_plant(&self) -> Option<f64> {
        let r: Vec<f64> = self
            .episodes
            .iter()
            .filter(|e| e.reset_plant_s > 0.0)
            .map(|e| e.reset_s / e.reset_plant_s)
            .collect();
        (!r.is_empty()).then(|| median(r.into_iter()))
    }

    /// The plant alone's decisions per second on one thread (median over the episodes).
    pub fn plant_steps_per_s(&self) -> f64 {
        median(
            self.episodes
                .iter()
                .map(|e| e.sim_s / self.decision_period_s / e.plant_s),
        )
    }

    /// The task's decisions per second on one thread (median over the episodes).
    pub fn task_steps_per_s(&self) -> f64 {
        median(
            self.episodes
                .iter()
                .map(|e| e.sim_s / self.decision_period_s / e.task_s),
        )
    }

    /// Every figure by name, as `examples/overhead.rs` prints them and `tetherfly bench`
    /// reports them: `task_over_plant`, `reset_over_plant`, `batch_over_plant_2t` (at
    /// [`HEADLINE_ENVS`] sub-envs; `_<n>` appended at other sizes), `batch_over_plant_1t_<n>`,
    /// `batch_scaling_2t_<n>` (2 threads over 1), the rates (`plant_steps_per_s`,
    /// `task_steps_per_s`, `batch_steps_per_s_<t>t_<n>`) and `same_start_episodes`.
    pub fn figures(&self) -> Vec<(String, f64)> {
        let mut out = vec![
            ("task_over_plant".to_owned(), self.task_over_plant()),
            (
                "reset_over_plant".to_owned(),
                self.reset_over_plant().unwrap_or(f64::NAN),
            ),
            ("plant_steps_per_s".to_owned(), self.plant_steps_per_s()),
            ("task_steps_per_s".to_owned(), self.task_steps_per_s()),
            (
                "same_start_episodes".to_owned(),
                self.episodes.iter().filter(|e| e.same_start).count() as f64,
            ),
        ];
        for b in &self.batches {
            let n = b.num_envs;
            let tail = if n == HEADLINE_ENVS {
                String::new()
            } else {
                format!("_{n}")
            };
            let plant = self.plant_steps_per_s();
            out.extend([
                (
                    format!("batch_over_plant_2t{tail}"),
                    b.two_threads() / (2.0 * plant),
                ),
                (format!("batch_over_plant_1t_{n}"), b.one_thread() / plant),
                (format!("batch_scaling_2t_{n}"), b.scaling()),
                (format!("batch_steps_per_s_1t_{n}"), b.one_thread()),
                (format!("batch_steps_per_s_2t_{n}"), b.two_threads()),
            ]);
        }
        out
    }
}

/// The batch size of the headline figure `batch_over_plant_2t` (issue 14).
pub const HEADLINE_ENVS: usize = 256;

/// The median (of an odd count; the upper middle of an even one); NaN when empty.
pub fn median(values: impl Iterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Runs the episodes and the batches of `opts` on `params` (see the module docs).
pub fn measure_overhead(
    params: &TaskParams,
    opts: &OverheadOptions,
) -> Result<Overhead, BenchError> {
    for (field, value) in [
        ("episodes", opts.episodes),
        ("rounds", opts.rounds),
        ("env_steps_per_round", opts.env_steps_per_round),
    ] {
        if value == 0 {
            return Err(BenchError::Option {
                field,
                value,
                allowed: ">= 1",
            });
        }
    }
    let mut env = TaskEnv::new(params, 0)?;
    let policy = ReferencePolicy::new(params)?;
    let episodes = (0..opts.episodes as u64)
        .map(|seed| episode_cost(&mut env, &policy, seed))
        .collect::<Result<_, _>>()?;
    let batches = opts
        .batch_envs
        .iter()
        .map(|&n| batch_rates(params, n, opts))
        .collect::<Result<_, _>>()?;
    Ok(Overhead {
        decision_period_s: env.params().decision_period_s,
        episodes,
        batches,
    })
}

/// One episode of the reference policy, its steps and its reset timed, then its plant
/// reference.
fn episode_cost(
    env: &mut TaskEnv,
    policy: &ReferencePolicy,
    seed: u64,
) -> Result<EpisodeCost, BenchError> {
    // A reset is short (about a millisecond): the least disturbed of a few identical ones
    // (the same seed gives the same episode), as for its plant reference below.
    let mut reset_s = f64::INFINITY;
    for _ in 0..RESET_REPEATS {
        let started = Instant::now();
        env.reset(Some(seed))?;
        reset_s = reset_s.min(started.elapsed().as_secs_f64());
    }
    let start = env.simulation().cloned();
    let mut state = policy.initial_state(env.observation());
    let mut task_s = 0.0;
    let mut min_altitude = f64::INFINITY;
    loop {
        let action = policy.act(env.observation(), &mut state);
        let t = Instant::now();
        let out = env.step(&action)?;
        task_s += t.elapsed().as_secs_f64();
        min_altitude = min_altitude.min(env.simulation().map_or(f64::NAN, |s| s.altitude_m()));
        if out.terminated || out.truncated {
            break;
        }
    }
    let start_s = env.episode_start_s().unwrap_or_default();
    let sim_s = env.time_s() - start_s;
    let mut mission = env.params().mission.clone();
    if let Some(wind) = env.wind() {
        mission.sim.wind = wind.clone();
    }
    let sim_seed = env.sim_seed().unwrap_or_default();
    let flight = plant_cost::record_flight(&mission, sim_seed, start_s, sim_s)?;
    let plant = plant_cost::time_plant(&flight)?;
    let same_start = start.is_some_and(|s| {
        let (a, b) = (s.true_measurements(), flight.start.true_measurements());
        s.time_s() == flight.start.time_s()
            && a.position_xyz_m.map(f64::to_bits) == b.position_xyz_m.map(f64::to_bits)
            && a.velocity_xyz_m_s.map(f64::to_bits) == b.velocity_xyz_m_s.map(f64::to_bits)
    });
    let reset_plant_s = if start_s > 0.0 {
        let takeoff = plant_cost::record_flight(&mission, sim_seed, 0.0, start_s)?;
        let mut best = f64::INFINITY;
        for _ in 0..RESET_REPEATS {
            best = best.min(plant_cost::time_plant(&takeoff)?.wall_s);
        }
        best
    } else {
        0.0
    };
    Ok(EpisodeCost {
        sim_s,
        task_s,
        plant_s: plant.wall_s,
        reset_sim_s: start_s,
        reset_s,
        reset_plant_s,
        same_start,
        min_altitude_m: [min_altitude, flight.altitude_range_m[0]],
    })
}

/// A batch of `n` on 1 and on 2 threads, reset once, then stepped with the reference policy
/// (its actions computed untimed between the calls), the two taking turns round by round.
fn batch_rates(
    params: &TaskParams,
    n: usize,
    opts: &OverheadOptions,
) -> Result<BatchRates, BenchError> {
    let mut actions = vec![0.0f32; n * ACTION_DIM];
    let mut runs = Vec::with_capacity(2);
    for threads in [1, 2] {
        let bopts = BatchOptions {
            num_threads: Some(threads),
            autoreset: AutoresetMode::NextStep,
            ..BatchOptions::default()
        };
        let mut batch = BatchEnv::new(params, n, 0, &bopts)?;
        let mut buf = BatchBuffers::new(n, batch.obs_dim());
        batch.reset(Some(0), None, &mut buf.obs)?;
        // The first call starts every sub-env's policy memory (the batch overwrites the flags).
        buf.autoreset.fill(true);
        runs.push((batch, buf, vec![PolicyState::default(); n]));
    }
    let calls = (opts.env_steps_per_round / n).max(1);
    let mut steps_per_s = Vec::with_capacity(opts.rounds);
    for _ in 0..opts.rounds {
        let mut rates = [0.0; 2];
        for (rate, (batch, buf, states)) in rates.iter_mut().zip(runs.iter_mut()) {
            let mut wall = 0.0;
            for _ in 0..calls {
                // A NEXT_STEP autoreset starts the policy's memory afresh.
                batch.predict_reference(&buf.obs, states, Some(&buf.autoreset), &mut actions)?;
                let t = Instant::now();
                batch.step(&actions, None, &mut buf.view())?;
                wall += t.elapsed().as_secs_f64();
            }
            *rate = (calls * n) as f64 / wall;
        }
        steps_per_s.push((rates[0], rates[1]));
    }
    Ok(BatchRates {
        num_envs: n,
        steps_per_s,
    })
}

#[cfg(test)]
mod tests;

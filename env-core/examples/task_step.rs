//! Returns of the reference policy and of a uniform random policy on the tasks, and the
//! wall-clock cost of `TaskEnv::step`.
//!
//! `cargo run --release -p tetherfly-core --example task_step -- [episodes]`

use std::time::Instant;

use rand::Rng;
use tetherfly_core::rng::sim_rng;
use tetherfly_core::task::{ReferencePolicy, TaskEnv, TaskError, task_config};

/// (return, steps, termination cause, wall seconds in step()).
fn episode(
    env: &mut TaskEnv,
    policy: Option<&ReferencePolicy>,
    seed: u64,
) -> Result<(f64, u64, &'static str, f64), TaskError> {
    let obs = env.reset(Some(seed))?.to_vec();
    let mut rng = sim_rng(seed ^ 0x5eed);
    let mut state = policy.map(|p| p.initial_state(&obs));
    let mut ret = 0.0;
    let mut wall = 0.0;
    loop {
        let action = match (policy, state.as_mut()) {
            (Some(p), Some(s)) => p.act(env.observation(), s).to_vec(),
            _ => (0..env.action_dim())
                .map(|_| rng.random_range(-1.0f32..=1.0))
                .collect(),
        };
        let t = Instant::now();
        let out = env.step(&action)?;
        wall += t.elapsed().as_secs_f64();
        ret += out.reward;
        if out.terminated || out.truncated {
            let cause = out.termination.map_or("truncated", |c| c.name());
            return Ok((ret, env.steps(), cause, wall));
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let episodes: u64 = std::env::args().nth(1).map_or(Ok(3), |s| s.parse())?;
    for id in [
        "tetherfly/FigureEight-v1",
        "tetherfly/TakeoffFigureEight-v1",
    ] {
        for wind in ["calm", "front", "side", "gusty", "random"] {
            for mode in ["guidance", "surfaces"] {
                let p = task_config(
                    id,
                    &format!(r#"{{"wind": "{wind}", "action_mode": "{mode}"}}"#),
                )?;
                let policy = ReferencePolicy::new(&p)?;
                let mut env = TaskEnv::new(&p, 0)?;
                for (name, pol) in [("reference", Some(&policy)), ("random", None)] {
                    let mut line = format!("{id} {wind:6} {mode:9} {name:9}:");
                    let (mut steps, mut wall) = (0, 0.0);
                    for seed in 0..episodes {
                        let (r, n, cause, w) = episode(&mut env, pol, seed)?;
                        line += &format!(" {r:8.1} ({n} {cause})");
                        steps += n;
                        wall += w;
                    }
                    println!("{line}  step {:.1} us", wall / steps as f64 * 1e6);
                }
            }
        }
    }
    Ok(())
}

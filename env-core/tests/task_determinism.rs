//! Same seed + same actions give bitwise the same episode; different seeds differ (random wind).

// Helpers outside #[test] functions are not covered by clippy.toml's allow-unwrap-in-tests.
#![allow(clippy::unwrap_used)]

use rand::Rng;
use tetherfly_core::rng::sim_rng;
use tetherfly_core::task::{FIGURE_EIGHT_ID, TAKEOFF_FIGURE_EIGHT_ID, TaskEnv, task_config};

/// Observations (as bits) and rewards of `steps` steps of a seeded random action sequence.
fn rollout(env: &mut TaskEnv, seed: Option<u64>, steps: usize) -> (Vec<u32>, Vec<u64>) {
    let mut obs: Vec<u32> = env
        .reset(seed)
        .unwrap()
        .iter()
        .map(|x| x.to_bits())
        .collect();
    let mut rewards = Vec::new();
    let mut rng = sim_rng(77);
    for _ in 0..steps {
        let a: [f32; 3] = std::array::from_fn(|_| rng.random_range(-0.3f32..=0.3));
        let out = env.step(&a).unwrap();
        obs.extend(env.observation().iter().map(|x| x.to_bits()));
        rewards.push(out.reward.to_bits());
        if out.terminated || out.truncated {
            break;
        }
    }
    (obs, rewards)
}

#[test]
fn same_seed_same_actions_give_bitwise_the_same_observations() {
    for id in [FIGURE_EIGHT_ID, TAKEOFF_FIGURE_EIGHT_ID] {
        // Random wind (turbulence, gusts) and noisy sensors: every RNG is exercised.
        let p = task_config(
            id,
            r#"{"sensors": "prototype", "observe_ground_station": true}"#,
        )
        .unwrap();
        let mut a = TaskEnv::new(&p, 11).unwrap();
        let mut b = TaskEnv::new(&p, 999).unwrap();
        let ra = rollout(&mut a, Some(4), 150);
        let rb = rollout(&mut b, Some(4), 150);
        assert_eq!(ra, rb, "{id}");
        // The constructor seed is the first reset(None)'s seed.
        let mut c = TaskEnv::new(&p, 4).unwrap();
        assert_eq!(rollout(&mut c, None, 150), ra, "{id}: new(s) + reset(None)");
        // A clone continues identically.
        let mut d = TaskEnv::new(&p, 4).unwrap();
        let _ = rollout(&mut d, Some(4), 20);
        let mut e = d.clone();
        let mut rng = sim_rng(1);
        for _ in 0..50 {
            if d.is_done() {
                break;
            }
            let act: [f32; 3] = std::array::from_fn(|_| rng.random_range(-0.3f32..=0.3));
            assert_eq!(d.step(&act).unwrap(), e.step(&act).unwrap());
            assert_eq!(d.observation(), e.observation());
        }
    }
}

#[test]
fn different_seeds_draw_different_episodes() {
    let p = task_config(FIGURE_EIGHT_ID, "{}").unwrap();
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let mut winds = Vec::new();
    let mut first_obs = Vec::new();
    for seed in 0..16 {
        env.reset(Some(seed)).unwrap();
        winds.push(env.wind().unwrap().clone());
        first_obs.push(env.observation().to_vec());
    }
    // Calm and gusty have no random magnitude, so some draws repeat; front and side do not.
    let distinct_winds = (0..winds.len())
        .filter(|&i| winds[..i].iter().all(|w| *w != winds[i]))
        .count();
    assert!(
        distinct_winds >= 6,
        "{distinct_winds} distinct winds in 16 seeds"
    );
    let distinct_obs = (0..first_obs.len())
        .filter(|&i| first_obs[..i].iter().all(|o| *o != first_obs[i]))
        .count();
    assert!(
        distinct_obs >= 6,
        "{distinct_obs} distinct first observations"
    );
    // reset(None) continues the sequence: two successive episodes differ.
    let mut env = TaskEnv::new(&p, 3).unwrap();
    let (a, _) = rollout(&mut env, None, 30);
    let (b, _) = rollout(&mut env, None, 30);
    assert_ne!(a, b);
}

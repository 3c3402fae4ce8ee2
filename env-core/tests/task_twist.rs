//! The tether twist in the tasks (issue 15): the reference policy flies every paper preset's
//! episodes within `envelope.max_twist_turns` and pays no twist penalty, while a policy that
//! circles is terminated with `twist_limit` within one 120 s episode; the task's twist (the
//! observation, the step's value) is the flight metrics' (one definition, `metrics::twist`).

// Helpers outside #[test] functions are not covered by clippy.toml's allow-unwrap-in-tests.
#![allow(clippy::unwrap_used)]

use rayon::prelude::*;
use tetherfly_core::task::{
    FIGURE_EIGHT_ID, IDX_TWIST, ReferencePolicy, TaskEnv, TaskParams, task_config,
};

/// What one reference episode showed: (termination, largest |twist|, largest twist penalty of
/// a step, twist at the end by the step and by the flight metrics).
fn reference_episode(p: &TaskParams, seed: u64) -> (Option<&'static str>, f64, f64, f64, f64) {
    let policy = ReferencePolicy::new(p).unwrap();
    let mut env = TaskEnv::new(p, seed).unwrap();
    env.set_recording(true);
    let obs = env.reset(Some(seed)).unwrap().to_vec();
    let mut state = policy.initial_state(&obs);
    let (mut max_abs, mut max_penalty) = (0.0f64, 0.0f64);
    loop {
        let out = env
            .step(&policy.act(env.observation(), &mut state))
            .unwrap();
        max_abs = max_abs.max(out.twist_turns.abs());
        max_penalty = max_penalty.max(-out.terms.twist);
        assert_eq!(env.observation()[IDX_TWIST], out.twist_turns as f32);
        if out.terminated || out.truncated {
            let m = env.episode_metrics().unwrap();
            // The metrics see every tick, the steps every fifth: within a step's turning.
            assert!(m.twist_max_abs_turns >= max_abs && m.twist_max_abs_turns < max_abs + 0.02);
            return (
                out.termination.map(|c| c.name()),
                max_abs,
                max_penalty,
                out.twist_turns,
                m.twist_net_turns,
            );
        }
    }
}

#[test]
fn the_reference_flies_every_paper_preset_within_the_twist_bound() {
    for preset in ["calm", "front", "side", "gusty"] {
        let p = task_config(
            FIGURE_EIGHT_ID,
            &format!(r#"{{"wind": "{preset}", "sensors": "prototype"}}"#),
        )
        .unwrap();
        let bound = p.envelope.max_twist_turns;
        let runs: Vec<_> = (0..14u64)
            .into_par_iter()
            .map(|s| reference_episode(&p, 1000 + s))
            .collect();
        let worst = runs.iter().map(|r| r.1).fold(0.0, f64::max);
        eprintln!("{preset}: largest |twist| {worst:.2} turns (bound {bound})");
        for (seed, (cause, max_abs, penalty, end_step, end_metric)) in runs.iter().enumerate() {
            assert_eq!(*cause, None, "{preset} {seed}");
            assert!(*max_abs < bound - 0.5, "{preset} {seed}: {max_abs}");
            // Below the free allowance: the reference pays no twist penalty.
            assert_eq!(*penalty, 0.0, "{preset} {seed}");
            assert_eq!(end_step.to_bits(), end_metric.to_bits(), "{preset} {seed}");
        }
    }
}

#[test]
fn a_policy_that_circles_is_terminated_by_the_twist_limit() {
    for (wind, roll) in [("calm", 0.4f32), ("calm", -0.4), ("gusty", 0.6)] {
        let p = task_config(FIGURE_EIGHT_ID, &format!(r#"{{"wind": "{wind}"}}"#)).unwrap();
        let mut env = TaskEnv::new(&p, 0).unwrap();
        env.reset(Some(3)).unwrap();
        let mut penalties = 0.0;
        let out = loop {
            let out = env.step(&[roll, -0.25, 0.0]).unwrap();
            assert!(out.terms.twist <= 0.0);
            penalties += out.terms.twist;
            if out.terminated || out.truncated {
                break out;
            }
        };
        let t = env.steps() as f64 * p.decision_period_s;
        eprintln!("{wind} roll {roll}: {:?} after {t:.1} s", out.termination);
        assert_eq!(out.termination.map(|c| c.name()), Some("twist_limit"));
        assert!(t < 120.0);
        assert!((out.twist_turns.abs() - p.envelope.max_twist_turns).abs() < 0.01);
        assert_eq!(out.twist_turns.signum(), f64::from(roll.signum()));
        // Paid from the free allowance on: at most 1 turn excess x the time beyond it.
        assert!(penalties < 0.0 && penalties > -p.reward.twist_per_turn_s * t);
    }
}

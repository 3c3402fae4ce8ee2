//! A failed autoreset (issue 11, item 3): the step still returns every sub-env's results, the
//! failing sub-env is reported (`reset_failed`, `reset_errors`), has no episode, is refused by
//! name at the next step before anything moves, and a reset with a mask recovers it. In an
//! 8 m/s tail wind the FigureEight take-off fails for most seeds.

#![allow(clippy::unwrap_used)]

use tetherfly_core::batch::{AutoresetMode, BatchBuffers, BatchEnv, BatchError, BatchOptions};
use tetherfly_core::task::{FIGURE_EIGHT_ID, TaskError, TaskParams, task_config};

/// Tail wind, 0.2 s episodes (an autoreset every other step).
fn tail_wind() -> TaskParams {
    task_config(
        FIGURE_EIGHT_ID,
        r#"{"wind": {"mean_speed_m_s": 8.0, "direction_from_rad": 3.14},
            "episode_duration_s": 0.2}"#,
    )
    .unwrap()
}

fn batch(n: usize, mode: AutoresetMode) -> BatchEnv {
    let opts = BatchOptions {
        num_threads: Some(2),
        autoreset: mode,
        ..BatchOptions::default()
    };
    BatchEnv::new(&tail_wind(), n, 0, &opts).unwrap()
}

/// Resets every sub-env with seeds from `next` on until each took off; returns the next seed.
fn reset_until_running(b: &mut BatchEnv, buf: &mut BatchBuffers, mut next: u64) -> u64 {
    let n = b.num_envs();
    let mut todo = vec![true; n];
    while todo.iter().any(|t| *t) {
        let seeds: Vec<Option<u64>> = (0..n).map(|i| Some(next + i as u64)).collect();
        next += n as u64;
        let result = b.reset_with_seeds(&seeds, Some(&todo), &mut buf.obs);
        let failed: Vec<usize> = b.reset_errors().iter().map(|(i, _)| *i).collect();
        assert_eq!(result.is_err(), !failed.is_empty());
        for (i, t) in todo.iter_mut().enumerate() {
            assert_eq!(b.without_episode(i), failed.contains(&i), "sub-env {i}");
            *t = failed.contains(&i);
        }
    }
    next
}

/// Steps until some autoreset fails; returns the failing sub-envs (and checks the step's
/// results were all written).
fn step_until_a_reset_fails(b: &mut BatchEnv, buf: &mut BatchBuffers) -> Vec<usize> {
    let n = b.num_envs();
    for _ in 0..200 {
        buf.t_s.fill(f64::NAN);
        b.step(&vec![0.0f32; 3 * n], None, &mut buf.view())
            .expect("a failed autoreset is not an error of the step");
        assert!(
            buf.t_s.iter().all(|t| t.is_finite()),
            "every result written"
        );
        let failed: Vec<usize> = (0..n).filter(|&i| buf.reset_failed[i]).collect();
        let reported: Vec<usize> = b.reset_errors().iter().map(|(i, _)| *i).collect();
        assert_eq!(failed, reported);
        if !failed.is_empty() {
            for (_, e) in b.reset_errors() {
                assert!(matches!(e, TaskError::ResetFailed { .. }), "{e}");
            }
            return failed;
        }
    }
    panic!("no autoreset failed in 200 steps: the scenario no longer exercises the path");
}

#[test]
fn a_failed_next_step_autoreset_is_a_reported_reset_step_and_a_mask_reset_recovers() {
    let n = 4;
    let mut b = batch(n, AutoresetMode::NextStep);
    let mut buf = BatchBuffers::new(n, b.obs_dim());
    let next = reset_until_running(&mut b, &mut buf, 0);
    let failed = step_until_a_reset_fails(&mut b, &mut buf);
    for &i in &failed {
        // A reset step as a successful one would be (reward 0, flags false), with no state.
        assert!(buf.autoreset[i] && buf.rewards[i] == 0.0 && buf.termination[i] == -1);
        assert!(!buf.terminated[i] && !buf.truncated[i] && buf.active_target[i] == -1);
        assert!(b.without_episode(i) && b.env(i).unwrap().telemetry().is_none());
    }
    // The next step is refused before anything moves, naming the lowest failing sub-env.
    let steps: Vec<u64> = (0..n).map(|i| b.env(i).unwrap().steps()).collect();
    let before = buf.clone();
    let e = b
        .step(&vec![0.0f32; 3 * n], None, &mut buf.view())
        .unwrap_err();
    assert!(
        matches!(e, BatchError::NoEpisode { index, .. } if index == failed[0]),
        "{e}"
    );
    assert!(e.to_string().contains("reset failed"), "{e}");
    assert_eq!(buf, before);
    let after: Vec<u64> = (0..n).map(|i| b.env(i).unwrap().steps()).collect();
    assert_eq!(steps, after, "nothing was stepped");
    // A reset of the failed sub-envs only recovers the batch.
    let mask: Vec<bool> = (0..n).map(|i| failed.contains(&i)).collect();
    let mut seed = next;
    while (0..n).any(|i| b.without_episode(i)) {
        let seeds: Vec<Option<u64>> = (0..n).map(|i| Some(seed + i as u64)).collect();
        seed += n as u64;
        let _ = b.reset_with_seeds(&seeds, Some(&mask), &mut buf.obs);
    }
    b.step(&vec![0.0f32; 3 * n], None, &mut buf.view()).unwrap();
}

#[test]
fn a_failed_same_step_autoreset_keeps_the_ending_steps_results() {
    let n = 4;
    let mut b = batch(n, AutoresetMode::SameStep);
    let mut buf = BatchBuffers::new(n, b.obs_dim());
    reset_until_running(&mut b, &mut buf, 0);
    let failed = step_until_a_reset_fails(&mut b, &mut buf);
    let dim = b.obs_dim();
    for &i in &failed {
        assert!(buf.autoreset[i] && (buf.terminated[i] || buf.truncated[i]));
        assert!(buf.t_s[i] > 0.0, "the ending step's time");
        let row = i * dim..(i + 1) * dim;
        assert_eq!(
            buf.obs[row.clone()],
            buf.final_obs[row],
            "obs row = final obs"
        );
        assert!(b.without_episode(i));
    }
}

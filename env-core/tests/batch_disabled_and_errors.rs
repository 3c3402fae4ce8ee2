//! DISABLED autoreset refuses to step a finished sub-env (naming it) and resets by mask; bad
//! inputs are refused before anything is stepped; the batch's time limit truncates.

#![allow(clippy::unwrap_used)]

mod batch_support;

use rand::Rng;

use batch_support::quick_params;
use tetherfly_core::batch::{
    AutoresetMode, BatchBuffers, BatchEnv, BatchError, BatchOptions, MAX_NUM_ENVS,
};
use tetherfly_core::task::{FIGURE_EIGHT_ID, TaskError};

fn batch(n: usize, mode: AutoresetMode, max_episode_steps: Option<u64>) -> BatchEnv {
    let opts = BatchOptions {
        num_threads: Some(2),
        autoreset: mode,
        max_episode_steps,
        ..BatchOptions::default()
    };
    BatchEnv::new(&quick_params(FIGURE_EIGHT_ID), n, 3, &opts).unwrap()
}

#[test]
fn disabled_refuses_a_finished_env_and_resets_by_mask() {
    let n = 3;
    // Episodes long enough (5 s) that random surfaces terminate them at different steps.
    let p = tetherfly_core::task::task_config(
        FIGURE_EIGHT_ID,
        r#"{"action_mode": "surfaces", "plant": "simplified", "episode_duration_s": 5.0}"#,
    )
    .unwrap();
    let opts = BatchOptions {
        num_threads: Some(2),
        autoreset: AutoresetMode::Disabled,
        max_episode_steps: None,
        ..BatchOptions::default()
    };
    let mut b = BatchEnv::new(&p, n, 3, &opts).unwrap();
    let dim = b.obs_dim();
    let mut buf = BatchBuffers::new(n, dim);
    b.reset(Some(3), None, &mut buf.obs).unwrap();
    let mut rng = batch_support::action_rng(3);
    let mut actions = vec![0.0f32; 3 * n];
    let done = |buf: &BatchBuffers, i: usize| buf.terminated[i] || buf.truncated[i];
    let mut steps = 0u64;
    while !(0..n).any(|i| done(&buf, i)) {
        actions
            .iter_mut()
            .for_each(|a| *a = rng.random_range(-1.0f32..=1.0));
        b.step(&actions, None, &mut buf.view()).unwrap();
        steps += 1;
    }
    let ended: Vec<bool> = (0..n).map(|i| done(&buf, i)).collect();
    let k = ended.iter().position(|d| *d).unwrap();
    assert!(
        ended.iter().any(|d| !d),
        "this seed ends the sub-envs at different steps"
    );
    let before = buf.clone();
    let err = b.step(&actions, None, &mut buf.view()).unwrap_err();
    assert_eq!(
        err,
        BatchError::Env {
            index: k,
            source: TaskError::EpisodeOver
        }
    );
    assert!(
        err.to_string().starts_with(&format!("sub-env {k}: ")),
        "{err}"
    );
    assert_eq!(buf, before, "a refused step writes nothing");

    // Reset the ended sub-envs only: the others' rows and episodes are untouched.
    b.reset(None, Some(&ended), &mut buf.obs).unwrap();
    for (i, &reset) in ended.iter().enumerate() {
        let row = i * dim..(i + 1) * dim;
        assert_eq!(buf.obs[row.clone()] == before.obs[row], !reset, "row {i}");
        let expected = if reset { 0 } else { steps };
        assert_eq!(b.env(i).unwrap().steps(), expected, "sub-env {i}");
    }
    b.step(&actions, None, &mut buf.view()).unwrap();
    assert!(
        buf.autoreset.iter().all(|a| !a),
        "DISABLED never autoresets"
    );
}

#[test]
fn bad_inputs_are_refused_before_stepping() {
    let p = quick_params(FIGURE_EIGHT_ID);
    let opts = |threads| BatchOptions {
        num_threads: threads,
        ..BatchOptions::default()
    };
    let e = BatchEnv::new(&p, 0, 0, &opts(None)).unwrap_err();
    assert!(e.to_string().contains("`num_envs` = 0"), "{e}");
    // Refused before anything is allocated (10**8 sub-envs would ask for 870 GB).
    for n in [MAX_NUM_ENVS + 1, 100_000_000, usize::MAX] {
        let e = BatchEnv::new(&p, n, 0, &opts(None)).unwrap_err();
        assert!(
            e.to_string().contains(&format!(
                "`num_envs` = {n}: allowed an integer in [1, 65536]"
            )),
            "{e}"
        );
    }
    let e = BatchEnv::new(&p, 2, 0, &opts(Some(0))).unwrap_err();
    assert!(e.to_string().contains("`num_threads` = 0"), "{e}");
    assert!(BatchEnv::new(&p, 2, 0, &opts(None)).unwrap().num_threads() >= 1);
    // More threads than sub-envs or cores can never work at once: capped (issue 11, item 11).
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    for (n, threads) in [(16, 1000), (3, usize::MAX), (1, 8)] {
        let b = BatchEnv::new(&p, n, 0, &opts(Some(threads))).unwrap();
        assert_eq!(b.num_threads(), n.min(cores), "{n} envs, {threads} threads");
    }

    let mut b = batch(2, AutoresetMode::NextStep, None);
    let mut buf = BatchBuffers::new(2, b.obs_dim());
    let e = b.step(&[0.0; 6], None, &mut buf.view()).unwrap_err();
    assert!(matches!(
        e,
        BatchError::Env {
            index: 0,
            source: TaskError::NotReset
        }
    ));
    b.reset(Some(0), None, &mut buf.obs).unwrap();
    let e = b.step(&[0.0; 5], None, &mut buf.view()).unwrap_err();
    assert_eq!(e.to_string(), "expected actions of length 6, got 5");
    let before = buf.clone();
    let e = b
        .step(&[0.0, 0.0, 0.0, 0.0, f32::NAN, 0.0], None, &mut buf.view())
        .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("sub-env 1: expected a finite action, got [0.0, NaN, 0.0]"),
        "{e}"
    );
    assert_eq!(buf, before);
    assert_eq!(b.env(0).unwrap().steps(), 0, "nothing was stepped");
}

#[test]
fn the_batch_time_limit_truncates_before_the_tasks() {
    let mut b = batch(2, AutoresetMode::NextStep, Some(4));
    assert_eq!(b.max_episode_steps(), 4);
    let mut buf = BatchBuffers::new(2, b.obs_dim());
    b.reset(Some(0), None, &mut buf.obs).unwrap();
    for k in 1..=5 {
        b.step(&[0.0; 6], None, &mut buf.view()).unwrap();
        assert_eq!(buf.truncated, [k == 4; 2], "step {k}");
        assert_eq!(buf.autoreset, [k == 5; 2], "step {k}");
    }
    // A limit beyond the task's (12 steps of 0.1 s) keeps the task's.
    assert_eq!(
        batch(1, AutoresetMode::NextStep, Some(100)).max_episode_steps(),
        12
    );
}

#[test]
fn reset_seeds_seed_the_autoresets() {
    let mut b = batch(2, AutoresetMode::SameStep, Some(2));
    let dim = b.obs_dim();
    let mut buf = BatchBuffers::new(2, dim);
    b.reset(Some(0), None, &mut buf.obs).unwrap();
    b.step(&[0.0; 6], Some(&[40, 41]), &mut buf.view()).unwrap();
    b.step(&[0.0; 6], Some(&[40, 41]), &mut buf.view()).unwrap();
    assert_eq!(buf.autoreset, [true, true]);
    let mut fresh = batch(2, AutoresetMode::SameStep, None);
    let mut obs = vec![0.0; 2 * dim];
    fresh.reset(Some(40), None, &mut obs).unwrap();
    assert_eq!(buf.obs, obs, "sub-env i reset with reset_seeds[i] = 40 + i");
}

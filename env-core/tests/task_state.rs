//! State snapshots and per-episode options of the task environments: a restored state
//! continues bit for bit, in process (a copy) and serialised (its log replayed); a state of
//! another configuration is refused; per-episode options give the episode the constructor's
//! options would, are validated as those are, and refuse what cannot change per episode.

#![allow(clippy::unwrap_used)]

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use tetherfly_core::batch::{BatchBuffers, BatchEnv, BatchOptions};
use tetherfly_core::task::{
    FIGURE_EIGHT_ID, ReferencePolicy, TAKEOFF_FIGURE_EIGHT_ID, TaskEnv, TaskEnvSnapshot, TaskError,
    task_config,
};

/// Everything a step shows, as bits: observation, reward, its terms, flags, cause, time,
/// phase and target.
fn step_bits(env: &mut TaskEnv, action: &[f32; 3]) -> Vec<u64> {
    let out = env.step(action).unwrap();
    let mut bits: Vec<u64> = env
        .observation()
        .iter()
        .map(|x| u64::from(x.to_bits()))
        .collect();
    bits.extend(out.terms.as_array().iter().map(|x| x.to_bits()));
    bits.extend([
        out.reward.to_bits(),
        out.t_s.to_bits(),
        u64::from(out.terminated),
        u64::from(out.truncated),
        out.termination.map_or(99, |c| c as u64),
        out.phase.code() as u64,
        out.active_target.sign().to_bits() as u64,
    ]);
    bits
}

/// `n` steps of random actions from `rng` (stopping at the episode's end), then seedless
/// resets and a few steps: the continuation whose bits a restored copy must reproduce.
fn continuation(env: &mut TaskEnv, rng: &mut Pcg64, n: usize) -> Vec<u64> {
    let mut bits = Vec::new();
    for _ in 0..n {
        if env.is_done() {
            bits.extend(
                env.reset(None)
                    .unwrap()
                    .iter()
                    .map(|x| u64::from(x.to_bits())),
            );
            bits.push(env.episode_seed().unwrap());
        }
        let a: [f32; 3] = std::array::from_fn(|_| rng.random_range(-1.0f32..=1.0));
        bits.extend(step_bits(env, &a));
    }
    bits
}

fn env_of(id: &str, options: &str, seed: u64) -> TaskEnv {
    TaskEnv::new(&task_config(id, options).unwrap(), seed).unwrap()
}

#[test]
fn a_restored_state_continues_bitwise_copied_and_replayed() {
    for (id, options, before, after) in [
        (
            TAKEOFF_FIGURE_EIGHT_ID,
            r#"{"sensors": "prototype"}"#,
            45,
            60,
        ),
        (FIGURE_EIGHT_ID, r#"{"episode_duration_s": 3}"#, 12, 40),
        (
            FIGURE_EIGHT_ID,
            r#"{"params": {"sim": {"tether": {"model": "lumped"}}}, "episode_duration_s": 2}"#,
            7,
            30,
        ),
    ] {
        let mut a = env_of(id, options, 3);
        a.reset(Some(11)).unwrap();
        let mut rng = Pcg64::seed_from_u64(1);
        continuation(&mut a, &mut rng, before);
        let snap = a.snapshot();
        let serialised: TaskEnvSnapshot =
            serde_json::from_str(&serde_json::to_string(&snap).unwrap()).unwrap();
        let rng_at = rng.clone();
        let expected = continuation(&mut a, &mut rng, after);
        for restored in [snap.clone(), serialised, snap.without_copy()] {
            let mut b = env_of(id, options, 77);
            b.reset(None).unwrap();
            b.restore(&restored).unwrap();
            let got = continuation(&mut b, &mut rng_at.clone(), after);
            assert!(got == expected, "{id} {options}: the continuation differs");
        }
        // A clone (what Python's deepcopy takes) continues the same way.
        let mut c = env_of(id, options, 3);
        c.reset(Some(11)).unwrap();
        continuation(&mut c, &mut Pcg64::seed_from_u64(1), before);
        let mut d = c.clone();
        let mut r = rng_at.clone();
        assert!(
            continuation(&mut d, &mut r, after) == expected,
            "{id}: clone"
        );
    }
}

#[test]
fn a_state_without_an_episode_restores_none_and_the_seed_sequence() {
    let mut a = env_of(TAKEOFF_FIGURE_EIGHT_ID, "{}", 5);
    let snap = a.snapshot();
    assert!(!snap.has_episode());
    let mut b = env_of(TAKEOFF_FIGURE_EIGHT_ID, "{}", 6);
    b.reset(None).unwrap();
    b.restore(&snap).unwrap();
    assert_eq!(b.step(&[0.0; 3]), Err(TaskError::NotReset));
    assert_eq!(a.reset(None).unwrap(), b.reset(None).unwrap());
}

#[test]
fn a_state_of_another_configuration_or_version_is_refused_and_changes_nothing() {
    let mut a = env_of(TAKEOFF_FIGURE_EIGHT_ID, "{}", 5);
    a.reset(None).unwrap();
    a.step(&[0.1, 0.2, 0.3]).unwrap();
    let snap = a.snapshot();
    let mut other = env_of(TAKEOFF_FIGURE_EIGHT_ID, r#"{"plant": "simplified"}"#, 5);
    other.reset(Some(2)).unwrap();
    let obs = other.observation().to_vec();
    let e = other.restore(&snap).unwrap_err();
    assert!(
        e.to_string().contains("state.config_fingerprint")
            && e.to_string().contains("same options"),
        "{e}"
    );
    assert_eq!(other.observation(), obs.as_slice());
    assert_eq!(other.steps(), 0);
    let (mut old, mut later) = (snap.clone(), snap.clone());
    old.model_version = 1;
    later.format = 9;
    for (bad, field) in [(old, "state.model_version"), (later, "state.format")] {
        let e = a.restore(&bad).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
    // A log that does not replay (an action past the episode's end) is refused by name.
    let mut log = snap.without_copy();
    let episode = log.episode.as_mut().unwrap();
    episode.actions = vec![[0.0; tetherfly_core::task::MAX_ACTION_DIM]; 2000];
    let e = a.restore(&log).unwrap_err();
    assert!(e.to_string().contains("state.episode"), "{e}");
    assert_eq!(a.steps(), 1, "unchanged after a refused state");
}

#[test]
fn per_episode_options_give_the_constructors_episode() {
    for (id, options) in [
        (FIGURE_EIGHT_ID, r#"{"wind": "front"}"#),
        (
            TAKEOFF_FIGURE_EIGHT_ID,
            r#"{"wind": {"mean_speed_m_s": 2.5}, "sensors": "prototype",
                "params": {"sim": {"aircraft": {"airframe": {"mass_kg": 0.75}}}}}"#,
        ),
    ] {
        let mut configured = env_of(id, options, 0);
        let mut per_episode = env_of(id, "{}", 0);
        per_episode.set_episode_options(options).unwrap();
        assert_eq!(per_episode.params(), env_of(id, "{}", 0).params());
        let (mut r1, mut r2) = (Pcg64::seed_from_u64(4), Pcg64::seed_from_u64(4));
        configured.reset(Some(8)).unwrap();
        per_episode.reset(Some(8)).unwrap();
        assert_eq!(configured.params(), per_episode.episode_params());
        assert!(
            continuation(&mut configured, &mut r1, 20)
                == continuation(&mut per_episode, &mut r2, 20),
            "{id}: per-episode options differ from the constructor's"
        );
        // `{}` returns to the constructor's from the next reset on.
        per_episode.set_episode_options("{}").unwrap();
        per_episode.reset(Some(8)).unwrap();
        assert_eq!(per_episode.episode_params(), per_episode.params());
    }
}

#[test]
fn per_episode_options_are_validated_by_name() {
    let mut env = env_of(FIGURE_EIGHT_ID, "{}", 0);
    for (options, field, says) in [
        (r#"{"plant": "simplified"}"#, "options.plant", "per episode"),
        (
            r#"{"action_mode": "surfaces"}"#,
            "options.action_mode",
            "per episode",
        ),
        (
            r#"{"observe_ground_station": true}"#,
            "options.observe_ground_station",
            "",
        ),
        (
            r#"{"decision_period_s": 0.2}"#,
            "options.decision_period_s",
            "",
        ),
        (r#"{"reward": {"zone_bonus": 1}}"#, "options.reward", ""),
        (r#"{"windd": "calm"}"#, "options.windd", "sensors"),
        (r#"{"wind": "storm"}"#, "options.wind", ""),
        (
            r#"{"params": {"sim": {"dt_s": 0.5}}}"#,
            "options.params.sim.dt_s",
            "",
        ),
        (
            r#"{"params": {"sim": {"aircraft": {"airframe": {"mass_kg": -1}}}}}"#,
            "options.params.sim.aircraft.airframe.mass_kg",
            "",
        ),
        (
            r#"{"params": {"controller": {"high": {"target_1_xyz_m": [60, 20, 30]}}}}"#,
            "options.params.controller.high.target_1_xyz_m",
            "targets_xyz_m",
        ),
        (
            r#"{"params": {"sim": {"wind": {"mean_speed_m_s": 3}}}}"#,
            "options.params.sim.wind.mean_speed_m_s",
            "`wind` option",
        ),
        ("[1]", "options", "JSON object"),
        ("{", "options", "JSON object"),
    ] {
        let Err(e) = env.set_episode_options(options) else {
            panic!("{options}: accepted")
        };
        let TaskError::Param(p) = &e else {
            panic!("{options}: {e:?}")
        };
        assert!(p.field.starts_with(field), "{options}: {e}");
        assert!(e.to_string().contains(says), "{options}: {e}");
        assert_eq!(env.episode_options(), &serde_json::json!({}), "unchanged");
    }
}

#[test]
fn a_state_carries_its_episode_options() {
    let mut a = env_of(TAKEOFF_FIGURE_EIGHT_ID, r#"{"plant": "simplified"}"#, 0);
    a.set_episode_options(r#"{"wind": "side"}"#).unwrap();
    a.reset(Some(3)).unwrap();
    a.set_episode_options(r#"{"wind": "front"}"#).unwrap();
    let mut rng = Pcg64::seed_from_u64(2);
    continuation(&mut a, &mut rng, 5);
    let snap = a.snapshot().without_copy();
    let mut b = env_of(TAKEOFF_FIGURE_EIGHT_ID, r#"{"plant": "simplified"}"#, 1);
    b.restore(&snap).unwrap();
    assert_eq!(b.wind(), a.wind(), "the episode's own options (side)");
    assert_eq!(b.episode_options(), &serde_json::json!({"wind": "front"}));
    let mut r = rng.clone();
    assert!(continuation(&mut a, &mut rng, 30) == continuation(&mut b, &mut r, 30));
}

#[test]
fn the_clock_counts_steps_without_drift() {
    let p = task_config(TAKEOFF_FIGURE_EIGHT_ID, r#"{"wind": "calm"}"#).unwrap();
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let policy = ReferencePolicy::new(env.params()).unwrap();
    let obs = env.reset(Some(0)).unwrap().to_vec();
    let mut state = policy.initial_state(&obs);
    for k in 1..=600u32 {
        let a = policy.act(env.observation(), &mut state);
        let out = env.step(&a).unwrap();
        assert!(!out.terminated, "the reference flies");
        // 0.1 s per decision from t = 0: k * 100 steps of 1 ms read k / 10 exactly (a sum of
        // 0.001 read 3.6799999999997057 at k = 37).
        assert_eq!(out.t_s, f64::from(k) / 10.0, "step {k}");
    }
}

#[test]
fn a_batch_restores_and_configures_each_sub_env() {
    let p = task_config(TAKEOFF_FIGURE_EIGHT_ID, r#"{"plant": "simplified"}"#).unwrap();
    let opts = BatchOptions::default();
    let mut batch = BatchEnv::new(&p, 2, 0, &opts).unwrap();
    let mut obs = vec![0.0f32; 2 * batch.obs_dim()];
    batch
        .set_episode_options(1, r#"{"wind": "front"}"#)
        .unwrap();
    batch.reset(Some(5), None, &mut obs).unwrap();
    assert_ne!(batch.env(0).unwrap().wind(), batch.env(1).unwrap().wind());
    let e = batch.set_episode_options(2, "{}").unwrap_err();
    assert!(e.to_string().contains("index"), "{e}");
    let e = batch
        .set_episode_options(0, r#"{"plant": "6dof"}"#)
        .unwrap_err();
    assert!(e.to_string().contains("sub-env 0") && e.to_string().contains("options.plant"));
    let mut outs = BatchBuffers::new(2, batch.obs_dim());
    let actions = [0.1f32, 0.0, 0.2, -0.1, 0.3, 0.0];
    for _ in 0..5 {
        batch.step(&actions, None, &mut outs.view()).unwrap();
    }
    let snap = batch.snapshot_one(1).unwrap();
    let run = |batch: &mut BatchEnv| -> Vec<u64> {
        let mut outs = BatchBuffers::new(2, batch.obs_dim());
        let mut bits = Vec::new();
        for _ in 0..20 {
            batch.step(&actions, None, &mut outs.view()).unwrap();
            bits.extend(
                outs.obs[batch.obs_dim()..]
                    .iter()
                    .map(|x| u64::from(x.to_bits())),
            );
            bits.push(outs.rewards[1].to_bits());
        }
        bits
    };
    let expected = run(&mut batch);
    batch.restore_one(1, &snap).unwrap();
    assert_eq!(run(&mut batch), expected);
    batch.restore_one(0, &snap.without_copy()).unwrap();
    assert_eq!(
        batch.env(0).unwrap().wind(),
        batch.env(1).unwrap().wind(),
        "sub-env 0 took sub-env 1's state"
    );
}

//! The paper's controller as a policy on the task's observation: it flies the FigureEight task
//! to the time limit, reproduces the mission's flight, and reads nothing but the observation;
//! a random policy terminates early.

// Helpers outside #[test] functions are not covered by clippy.toml's allow-unwrap-in-tests.
#![allow(clippy::unwrap_used)]

mod task_support;

use tetherfly_core::mission::run_mission;
use tetherfly_core::task::PolicyState;
use tetherfly_core::task::{
    FIGURE_EIGHT_ID, OBS_DIM_ONBOARD, ReferencePolicy, TaskEnv, TaskParams, task_config,
};

/// Return, steps and termination of one episode under the reference policy (false: uniform
/// random actions).
fn episode(p: &TaskParams, seed: u64, reference: bool) -> (f64, u64, Option<&'static str>) {
    let e = task_support::fly(p, seed, reference, false);
    (e.ret, e.steps, e.termination)
}

#[test]
fn reference_flies_to_the_time_limit_in_calm_air_and_random_terminates_early() {
    for mode in ["guidance", "surfaces"] {
        let p = task_config(
            FIGURE_EIGHT_ID,
            &format!(r#"{{"wind": "calm", "action_mode": "{mode}"}}"#),
        )
        .unwrap();
        let (ret, steps, cause) = episode(&p, 0, true);
        eprintln!("{mode}: reference return {ret:.1} over {steps} steps ({cause:?})");
        assert_eq!(cause, None, "{mode}");
        assert_eq!(steps, p.max_episode_steps());
        assert!(ret > 20.0, "{mode}: reference return {ret}");
        let (rret, rsteps, rcause) = episode(&p, 0, false);
        eprintln!("{mode}: random return {rret:.1} over {rsteps} steps ({rcause:?})");
        assert!(
            rcause.is_some() && rsteps < steps / 2,
            "{mode}: random flew {rsteps}"
        );
        assert!(
            rret < ret - 50.0,
            "{mode}: random {rret} vs reference {ret}"
        );
    }
}

#[test]
fn reference_policy_reproduces_the_mission_flight() {
    // 50 Hz decisions, ideal sensors, calm: the task's loop is then the mission's, except that
    // the policy sees the float32 observation.
    let p = task_config(
        FIGURE_EIGHT_ID,
        r#"{"wind": "calm", "decision_period_s": 0.02, "episode_duration_s": 60}"#,
    )
    .unwrap();
    let policy = ReferencePolicy::new(&p).unwrap();
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let obs = env.reset(Some(1)).unwrap().to_vec();
    let t0 = env.episode_start_s().unwrap();
    let mut mission = p.mission.clone();
    mission.sim.wind = env.wind().unwrap().clone();
    mission.duration_s = t0 + 60.0;
    let log = run_mission(&mission, env.sim_seed().unwrap()).unwrap();
    let mut state = policy.initial_state(&obs);
    let mut max_err_m: f64 = 0.0;
    loop {
        let a = policy.act(env.observation(), &mut state);
        let out = env.step(&a).unwrap();
        let k = (out.t_s / 0.02).round() as usize;
        let pos = env.telemetry().unwrap().position_xyz_m;
        let rec = &log.records[k];
        assert!((rec.t_s - out.t_s).abs() < 1e-9);
        let err = (0..3)
            .map(|i| (pos[i] - rec.position_xyz_m[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        max_err_m = max_err_m.max(err);
        assert!(!out.terminated, "{:?}", out.termination);
        if out.truncated {
            break;
        }
    }
    eprintln!("max position difference to the mission over 60 s: {max_err_m:.2e} m");
    assert!(max_err_m < 0.5, "{max_err_m} m");
    assert!(log.events.figure_eight_s.is_some());
}

#[test]
fn reference_policy_reads_only_the_observation() {
    let p = task_config(
        FIGURE_EIGHT_ID,
        r#"{"wind": "gusty", "observe_ground_station": true}"#,
    )
    .unwrap();
    let policy = ReferencePolicy::new(&p).unwrap();
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let obs = env.reset(Some(2)).unwrap().to_vec();
    let mut state = policy.initial_state(&obs);
    for _ in 0..100 {
        let o = env.observation().to_vec();
        let (s0, a) = (state, policy.act(&o, &mut state));
        // The same observation and memory give the same action, whatever the simulation's
        // hidden state: replay it on a fresh policy after the env has moved on.
        let fresh = ReferencePolicy::new(&p).unwrap();
        let mut s1 = s0;
        assert_eq!(fresh.act(&o, &mut s1), a);
        // The ground-station components are not read.
        let mut altered = o.clone();
        for x in &mut altered[OBS_DIM_ONBOARD..] {
            *x = 0.123;
        }
        let mut s2 = s0;
        assert_eq!(policy.act(&altered, &mut s2), a);
        env.step(&a).unwrap();
    }
    // Batch predict = a loop of act().
    let n = 4;
    let obs: Vec<f32> = (0..n).flat_map(|_| env.observation().to_vec()).collect();
    let mut states = vec![PolicyState::default(); n];
    let starts = vec![true; n];
    let mut actions = vec![0.0f32; n * 3];
    policy
        .predict(&obs, &mut states, Some(&starts), &mut actions)
        .unwrap();
    let mut s = policy.initial_state(env.observation());
    let single = policy.act(env.observation(), &mut s);
    for i in 0..n {
        assert_eq!(&actions[i * 3..i * 3 + 3], &single[..]);
        assert_eq!(states[i], s);
    }
    assert!(
        policy
            .predict(&obs[1..], &mut states, None, &mut actions)
            .is_err()
    );
}

//! Episode metrics of the task: the recorder follows the flight as the task steps (the same
//! definitions as the mission's), and the batch hands out every ended episode's summary with
//! its seed, length, return, end and metrics, identical to a single env's.
#![allow(clippy::unwrap_used)]

mod task_support;

use rand::Rng;
use tetherfly_core::batch::{AutoresetMode, BatchBuffers, BatchEnv, BatchOptions};
use tetherfly_core::metrics::FlightMetrics;
use tetherfly_core::mission::run_mission;
use tetherfly_core::rng::sim_rng;
use tetherfly_core::task::PolicyState;
use tetherfly_core::task::{FIGURE_EIGHT_ID, TaskEnv, TaskParams, TerminationCause, task_config};

/// One reference-policy episode of a recording env: its metrics, steps, return and whether it
/// terminated.
fn reference_episode(p: &TaskParams, seed: u64) -> (FlightMetrics, u64, f64, bool) {
    let e = task_support::fly(p, seed, true, true);
    (e.metrics.unwrap(), e.steps, e.ret, e.terminated)
}

#[test]
fn the_tasks_metrics_of_the_reference_flight_are_the_missions() {
    // 50 Hz decisions, ideal sensors, calm: the task's flight is the mission's within the
    // float32 of the observation (tests/task_reference_policy.rs), so are its figures.
    let p = task_config(
        FIGURE_EIGHT_ID,
        r#"{"wind": "calm", "decision_period_s": 0.02, "episode_duration_s": 80}"#,
    )
    .unwrap();
    let (task, steps, _, _) = reference_episode(&p, 1);
    assert_eq!(steps, p.max_episode_steps());
    let mut env = TaskEnv::new(&p, 1).unwrap();
    env.reset(Some(1)).unwrap();
    let mut mission = p.mission.clone();
    mission.sim.wind = env.wind().unwrap().clone();
    mission.duration_s = env.episode_start_s().unwrap() + 80.0;
    let m = FlightMetrics::from_log(&run_mission(&mission, env.sim_seed().unwrap()).unwrap());
    eprintln!("task: {task:?}\nmission: {m:?}");
    // The first switch is the same instant: the task notes it at the end of the tick that
    // passed the target, the controller at the start of the next sample.
    assert_eq!(task.figure_eight_s, m.figure_eight_s);
    assert_eq!(task.safe_altitude_s, m.safe_altitude_s);
    assert_eq!(task.liftoff_s, m.liftoff_s);
    assert_eq!(
        (task.cycles, task.crossings_per_cycle),
        (m.cycles, m.crossings_per_cycle)
    );
    assert!(task.cycles >= 2 && task.crossings_per_cycle == Some(1.0));
    let close = |x: Option<f64>, y: Option<f64>, tol: f64| (x.unwrap() - y.unwrap()).abs() < tol;
    assert!(close(
        task.altitude_rms_error_m,
        m.altitude_rms_error_m,
        0.05
    ));
    assert!(close(
        task.turn_bank_plateau_deg,
        m.turn_bank_plateau_deg,
        0.5
    ));
    assert!(close(task.aileron_p99_deg, m.aileron_p99_deg, 0.5));
    assert!(close(task.cycles_per_min, m.cycles_per_min, 0.05));
    assert!(close(task.turn_point_spread_m, m.turn_point_spread_m, 0.2));
    assert!(close(
        task.thrust_energy_per_cycle_j,
        m.thrust_energy_per_cycle_j,
        0.02 * m.thrust_energy_per_cycle_j.unwrap()
    ));
    // The episode window starts at the handover, after the launch's tension peaks.
    assert!(
        task.duration_s > 79.9 && task.duration_s < 80.01,
        "{}",
        task.duration_s
    );
    // The task's window is a part of the mission's: its largest tension is at most the
    // mission's (equal, to the observation's float32, when the peak falls in the pattern).
    assert!(task.tension_peak_n <= m.tension_peak_n * (1.0 + 1e-6));
}

fn recording_batch(p: &TaskParams, n: usize, opts: BatchOptions) -> (BatchEnv, BatchBuffers) {
    let b = BatchEnv::new(
        p,
        n,
        0,
        &BatchOptions {
            record_episodes: true,
            ..opts
        },
    )
    .unwrap();
    let buf = BatchBuffers::new(n, b.obs_dim());
    (b, buf)
}

#[test]
fn the_batch_logs_each_ended_episode_as_a_single_env_records_it() {
    let p = task_config(
        FIGURE_EIGHT_ID,
        r#"{"wind": "random", "plant": "simplified", "episode_duration_s": 70}"#,
    )
    .unwrap();
    let seeds = [11u64, 12, 13];
    let (mut b, mut buf) = recording_batch(&p, 3, BatchOptions::default());
    b.reset_with_seeds(&seeds.map(Some), None, &mut buf.obs)
        .unwrap();
    let mut state = vec![PolicyState::default(); 3];
    let mut start = vec![true; 3];
    let mut actions = vec![0.0f32; 9];
    for _ in 0..p.max_episode_steps() {
        let obs = buf.obs.clone();
        b.predict_reference(&obs, &mut state, Some(&start), &mut actions)
            .unwrap();
        start = vec![false; 3];
        b.step(&actions, None, &mut buf.view()).unwrap();
    }
    let log = b.take_episodes();
    assert!(b.take_episodes().is_empty(), "taking empties the log");
    let mut successes = 0;
    for (i, seed) in seeds.iter().enumerate() {
        // The first episode of each sub-env (a terminated one may be followed by another).
        let e = log.iter().find(|e| e.env_index == i).unwrap();
        let (metrics, steps, ret, terminated) = reference_episode(&p, *seed);
        assert_eq!(e.reset_seed, Some(*seed));
        assert_eq!(
            (e.steps, e.terminated, e.truncated),
            (steps, terminated, !terminated)
        );
        assert_eq!(
            (e.success(), e.termination.is_some()),
            (!terminated, terminated)
        );
        assert_eq!(e.episode_return.to_bits(), ret.to_bits());
        assert_eq!(e.metrics, metrics);
        if e.success() {
            successes += 1;
            assert!((e.end_s - e.start_s - 70.0).abs() < 1e-6);
            assert!(e.metrics.cycles >= 1, "{:?}", e.metrics);
        }
    }
    assert!(successes >= 2, "{log:?}");
}

#[test]
fn terminations_and_the_batchs_time_limit_are_logged_once_per_episode() {
    let p = task_config(
        FIGURE_EIGHT_ID,
        r#"{"action_mode": "surfaces", "plant": "simplified", "wind": "calm",
            "episode_duration_s": 5.0}"#,
    )
    .unwrap();
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        let opts = BatchOptions {
            autoreset: mode,
            max_episode_steps: Some(30),
            ..BatchOptions::default()
        };
        let (mut b, mut buf) = recording_batch(&p, 4, opts);
        b.reset(Some(5), None, &mut buf.obs).unwrap();
        let mut rng = sim_rng(9);
        let (mut ends, mut terminated) = (0, 0);
        for _ in 0..200 {
            let actions: Vec<f64> = (0..12).map(|_| rng.random_range(-1.0..=1.0)).collect();
            b.step(&actions, None, &mut buf.view()).unwrap();
            for i in 0..4 {
                ends += usize::from(buf.terminated[i] || buf.truncated[i]);
                terminated += usize::from(buf.terminated[i]);
            }
        }
        let log = b.take_episodes();
        assert_eq!(log.len(), ends, "{mode:?}");
        assert!(
            terminated > 0 && terminated < ends,
            "{terminated} of {ends}"
        );
        for e in &log {
            assert_eq!(e.terminated, !e.success());
            assert_eq!(e.termination.is_some(), e.terminated);
            if e.truncated {
                assert_eq!(e.steps, 30, "the batch's limit comes first");
            }
            assert!(e.metrics.duration_s > 0.0 && e.metrics.tension_mean_n.is_some());
        }
        // Autoresets continue each sub-env's seed sequence: only the first episodes carry the
        // reset seed.
        assert!(log.iter().any(|e| e.reset_seed.is_none()));
        assert!(
            log.iter()
                .any(|e| e.termination == Some(TerminationCause::Envelope))
        );
    }
    let mut b = BatchEnv::new(&p, 2, 0, &BatchOptions::default()).unwrap();
    let mut buf = BatchBuffers::new(2, b.obs_dim());
    b.reset(Some(0), None, &mut buf.obs).unwrap();
    b.step(&[0.0f32; 6], None, &mut buf.view()).unwrap();
    assert!(b.take_episodes().is_empty(), "not recording");
}

//! Unit tests of the task env (fast; the long flights are in `env-core/tests/task_*.rs`).

use super::*;
use crate::controller::{Phase, References, Target};
use crate::mission::ClosedLoop;
use crate::rng::sim_rng;
use rand::Rng;

fn calm(id: &str, extra: &str) -> TaskParams {
    task_config(id, &format!(r#"{{"wind": "calm"{extra}}}"#)).unwrap()
}

#[test]
fn env_is_send_and_clone() {
    fn check<T: Send + Sync + Clone>() {}
    check::<TaskEnv>();
    check::<ReferencePolicy>();
}

#[test]
fn step_before_reset_and_after_the_end_are_errors() {
    let p = calm(FIGURE_EIGHT_ID, r#", "episode_duration_s": 0.2"#);
    let mut env = TaskEnv::new(&p, 1).unwrap();
    assert_eq!(env.step(&[0.0; 3]), Err(TaskError::NotReset));
    env.reset(None).unwrap();
    assert!(!env.step(&[0.0; 3]).unwrap().truncated);
    let last = env.step(&[0.0; 3]).unwrap();
    assert!(last.truncated && !last.terminated && last.termination.is_none());
    assert_eq!(env.step(&[0.0; 3]), Err(TaskError::EpisodeOver));
}

#[test]
fn figure_eight_reset_starts_at_the_safe_altitude_in_the_transition() {
    let p = calm(FIGURE_EIGHT_ID, "");
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let obs = env.reset(Some(5)).unwrap().to_vec();
    assert_eq!(env.phase(), Some(Phase::Transition));
    let z_min = p.mission.controller.high.safe_altitude_m;
    // Eq. 26 switched at the last controller sample: one 20 ms hold above Z_min at most.
    assert!(
        obs[2] >= z_min as f32 && obs[2] < z_min as f32 + 1.0,
        "z = {}",
        obs[2]
    );
    let t0 = env.episode_start_s().unwrap();
    assert!(t0 > 1.0 && t0 < 10.0, "handover at {t0} s");
    // The same mission flown by the paper's controller reaches the transition at the same
    // instant, and the task's target is the one the controller chose (the farthest, eq. 26).
    let mut mission = p.mission.clone();
    mission.sim.wind = env.wind().unwrap().clone();
    let mut cl = ClosedLoop::new(&mission, env.sim_seed().unwrap()).unwrap();
    while cl.controller().high().state().phase != Phase::Transition {
        cl.sample().unwrap();
    }
    assert_eq!(cl.sim().time_s().to_bits(), t0.to_bits());
    let chosen = cl.controller().high().state().active_target.unwrap();
    assert_eq!(env.active_target(), Some(chosen));
    assert_eq!(obs[IDX_ZONE], chosen.sign());
    assert!(!env.is_done());
}

#[test]
fn takeoff_reset_starts_on_the_slide() {
    let p = calm(TAKEOFF_FIGURE_EIGHT_ID, "");
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let obs = env.reset(Some(1)).unwrap().to_vec();
    assert_eq!(env.phase(), Some(Phase::WaitingOnSlide));
    assert_eq!(env.time_s(), 0.0);
    assert!(obs[2] > 0.5 && obs[2] < 2.0, "on the rails: z = {}", obs[2]);
    assert_eq!(obs[IDX_ZONE], 1.0, "p^I is the farthest from the slide");
}

#[test]
fn observation_stays_within_bounds_and_reward_is_the_sum_of_its_terms() {
    let p = task_config(
        TAKEOFF_FIGURE_EIGHT_ID,
        r#"{"wind": "gusty", "observe_ground_station": true, "sensors": "prototype"}"#,
    )
    .unwrap();
    let mut env = TaskEnv::new(&p, 3).unwrap();
    let layout = ObservationLayout::Ground;
    let (lo, hi) = (observation_low(layout), observation_high(layout));
    assert_eq!(observation_names(layout).len(), env.obs_dim());
    assert_eq!(env.obs_dim(), OBS_DIM_WITH_GROUND);
    let mut rng = sim_rng(9);
    let mut steps = 0;
    for seed in 0..3 {
        env.reset(Some(seed)).unwrap();
        loop {
            let a: [f32; 3] = std::array::from_fn(|_| rng.random_range(-1.5f32..=1.5));
            let out = env.step(&a).unwrap();
            steps += 1;
            for (i, x) in env.observation().iter().enumerate() {
                assert!(
                    x.is_finite() && *x >= lo[i] && *x <= hi[i],
                    "obs[{i}] = {x}"
                );
            }
            let sum = out.terms.named().iter().fold(0.0, |acc, (_, v)| acc + v);
            assert_eq!(sum.to_bits(), out.reward.to_bits());
            assert!(out.reward.is_finite());
            assert_eq!(out.terminated, out.termination.is_some());
            if out.terminated {
                assert_eq!(out.terms.termination, -p.reward.termination_penalty);
            }
            if out.terminated || out.truncated {
                break;
            }
        }
    }
    assert!(steps > 10);
}

#[test]
fn guidance_and_surface_actions_map_linearly_to_their_ranges() {
    let p = calm(FIGURE_EIGHT_ID, "");
    let env = TaskEnv::new(&p, 0).unwrap();
    let g = p.guidance;
    let refs = |a: [f32; 3]| match env.command_of(&a).unwrap() {
        Command::Guidance(r) => r,
        Command::Surfaces(_) => panic!("guidance expected"),
    };
    let low = refs([-1.0; 3]);
    assert_eq!(
        low,
        References {
            roll_rad: g.roll_ref_rad[0],
            pitch_rad: g.pitch_ref_rad[0],
            airspeed_m_s: g.airspeed_ref_m_s[0]
        }
    );
    let high = refs([1.0; 3]);
    assert_eq!(high.roll_rad, g.roll_ref_rad[1]);
    assert_eq!(high.pitch_rad, g.pitch_ref_rad[1]);
    assert_eq!(high.airspeed_m_s, g.airspeed_ref_m_s[1]);
    let mid = refs([0.0; 3]);
    assert!((mid.airspeed_m_s - 12.5).abs() < 1e-12);
    assert!((mid.pitch_rad - 0.175).abs() < 1e-12);
    // Clipping: finite values outside [-1, 1] act as the nearest end.
    assert_eq!(refs([5.0, -7.0, 1.0001]), refs([1.0, -1.0, 1.0]));

    let s = calm(FIGURE_EIGHT_ID, r#", "action_mode": "surfaces""#);
    let env = TaskEnv::new(&s, 0).unwrap();
    let Command::Surfaces(u) = env.command_of(&[-1.0, 1.0, -1.0]).unwrap() else {
        panic!("surfaces expected")
    };
    assert_eq!(
        (u.aileron_rad, u.elevator_rad, u.thrust_n),
        (-0.34, 0.34, 0.0)
    );
    let Command::Surfaces(u) = env.command_of(&[0.0, 0.0, 3.0]).unwrap() else {
        panic!("surfaces expected")
    };
    assert_eq!(
        (u.aileron_rad, u.elevator_rad, u.thrust_n),
        (0.0, 0.0, 20.0)
    );
    // The inverse map saturates.
    assert_eq!(range_to_normalized(20.0, [0.0, 20.0]), 1.0);
    assert_eq!(range_to_normalized(-3.0, [-1.0, 1.0]), -1.0);
    assert_eq!(range_to_normalized(f64::NAN, [-1.0, 1.0]), 0.0);
}

#[test]
fn clipped_actions_fly_exactly_like_their_clipped_values() {
    let p = calm(FIGURE_EIGHT_ID, "");
    let mut a = TaskEnv::new(&p, 0).unwrap();
    a.reset(Some(2)).unwrap();
    let mut b = a.clone();
    for _ in 0..20 {
        let ra = a.step(&[3.0, -2.0, 0.5]).unwrap();
        let rb = b.step(&[1.0, -1.0, 0.5]).unwrap();
        assert_eq!(ra, rb);
        assert_eq!(a.observation(), b.observation());
    }
}

#[test]
fn non_finite_actions_are_rejected_without_advancing() {
    let p = calm(FIGURE_EIGHT_ID, "");
    let mut env = TaskEnv::new(&p, 0).unwrap();
    env.reset(Some(0)).unwrap();
    let before = env.observation().to_vec();
    let t = env.time_s();
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let e = env.step(&[0.0, bad, 0.0]).unwrap_err();
        assert!(
            matches!(e, TaskError::InvalidAction { index: 1, .. }),
            "{e}"
        );
    }
    assert_eq!(env.time_s(), t);
    assert_eq!(env.observation(), &before[..]);
    assert!(env.step(&[0.0; 3]).is_ok());
}

#[test]
fn decision_period_sets_the_simulated_time_per_step() {
    for (period, ticks) in [(0.02, 1u32), (0.1, 5), (0.5, 25)] {
        let p = calm(
            FIGURE_EIGHT_ID,
            &format!(r#", "decision_period_s": {period}"#),
        );
        assert_eq!(p.ticks_per_decision(), ticks);
        let mut env = TaskEnv::new(&p, 0).unwrap();
        env.reset(Some(0)).unwrap();
        let t0 = env.time_s();
        env.step(&[0.0, 0.3, 0.1]).unwrap();
        assert!((env.time_s() - t0 - period).abs() < 1e-9, "{period}");
    }
    let e = task_config(FIGURE_EIGHT_ID, r#"{"decision_period_s": 0.03}"#).unwrap_err();
    assert_eq!(e.field, "decision_period_s");
    assert!(e.to_string().contains("multiple"), "{e}");
}

#[test]
fn telemetry_describes_the_current_instant_with_the_tasks_guidance() {
    let p = calm(FIGURE_EIGHT_ID, "");
    let mut env = TaskEnv::new(&p, 0).unwrap();
    assert!(env.telemetry().is_none());
    env.reset(Some(0)).unwrap();
    let r = env.telemetry().unwrap();
    let obs = env.observation().to_vec();
    assert!((r.position_xyz_m[2] as f32 - obs[2]).abs() < 1e-3);
    let target = env.active_target().unwrap();
    assert_eq!(r.active_target, Target::code(Some(target)));
    assert_eq!(target.sign(), obs[IDX_ZONE]);
    assert_eq!(r.altitude_ref_m, env.pattern().target_xyz_m(target)[2]);
    assert_eq!(r.phase, Phase::Transition.code());
    assert!(r.pulley_xyz_m[2] > 0.5 && r.tether_tension_n >= 0.0 && r.t_s == env.time_s());
    // No action yet: the references are not defined; after a guidance step they are its.
    assert!(r.roll_ref_rad.is_nan() && r.airspeed_ref_m_s.is_nan());
    env.step(&[0.5, 0.0, 1.0]).unwrap();
    let r = env.telemetry().unwrap();
    let Command::Guidance(refs) = env.command_of(&[0.5, 0.0, 1.0]).unwrap() else {
        panic!("guidance mode")
    };
    assert_eq!((r.roll_ref_rad, r.airspeed_ref_m_s), (refs.roll_rad, 16.0));
}

#[test]
fn termination_causes_have_stable_names() {
    let all = [
        TerminationCause::Crash,
        TerminationCause::Stall,
        TerminationCause::TetherLimit,
        TerminationCause::Envelope,
        TerminationCause::Numerical,
        TerminationCause::TwistLimit,
        TerminationCause::HardLanding,
        TerminationCause::MissedLanding,
    ];
    let names: Vec<_> = all.iter().map(|c| c.name()).collect();
    assert_eq!(names, TerminationCause::NAMES);
    // The batch's code is the index in NAMES.
    for (i, c) in all.iter().enumerate() {
        assert_eq!(TerminationCause::code(Some(*c)), i as i8);
    }
}

#[test]
fn a_restored_snapshot_continues_the_seed_sequence() {
    // The episode in progress is restored too: env-core/tests/task_state.rs.
    let p = task_config(TAKEOFF_FIGURE_EIGHT_ID, r#"{"plant": "simplified"}"#).unwrap();
    let mut a = TaskEnv::new(&p, 5).unwrap();
    a.reset(None).unwrap();
    a.step(&[0.0; 3]).unwrap();
    let snap = a.snapshot();
    let json = serde_json::to_string(&snap).unwrap();
    let mut b = TaskEnv::new(&p, 99).unwrap();
    b.reset(None).unwrap();
    b.restore(&serde_json::from_str(&json).unwrap()).unwrap();
    for _ in 0..3 {
        let obs_a = a.reset(None).unwrap().to_vec();
        let obs_b = b.reset(None).unwrap().to_vec();
        assert_eq!(a.episode_seed(), b.episode_seed());
        assert_eq!(obs_a, obs_b);
    }
    let mut other = snap;
    other.format = 3;
    let e = b.restore(&other).unwrap_err();
    assert!(e.to_string().contains("state.format"), "{e}");
}

#[test]
fn every_reward_lies_within_the_specs_bound() {
    // Random surfaces: crashes, stalls and tether snaps, every term at work.
    let p = task_config(FIGURE_EIGHT_ID, r#"{"action_mode": "surfaces"}"#).unwrap();
    let bound = TaskSpec::new(&p).unwrap().reward_bound;
    // 62.357 before the twist term, which adds 1 per turn s x 10 turns x 0.1 s.
    assert!((bound - 63.357).abs() < 1e-3, "{bound}");
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let mut rng = sim_rng(9);
    for episode in 0..4 {
        env.reset(Some(episode)).unwrap();
        while !env.is_done() {
            let a: [f32; 3] = std::array::from_fn(|_| rng.random_range(-1.0f32..=1.0));
            let out = env.step(&a).unwrap();
            assert!(out.reward.abs() <= bound, "{} > {bound}", out.reward);
        }
    }
}

#[test]
fn a_failed_take_off_names_the_mission_fields_that_differ_from_the_papers() {
    let p = task_config(
        FIGURE_EIGHT_ID,
        r#"{"wind": {"mean_speed_m_s": 9.0, "direction_from_rad": 3.14},
            "params": {"sim": {"aircraft": {"aero": {"cm0": 0.05}}}}}"#,
    )
    .unwrap();
    assert_eq!(
        p.mission_changes(6),
        ["mission.sim.aircraft.aero.cm0 = 0.05"],
        "the episode's wind is not a mission change"
    );
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let e = (0..20)
        .find_map(|s| env.reset(Some(s)).err())
        .expect("a 9 m/s tail wind fails some take-offs");
    assert!(matches!(e, TaskError::ResetFailed { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("mission.sim.aircraft.aero.cm0 = 0.05"),
        "{e}"
    );
}

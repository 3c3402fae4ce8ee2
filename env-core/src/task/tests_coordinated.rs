//! Unit tests of the coordinated tasks (`coordinated`: the reel-speed action, the link's
//! observation, the two references).

use super::*;

fn calm(id: &str, extra: &str) -> TaskParams {
    task_config(id, &format!(r#"{{"wind": "calm"{extra}}}"#)).unwrap()
}

/// The reference policy's flight components with the given normalised reel speed.
fn with_reel(
    policy: &ReferencePolicy,
    obs: &[f32],
    state: &mut crate::task::PolicyState,
    reel: f32,
) -> [f32; 4] {
    let mut a: [f32; 4] = policy.act(obs, state)[..].try_into().unwrap();
    a[IDX_REEL_SPEED] = reel;
    a
}

#[test]
fn the_coordinated_id_widens_the_action_and_the_observation() {
    let p = calm(COORDINATED_FIGURE_EIGHT_ID, "");
    assert!(p.coordinated && p.observe_ground_station && p.commands_reel_speed());
    let env = TaskEnv::new(&p, 0).unwrap();
    assert_eq!((env.obs_dim(), env.action_dim()), (OBS_DIM_COORDINATED, 4));
    let spec = TaskSpec::new(&p).unwrap();
    assert_eq!(spec.action[IDX_REEL_SPEED], ("reel_speed_ref", "m/s"));
    // The take-off task's option does the same.
    let t = calm(TAKEOFF_FIGURE_EIGHT_ID, r#", "coordinated": true"#);
    assert_eq!(TaskEnv::new(&t, 0).unwrap().action_dim(), 4);
    // "ignored" needs a coordinated task; a bad value is named.
    let e = task_config(FIGURE_EIGHT_ID, r#"{"reel_speed_action": "ignored"}"#).unwrap_err();
    assert_eq!(e.field, "reel_speed_action", "{e}");
    let e = task_config(
        COORDINATED_FIGURE_EIGHT_ID,
        r#"{"reel_speed_action": "maybe"}"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("commanded"), "{e}");
    let e = task_config(
        COORDINATED_FIGURE_EIGHT_ID,
        r#"{"coordinated_law": {"tension_gain_m_s_n": -1}}"#,
    )
    .unwrap_err();
    assert_eq!(e.field, "coordinated_law.tension_gain_m_s_n", "{e}");
    // A three-component action is refused by shape.
    let mut env = TaskEnv::new(&p, 0).unwrap();
    env.reset(Some(0)).unwrap();
    assert!(matches!(
        env.step(&[0.0f32; 3]),
        Err(TaskError::Shape {
            expected: 4,
            got: 3,
            ..
        })
    ));
}

#[test]
fn the_reel_speed_action_drives_the_winch_within_its_limits() {
    let p = calm(COORDINATED_FIGURE_EIGHT_ID, "");
    let [lo, hi] = p.reel_speed_range_m_s();
    assert!((hi - 20.8).abs() < 1e-9 && lo == -hi, "{lo} {hi}");
    let policy = ReferencePolicy::new(&p).unwrap();
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let mut obs = env.reset(Some(3)).unwrap().to_vec();
    let mut state = policy.initial_state(&obs);
    // The rated speed, half of it, a quarter reeled in; each held for a few decisions, within
    // which the speed loop has reached it (the drive's torque limit sets how fast: 26 N m on
    // 0.01 kg m^2 with a 0.1 m drum, about 260 m/s^2 at the line). The reel-in is short: it
    // eats the slack paid out before, and once the line is taut the aircraft, receding at
    // about 10 m/s, would snap it to the spring's end stop (370 N, measured).
    for (reel, expected, steps) in [(1.0f32, hi, 3), (0.5, 0.5 * hi, 3), (-0.25, -0.25 * hi, 2)] {
        for _ in 0..steps {
            let a = with_reel(&policy, &obs, &mut state, reel);
            let commanded = env.reel_speed_of(&a).unwrap().unwrap();
            assert!((commanded - expected).abs() < 1e-9, "{commanded}");
            let out = env.step(&a).unwrap();
            assert!(!out.terminated, "{:?}", out.termination);
            obs = env.observation().to_vec();
            let rate = env
                .simulation()
                .unwrap()
                .ground_station()
                .tether_out_rate_m_s();
            assert!(rate.abs() <= hi + 1e-9, "{rate}");
        }
        let gs = env.simulation().unwrap().ground_station();
        assert!((gs.reel_speed_command_m_s().unwrap() - expected).abs() < 1e-6);
        let ref_m_s = gs.winch_speed_ref_rad_s() * gs.params().winch.drum_radius_m;
        assert!((ref_m_s - expected).abs() < 1e-6, "{ref_m_s}");
        let rate = gs.tether_out_rate_m_s();
        assert!((rate - expected).abs() < 0.5, "tracks {expected}: {rate}");
        // The observation's reel speed is the drum's.
        assert!((f64::from(obs[IDX_TETHER_LENGTH + 1]) - rate).abs() < 1e-4);
    }
    // Beyond +-1 the action is clipped to the winch's rated speed.
    let a = with_reel(&policy, &obs, &mut state, 7.0);
    assert_eq!(env.reel_speed_of(&a).unwrap(), Some(hi));
}

#[test]
fn the_observation_carries_the_stations_link_signals() {
    let p = calm(TAKEOFF_FIGURE_EIGHT_ID, r#", "coordinated": true"#);
    let policy = ReferencePolicy::new(&p).unwrap();
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let mut obs = env.reset(Some(1)).unwrap().to_vec();
    let mut state = policy.initial_state(&obs);
    let mut slide_moved = false;
    for _ in 0..40 {
        let a = policy.act(&obs, &mut state);
        let out = env.step(&a).unwrap();
        assert!(!out.terminated, "{:?}", out.termination);
        obs = env.observation().to_vec();
        let sim = env.simulation().unwrap();
        let gs = sim.ground_station();
        let f = |x: f64| x as f32;
        assert_eq!(obs[IDX_STATION_TENSION], f(sim.tether().tension_n));
        assert_eq!(obs[IDX_SLIDE_POSITION], f(gs.slide_position_m()));
        assert_eq!(obs[IDX_SLIDE_SPEED], f(gs.slide_speed_m_s()));
        assert_eq!(obs[IDX_TETHER_LENGTH], f(gs.free_length_m()));
        assert_eq!(obs[IDX_TETHER_LENGTH + 2], f(gs.spring_compression_m()));
        slide_moved |= gs.slide_speed_m_s() > 1.0;
    }
    assert!(slide_moved, "the launch is within the first 4 s");
    // The take-off flew under the coordinated law: the winch tracked the policy's command.
    assert!(
        env.simulation()
            .unwrap()
            .ground_station()
            .reel_speed_command_m_s()
            .is_some()
    );
}

#[test]
fn ignored_reel_speed_is_the_papers_decoupled_system() {
    // The decoupled reference in the coordinated spaces flies the FigureEight reference's
    // episode exactly: the same observation entries (28 of them), bit for bit.
    let coordinated = calm(
        COORDINATED_FIGURE_EIGHT_ID,
        r#", "reel_speed_action": "ignored""#,
    );
    let plain = calm(FIGURE_EIGHT_ID, r#", "observe_ground_station": true"#);
    let (pc, pp) = (
        ReferencePolicy::new(&coordinated).unwrap(),
        ReferencePolicy::new(&plain).unwrap(),
    );
    let (mut ec, mut ep) = (
        TaskEnv::new(&coordinated, 4).unwrap(),
        TaskEnv::new(&plain, 4).unwrap(),
    );
    let (mut oc, mut op) = (
        ec.reset(None).unwrap().to_vec(),
        ep.reset(None).unwrap().to_vec(),
    );
    let (mut sc, mut sp) = (pc.initial_state(&oc), pp.initial_state(&op));
    for _ in 0..100 {
        assert_eq!(oc[..OBS_DIM_WITH_GROUND], op[..]);
        let ac = pc.act(&oc, &mut sc);
        let ap = pp.act(&op, &mut sp);
        assert_eq!(
            ac[IDX_REEL_SPEED], 0.0,
            "the decoupled reference leaves it at 0"
        );
        assert_eq!(ac[..3], ap[..3]);
        assert_eq!(ec.reel_speed_of(&ac).unwrap(), None);
        let (rc, rp) = (ec.step(&ac).unwrap(), ep.step(&ap[..3]).unwrap());
        assert_eq!(rc.reward.to_bits(), rp.reward.to_bits());
        oc = ec.observation().to_vec();
        op = ep.observation().to_vec();
    }
    assert!(
        ec.simulation()
            .unwrap()
            .ground_station()
            .reel_speed_command_m_s()
            .is_none()
    );
}

#[test]
fn the_coordinated_reference_keeps_the_line_taut_at_a_low_tension() {
    // 20 s of the settled pattern in calm air: the coordinated law holds the tension near its
    // set point and the slack near its allowance, where the spring-zone law leaves tens of
    // metres (docs/model.md, "Ground station").
    let p = calm(COORDINATED_FIGURE_EIGHT_ID, "");
    let policy = ReferencePolicy::new(&p).unwrap();
    let mut env = TaskEnv::new(&p, 0).unwrap();
    let mut obs = env.reset(Some(2)).unwrap().to_vec();
    let mut state = policy.initial_state(&obs);
    let (mut slack_sum, mut tension_sum, mut n) = (0.0, 0.0, 0.0);
    for k in 0..300 {
        let a = policy.act(&obs, &mut state);
        let out = env.step(&a).unwrap();
        assert!(!out.terminated, "{:?} at step {k}", out.termination);
        obs = env.observation().to_vec();
        if k >= 100 {
            let sim = env.simulation().unwrap();
            let pulley = sim.pulley_xyz_m();
            let pos = sim.true_measurements().position_xyz_m;
            let d = (0..3)
                .map(|i| (pos[i] - pulley[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            slack_sum += sim.ground_station().free_length_m() - d;
            tension_sum += sim.tether().tension_n;
            n += 1.0;
        }
    }
    let (slack, tension) = (slack_sum / n, tension_sum / n);
    let law = &p.coordinated_law;
    assert!(
        slack > 0.5 * law.slack_allowance_m && slack < law.slack_allowance_m + 2.0,
        "mean slack {slack} m"
    );
    assert!(
        (tension - law.tension_set_point_n).abs() < 1.0,
        "mean tension {tension} N"
    );
}

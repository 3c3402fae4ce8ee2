use super::*;
use crate::sim::SimParams;
use crate::task::{
    FIGURE_EIGHT_ID, LANDING_ID, OBS_DIM_LANDING, TAKEOFF_FLY_LAND_ID, TaskKind, TaskSpec,
    task_config,
};

#[test]
fn the_landing_ids_configure_their_kind_and_their_observation() {
    for (id, kind, duration) in [
        (LANDING_ID, TaskKind::Landing, 90.0),
        (TAKEOFF_FLY_LAND_ID, TaskKind::TakeoffFlyLand, 180.0),
    ] {
        let p = task_config(id, "{}").unwrap();
        assert_eq!((p.kind, p.episode_duration_s), (kind, duration));
        let spec = TaskSpec::new(&p).unwrap();
        assert_eq!(spec.obs_dim(), OBS_DIM_LANDING);
        assert_eq!(spec.action_dim(), 3);
        assert!(spec.termination_causes.contains(&"missed_landing"));
        // The landing's terms widen the step's bound: the latch bonus and the cross-track.
        let same_period = format!(r#"{{"decision_period_s": {}}}"#, p.decision_period_s);
        let other = TaskSpec::new(&task_config(FIGURE_EIGHT_ID, &same_period).unwrap()).unwrap();
        let w = &p.reward;
        let extra = w.landing_bonus + w.cross_track_per_m_s * 200.0 * p.decision_period_s;
        assert!((spec.reward_bound - other.reward_bound - extra).abs() < 1e-9);
    }
}

#[test]
fn bad_landing_options_are_named() {
    for (id, opts, field) in [
        (
            LANDING_ID,
            r#"{"landing": {"order_after_s": -1}}"#,
            "landing.order_after_s",
        ),
        (
            LANDING_ID,
            r#"{"landing": {"touchdown_box": {"max_sink_m_s": 0}}}"#,
            "landing.touchdown_box.max_sink_m_s",
        ),
        (LANDING_ID, r#"{"coordinated": true}"#, "coordinated"),
        (LANDING_ID, r#"{"plant": "simplified"}"#, "plant"),
        (
            TAKEOFF_FLY_LAND_ID,
            r#"{"landing": {"order_after_s": 4000}}"#,
            "landing.order_after_s",
        ),
        (
            LANDING_ID,
            r#"{"landing": {"order_s": 5}}"#,
            "options.landing",
        ),
    ] {
        let e = task_config(id, opts).unwrap_err();
        assert!(e.field.starts_with(field), "{opts}: {e}");
        assert!(!e.allowed.is_empty(), "{opts}: {e}");
    }
}

#[test]
fn the_cradle_frame_follows_the_rails_and_the_slide() {
    for course in [0.0, 1.2, -2.5] {
        let sim_params = SimParams {
            takeoff_course_rad: course,
            ..SimParams::default()
        };
        let frame = CradleFrame::new(&sim_params);
        let sim = Simulation::new(&sim_params, 0).unwrap();
        // At standstill the cradle holds the aircraft at its holding point, on the deck.
        let [x0, y0, z0] = sim.true_measurements().position_xyz_m;
        let at0 = frame.signals(&sim, &sim.true_measurements());
        assert!(
            at0.along_m.abs() < 1e-9 && at0.across_m.abs() < 1e-9,
            "{at0:?}"
        );
        assert!(at0.height_m.abs() < 1e-9, "{at0:?}");
        let (s, c) = course.sin_cos();
        let meas = OnboardMeasurements {
            position_xyz_m: [x0 + 2.0 * c - 0.5 * s, y0 + 2.0 * s + 0.5 * c, z0 + 3.0],
            velocity_xyz_m_s: [-10.0 * c, -10.0 * s, -1.0],
            yaw_rad: course + 3.0,
            ..OnboardMeasurements::default()
        };
        let at = frame.signals(&sim, &meas);
        assert!((at.along_m - 2.0).abs() < 1e-9, "{course}: {at:?}");
        assert!((at.across_m - 0.5).abs() < 1e-9, "{course}: {at:?}");
        assert!((at.height_m - 3.0).abs() < 1e-9, "{course}: {at:?}");
        assert!((at.along_speed_m_s + 10.0).abs() < 1e-9);
        assert!(at.across_speed_m_s.abs() < 1e-9);
        assert!((at.climb_rate_m_s + 1.0).abs() < 1e-9);
        assert!((at.heading_rad - 3.0).abs() < 1e-9);
        assert!(!at.ordered);
    }
}

//! Unit tests of the high level: take-off detection, climb, the safe-altitude switch, eq. 29,
//! the turn rules, the altitude law and the state round trip.

use super::*;
use crate::rng::sim_rng;
use rand::Rng;

/// A measurement at `pos` flying horizontally on course `course_rad` at `speed_m_s`.
fn flying(pos: [f64; 3], course_rad: f64, speed_m_s: f64) -> OnboardMeasurements {
    OnboardMeasurements {
        position_xyz_m: pos,
        velocity_xyz_m_s: [
            speed_m_s * course_rad.cos(),
            speed_m_s * course_rad.sin(),
            0.0,
        ],
        airspeed_m_s: speed_m_s,
        ..Default::default()
    }
}

fn controller(f: impl FnOnce(&mut HighLevelParams)) -> HighLevelController {
    let mut p = HighLevelParams::default();
    f(&mut p);
    HighLevelController::new(&p).expect("valid params")
}

fn in_phase(c: &mut HighLevelController, phase: Phase, target: Option<Target>) {
    c.set_state(HighLevelState {
        phase,
        active_target: target,
        turn_latch: None,
    });
}

/// On the slide, pitched up 0.1 rad: the IMU reads g sin(theta) along body x at rest.
fn on_slide(forward_acc_m_s2: f64) -> OnboardMeasurements {
    OnboardMeasurements {
        pitch_rad: 0.1,
        specific_force_body_m_s2: [forward_acc_m_s2, 0.0, -G_M_S2],
        ..Default::default()
    }
}

#[test]
fn takeoff_fires_on_a_launch_like_acceleration() {
    let mut c = controller(|_| ());
    let mut rng = sim_rng(17);
    let rest = G_M_S2 * 0.1_f64.sin();
    for _ in 0..100 {
        let out = c.update(&on_slide(rest + rng.random_range(-5.0..5.0)));
        assert!(out.passive && out.phase == Phase::WaitingOnSlide);
    }
    // Slide launch at 50 Hz: ramp to a 40 m/s^2 peak, hold, then brake / leave the slide.
    let launch = [
        8.0, 16.0, 24.0, 32.0, 40.0, 40.0, 40.0, 30.0, 10.0, -20.0, -30.0, 0.0,
    ];
    let mut fired_at = None;
    for (k, a) in launch.iter().enumerate() {
        let out = c.update(&on_slide(*a));
        if fired_at.is_none() && !out.passive {
            fired_at = Some(k);
        }
        if fired_at.is_some() {
            // Once launched, the climb latches: braking does not bring back the wait.
            assert_eq!(out.phase, Phase::Climb, "sample {k}");
            assert!(!out.passive);
        }
    }
    assert_eq!(
        fired_at,
        Some(2),
        "first sample with a >= 20 m/s^2 (eq. 17)"
    );
}

#[test]
fn no_takeoff_on_gusts_and_vibrations_while_waiting() {
    let mut c = controller(|_| ());
    let mut rng = sim_rng(4);
    let rest = G_M_S2 * 0.1_f64.sin();
    for k in 0..1500 {
        let spike = match k {
            700 => 8.0,
            701 => -8.0,
            900 => 19.99 - rest,
            _ => 0.0,
        };
        let meas =
            on_slide(rest + spike + rng.random_range(-5.0_f64..5.0).min(19.99 - rest - spike));
        let out = c.update(&meas);
        assert!(out.passive, "sample {k}");
        assert_eq!(out.phase, Phase::WaitingOnSlide);
        assert_eq!(out.refs.roll_rad, 0.0);
        assert_eq!(out.refs.pitch_rad, meas.pitch_rad);
        assert_eq!(out.refs.airspeed_m_s, 0.0);
        assert_eq!(out.active_target, None);
    }
    // The threshold itself fires (eq. 17 is >=).
    assert_eq!(c.update(&on_slide(20.0)).phase, Phase::Climb);
}

#[test]
fn climb_holds_the_take_off_course_with_full_thrust_and_constant_pitch() {
    let mut c = controller(|_| ());
    in_phase(&mut c, Phase::Climb, None);
    let v = 12.0;
    for course in [0.1, -0.1, 0.3] {
        let out = c.update(&flying([5.0, 0.0, 5.0], course, v));
        assert_eq!(out.phase, Phase::Climb);
        assert_eq!(out.refs.airspeed_m_s, 16.0); // eq. 18
        assert_eq!(out.refs.pitch_rad, 0.69); // eq. 19
        assert_eq!(out.course_ref_rad, 0.0);
        // Eq. 21 with the raw ground speed (the 1 m/s floor does not act at 12 m/s);
        // course right of the rails -> roll left.
        let want = 1.0 * v / G_M_S2 * (0.0 - course);
        assert!((out.refs.roll_rad - want).abs() < 1e-12, "{out:?}");
    }
    // Course error wrapped across the branch cut: rails at 3.0 rad, course -3.0 rad is
    // 0.283 rad clockwise of them: a small left turn, not a 6 rad right one.
    let mut c = controller(|p| {
        p.takeoff_course_rad = 3.0;
        p.target_1_xyz_m = [30.0 * 3.0_f64.cos(), 30.0 * 3.0_f64.sin(), 50.0];
        p.target_2_xyz_m = [-30.0 * 3.0_f64.cos(), -30.0 * 3.0_f64.sin(), 50.0];
    });
    in_phase(&mut c, Phase::Climb, None);
    let out = c.update(&flying([0.0, 0.0, 5.0], -3.0, v));
    let err = 6.0 - TAU;
    assert!((out.course_error_rad - err).abs() < 1e-12);
    assert!((out.refs.roll_rad - v / G_M_S2 * err).abs() < 1e-12);
}

#[test]
fn roll_reference_respects_the_minimum_radius_bound_eq_25() {
    let mut rng = sim_rng(25);
    for rule in [TurnRule::Alternating, TurnRule::Wrapped, TurnRule::Literal] {
        let mut c = controller(|p| p.turn_rule = rule);
        for _ in 0..2000 {
            let phase =
                [Phase::Climb, Phase::Transition, Phase::FigureEight][rng.random_range(0..3)];
            let target = [Target::P1, Target::P2][rng.random_range(0..2)];
            c.set_state(HighLevelState {
                phase,
                active_target: Some(target),
                turn_latch: [None, Some(TurnSense::Left), Some(TurnSense::Right)]
                    [rng.random_range(0..3)],
            });
            let speed = rng.random_range(0.0..30.0);
            let pos = [
                rng.random_range(-80.0..80.0),
                rng.random_range(-80.0..80.0),
                rng.random_range(0.0..19.0),
            ];
            let out = c.update(&flying(pos, rng.random_range(-PI..PI), speed));
            let v = f64::max(speed, 1.0);
            let bound = v * v / (G_M_S2 * 20.0);
            assert!(out.refs.roll_rad.abs() <= bound * (1.0 + 1e-12), "{out:?}");
        }
    }
    // A large error at 13 m/s saturates at exactly the bound: 169 / (9.80665 * 20) rad.
    let mut c = controller(|_| ());
    in_phase(&mut c, Phase::Climb, None);
    let out = c.update(&flying([0.0, 0.0, 5.0], 2.0, 13.0));
    assert!((out.refs.roll_rad + 169.0 / (G_M_S2 * 20.0)).abs() < 1e-12);
}

#[test]
fn safe_altitude_switch_makes_the_farthest_target_active() {
    for (pos_xy, want) in [([24.0, 0.0], Target::P2), ([-10.0, 60.0], Target::P1)] {
        let mut c = controller(|_| ());
        in_phase(&mut c, Phase::Climb, None);
        let below = c.update(&flying([pos_xy[0], pos_xy[1], 19.99], 0.0, 14.0));
        assert_eq!(below.phase, Phase::Climb);
        let out = c.update(&flying([pos_xy[0], pos_xy[1], 20.0], 0.0, 14.0)); // eq. 26
        assert_eq!(out.phase, Phase::Transition);
        assert_eq!(out.active_target, Some(want));
        let t = [[30.0, 55.0], [-30.0, 40.0]][want.index()];
        let course_ref = (t[1] - pos_xy[1]).atan2(t[0] - pos_xy[0]); // eq. 28
        assert!((out.course_ref_rad - course_ref).abs() < 1e-12);
        assert_eq!(out.refs.airspeed_m_s, 13.0);
        assert_eq!(out.altitude_ref_m, 50.0);
        assert!((out.refs.pitch_rad - 0.1 / 14.0 * 30.0).abs() < 1e-12); // eq. 30
        assert_eq!(c.state().turn_latch, None);
    }
}

/// (position along the take-off course s (m), expected active target after the sample).
/// Table II: s(p^I) = 30, s(p^II) = -30, delta_X = 0.5.
const EQ29_WALK: [(f64, Target); 12] = [
    (0.0, Target::P1),         // start: P1 active, inside: keep
    (29.0, Target::P1),        // keep
    (29.5, Target::P1),        // s > 29.5 is strict: keep
    (29.500_001, Target::P2),  // passed p^I - delta_X: switch
    (29.9, Target::P2),        // keep (hysteresis, not back to P1)
    (35.0, Target::P2),        // keep
    (0.0, Target::P2),         // keep
    (-29.5, Target::P2),       // s < -29.5 is strict: keep
    (-29.500_001, Target::P1), // switch
    (-40.0, Target::P1),       // keep
    (-29.0, Target::P1),       // keep
    (31.0, Target::P2),        // switch
];

fn walk_eq29(takeoff_course_rad: f64) {
    let rot = |x: f64, y: f64| {
        let (s, c) = takeoff_course_rad.sin_cos();
        [x * c - y * s, x * s + y * c]
    };
    let t1 = rot(30.0, 55.0);
    let t2 = rot(-30.0, 40.0);
    let mut c = controller(|p| {
        p.takeoff_course_rad = takeoff_course_rad;
        p.target_1_xyz_m = [t1[0], t1[1], 50.0];
        p.target_2_xyz_m = [t2[0], t2[1], 50.0];
    });
    in_phase(&mut c, Phase::Transition, Some(Target::P1));
    let mut rng = sim_rng(29);
    let mut switches = 0;
    for (k, (s, want)) in EQ29_WALK.iter().enumerate() {
        // Any offset across the take-off course leaves the decision unchanged.
        let xy = rot(*s, rng.random_range(-60.0..60.0));
        let before = c.state().active_target;
        let out = c.update(&flying([xy[0], xy[1], 50.0], 0.0, 13.0));
        assert_eq!(out.active_target, Some(*want), "step {k}, s = {s}");
        if before != Some(*want) {
            switches += 1;
        }
        // The first switch ends the transition.
        let phase = if switches == 0 {
            Phase::Transition
        } else {
            Phase::FigureEight
        };
        assert_eq!(out.phase, phase, "step {k}");
    }
    assert_eq!(switches, 3);
}

#[test]
fn target_switching_follows_eq_29() {
    walk_eq29(0.0);
}

#[test]
fn target_switching_follows_eq_29_along_a_rotated_take_off_course() {
    walk_eq29(0.8);
    walk_eq29(-2.5);
}

/// Switches from `from` at `pos` on course `course`; returns the output of that sample.
fn switch_with(rule: TurnRule, from: Target, pos: [f64; 3], course: f64) -> HighLevelOutput {
    let mut c = controller(|p| p.turn_rule = rule);
    in_phase(&mut c, Phase::FigureEight, Some(from));
    let out = c.update(&flying(pos, course, 13.0));
    assert_ne!(out.active_target, Some(from), "the sample must switch");
    out
}

#[test]
fn turn_after_passing_p1_goes_left_under_alternating() {
    // Just past p^I; course toward p^II is atan2(-15, -59.6) = -2.896 rad.
    let pos = [29.6, 55.0, 50.0];
    // Course 0.5 rad: the shorter turn to p^II is to the right (+2.887 rad).
    let alt = switch_with(TurnRule::Alternating, Target::P1, pos, 0.5);
    let wrp = switch_with(TurnRule::Wrapped, Target::P1, pos, 0.5);
    let lit = switch_with(TurnRule::Literal, Target::P1, pos, 0.5);
    let raw = (-15.0_f64).atan2(-59.6) - 0.5;
    assert!((alt.course_error_rad - raw).abs() < 1e-12, "{alt:?}");
    assert!((lit.course_error_rad - raw).abs() < 1e-12, "{lit:?}");
    assert!(
        (wrp.course_error_rad - (raw + TAU)).abs() < 1e-12,
        "{wrp:?}"
    );
    assert!(alt.refs.roll_rad < 0.0 && lit.refs.roll_rad < 0.0 && wrp.refs.roll_rad > 0.0);
    // Course 0: all three turn left.
    for rule in [TurnRule::Alternating, TurnRule::Wrapped, TurnRule::Literal] {
        assert!(
            switch_with(rule, Target::P1, pos, 0.0).refs.roll_rad < 0.0,
            "{rule:?}"
        );
    }
}

#[test]
fn turn_after_passing_p2_goes_right_under_alternating_across_the_branch_cut() {
    // Just past p^II, flying about along -X: course near +-pi, the atan2 branch cut.
    // The course toward p^I is atan2(15, 59.6) = 0.246 rad.
    let pos = [-29.6, 40.0, 50.0];
    let course_ref = 15.0_f64.atan2(59.6);
    for course in [PI - 0.1, -PI + 0.1] {
        let wrapped = wrap_pi(course_ref - course);
        let alt = switch_with(TurnRule::Alternating, Target::P2, pos, course);
        assert!(
            (alt.course_error_rad - (wrapped + TAU)).abs() < 1e-12,
            "{alt:?}"
        );
        assert!(alt.refs.roll_rad > 0.0, "alternating turns right: {alt:?}");
        let wrp = switch_with(TurnRule::Wrapped, Target::P2, pos, course);
        assert_eq!(wrp.course_error_rad, wrapped);
        assert!(
            wrp.refs.roll_rad < 0.0,
            "wrapped takes the shorter (left) turn"
        );
    }
    // Literal: gamma' and gamma'_ref relative to gamma_to = 0, unwrapped difference: the sense
    // flips when the course crosses the cut behind the take-off course (the loop hazard).
    let lit_left = switch_with(TurnRule::Literal, Target::P2, pos, PI - 0.1);
    let lit_right = switch_with(TurnRule::Literal, Target::P2, pos, -PI + 0.1);
    assert!((lit_left.course_error_rad - (course_ref - (PI - 0.1))).abs() < 1e-12);
    assert!((lit_right.course_error_rad - (course_ref + PI - 0.1)).abs() < 1e-12);
    assert!(lit_left.refs.roll_rad < 0.0 && lit_right.refs.roll_rad > 0.0);
}

#[test]
fn alternating_latch_holds_the_sense_through_the_cut_and_releases_below_90_degrees() {
    let mut c = controller(|_| ());
    in_phase(&mut c, Phase::FigureEight, Some(Target::P2));
    let pos = [-29.6, 40.0, 50.0];
    let course_ref = 15.0_f64.atan2(59.6);
    let mut course = PI - 0.1;
    let first = c.update(&flying(pos, course, 13.0));
    assert_eq!(c.state().turn_latch, Some(TurnSense::Right));
    let mut prev_err = first.course_error_rad;
    let mut released = false;
    for _ in 0..200 {
        course = wrap_pi(course + 0.05); // turning right, through +-pi
        let out = c.update(&flying(pos, course, 13.0));
        let wrapped = wrap_pi(course_ref - course);
        if !released && wrapped.abs() >= TURN_LATCH_RELEASE_RAD {
            assert_eq!(c.state().turn_latch, Some(TurnSense::Right));
            assert!(out.course_error_rad > 0.0);
            // Continuous through the branch cut: the error shrinks by the course step.
            assert!((prev_err - out.course_error_rad - 0.05).abs() < 1e-9);
        } else {
            released = true;
            assert_eq!(c.state().turn_latch, None);
            assert!((out.course_error_rad - wrapped).abs() < 1e-12);
        }
        prev_err = out.course_error_rad;
        if (course - course_ref).abs() < 0.03 {
            break;
        }
    }
    assert!(released);
    // Once released, a large error takes the shorter turn again (straight legs).
    let out = c.update(&flying(pos, PI - 0.1, 13.0));
    assert!(out.course_error_rad < 0.0);
}

#[test]
fn latch_is_not_engaged_when_the_switch_needs_less_than_90_degrees() {
    let pos = [29.6, 55.0, 50.0];
    let course_ref = (-15.0_f64).atan2(-59.6);
    let mut c = controller(|_| ());
    in_phase(&mut c, Phase::FigureEight, Some(Target::P1));
    let out = c.update(&flying(pos, wrap_pi(course_ref - 0.3), 13.0));
    assert_eq!(c.state().turn_latch, None);
    assert!((out.course_error_rad - 0.3).abs() < 1e-12);
}

#[test]
fn transition_turn_is_the_shorter_one_under_alternating() {
    let mut c = controller(|_| ());
    in_phase(&mut c, Phase::Climb, None);
    // (24, 0): p^II is farthest; course ref atan2(40, -54) = 2.504 rad; flying on course -1
    // the shorter turn is left (2.504 + 1 = 3.504 > pi).
    let out = c.update(&flying([24.0, 0.0, 20.0], -1.0, 14.0));
    assert_eq!(out.phase, Phase::Transition);
    assert_eq!(c.state().turn_latch, None);
    assert!((out.course_error_rad - wrap_pi(40.0_f64.atan2(-54.0) + 1.0)).abs() < 1e-12);
    assert!(out.course_error_rad < 0.0);
}

#[test]
fn altitude_law_pitches_up_below_the_target_eq_30() {
    let mut c = controller(|_| ());
    in_phase(&mut c, Phase::FigureEight, Some(Target::P1));
    let below = c.update(&flying([0.0, 0.0, 40.0], 0.0, 13.0));
    assert!((below.refs.pitch_rad - 0.1 / 13.0 * 10.0).abs() < 1e-12);
    let above = c.update(&flying([0.0, 0.0, 60.0], 0.0, 13.0));
    assert!((above.refs.pitch_rad + 0.1 / 13.0 * 10.0).abs() < 1e-12);
    // At rest the floor keeps eq. 30 finite: K_theta / 1 m/s * 10 m.
    let rest = c.update(&flying([0.0, 0.0, 40.0], 0.0, 0.0));
    assert!((rest.refs.pitch_rad - 1.0).abs() < 1e-12);
    assert!(rest.refs.roll_rad.abs() <= 1.0 / (G_M_S2 * 20.0));
}

#[test]
fn state_round_trip_and_mid_mission_start() {
    let mut c = controller(|_| ());
    let s = HighLevelState {
        phase: Phase::FigureEight,
        active_target: Some(Target::P2),
        turn_latch: Some(TurnSense::Left),
    };
    c.set_state(s);
    assert_eq!(c.state(), s);
    // A pattern phase without a target: the farthest one is chosen.
    in_phase(&mut c, Phase::FigureEight, None);
    let out = c.update(&flying([20.0, 50.0, 50.0], 0.0, 13.0));
    assert_eq!(out.active_target, Some(Target::P2));
    assert_eq!(out.phase, Phase::FigureEight);
    // Before the pattern, target and latch are cleared.
    c.set_state(HighLevelState {
        phase: Phase::Climb,
        ..s
    });
    assert_eq!(c.state().active_target, None);
    assert_eq!(c.state().turn_latch, None);
    c.reset();
    assert_eq!(c.state(), HighLevelState::default());
    assert_eq!(c.state().phase, Phase::WaitingOnSlide);
}

#[test]
fn phase_codes_and_names_are_stable() {
    let codes: Vec<u8> = Phase::ALL.iter().map(|p| p.code()).collect();
    assert_eq!(codes, [0, 1, 2, 3, 4, 5, 6, 7, 8]);
    let names: Vec<&str> = Phase::ALL.iter().map(|p| p.name()).collect();
    assert_eq!(
        names,
        [
            "waiting_on_slide",
            "climb",
            "transition",
            "figure_eight",
            "landing_outbound",
            "landing_approach",
            "landing_final",
            "landing_flare",
            "landing_rollout"
        ]
    );
    assert!(Phase::ALL.iter().all(|p| p.is_landing() == (p.code() >= 4)));
    for p in Phase::ALL {
        assert_eq!(Phase::from_code(p.code()), Some(p));
        let json = serde_json::to_string(&p).expect("serialize");
        assert_eq!(json, format!("\"{}\"", p.name()));
    }
    assert_eq!(Phase::from_code(9), None);
}

#[test]
fn validation_names_the_field() {
    let bad = |f: fn(&mut HighLevelParams)| {
        let mut p = HighLevelParams::default();
        f(&mut p);
        HighLevelController::new(&p).expect_err("invalid").field
    };
    assert_eq!(bad(|p| p.k_phi_1_s = 0.0), "controller.high.k_phi_1_s");
    assert_eq!(
        bad(|p| p.takeoff_course_rad = 4.0),
        "controller.high.takeoff_course_rad"
    );
    assert_eq!(
        bad(|p| p.min_ground_speed_m_s = 8.0),
        "controller.high.min_ground_speed_m_s"
    );
    assert_eq!(
        bad(|p| p.target_2_xyz_m[2] = -1.0),
        "controller.high.target_2_xyz_m[2]"
    );
    // Targets swapped along the take-off course: eq. 29 would be ill-posed.
    assert_eq!(
        bad(|p| std::mem::swap(&mut p.target_1_xyz_m, &mut p.target_2_xyz_m)),
        "controller.high.target_1_xyz_m"
    );
    assert_eq!(
        bad(|p| p.takeoff_course_rad = PI),
        "controller.high.target_1_xyz_m"
    );
}

/// The pattern on the paper's kinematic model with a fast roll loop: course rate
/// gamma' = g phi / |p'| (eqs. 4, 23), roll a first-order lag of phi_ref, altitude
/// pZ' = |p'| theta_ref (eq. 7), constant speed. Returns the net course change of each
/// turn (between one switch and the next), in order.
fn fly_pattern(rule: TurnRule, wind_xy_m_s: [f64; 2]) -> Vec<f64> {
    const DT_S: f64 = 0.02;
    const ROLL_LAG_S: f64 = 0.3;
    let mut c = controller(|p| p.turn_rule = rule);
    in_phase(&mut c, Phase::Climb, None);
    let airspeed = 13.0;
    let (mut x, mut y, mut z, mut heading, mut roll) = (20.0, 0.0, 19.0, 0.0_f64, 0.0);
    let mut turns = Vec::new();
    let mut turned = 0.0;
    let mut last_target = None;
    let mut last_phase = Phase::Climb;
    for _ in 0..(240.0 / DT_S) as usize {
        let vx = airspeed * heading.cos() + wind_xy_m_s[0];
        let vy = airspeed * heading.sin() + wind_xy_m_s[1];
        let mut meas = flying([x, y, z], 0.0, 0.0);
        meas.velocity_xyz_m_s = [vx, vy, 0.0];
        let out = c.update(&meas);
        if out.phase == Phase::FigureEight && out.active_target != last_target {
            // The first switch ends the transition leg, which is not a pattern turn.
            if last_phase == Phase::FigureEight {
                turns.push(turned);
            }
            turned = 0.0;
        }
        last_target = out.active_target;
        last_phase = out.phase;
        let speed = (vx * vx + vy * vy).sqrt();
        roll += DT_S / ROLL_LAG_S * (out.refs.roll_rad - roll);
        let rate = G_M_S2 * roll / speed;
        heading += rate * DT_S;
        turned += rate * DT_S;
        x += vx * DT_S;
        y += vy * DT_S;
        z += speed * out.refs.pitch_rad.clamp(-0.5, 0.5) * DT_S;
    }
    turns
}

#[test]
fn alternating_flies_a_figure_eight_and_wrapped_an_oval() {
    for wind in [[0.0, 0.0], [-4.0, 0.0], [4.0, 0.0], [0.0, 3.5]] {
        let eight = fly_pattern(TurnRule::Alternating, wind);
        assert!(eight.len() >= 4, "{wind:?}: {eight:?}");
        for pair in eight.windows(2) {
            // Each leg from one switch to the next turns opposite to the previous one.
            assert!(pair[0] * pair[1] < 0.0, "{wind:?}: {eight:?}");
        }
        for t in &eight {
            assert!(t.abs() < 1.6 * PI, "no loop-around: {wind:?}: {eight:?}");
        }
    }
    let oval = fly_pattern(TurnRule::Wrapped, [0.0, 0.0]);
    assert!(oval.len() >= 4, "{oval:?}");
    let sense = oval[0].signum();
    assert!(oval.iter().all(|t| t.signum() == sense), "{oval:?}");
}

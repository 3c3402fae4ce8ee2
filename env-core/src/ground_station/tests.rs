//! Whole-station tests: the launch, the take-off feed-forward and latch, the zones in closed
//! loop, geometry, parameter validation and input handling.

use super::*;

const DT: f64 = 1e-3;
const AIRCRAFT: SlideLoad = SlideLoad {
    mass_kg: 1.2,
    force_along_rail_n: 0.0,
};

/// Figures of a launch run: the aircraft rides the whole way (10.2 kg on the rails).
#[derive(Debug)]
struct LaunchFigures {
    max_speed_m_s: f64,
    /// Travel when the speed first reached 99 % of its maximum.
    travel_at_99_percent_m: f64,
    /// Travel at the maximum speed.
    travel_at_max_speed_m: f64,
    peak_accel_m_s2: f64,
    peak_decel_m_s2: f64,
    max_position_m: f64,
    final_position_m: f64,
    final_speed_m_s: f64,
    max_abs_torque_n_m: f64,
}

fn run_launch(params: &GroundStationParams, seconds: f64) -> LaunchFigures {
    let mut gs = GroundStation::new(params, 0.5).expect("valid params");
    let tension = gs.equilibrium_tension_n();
    let n = (seconds / DT).round() as usize;
    let mut speeds = Vec::with_capacity(n);
    let mut f = LaunchFigures {
        max_speed_m_s: 0.0,
        travel_at_99_percent_m: f64::NAN,
        travel_at_max_speed_m: f64::NAN,
        peak_accel_m_s2: 0.0,
        peak_decel_m_s2: 0.0,
        max_position_m: 0.0,
        final_position_m: 0.0,
        final_speed_m_s: 0.0,
        max_abs_torque_n_m: 0.0,
    };
    for i in 0..n {
        let out = gs.step(i as f64 * DT, DT, tension, AIRCRAFT);
        assert!(!out.input_rejected);
        f.peak_accel_m_s2 = f.peak_accel_m_s2.max(out.slide_acceleration_m_s2);
        f.peak_decel_m_s2 = f.peak_decel_m_s2.max(-out.slide_acceleration_m_s2);
        if gs.slide_speed_m_s() > f.max_speed_m_s {
            f.max_speed_m_s = gs.slide_speed_m_s();
            f.travel_at_max_speed_m = gs.slide_position_m();
        }
        f.max_position_m = f.max_position_m.max(gs.slide_position_m());
        f.max_abs_torque_n_m = f.max_abs_torque_n_m.max(gs.slide_torque_n_m().abs());
        speeds.push((gs.slide_speed_m_s(), gs.slide_position_m()));
    }
    f.travel_at_99_percent_m = speeds
        .iter()
        .find(|(v, _)| *v >= 0.99 * f.max_speed_m_s)
        .map_or(f64::NAN, |(_, s)| *s);
    f.final_position_m = gs.slide_position_m();
    f.final_speed_m_s = gs.slide_speed_m_s();
    f
}

#[test]
fn launch_reaches_take_off_speed_within_two_metres_and_stops_within_the_rails() {
    let f = run_launch(&GroundStationParams::default(), 3.0);
    eprintln!("default launch: {f:?}");
    assert!((8.5..=9.5).contains(&f.max_speed_m_s), "{f:?}");
    assert!(f.travel_at_max_speed_m < 2.0, "{f:?}");
    assert!((35.0..=45.0).contains(&f.peak_accel_m_s2), "{f:?}");
    // Braking: within the rails with margin, and it stays stopped.
    assert!(f.max_position_m < 4.2, "{f:?}");
    assert!(
        (f.final_position_m - f.max_position_m).abs() < 0.01,
        "{f:?}"
    );
    assert!(f.final_speed_m_s.abs() < 1e-3, "{f:?}");
    assert!(f.max_abs_torque_n_m <= 26.0, "{f:?}");
}

#[test]
fn torque_limited_launch_still_stops_within_the_rails() {
    // 18 N m peak: 360 N on 11 kg is 33 m/s^2, below both profile peaks, so the drive runs
    // saturated in both pulses and lags the reference; it must still stop on the rails.
    let mut p = GroundStationParams::default();
    p.slide.motor.peak_torque_n_m = 18.0;
    let f = run_launch(&p, 3.0);
    eprintln!("torque-limited launch: {f:?}");
    assert!(f.max_abs_torque_n_m <= 18.0, "{f:?}");
    assert!(
        (f.max_abs_torque_n_m - 18.0).abs() < 1e-9,
        "saturated: {f:?}"
    );
    assert!(f.peak_accel_m_s2 < 34.0, "{f:?}");
    assert!(f.max_position_m < 4.5, "{f:?}");
    assert!(f.final_speed_m_s.abs() < 1e-3, "{f:?}");
}

#[test]
fn slide_does_not_move_before_the_launch_time() {
    let p = GroundStationParams {
        launch_time_s: 0.5,
        ..GroundStationParams::default()
    };
    let mut gs = GroundStation::new(&p, 0.5).expect("valid");
    // The aircraft pushes a little (2 N, below the 3 N of stiction): still nothing moves.
    let load = SlideLoad {
        mass_kg: 1.2,
        force_along_rail_n: 2.0,
    };
    let mut i = 0;
    while (i as f64) * DT < 0.5 - 1e-9 {
        let out = gs.step(i as f64 * DT, DT, 3.0, load);
        assert_eq!(gs.slide_position_m(), 0.0, "moved at step {i}");
        assert_eq!(gs.slide_speed_m_s(), 0.0);
        assert_eq!(out.slide_acceleration_m_s2, 0.0);
        assert!(!gs.launched());
        assert_eq!(gs.launch_phase(), LaunchPhase::Waiting);
        i += 1;
    }
    assert_eq!(i, 500);
    gs.step(0.5, DT, 3.0, load);
    assert!(gs.launched());
    assert_eq!(gs.launch_phase(), LaunchPhase::Accelerating);
    for j in 1..20 {
        gs.step(0.5 + j as f64 * DT, DT, 3.0, load);
    }
    assert!(gs.slide_speed_m_s() > 0.0);
}

#[test]
fn feed_forward_tracks_the_slide_and_latches_at_braking() {
    let p = GroundStationParams::default();
    let mut gs = GroundStation::new(&p, 0.5).expect("valid");
    let r_w = p.winch.drum_radius_m;
    let t_brake = p.launch_time_s + p.slide.accel_duration_s();
    let mut ff_samples = 0;
    let mut l_free_min = f64::INFINITY;
    let mut l_free_max = f64::NEG_INFINITY;
    // The equilibrium tension keeps the spring in the middle of zone b: only the
    // feed-forward and the latch move the reference.
    let tension = gs.equilibrium_tension_n();
    for i in 0..2500 {
        let t = i as f64 * DT;
        let v_before = gs.slide_speed_m_s();
        let phase = p.slide.profile(t - p.launch_time_s).0;
        gs.step(t, DT, tension, AIRCRAFT);
        if phase == LaunchPhase::Accelerating && i % 10 == 0 {
            ff_samples += 1;
            assert_eq!(gs.winch_control_mode(), WinchControlMode::FeedForward);
            assert!((gs.winch_speed_ref_rad_s() - v_before / r_w).abs() < 1e-12);
        }
        if t >= p.launch_time_s && t < t_brake {
            l_free_min = l_free_min.min(gs.free_length_m());
            l_free_max = l_free_max.max(gs.free_length_m());
        }
        if t > t_brake + 0.011 {
            assert_eq!(gs.winch_control_mode(), WinchControlMode::Feedback);
        }
    }
    // One sample per 10 ms over the 0.353 s pulse.
    assert_eq!(ff_samples, 36);
    let latched = gs.latched_speed_rad_s().expect("latched");
    // The last feed-forward sample is at most 10 ms before the end of the pulse, where the
    // reference acceleration is nearly zero: the latch is within 0.1 m/s of 9 m/s.
    assert!((latched * r_w - 9.0).abs() < 0.1, "{latched}");
    assert_eq!(gs.spring_zone(), SpringZone::B);
    // Zone b holds the feedback part at zero: what is left is the latched feed-forward, fading
    // with tau_ff since the hand-over.
    let fade_s = p.control.feed_forward_fade_s;
    let since_s = 2.5 - t_brake;
    let expected = latched * (-since_s / fade_s).exp();
    assert!(
        (gs.winch_speed_ref_rad_s() - expected).abs() < 0.01 * latched,
        "{} vs {expected}",
        gs.winch_speed_ref_rad_s()
    );
    // Paying out at the slide speed keeps the free length nearly constant during the launch
    // (the slide alone would take 1.59 m out of it); what is left is the speed-loop lag.
    eprintln!("L_free during the launch: {l_free_min} .. {l_free_max}");
    assert!(
        l_free_max - l_free_min < 0.1,
        "{l_free_min} .. {l_free_max}"
    );
}

#[test]
fn zones_in_closed_loop_reel_in_hold_and_reel_out() {
    let mut p = GroundStationParams {
        launch_time_s: 100.0,
        ..GroundStationParams::default()
    };
    // Round hand-check numbers: thresholds 0.05 and 0.15 m, 10 m/s^2 and 15 m/s at the line in
    // zone c, -2 m/s in zone a.
    p.control.x_s_ii_m = 0.15;
    p.control.x_s_iic_m = 0.235;
    p.control.zone_c_accel_m_s2 = 10.0;
    p.control.max_speed_m_s = 15.0;
    p.control.min_speed_m_s = -2.0;
    let r_w = p.winch.drum_radius_m;
    // Zone a: slack tether. The spring relaxes to 0, the reference goes negative and settles at
    // the minimum (-2 m/s), and the winch reels in.
    let mut gs = GroundStation::new(&p, 20.0).expect("valid");
    let l0 = gs.tether_out_m();
    for i in 0..3000 {
        gs.step(i as f64 * DT, DT, 0.0, SlideLoad::NONE);
        if gs.spring_zone() == SpringZone::A {
            assert!(gs.winch_speed_ref_rad_s() <= 0.0);
        }
    }
    assert_eq!(gs.spring_zone(), SpringZone::A);
    assert_eq!(gs.spring_compression_m(), 0.0);
    assert!((gs.winch_speed_ref_rad_s() * r_w + 2.0).abs() < 1e-12);
    assert!((gs.tether_out_rate_m_s() + 2.0).abs() < 0.01);
    assert!(gs.tether_out_m() < l0 - 2.0);

    // Zone b: 3 N, the spring stays at 0.1 m and the reference at 0.
    let mut gs = GroundStation::new(&p, 20.0).expect("valid");
    for i in 0..3000 {
        gs.step(i as f64 * DT, DT, 3.0, SlideLoad::NONE);
        assert_eq!(gs.spring_zone(), SpringZone::B);
        assert_eq!(gs.winch_speed_ref_rad_s(), 0.0);
    }

    // Zone c: 6 N settles the spring at 0.2 m, xbar = 0.05 / 0.085; the reference then rises
    // by Ts acc_c xbar = 0.01 * 100 * 0.588 rad/s per sample until the 150 rad/s maximum.
    let mut gs = GroundStation::new(&p, 20.0).expect("valid");
    let mut history = Vec::new();
    for i in 0..6000 {
        gs.step(i as f64 * DT, DT, 6.0, SlideLoad::NONE);
        if i % 10 == 0 {
            history.push((
                gs.spring_compression_m(),
                gs.winch_speed_ref_rad_s(),
                gs.spring_zone(),
            ));
        }
    }
    // After the spring has settled (2 s), each sample's increment matches the formula.
    for w in history[200..].windows(2) {
        let ((x, r_prev, _), (_, r, z)) = (w[0], w[1]);
        if z == SpringZone::C && r < 150.0 {
            let expected = r_prev + 0.01 * 100.0 * (x - 0.15) / (0.235 - 0.15);
            assert!((r - expected).abs() < 1e-3, "{r} vs {expected}");
        }
    }
    assert_eq!(gs.spring_zone(), SpringZone::C);
    assert_eq!(gs.winch_speed_ref_rad_s(), 150.0);
    assert!((gs.winch_speed_rad_s() - 150.0).abs() < 1.0);
}

#[test]
fn geometry_of_the_ground_path() {
    let p = GroundStationParams::default();
    let gs = GroundStation::new(&p, 0.5).expect("valid");
    // x_s0 = (x^I + x^II) / 2 = 0.075, so L_out = 0.5 + 2.0 - 0.15; T0 = 60 x 0.075 / 2.
    assert!((gs.tether_out_m() - 2.35).abs() < 1e-12);
    assert!((gs.free_length_m() - 0.5).abs() < 1e-12);
    assert!((gs.spring_compression_m() - 0.075).abs() < 1e-15);
    assert!((gs.equilibrium_tension_n() - 2.25).abs() < 1e-12);
    assert_eq!(gs.internal_path_m(), 2.0);
    assert_eq!(gs.spring_zone(), SpringZone::B);

    // Over a launch, L_free changes by the integral of its rate.
    let mut gs = GroundStation::new(&p, 0.5).expect("valid");
    let mut integral = 0.0;
    for i in 0..2000 {
        gs.step(i as f64 * DT, DT, 3.0 + (i as f64 * 0.01).sin(), AIRCRAFT);
        integral += gs.free_length_rate_m_s() * DT;
        let expected =
            gs.tether_out_m() - 2.0 + 2.0 * gs.spring_compression_m() - gs.slide_position_m();
        assert!((gs.free_length_m() - expected).abs() < 1e-12);
    }
    assert!((gs.free_length_m() - 0.5 - integral).abs() < 1e-9);
    let m = gs.measurements();
    assert_eq!(m.spring_compression_m, gs.spring_compression_m());
    assert_eq!(m.tether_length_m, gs.free_length_m());
    assert_eq!(m.tether_speed_m_s, gs.tether_out_rate_m_s());
    assert_eq!(m.winch_speed_rad_s, gs.winch_speed_rad_s());
}

#[test]
fn a_long_step_is_split_into_substeps() {
    let p = GroundStationParams::default();
    let mut a = GroundStation::new(&p, 0.5).expect("valid");
    let mut b = a.clone();
    for k in 0..200 {
        let t = k as f64 * 0.01;
        a.step(t, 0.01, 3.0, AIRCRAFT);
        for j in 0..10 {
            b.step(t + j as f64 * DT, DT, 3.0, AIRCRAFT);
        }
    }
    assert!((a.slide_position_m() - b.slide_position_m()).abs() < 1e-9);
    assert!((a.tether_out_m() - b.tether_out_m()).abs() < 1e-9);
    assert!((a.winch_speed_rad_s() - b.winch_speed_rad_s()).abs() < 1e-9);
}

#[test]
fn invalid_inputs_leave_the_state_untouched() {
    let p = GroundStationParams::default();
    let mut gs = GroundStation::new(&p, 0.5).expect("valid");
    for i in 0..1200 {
        gs.step(i as f64 * DT, DT, 3.0, AIRCRAFT);
    }
    let before = gs.clone();
    let bad_load = SlideLoad {
        mass_kg: f64::NAN,
        force_along_rail_n: 0.0,
    };
    let cases = [
        (1.2, DT, f64::NAN, AIRCRAFT),
        (1.2, DT, f64::INFINITY, AIRCRAFT),
        (1.2, DT, 3.0, bad_load),
        (1.2, f64::NAN, 3.0, AIRCRAFT),
        (1.2, 0.0, 3.0, AIRCRAFT),
        (1.2, -DT, 3.0, AIRCRAFT),
        (1.2, 2.0, 3.0, AIRCRAFT),
        (f64::NAN, DT, 3.0, AIRCRAFT),
    ];
    for (k, (t, dt, tension, load)) in cases.into_iter().enumerate() {
        let out = gs.step(t, dt, tension, load);
        assert!(out.input_rejected, "case {k}");
        assert_eq!(gs.rejected_input_count(), k as u64 + 1);
    }
    assert_eq!(gs.slide_position_m(), before.slide_position_m());
    assert_eq!(gs.winch_speed_rad_s(), before.winch_speed_rad_s());
    assert_eq!(gs.spring_compression_m(), before.spring_compression_m());
    assert_eq!(gs.winch_speed_ref_rad_s(), before.winch_speed_ref_rad_s());
}

#[test]
fn extreme_finite_inputs_keep_the_state_finite_and_in_bounds() {
    let p = GroundStationParams::default();
    let mut gs = GroundStation::new(&p, 0.5).expect("valid");
    let loads = [
        SlideLoad {
            mass_kg: 1e300,
            force_along_rail_n: -1e300,
        },
        SlideLoad {
            mass_kg: -5.0,
            force_along_rail_n: 1e300,
        },
        AIRCRAFT,
    ];
    for i in 0..4000 {
        let tension = [1e300, -1e300, 0.0, 50.0][i % 4];
        let out = gs.step(i as f64 * DT, DT, tension, loads[(i / 7) % 3]);
        assert!(!out.input_rejected && out.slide_acceleration_m_s2.is_finite());
        assert!((0.0..=4.5).contains(&gs.slide_position_m()));
        assert!((0.0..=0.32).contains(&gs.spring_compression_m()));
        assert!((2.0..=150.0).contains(&gs.tether_out_m()));
        assert!(gs.winch_torque_n_m().abs() <= 26.0);
        assert!(gs.slide_torque_n_m().abs() <= 26.0);
        assert!(gs.winch_speed_rad_s().is_finite() && gs.free_length_rate_m_s().is_finite());
    }
}

#[test]
fn invalid_params_are_rejected_with_the_field_named() {
    fn field_of(p: &GroundStationParams) -> String {
        GroundStation::new(p, 0.5)
            .expect_err("must be rejected")
            .field
    }
    let d = GroundStationParams::default;
    let mut p = d();
    p.slide.mass_kg = -1.0;
    assert_eq!(field_of(&p), "slide.mass_kg");
    let mut p = d();
    p.slide.target_speed_m_s = 11.0; // beyond 0.05 m * 208 rad/s = 10.4 m/s
    assert_eq!(field_of(&p), "slide.target_speed_m_s");
    let mut p = d();
    p.slide.braking_decel_m_s2 = 10.0; // stop at 1.59 + 6.36 m
    let e = GroundStation::new(&p, 0.5).expect_err("rejected");
    assert_eq!(e.field, "slide.braking_decel_m_s2");
    assert!(e.to_string().contains("at least 21.86"), "{e}");
    let mut p = d();
    p.winch.motor.peak_torque_n_m = 10.0;
    assert_eq!(field_of(&p), "winch.motor.peak_torque_n_m");
    let mut p = d();
    p.slide.motor.rated_speed_rad_s = f64::NAN;
    assert_eq!(field_of(&p), "slide.motor.rated_speed_rad_s");
    let mut p = d();
    p.tensioner.stiffness_n_m = 0.0;
    assert_eq!(field_of(&p), "tensioner.stiffness_n_m");
    let mut p = d();
    p.control.x_s_ia_m = 0.06;
    assert_eq!(field_of(&p), "control.x_s_ia_m");
    let mut p = d();
    p.control.x_s_ii_m = 0.04;
    assert_eq!(field_of(&p), "control.x_s_ii_m");
    let mut p = d();
    p.control.zone_a_accel_m_s2 = 5.0;
    assert_eq!(field_of(&p), "control.zone_a_accel_m_s2");
    let mut p = d();
    p.control.min_speed_m_s = 0.0;
    assert_eq!(field_of(&p), "control.min_speed_m_s");
    let mut p = d();
    p.launch_time_s = -1.0;
    assert_eq!(field_of(&p), "launch_time_s");
    let e = GroundStation::new(&d(), -0.1).expect_err("negative length");
    assert_eq!(e.field, "initial_free_length_m");
    let e = GroundStation::new(&d(), 200.0).expect_err("beyond the tether");
    assert_eq!(e.field, "initial_free_length_m");
}

#[test]
fn params_round_trip_through_serde_and_reject_unknown_fields() {
    let p = GroundStationParams::default();
    let json = serde_json::to_string(&p).expect("serialize");
    let back: GroundStationParams = serde_json::from_str(&json).expect("deserialize");
    assert_eq!(p, back);
    // Missing fields take their defaults; a misspelt one is an error.
    let partial: GroundStationParams =
        serde_json::from_str(r#"{"slide": {"target_speed_m_s": 8.0}}"#).expect("partial");
    assert_eq!(partial.slide.target_speed_m_s, 8.0);
    assert_eq!(partial.slide.mass_kg, 9.0);
    assert!(serde_json::from_str::<GroundStationParams>(r#"{"slide": {"mass": 8.0}}"#).is_err());
}

#[test]
fn the_catch_follows_the_landing_link_under_slack_and_the_free_line_without_it() {
    // 40 m of free line, but the link reports the aircraft 3 m from the pulley, closing at
    // 10 m/s (the rest is slack): the catch engages on the link, not on the line.
    let run = |catch_on_link: bool, link: Option<(f64, f64)>| {
        let mut p = GroundStationParams::default();
        p.landing.catch_on_link = catch_on_link;
        let mut gs = GroundStation::new(&p, 40.0).unwrap();
        gs.begin_landing(0.0);
        for k in 0..50 {
            gs.set_landing_link(link);
            gs.step(f64::from(k) * DT, DT, 0.5, SlideLoad::default());
        }
        gs.catch_phase().unwrap()
    };
    let link = Some((3.0, -10.0));
    assert_eq!(run(true, link), CatchPhase::Following);
    assert_eq!(run(false, link), CatchPhase::Waiting);
    assert_eq!(run(true, None), CatchPhase::Waiting);
    // A non-finite report is no report.
    assert_eq!(run(true, Some((f64::NAN, -10.0))), CatchPhase::Waiting);
}

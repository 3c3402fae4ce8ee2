//! Unit tests of the flight metrics on hand-made flights whose figures are known.

use super::shape::{mean_of, percentile};
use super::*;
use crate::telemetry::Record;

#[test]
fn an_eight_crosses_itself_once_and_an_oval_never() {
    // One lap of a lemniscate, started away from its crossing point.
    let eight: Vec<[f64; 2]> = (0..=200)
        .map(|i| {
            let t = 0.3 + i as f64 / 200.0 * 2.0 * std::f64::consts::PI;
            [30.0 * t.sin(), 15.0 * (2.0 * t).sin()]
        })
        .collect();
    assert_eq!(self_crossings(&eight), 1);
    let oval: Vec<[f64; 2]> = (0..200)
        .map(|i| {
            let t = i as f64 / 200.0 * 2.0 * std::f64::consts::PI;
            [30.0 * t.cos(), 15.0 * t.sin()]
        })
        .collect();
    assert_eq!(self_crossings(&oval), 0);
}

/// 70 s of a hand-made pattern at 50 Hz: a lemniscate of period 10 s, the altitude swinging
/// 3 m around 50 m, a 5 N, 0.5 s tether pull every 10 s, the active target switching at each
/// end of the eight.
fn hand_made_log() -> MissionLog {
    use crate::mission::{MissionEvents, MissionParams};
    let dt = 0.02;
    let records = (0..3500)
        .map(|k| {
            let t = k as f64 * dt;
            let w = 2.0 * std::f64::consts::PI / 10.0;
            let phase_in_cycle = (t % 10.0) / 10.0;
            Record {
                t_s: t,
                position_xyz_m: [
                    30.0 * (w * t).sin(),
                    45.0 + 15.0 * (2.0 * w * t).sin(),
                    50.0 + 3.0 * (w * t).sin(),
                ],
                velocity_xyz_m_s: [13.0, 0.0, 0.0],
                altitude_ref_m: 50.0,
                tether_tension_n: if (2.0..2.5).contains(&(t % 10.0)) {
                    5.0
                } else {
                    0.0
                },
                // p^II after passing X = +30 (quarter cycle), p^I after X = -30.
                active_target: if (0.25..0.75).contains(&phase_in_cycle) {
                    1
                } else {
                    0
                },
                ..Default::default()
            }
        })
        .collect();
    let events = MissionEvents {
        figure_eight_s: Some(0.0),
        ..Default::default()
    };
    MissionLog {
        records,
        lines: Vec::new(),
        events,
        params: MissionParams::default(),
        seed: 0,
    }
}

#[test]
fn figures_of_a_hand_made_pattern_have_the_known_values() {
    let m = FlightMetrics::from_log(&hand_made_log());
    assert_eq!(m.window_start_s, Some(SETTLE_AFTER_FIRST_SWITCH_S));
    // 3 sin: RMS 3 / sqrt(2), mean 0, largest drop 3 m (over whole periods).
    assert!(
        (m.altitude_rms_error_m.unwrap() - 3.0 / 2f64.sqrt()).abs() < 1e-3,
        "{:?}",
        m.altitude_rms_error_m
    );
    assert!(m.altitude_mean_error_m.unwrap().abs() < 1e-3);
    assert!((m.altitude_max_drop_m.unwrap() - 3.0).abs() < 1e-3);
    // Six pulls in the 60 s window, 5 N, 0.5 s each.
    assert_eq!(m.impulse_count, 6);
    assert_eq!(m.impulse_peak_max_n, Some(5.0));
    assert!((m.impulse_duration_median_s.unwrap() - 0.5).abs() < 0.021);
    // One switch to p^II per 10 s: six in the window, five whole cycles, one crossing each.
    assert_eq!(m.cycles, 5);
    assert_eq!(m.crossings_per_cycle, Some(1.0));
    // The pattern repeats exactly: the turn points do not spread.
    assert!(m.turn_point_spread_m.unwrap() < 1e-6);
}

#[test]
fn percentile_and_mean() {
    assert_eq!(percentile(vec![3.0, 1.0, 2.0], 0.5), Some(2.0));
    assert_eq!(percentile(vec![], 0.5), None);
    assert_eq!(mean_of(4.0, 2), Some(2.0));
    assert_eq!(mean_of(0.0, 0), None);
}

#[test]
fn the_added_figures_of_the_hand_made_pattern_have_the_known_values() {
    let log = hand_made_log();
    let m = FlightMetrics::from_log(&log);
    // 70 s at 50 Hz, one 0.5 s pull of 5 N per 10 s.
    assert!((m.duration_s - 69.98).abs() < 1e-9);
    assert!((m.tension_mean_n.unwrap() - 0.25).abs() < 0.01);
    // The pulls are 175 of the 3500 samples, exactly 5 %: the nearest rank of the 95th
    // percentile, round(3499 x 0.95) = 3324, is the last sample without a pull.
    assert_eq!(m.tension_p95_n, Some(0.0));
    assert_eq!(m.slack_mean_m, Some(0.0));
    // One cycle per 10 s: five complete cycles from the first to the last switch to p^II.
    assert!(
        (m.cycles_per_min.unwrap() - 6.0).abs() < 1e-6,
        "{:?}",
        m.cycles_per_min
    );
    // No thrust in the hand-made log; no roll either.
    assert_eq!(m.thrust_energy_per_cycle_j, Some(0.0));
    assert_eq!((m.roll_rms_deg, m.roll_peak_deg), (Some(0.0), Some(0.0)));
    assert_eq!(m.aileron_rms_deg, Some(0.0));
}

#[test]
fn propulsive_work_per_cycle_is_thrust_times_airspeed_over_a_cycle() {
    let mut log = hand_made_log();
    for r in &mut log.records {
        r.thrust_n = 2.0;
        r.airspeed_m_s = 13.0;
    }
    let m = FlightMetrics::from_log(&log);
    // 26 W for the 10 s of a cycle.
    let e = m.thrust_energy_per_cycle_j.unwrap();
    assert!((e - 260.0).abs() < 1e-6, "{e}");
}

#[test]
fn a_short_or_unswitched_flight_has_only_the_episode_figures() {
    let mut log = hand_made_log();
    log.events.figure_eight_s = None;
    let m = FlightMetrics::from_log(&log);
    assert_eq!(m.window_start_s, None);
    assert_eq!((m.cycles, m.impulse_count), (0, 0));
    assert!(m.altitude_rms_error_m.is_none() && m.cycles_per_min.is_none());
    assert_eq!(m.tension_peak_n, 5.0);
    // A window shorter than MIN_PATTERN_SAMPLES counts as none.
    log.events.figure_eight_s = Some(69.98 - SETTLE_AFTER_FIRST_SWITCH_S - 0.5);
    assert_eq!(FlightMetrics::from_log(&log).window_start_s, None);
}

#[test]
fn a_cleared_recorder_gives_the_figures_of_the_next_flight_alone() {
    let log = hand_made_log();
    let mut rec = Recorder::new(&log.params);
    rec.note_first_switch(0.0);
    for r in log.records.iter().take(1000) {
        rec.push(&Record {
            tether_tension_n: 100.0,
            ..*r
        });
    }
    rec.clear();
    rec.note_first_switch(0.0);
    for r in &log.records {
        rec.push(r);
    }
    assert_eq!(rec.metrics(&log.events), FlightMetrics::from_log(&log));
}

/// 60 s of hand-made records with settled turns, straights, two pulls and winch swings: the
/// window runs from 10 s (the first switch at 0 s) to the end.
fn turns_and_pulls_log() -> MissionLog {
    let mut log = hand_made_log();
    let v_max = log.params.sim.ground_station.control.max_speed_m_s;
    let travel = log.params.sim.ground_station.tensioner.travel_m;
    // At 13 m/s and R_min = 20 m, eq. 25's bound is 49.4 deg: a reference of 0.9 rad is at it.
    let turns: [(f64, f64, f64); 4] = [
        (12.0, 16.0, 40.0),
        (20.0, 21.5, 70.0),
        (25.0, 29.0, 45.0),
        (30.0, 35.0, 50.0),
    ];
    log.records.truncate(3000);
    for r in &mut log.records {
        let t = r.t_s;
        r.velocity_xyz_m_s = [13.0, 0.0, 0.0];
        r.tether_tension_n = 0.0;
        r.airspeed_m_s = 13.0;
        r.pitch_rad = 8f64.to_radians();
        if let Some(&(start, end, plateau)) = turns.iter().find(|(a, b, _)| (*a..*b).contains(&t)) {
            // A 0.3 s flicker off the bound in the first turn is bridged.
            let flicker = (14.0..14.3).contains(&t);
            r.roll_ref_rad = if flicker { 0.0 } else { 0.9 };
            // The roll-in: 30 deg in the first second; then a ramp through the plateau, +-5 deg
            // (a median that included the roll-in would fall below the plateau).
            r.roll_rad = if t < start + 1.0 {
                30.0
            } else {
                plateau - 5.0 + 10.0 * (t - start - 1.0) / (end - start - 1.0)
            }
            .to_radians();
            r.pitch_rad = -5f64.to_radians();
        }
        // Pulls: 6 N for 0.4 s (line 10 N, 20 N and 1.5 m/s of dip just after it), then one
        // at the end stop (30 N, 3 m/s of dip).
        if (40.0..40.4).contains(&t) {
            r.spring_compression_m = 0.2;
            r.tether_tension_n = 10.0;
        }
        if (40.6..40.62).contains(&t) {
            r.tether_tension_n = 20.0;
        }
        if (40.7..40.72).contains(&t) {
            r.airspeed_m_s = 11.5;
        }
        if (41.0..41.02).contains(&t) {
            r.airspeed_m_s = 5.0; // past the pull's aftermath: not its dip
        }
        if (50.0..50.3).contains(&t) {
            r.spring_compression_m = travel;
            r.tether_tension_n = 30.0;
            r.airspeed_m_s = if t >= 50.1 { 10.0 } else { 13.0 };
        }
        r.winch_speed_ref_m_s = if (45.0..45.5).contains(&t) || (55.0..55.5).contains(&t) {
            v_max
        } else {
            0.0
        };
    }
    log
}

#[test]
fn settled_turns_have_their_plateau_after_the_roll_in_and_short_turns_do_not_count() {
    let m = FlightMetrics::from_log(&turns_and_pulls_log());
    // Plateaus 40, 45 and 50 deg (the 1.5 s turn at 70 deg is too short; the roll-in's 30 deg
    // and the bridged flicker do not split or lower the first).
    assert_eq!(m.turn_count, 3);
    assert!((m.turn_bank_plateau_deg.unwrap() - 45.0).abs() < 1e-6);
    assert!((m.turn_bank_plateau_max_deg.unwrap() - 50.0).abs() < 1e-6);
    assert!((m.pitch_error_turn_deg.unwrap() + 5.0).abs() < 1e-9);
    assert!((m.pitch_error_straight_deg.unwrap() - 8.0).abs() < 1e-9);
}

#[test]
fn pulls_report_the_end_stop_the_line_peak_and_the_airspeed_dip_of_their_aftermath() {
    let m = FlightMetrics::from_log(&turns_and_pulls_log());
    assert_eq!(m.spring_impulse_count, 2);
    assert_eq!(m.spring_end_stop_share, Some(0.5));
    // Peaks 20 N (0.2 s after the first pull) and 30 N; dips 1.5 and 3 m/s (the 5 m/s sample
    // 0.6 s after the first pull is outside its aftermath).
    assert_eq!(m.pull_tension_peak_p90_n, Some(30.0));
    assert_eq!(m.pull_airspeed_dip_p90_m_s, Some(3.0));
    assert_eq!(m.pull_airspeed_dip_max_m_s, Some(3.0));
    // 36 of the window's 2500 samples are loaded: the 99th percentile's rank falls on a 10 N one.
    assert_eq!(m.tension_settled_p99_n, Some(10.0));
    // Two swings from 0 to the reel-out limit in 50 s.
    assert!((m.winch_full_swings_per_min.unwrap() - 2.4).abs() < 1e-9);
    let mut first_only = turns_and_pulls_log();
    first_only.records.truncate(2021); // up to 40.4 s: the pull ended, its aftermath cut
    let m = FlightMetrics::from_log(&first_only);
    assert_eq!(m.pull_tension_peak_p90_n, Some(10.0));
    assert_eq!(m.spring_end_stop_share, Some(0.0));
}

#[test]
fn the_climb_is_taken_from_a_second_after_lift_off_to_the_safe_altitude() {
    use crate::controller::Phase;
    let mut log = hand_made_log();
    log.events.figure_eight_s = None;
    log.records.truncate(500);
    for r in &mut log.records {
        let t = r.t_s;
        r.on_slide = t < 1.0;
        r.phase = if t < 0.9 {
            Phase::WaitingOnSlide
        } else if t < 6.0 {
            Phase::Climb
        } else {
            Phase::Transition
        }
        .code();
        r.velocity_xyz_m_s = [12.0, 0.0, if t < 3.0 { 8.0 } else { 10.0 }];
        r.pitch_rad = if (4.0..4.02).contains(&t) { 0.7 } else { 0.6 };
    }
    let m = FlightMetrics::from_log(&log);
    // From 2 s to 6 s: 50 samples at 8 m/s and 150 at 10 m/s.
    assert!((m.climb_rate_mean_m_s.unwrap() - 9.5).abs() < 1e-9);
    assert!((m.climb_rate_cv.unwrap() - 0.75f64.sqrt() / 9.5).abs() < 1e-9);
    assert!((m.climb_pitch_max_deg.unwrap() - 0.7f64.to_degrees()).abs() < 1e-9);
    // A flight that starts after the climb has none.
    assert_eq!(
        FlightMetrics::from_log(&hand_made_log()).climb_rate_mean_m_s,
        None
    );
}

#[test]
fn undefined_references_give_no_turns_and_no_airspeed_error() {
    let mut log = hand_made_log();
    for r in &mut log.records {
        r.roll_ref_rad = f64::NAN;
        r.airspeed_ref_m_s = f64::NAN;
    }
    let m = FlightMetrics::from_log(&log);
    assert_eq!((m.turn_count, m.turn_bank_plateau_deg), (0, None));
    assert_eq!(m.airspeed_error_free_median_m_s, None);
    assert!(m.altitude_rms_error_m.is_some());
}

//! The whole cycle with a landing (issue 17) in calm air: the reference landing controller
//! flies from the settled figure-of-eight back onto the slide's cradle, the latch closes within
//! the touchdown box and the slide comes to rest.
#![allow(clippy::unwrap_used)]

use tetherfly_core::landing::{CycleParams, LandingOutcome, run_cycle};

#[test]
fn calm_cycle_lands_on_the_cradle_within_the_touchdown_box() {
    let p = CycleParams::preset("calm").unwrap();
    let c = run_cycle(&p, 1).unwrap();
    let r = &c.landing;
    assert_eq!(r.outcome, Some(LandingOutcome::Landed), "{r:?}");
    let td = r.events.touchdown.unwrap();
    let latch = r.events.latch.unwrap();
    let b = &p.touchdown_box;
    assert!(td.sink_speed_m_s < b.max_sink_m_s, "{td:?}");
    assert!(
        td.roll_rad.abs() < b.max_roll_rad && td.heading_error_rad.abs() < 0.1,
        "{td:?}"
    );
    assert!(td.across_m.abs() < 0.1, "lateral {}", td.across_m);
    assert!(latch.speed_relative_to_slide_m_s <= p.mission.sim.deck.latch_speed_m_s);
    assert!(latch.along_m.abs() <= p.mission.sim.deck.latch_half_length_m);
    // Ordered after the settled eight (60 s), landed within a minute of the order.
    let order = r.events.order_s.unwrap();
    assert!(order >= p.landing_order_after_s);
    assert!(r.time_to_land_s.unwrap() < 60.0, "{:?}", r.time_to_land_s);
    assert!(r.events.peak_normal_n < b.max_normal_force_n);
    // The slight tension: the approach's median 1.5 N, the bottom of the take-off law's zone b
    // (measured; 1.2 N before the outbound orbit, whose tangential flight keeps the line a
    // little tauter).
    assert!(r.approach_tension_p50_n.unwrap() < 2.0, "{r:?}");
    // The aircraft ends held on the cradle, at rest.
    let last = c.log.records.last().unwrap();
    assert!(last.on_slide);
    assert!(last.slide_speed_m_s.abs() < 0.05);
}

#[test]
fn a_latch_slower_than_the_catch_does_not_close_fast_and_the_landing_is_not_a_success() {
    let mut p = CycleParams::preset("calm").unwrap();
    // The catch brings the aircraft onto the cradle 1.6-1.7 m/s faster than the slide
    // (measured): a 0.3 m/s latch cannot close on the first pass. (A 0.5 m/s latch could not
    // with the link on the true state; with the aircraft's report 0.1 s late the slide's speed
    // comes to within 0.498 m/s of the aircraft's 0.09 s after the touchdown, and it closes.)
    let latch_speed_m_s = 0.3;
    p.mission.sim.deck.latch_speed_m_s = latch_speed_m_s;
    let c = run_cycle(&p, 1).unwrap();
    let r = &c.landing;
    assert!(r.outcome.is_some(), "{r:?}");
    assert_ne!(r.outcome, Some(LandingOutcome::Landed), "{r:?}");
    assert!(r.events.touchdown.unwrap().speed_relative_to_slide_m_s > latch_speed_m_s);
    if let Some(latch) = r.events.latch {
        assert!(
            latch.speed_relative_to_slide_m_s <= latch_speed_m_s,
            "{latch:?}"
        );
    }
}

/// Lateral offset from the rails' axis (m) where the aircraft passes the cradle's waiting
/// point after the order, if it does.
fn offset_at_the_cradle(p: &CycleParams, seed: u64) -> Option<f64> {
    let c = run_cycle(p, seed).unwrap();
    let order = c.landing.events.order_s?;
    let lp = p.landing_params();
    // Along the landing axis from the touchdown point (positive on the approach side), and
    // across it.
    let (sn, cs) = lp.rails_course_rad.sin_cos();
    let [tx, ty, _] = lp.touchdown_xyz_m;
    let axis = |q: &[f64; 3]| {
        let (dx, dy) = (q[0] - tx, q[1] - ty);
        (dx * cs + dy * sn, -dx * sn + dy * cs)
    };
    c.log
        .records
        .windows(2)
        .find(|w| {
            w[0].t_s > order
                && w[0].phase >= 5
                && axis(&w[0].position_xyz_m).0 > 0.0
                && axis(&w[1].position_xyz_m).0 <= 0.0
                && axis(&w[1].position_xyz_m).1.abs() < 5.0
        })
        .map(|w| axis(&w[1].position_xyz_m).1)
}

#[test]
fn front_wind_approaches_reach_the_cradle_on_the_rails_axis() {
    // The course law's capture left an undamped lateral weave whose second lobe put the
    // aircraft 0.4-1.2 m beside the cradle in every one of these seeds (docs/controller.md,
    // "Lateral loop"); the lateral state feedback brings most within the deck's half width.
    let p = CycleParams::preset("front").unwrap();
    let half_width = p.mission.sim.deck.half_width_m;
    let offsets: Vec<f64> = (1..=6)
        .filter_map(|s| offset_at_the_cradle(&p, s))
        .collect();
    assert!(offsets.len() >= 5, "{offsets:?}");
    let on_deck = offsets.iter().filter(|y| y.abs() < half_width).count();
    assert!(on_deck >= 4, "{offsets:?}");
    let mut abs: Vec<f64> = offsets.iter().map(|y| y.abs()).collect();
    abs.sort_by(f64::total_cmp);
    assert!(abs[abs.len() / 2] < 0.1, "{offsets:?}");
}

/// The cycle with the final on the take-off course (over the winch, the slide catching
/// forward), in calm air.
fn takeoff_course_cycle(winch_on_link: bool) -> tetherfly_core::landing::CycleLog {
    use tetherfly_core::ground_station::RailsApproach;
    let mut p = CycleParams::preset("calm").unwrap();
    let station = &mut p.mission.sim.ground_station.landing;
    station.approach = RailsApproach::TakeoffCourse;
    station.winch_on_link = winch_on_link;
    run_cycle(&p, 1).unwrap()
}

#[test]
fn the_final_comes_over_the_winch_on_the_takeoff_course_and_the_slide_catches_forward() {
    let c = takeoff_course_cycle(true);
    let r = &c.landing;
    assert_eq!(r.outcome, Some(LandingOutcome::Landed), "{r:?}");
    // The legs fly behind the station and the final comes over the winch onto the deck,
    // heading along the take-off course (the deck judges the heading against it).
    let td = r.events.touchdown.expect("no touchdown");
    assert!(td.heading_error_rad.abs() < 0.1, "{td:?}");
    // The aircraft's own velocity: the last record before the touchdown (from it on, on the
    // cradle, it is the slide's).
    let v = c.log.records.iter().rev().find(|x| x.t_s < td.t_s).unwrap();
    assert!(!v.on_slide && v.velocity_xyz_m_s[0] > 8.0, "{v:?}");
    // The slide caught it running forward from its waiting travel near the rails' start, and
    // holds it at rest short of the rails' end.
    let latch = r.events.latch.unwrap();
    let at_latch = c.log.records.iter().find(|x| x.t_s >= latch.t_s).unwrap();
    assert!(at_latch.slide_speed_m_s > 5.0, "{at_latch:?}");
    let last = c.log.records.last().unwrap();
    assert!(last.on_slide && last.slide_position_m < 4.5 && last.slide_position_m > 1.0);
    // The feed-forward keeps the line slight all the way (no snap when the legs turn away:
    // 275 N without it; 31 N on the outbound orbit's outward half, 5 N before the orbit).
    assert!(r.approach_tension_max_n.unwrap() < 40.0, "{r:?}");
}

#[test]
fn takeoff_course_legs_without_the_link_feed_forward_snap_the_line_and_never_reach_the_deck() {
    let r = takeoff_course_cycle(false).landing;
    // The snap stalls the glider on the legs; without the brake it never reached the deck
    // (a ground contact), with it the dive ends on the deck far too fast (2.1 m/s of sink).
    assert!(r.approach_tension_max_n.unwrap() > 100.0, "{r:?}");
    assert_ne!(r.outcome, Some(LandingOutcome::Landed), "{r:?}");
    assert!(
        r.cause.as_deref() == Some("ground_contact") || r.cause.as_deref() == Some("sink_speed"),
        "{r:?}"
    );
}

/// Landed cycles in seeds 1-10 of the front and gusty winds.
fn landed_in_front_and_gusty(patch: impl Fn(&mut CycleParams)) -> usize {
    ["front", "gusty"]
        .iter()
        .flat_map(|w| (1..=10).map(move |s| (*w, s)))
        .filter(|(w, s)| {
            let mut p = CycleParams::preset(w).unwrap();
            patch(&mut p);
            run_cycle(&p, *s).unwrap().landing.outcome == Some(LandingOutcome::Landed)
        })
        .count()
}

#[test]
fn landing_into_the_wind_lands_more_of_the_front_and_gusty_cycles_than_over_the_rails_end() {
    use tetherfly_core::controller::LandingParams;
    use tetherfly_core::ground_station::RailsApproach;
    // The default: on the take-off course, a head wind on the final (measured 14 of 20 with
    // the speed brake).
    let into_wind = landed_in_front_and_gusty(|_| {});
    // The earlier design: over the rails' end, a tail wind on the final, the catch on the
    // link's distance, no feed-forward, no thrust on the height error (measured 2 of 20).
    let over_end = landed_in_front_and_gusty(|p| {
        let s = &mut p.mission.sim.ground_station.landing;
        s.approach = RailsApproach::RailsEnd;
        s.winch_on_link = false;
        s.catch_along_rails = false;
        p.landing = Some(LandingParams {
            glide_slope_rad: 0.07,
            final_thrust_gain_n_m: 0.0,
            brake_band_m_s: 0.0,
            ..LandingParams::for_station(&p.mission.sim)
        });
    });
    assert!(into_wind >= 6, "{into_wind} of 20");
    assert!(over_end <= 3, "{over_end} of 20");
}

/// The calm cycle of seed 1 with or without the speed brake: the mean airspeed in the final
/// (m/s) and the largest spoiler deflection there.
fn calm_final_airspeed_and_spoiler(brake: bool) -> (f64, f64) {
    use tetherfly_core::controller::LandingParams;
    let mut p = CycleParams::preset("calm").unwrap();
    p.landing = Some(LandingParams {
        brake_band_m_s: if brake { 0.5 } else { 0.0 },
        ..LandingParams::for_station(&p.mission.sim)
    });
    let c = run_cycle(&p, 1).unwrap();
    if brake {
        assert_eq!(c.landing.outcome, Some(LandingOutcome::Landed));
    }
    let fin: Vec<_> = c.log.records.iter().filter(|x| x.phase == 6).collect();
    let airspeed = fin.iter().map(|x| x.airspeed_m_s).sum::<f64>() / fin.len() as f64;
    let spoiler = fin.iter().map(|x| x.spoiler_fraction).fold(0.0, f64::max);
    (airspeed, spoiler)
}

#[test]
fn the_speed_brake_flies_the_final_at_its_reference_and_lands_more_wind_cycles() {
    use tetherfly_core::controller::LandingParams;
    // Calm air: without the brake the glider holds the path at 11-12 m/s with no thrust (the
    // line's pull and the path's slope against its drag); with it, within the brake's band of
    // the final's 9.5 m/s, which the slide's 10.4 m/s can match, in the final's mean
    // (measured 9.8 and 11.3 m/s).
    let (braked, spoiler) = calm_final_airspeed_and_spoiler(true);
    let (unbraked, none) = calm_final_airspeed_and_spoiler(false);
    assert!(braked < 9.5 + 0.5 && unbraked > 10.8, "{braked} {unbraked}");
    assert!(spoiler > 0.3 && none == 0.0, "{spoiler} {none}");
    // Front and gusty winds, seeds 1-10 (measured 14 of 20 with the brake, 8 without).
    let with = landed_in_front_and_gusty(|_| {});
    let without = landed_in_front_and_gusty(|p| {
        p.landing = Some(LandingParams {
            brake_band_m_s: 0.0,
            ..LandingParams::for_station(&p.mission.sim)
        });
    });
    assert!(with >= 11 && with >= without + 4, "{with} {without} of 20");
}

#[test]
fn the_outbound_orbit_keeps_the_line_within_the_drum() {
    // Before the orbit the outbound leg's eq. 28 toward the turn-in point overshot it pass
    // after pass and paid out the drum's 150 m in calm air (the task's `tether_limit`); with
    // it, 136.0 m at most (measured), the aircraft circling within rho of the point.
    let p = CycleParams::preset("calm").unwrap();
    let c = run_cycle(&p, 1).unwrap();
    let order = c.landing.events.order_s.unwrap();
    let paid_out = c
        .log
        .records
        .iter()
        .filter(|x| x.t_s >= order)
        .map(|x| x.tether_out_m)
        .fold(0.0, f64::max);
    assert!(paid_out < 142.0, "{paid_out} m");
    let lp = p.landing_params();
    let (sn, cs) = lp.rails_course_rad.sin_cos();
    let farthest_out = c
        .log
        .records
        .iter()
        .filter(|x| x.t_s >= order)
        .map(|x| (x.position_xyz_m[0] - lp.touchdown_xyz_m[0]) * cs + x.position_xyz_m[1] * sn)
        .fold(f64::MIN, f64::max);
    assert!(
        farthest_out < lp.outbound_distance_m + 1.5 * lp.loiter_radius_m,
        "{farthest_out} m out"
    );
}

#[test]
fn the_flare_continues_the_finals_pitch_reference_in_the_side_wind() {
    // The final's vertical feedback left the flight-path integral at the approach's value, and
    // the flare added it: its first pitch reference jumped by -10..+9 degrees in the paper's
    // winds (side seeds 4, 5, 7: -4.6 -> -9.1,
    // +1.1 -> -8.2, +1.2 -> -8.8 deg), -2.6 in calm air (measured).
    for (preset, seed) in [("calm", 1), ("side", 4), ("side", 5), ("side", 7)] {
        let c = run_cycle(&CycleParams::preset(preset).unwrap(), seed).unwrap();
        let entry = c
            .log
            .records
            .windows(2)
            .find(|w| w[0].phase == 6 && w[1].phase == 7)
            .unwrap_or_else(|| panic!("{preset} {seed}: no flare"));
        let jump = (entry[1].pitch_ref_rad - entry[0].pitch_ref_rad).to_degrees();
        assert!(jump.abs() < 0.5, "{preset} {seed}: {jump} deg");
    }
}

/// Landed of calm cycles 1..=10 on the prototype's own sensors (0.5 m single-point GNSS),
/// the guidance reading the altitude through its vertical navigation filter or raw.
fn prototype_calm_landed(filter: bool) -> usize {
    let mut p = CycleParams::preset("calm").unwrap();
    p.mission.sim.sensors = tetherfly_core::sensors::SensorParams::prototype();
    let mut lp = p.landing_params();
    assert!(lp.vertical_filter.is_some(), "designed for the sensors");
    if !filter {
        lp.vertical_filter = None;
    }
    p.landing = Some(lp);
    (1..=10)
        .filter(|&seed| {
            run_cycle(&p, seed).unwrap().landing.outcome == Some(LandingOutcome::Landed)
        })
        .count()
}

#[test]
fn the_prototypes_own_sensors_land_through_the_vertical_navigation_filter() {
    // Raw, the GNSS's 0.5 m scatter trips the flare about 1.2 m above the deck and the
    // rollout up to 0.9 m above it (measured, examples/landing_sensing.rs): none of 10 lands;
    // filtered, the flare starts about 0.3 m up, as with the RTK fix, and 4 of 10 land.
    let (filtered, raw) = (prototype_calm_landed(true), prototype_calm_landed(false));
    assert!(filtered >= 3, "filtered {filtered} of 10");
    assert!(raw <= 1, "raw {raw} of 10");
}

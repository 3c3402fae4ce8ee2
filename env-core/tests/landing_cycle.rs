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
    // The slight tension: the approach's median below the take-off law's zone b.
    assert!(r.approach_tension_p50_n.unwrap() < 1.5, "{r:?}");
    // The aircraft ends held on the cradle, at rest.
    let last = c.log.records.last().unwrap();
    assert!(last.on_slide);
    assert!(last.slide_speed_m_s.abs() < 0.05);
}

#[test]
fn a_slower_latch_closes_only_after_the_cradle_s_friction_has_matched_the_speeds() {
    let p = CycleParams::preset("calm").unwrap();
    let quick = run_cycle(&p, 1).unwrap().landing.events.latch.unwrap();
    let mut slow_latch = p.clone();
    // The catch brings the aircraft to the cradle about 2.5 m/s faster than the slide: a
    // 0.5 m/s latch must wait until the skid's friction on the cradle has rubbed that off.
    slow_latch.mission.sim.deck.latch_speed_m_s = 0.5;
    let c = run_cycle(&slow_latch, 1).unwrap();
    let latch = c
        .landing
        .events
        .latch
        .expect("the friction matches the speeds");
    assert!(quick.speed_relative_to_slide_m_s > 1.0, "{quick:?}");
    assert!(latch.speed_relative_to_slide_m_s <= 0.5, "{latch:?}");
    assert!(latch.t_s > quick.t_s, "{} vs {}", latch.t_s, quick.t_s);
    assert!(latch.on_cradle);
}

use super::*;
use crate::sensors::SensorParams;

#[test]
fn the_landing_link_reports_the_guidances_own_vertical_estimate() {
    // The aircraft's navigation filter that the link carries and the guidance's are one
    // design on the same samples from the order on: they agree sample for sample.
    let mut p = CycleParams::preset("calm").unwrap();
    p.mission.sim.sensors = SensorParams::prototype();
    assert!(p.landing_params().vertical_filter.is_some());
    let mut c = Cycle::new(&p, 2).unwrap();
    let mut compared = 0;
    for _ in 0..(p.mission.duration_s / CONTROL_PERIOD_S) as usize {
        c.sample().unwrap();
        let seen = (
            c.guidance.vertical_estimate(),
            c.sim().landing_link_estimate(),
        );
        match seen {
            (Some(g), Some(l)) => {
                assert_eq!(g, l, "at {} s", c.sim().time_s());
                compared += 1;
            }
            // Before the order neither runs; from it on both do.
            (g, l) => assert!(!c.landing() && g.is_none() && l.is_none(), "{g:?} {l:?}"),
        }
        if c.outcome().is_some() {
            break;
        }
    }
    assert!(compared > 1000, "{compared} samples");
}

#[test]
fn ideal_sensors_have_no_filter_and_report_the_truth() {
    let p = CycleParams::preset("calm").unwrap();
    assert_eq!(p.landing_params().vertical_filter, None);
    let mut c = Cycle::new(&p, 2).unwrap();
    for _ in 0..(80.0 / CONTROL_PERIOD_S) as usize {
        c.sample().unwrap();
    }
    assert!(c.landing());
    assert_eq!(c.sim().landing_link_estimate(), None);
}

//! The paper's flights (Sec. IV-B, Figs. 10-16) on the default 6-DOF plant: 14 seeded missions of
//! 120 s in each of the presets `calm`, `front`, `side` and `gusty`, flown by the paper's
//! controller with Table II's gains, with the prototype's sensor noise (so the 14 flights differ
//! as the paper's did). Every flight is checked against the figures the paper reports; where the
//! simulation does not match them the test says which, by how much and why, and checks the
//! simulated value instead of widening the paper's bound (docs/model.md "Reproduction").
#![allow(clippy::unwrap_used)]

use rayon::prelude::*;
use tetherfly_core::metrics::FlightMetrics;
use tetherfly_core::mission::{MissionParams, run_mission};
use tetherfly_core::sensors::SensorParams;

const FLIGHTS: u64 = 14;

fn fly(preset: &str) -> Vec<FlightMetrics> {
    let mut params = MissionParams::preset(preset).unwrap();
    params.sim.sensors = SensorParams::prototype();
    let flights: Vec<FlightMetrics> = (0..FLIGHTS)
        .into_par_iter()
        .map(|seed| FlightMetrics::from_log(&run_mission(&params, seed).unwrap()))
        .collect();
    eprintln!(
        "{preset}: seed lift-off_m alt_rms_m alt_drop_m turn_bank_deg ail<=10 ail_p99_deg va_err_m_s spring_imp_N spring_imp_s tension_peak_N cycles crossings spread_m stall_s"
    );
    for (seed, m) in flights.iter().enumerate() {
        let f = |v: Option<f64>| v.map_or(f64::NAN, |x| x);
        eprintln!(
            "{preset}: {seed:2} {:5.2} {:5.2} {:5.1} {:5.1} {:5.2} {:5.1} {:5.2} {:5.2} {:5.2} {:6.1} {:2} {:4.2} {:5.2} {:4.2}",
            f(m.liftoff_slide_travel_m),
            f(m.altitude_rms_error_m),
            f(m.altitude_max_drop_m),
            f(m.turn_bank_plateau_deg),
            f(m.aileron_within_10deg_share),
            f(m.aileron_p99_deg),
            f(m.airspeed_error_free_median_m_s),
            f(m.spring_impulse_peak_median_n),
            f(m.spring_impulse_duration_median_s),
            m.tension_peak_n,
            m.cycles,
            f(m.crossings_per_cycle),
            f(m.turn_point_spread_m),
            m.stall_duration_s
        );
    }
    flights
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// What every flight must show in every preset: the take-off and the pattern.
fn check_common(
    preset: &str,
    flights: &[FlightMetrics],
    impulse_duration_s: std::ops::RangeInclusive<f64>,
    crossings_per_cycle: std::ops::RangeInclusive<f64>,
) {
    for (seed, m) in flights.iter().enumerate() {
        let id = format!("{preset} seed {seed}");
        // Lift-off within 2 m of slide travel (Sec. V: "less than 2 m of rails").
        assert!(
            m.liftoff_slide_travel_m.unwrap() < 2.0,
            "{id}: lift-off after {:?} m",
            m.liftoff_slide_travel_m
        );
        // Safe altitude reached, the transition made, the figure-of-eight engaged.
        assert!(
            m.safe_altitude_s.is_some() && m.figure_eight_s.is_some(),
            "{id}: no transition"
        );
        assert!(!m.crashed, "{id}: crashed");
        assert!(
            !m.tether_limit_reached,
            "{id}: tether limit (longest {} m)",
            m.tether_out_max_m
        );
        // Aileron mostly within 10 deg, peaks near 15 deg, rarely at the 0.34 rad saturation.
        assert!(
            m.aileron_within_10deg_share.unwrap() >= 0.9,
            "{id}: aileron within 10 deg {:?}",
            m.aileron_within_10deg_share
        );
        assert!(
            m.aileron_p99_deg.unwrap() <= 20.0,
            "{id}: aileron p99 {:?} deg",
            m.aileron_p99_deg
        );
        assert!(
            m.aileron_saturated_share.unwrap() < 0.02,
            "{id}: aileron saturated {:?}",
            m.aileron_saturated_share
        );
        // A figure-of-eight (one self-crossing per cycle) that settles into a periodic motion.
        assert!(m.cycles >= 2, "{id}: {} cycles", m.cycles);
        assert!(
            m.turn_point_spread_m.unwrap() < 5.0,
            "{id}: turn points spread {:?} m",
            m.turn_point_spread_m
        );
    }
    let crossings = median(
        flights
            .iter()
            .map(|m| m.crossings_per_cycle.unwrap())
            .collect(),
    );
    assert!(
        crossings_per_cycle.contains(&crossings),
        "{preset}: median self-crossings per cycle {crossings}"
    );
    // Airspeed error about 0.5 m/s away from tether pulls (Fig. 13).
    let va = median(
        flights
            .iter()
            .map(|m| m.airspeed_error_free_median_m_s.unwrap())
            .collect(),
    );
    assert!(
        va <= 0.8,
        "{preset}: airspeed error {va} m/s away from pulls"
    );
    // Tether force impulses as the paper measures them (spring compression x k / 2, Sec. II-C):
    // "about 3-8 N peak and 0.3-0.7 s of duration".
    let peak = median(
        flights
            .iter()
            .map(|m| m.spring_impulse_peak_median_n.unwrap())
            .collect(),
    );
    let duration = median(
        flights
            .iter()
            .map(|m| m.spring_impulse_duration_median_s.unwrap())
            .collect(),
    );
    assert!(
        (3.0..=9.6).contains(&peak),
        "{preset}: spring-measured impulse peak {peak} N"
    );
    assert!(
        impulse_duration_s.contains(&duration),
        "{preset}: impulse duration {duration} s"
    );
}

/// A figure-of-eight crosses itself once per cycle (an oval never).
const EIGHT: std::ops::RangeInclusive<f64> = 1.0..=1.0;

/// The paper's "0.3-0.7 s", read as the median over the flights of each flight's median.
const PAPER_IMPULSE_S: std::ops::RangeInclusive<f64> = 0.3..=0.7;

/// No stall at any instant, and the settled turns' bank plateau (Fig. 11b: about 35 deg).
/// DEVIATION: the plateau is 41-46 deg in calm air (eq. 25's bound is 49 deg at 13 m/s) and
/// 26-58 deg in wind, where the median over the turns mixes the upwind and the downwind ones.
fn check_no_stall_and_turn_roll(preset: &str, flights: &[FlightMetrics]) {
    for (seed, m) in flights.iter().enumerate() {
        assert!(
            !m.stalled,
            "{preset} seed {seed}: stalled for {} s",
            m.stall_duration_s
        );
        let roll = m.turn_bank_plateau_deg.unwrap();
        assert!(
            (25.0..=60.0).contains(&roll),
            "{preset} seed {seed}: bank plateau {roll} deg"
        );
    }
}

#[test]
fn calm_flights_match_the_paper() {
    let flights = fly("calm");
    check_common("calm", &flights, PAPER_IMPULSE_S, EIGHT);
    check_no_stall_and_turn_roll("calm", &flights);
    for (seed, m) in flights.iter().enumerate() {
        // Altitude at 50 m with a typical error of about 3-4 m RMS and drops under 10 m.
        let rms = m.altitude_rms_error_m.unwrap();
        assert!(rms <= 5.0, "calm seed {seed}: altitude RMS {rms} m");
        assert!(
            m.altitude_max_drop_m.unwrap() < 10.0,
            "calm seed {seed}: drop {:?} m",
            m.altitude_max_drop_m
        );
    }
}

/// Side wind and moderate gusts: the take-off, the pattern, the roll, the aileron, the airspeed
/// and the impulses match; the altitude does not quite. DEVIATION: RMS errors of 5.4-7.6 m
/// (paper: about 3-4 m) and drops of 13-20 m below the target (paper: under 10 m). Why: in wind
/// the downwind side of each turn needs a steeper bank (eq. 25's bound grows with the ground
/// speed squared), and the glider, whose cascade has no integrator, sinks in every turn by more
/// than in calm air. The checks below hold the simulated values.
fn check_windy_altitude(preset: &str, flights: &[FlightMetrics]) {
    for (seed, m) in flights.iter().enumerate() {
        let rms = m.altitude_rms_error_m.unwrap();
        assert!(
            rms <= 8.0,
            "{preset} seed {seed}: altitude RMS {rms} m (paper 3-4 m)"
        );
        let drop = m.altitude_max_drop_m.unwrap();
        assert!(
            drop < 22.0,
            "{preset} seed {seed}: drop {drop} m (paper < 10 m)"
        );
    }
}

#[test]
fn side_wind_flights_match_the_paper_except_the_altitude_drops() {
    let flights = fly("side");
    check_common("side", &flights, PAPER_IMPULSE_S, EIGHT);
    check_no_stall_and_turn_roll("side", &flights);
    check_windy_altitude("side", &flights);
}

#[test]
fn gusty_flights_match_the_paper_except_the_altitude_drops() {
    let flights = fly("gusty");
    check_common("gusty", &flights, PAPER_IMPULSE_S, EIGHT);
    check_no_stall_and_turn_roll("gusty", &flights);
    check_windy_altitude("gusty", &flights);
}

/// Front wind, 4.5 m/s at 6 m, 6.3 m/s at the 50 m of the pattern (log law). DEVIATIONS:
/// (1) a momentary stall in 13 of 14 flights (0.26-0.75 s past the stall angle), in the first
/// turn from downwind to upwind: with the tail wind the ground speed reaches 19 m/s and eq. 25
/// allows a 100 deg bank; the glider rolls to 70 deg and sinks, and when the line comes taut in
/// the turn it snaps at the tensioner's end stop (line peaks of 100-180 N, where the paper's
/// spring shows 3-8 N) and pitches the wing past the stall; it recovers and flies the pattern to
/// the end. With a ten times softer line the same flights do not stall, so the snap is the
/// trigger; the winch law's thresholds and gains are reconstructions (docs/model.md, "Sources of the parameters")
/// and the real line's compliance is not known.
/// (2) bank plateau 11-18 deg over the turns (median), not about 35: upwind the bound of eq. 25
/// falls to 15 deg.
/// (3) altitude RMS 6-11 m and drops of 16-45 m (paper: 3-4 m and under 10 m), for the reasons of
/// the side-wind case, stronger.
/// (4) spring-measured impulses of 0.6-1.4 s (paper 0.3-0.7 s): the line stays loaded longer
/// on the upwind legs.
/// (5) the pattern is an eight with, in about half the cycles, a second self-crossing: the
/// steep downwind turn at p^II overshoots and closes a small loop (median 1-2 crossings per
/// cycle instead of 1).
/// The paper's own flights met "3-4 m/s" of wind at 50 m (Sec. IV-B), weaker than this preset's.
#[test]
fn front_wind_flights_match_the_paper_except_a_momentary_stall_the_turn_roll_and_the_drops() {
    let flights = fly("front");
    check_common("front", &flights, 0.3..=1.4, 1.0..=2.0);
    for (seed, m) in flights.iter().enumerate() {
        assert!(
            m.stall_duration_s <= 1.0,
            "front seed {seed}: past the stall for {} s",
            m.stall_duration_s
        );
        let roll = m.turn_bank_plateau_deg.unwrap();
        assert!(
            (10.0..=20.0).contains(&roll),
            "front seed {seed}: bank plateau {roll} deg"
        );
        let rms = m.altitude_rms_error_m.unwrap();
        assert!(
            rms <= 12.0,
            "front seed {seed}: altitude RMS {rms} m (paper 3-4 m)"
        );
        let drop = m.altitude_max_drop_m.unwrap();
        assert!(
            drop < 50.0,
            "front seed {seed}: drop {drop} m (paper < 10 m)"
        );
    }
}

//! The issue-13 acceptance figures of the paper's flights, for any parameter patch: 14 seeds x
//! the four presets x ideal and prototype sensors, each flight's [`FlightMetrics`] (the one
//! definition of every figure) scored against the targets (docs/model.md
//! "Reproduction"), with the pass counts per preset and over all flights.
//!
//! `cargo run --release -p tetherfly-core --example fidelity -- ['<json patch>'] [seeds]
//! [sensors] [presets] [seconds] [rows]`
//!
//! - the patch is merged into each preset's `MissionParams` (`common/patch.rs`), e.g.
//!   `'{"sim": {"ground_station": {"tensioner": {"carriage_mass_kg": 0.05}}}}'`, with
//!   `"wind_at_50m_m_s"` to set the presets' mean wind at 50 m;
//! - sensors: `ideal`, `prototype` or `both` (default);
//! - presets: comma-separated (default `calm,front,side,gusty`);
//! - rows: `rows` prints one line per flight as well.
//!
//! One flight's records: `examples/trace.rs` with the same patch.

#[path = "common/patch.rs"]
mod patch;

use rayon::prelude::*;
use serde_json::Value;
use tetherfly_core::metrics::FlightMetrics;
use tetherfly_core::mission::{MissionParams, run_mission};
use tetherfly_core::sensors::SensorParams;

/// The figures of one flight (NaN where the flight has none).
fn nan(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

/// A printed column: its name and how to read it from a flight's metrics.
type Column = (&'static str, fn(&FlightMetrics) -> f64);

const COLUMNS: [Column; 26] = [
    ("end_s", |m| m.duration_s),
    ("stall_s", |m| m.stall_longest_s),
    ("alt_rms", |m| nan(m.altitude_rms_error_m)),
    ("drop", |m| nan(m.altitude_max_drop_m)),
    ("bank", |m| nan(m.turn_bank_plateau_deg)),
    ("bankmx", |m| nan(m.turn_bank_plateau_max_deg)),
    ("impN", |m| nan(m.spring_impulse_peak_median_n)),
    ("imp_s", |m| nan(m.spring_impulse_duration_median_s)),
    ("stop%", |m| 100.0 * nan(m.spring_end_stop_share)),
    ("swg/mn", |m| nan(m.winch_full_swings_per_min)),
    ("Tp99", |m| nan(m.tension_settled_p99_n)),
    ("Tpk90", |m| nan(m.pull_tension_peak_p90_n)),
    ("Tpeak", |m| m.tension_peak_n),
    ("va_e", |m| nan(m.airspeed_error_free_median_m_s)),
    ("dip90", |m| nan(m.pull_airspeed_dip_p90_m_s)),
    ("dipmx", |m| nan(m.pull_airspeed_dip_max_m_s)),
    ("x/cyc", |m| nan(m.crossings_per_cycle)),
    ("th_str", |m| nan(m.pitch_error_straight_deg)),
    ("th_trn", |m| nan(m.pitch_error_turn_deg)),
    ("climbθ", |m| nan(m.climb_pitch_max_deg)),
    ("vz_clb", |m| nan(m.climb_rate_mean_m_s)),
    ("vz_cv", |m| nan(m.climb_rate_cv)),
    ("liftm", |m| nan(m.liftoff_slide_travel_m)),
    ("ail10", |m| nan(m.aileron_within_10deg_share)),
    ("slack", |m| m.slack_max_m),
    ("Lmax", |m| m.tether_out_max_m),
];

fn pct(mut v: Vec<f64>, q: f64) -> f64 {
    v.retain(|x| !x.is_nan());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn patched(
    preset: &str,
    patch: &Value,
    sensors: &str,
    seconds: f64,
) -> Result<MissionParams, patch::BoxError> {
    let mut params = patch::preset_with_patch(preset, patch)?;
    params.duration_s = seconds;
    if sensors == "prototype" {
        params.sim.sensors = SensorParams::prototype();
    }
    Ok(params)
}

fn header(tag: &str, first: &str) {
    print!("{tag:>16} {first:>4}");
    for c in &COLUMNS {
        print!(" {:>6}", c.0);
    }
    println!();
}

fn main() -> Result<(), patch::BoxError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let patch: Value = serde_json::from_str(args.first().map_or("{}", String::as_str))?;
    let seeds: u64 = args.get(1).map_or(Ok(14), |s| s.parse())?;
    let sensors = args.get(2).map_or("both", String::as_str);
    let presets: Vec<&str> = args
        .get(3)
        .map_or("calm,front,side,gusty", String::as_str)
        .split(',')
        .collect();
    let seconds: f64 = args.get(4).map_or(Ok(120.0), |s| s.parse())?;
    let rows = args.get(5).is_some_and(|s| s == "rows");
    let sensor_sets: Vec<&str> = match sensors {
        "both" => vec!["ideal", "prototype"],
        s => vec![s],
    };
    println!("patch: {patch}");
    let mut all: Vec<FlightMetrics> = Vec::new();
    for preset in &presets {
        for s in &sensor_sets {
            let params = patched(preset, &patch, s, seconds)?;
            let flights: Vec<FlightMetrics> = (0..seeds)
                .into_par_iter()
                .map(|seed| run_mission(&params, seed).map(|log| FlightMetrics::from_log(&log)))
                .collect::<Result<_, _>>()?;
            let tag = format!("{preset}/{s}");
            if rows {
                header("", "seed");
                for (seed, m) in flights.iter().enumerate() {
                    print!("{tag:>16} {seed:>4}");
                    for c in &COLUMNS {
                        print!(" {:6.2}", (c.1)(m));
                    }
                    println!();
                }
            }
            header(&tag, "");
            for (q, label) in [(0.0, "min"), (0.5, "med"), (1.0, "max")] {
                print!("{tag:>16} {label:>4}");
                for c in &COLUMNS {
                    print!(" {:6.2}", pct(flights.iter().map(c.1).collect(), q));
                }
                println!();
            }
            summary(&tag, &flights, seconds);
            all.extend(flights);
        }
    }
    summary("ALL", &all, seconds);
    Ok(())
}

/// The pass counts for a set of flights.
fn summary(tag: &str, fl: &[FlightMetrics], seconds: f64) {
    let n = fl.len();
    let count = |p: &dyn Fn(&FlightMetrics) -> bool| fl.iter().filter(|m| p(m)).count();
    let full = count(&|m| !m.crashed && m.duration_s >= seconds - 0.03);
    let ok = count(&|m| !m.crashed && m.stall_longest_s <= 0.2);
    let rms = count(&|m| m.altitude_rms_error_m.is_some_and(|v| v <= 5.0));
    let d10 = count(&|m| m.altitude_max_drop_m.is_some_and(|v| v <= 10.0));
    let d13 = count(&|m| m.altitude_max_drop_m.is_some_and(|v| v <= 13.0));
    let bank = count(&|m| {
        m.turn_bank_plateau_deg
            .is_some_and(|v| (30.0..=50.0).contains(&v))
    });
    let bankmx = count(&|m| m.turn_bank_plateau_max_deg.is_some_and(|v| v <= 50.0));
    let p99 = count(&|m| m.tension_settled_p99_n.is_some_and(|v| v < 30.0));
    let swing = count(&|m| m.winch_full_swings_per_min == Some(0.0));
    let x1 = count(&|m| m.crossings_per_cycle == Some(1.0));
    let dips = count(&|m| m.pull_airspeed_dip_p90_m_s.is_some_and(|v| v < 2.0));
    let pulls: usize = fl.iter().map(|m| m.spring_impulse_count).sum();
    let stops: f64 = fl
        .iter()
        .map(|m| m.spring_end_stop_share.unwrap_or(0.0) * m.spring_impulse_count as f64)
        .sum();
    let med =
        |f: &dyn Fn(&FlightMetrics) -> Option<f64>| pct(fl.iter().filter_map(f).collect(), 0.5);
    let imp_n = med(&|m| m.spring_impulse_peak_median_n);
    let imp_s = med(&|m| m.spring_impulse_duration_median_s);
    let va = med(&|m| m.airspeed_error_free_median_m_s);
    println!(
        "{tag:>16} PASS 120s {full}/{n} ok {ok}/{n} rms<=5 {rms}/{n} drop<=10 {d10}/{n} drop<=13 {d13}/{n} bank30-50 {bank}/{n} bankmax<=50 {bankmx}/{n} Tp99<30 {p99}/{n} noswing {swing}/{n} eight {x1}/{n} dip90<2 {dips}/{n} | imp {imp_n:.2} N {imp_s:.2} s | endstop {stops:.0}/{pulls} = {:.1}% | va_err {va:.2}",
        100.0 * stops / pulls.max(1) as f64,
    );
}

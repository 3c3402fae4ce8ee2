//! Flies a set of missions with parameter overrides and prints the flight figures per preset:
//! the calibration tool of docs/model.md "Calibration".
//!
//! `cargo run --release -p tetherfly-core --example sweep -- '<json patch of MissionParams>' [seconds] [seeds]`
//!
//! The patch is merged into the defaults, e.g.
//! `'{"sim": {"aircraft": {"aero": {"cm0": 0.06}}}}'`.

use serde_json::Value;
use tetherfly_core::metrics::FlightMetrics;
use tetherfly_core::mission::{MissionParams, run_mission};
use tetherfly_core::wind::PRESET_NAMES;

fn merge(base: &mut Value, patch: &Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                merge(b.entry(k.clone()).or_insert(Value::Null), v);
            }
        }
        (b, p) => *b = p.clone(),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let patch: Value = serde_json::from_str(args.first().map_or("{}", String::as_str))?;
    let seconds: f64 = args.get(1).map_or(Ok(90.0), |s| s.parse())?;
    let seeds: u64 = args.get(2).map_or(Ok(3), |s| s.parse())?;
    println!(
        "{:>6} {:>4} | {:>5} {:>5} {:>5} | {:>5} {:>5} {:>5} | {:>5} {:>5} {:>5} | {:>4} {:>5} {:>5} {:>5} | {:>5} {:>5}",
        "wind",
        "seed",
        "liftm",
        "alt_e",
        "alt_r",
        "drop",
        "roll",
        "ail10",
        "va_e",
        "impN",
        "imp_s",
        "cyc",
        "x/cyc",
        "Tpeak",
        "spred",
        "Lmax",
        "fail"
    );
    for wind in PRESET_NAMES {
        let mut base = serde_json::to_value(MissionParams::preset(wind)?)?;
        merge(&mut base, &patch);
        let mut params: MissionParams = serde_json::from_value(base)?;
        params.duration_s = seconds;
        for seed in 0..seeds {
            let log = run_mission(&params, seed)?;
            let m = FlightMetrics::from_log(&log);
            let f = |v: Option<f64>| v.map_or("  -  ".to_string(), |x| format!("{x:5.2}"));
            let fail = if m.crashed {
                "CRASH"
            } else if m.stalled {
                "stall"
            } else if m.tether_limit_reached {
                "limit"
            } else {
                ""
            };
            println!(
                "{:>6} {:>4} | {} {} {} | {} {} {} | {} {} {} | {:>4} {} {:5.1} {} | {:5.1} {}",
                wind,
                seed,
                f(m.liftoff_slide_travel_m),
                f(m.altitude_mean_error_m),
                f(m.altitude_rms_error_m),
                f(m.altitude_max_drop_m),
                f(m.turn_roll_mean_deg),
                f(m.aileron_within_10deg_share),
                f(m.airspeed_error_free_median_m_s),
                f(m.spring_impulse_peak_median_n),
                f(m.spring_impulse_duration_median_s),
                m.cycles,
                f(m.crossings_per_cycle),
                m.tension_peak_n,
                f(m.turn_point_spread_m),
                m.tether_out_max_m,
                fail
            );
        }
    }
    Ok(())
}

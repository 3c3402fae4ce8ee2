//! The whole cycle with a landing in a wind preset: the landing report, and a trace of the
//! landing (every 0.5 s, every sample in the last 2 s before the outcome).
//!
//! cargo run --release -p tetherfly-core --example landing -- [preset] [seed] [trace]
//! cargo run --release -p tetherfly-core --example landing -- summary [seeds] [preset...]
//!
//! `summary` counts the outcomes over seeds 1..=seeds per preset (from
//! `TETHERFLY_CYCLE_FIRST_SEED` on, if set), with the aircraft's lateral offset and height
//! above the deck where it passes the cradle's waiting point, and the line paid out.

use tetherfly_core::landing::{CycleParams, run_cycle};

/// The preset's cycle with `TETHERFLY_CYCLE_PATCH` (a JSON object merged into the
/// CycleParams, e.g. `{"landing": {"glide_slope_rad": 0.06}}`) applied, for sweeps.
fn cycle(preset: &str) -> Result<CycleParams, Box<dyn std::error::Error>> {
    fn merge(a: &mut serde_json::Value, b: &serde_json::Value) {
        match (a, b) {
            (serde_json::Value::Object(a), serde_json::Value::Object(b)) => {
                for (k, v) in b {
                    merge(a.entry(k.clone()).or_insert(serde_json::Value::Null), v);
                }
            }
            (a, b) => *a = b.clone(),
        }
    }
    let mut p = CycleParams::preset(preset)?;
    if let Ok(patch) = std::env::var("TETHERFLY_CYCLE_PATCH") {
        let mut patch: serde_json::Value = serde_json::from_str(&patch)?;
        // The landing's fields last, over `LandingParams::for_station` of the patched system
        // (its geometry, and its navigation filter for the patched sensors).
        let landing = patch.as_object_mut().and_then(|o| o.remove("landing"));
        let mut v = serde_json::to_value(&p)?;
        merge(&mut v, &patch);
        p = serde_json::from_value(v)?;
        if let Some(landing) = landing {
            let mut v = serde_json::to_value(&p)?;
            if v["landing"].is_null() {
                v["landing"] = serde_json::to_value(p.landing_params())?;
            }
            merge(&mut v["landing"], &landing);
            p = serde_json::from_value(v)?;
        }
    }
    Ok(p)
}

fn summary(seeds: u64, presets: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    for preset in presets {
        let p = cycle(preset)?;
        let lp = p.landing_params();
        let z_td = lp.touchdown_xyz_m[2];
        // Along the landing axis from the touchdown point (positive on the approach side) and
        // across it.
        let (sn, cs) = lp.rails_course_rad.sin_cos();
        let [tx, ty, _] = lp.touchdown_xyz_m;
        let axis = |q: &[f64; 3]| {
            let (dx, dy) = (q[0] - tx, q[1] - ty);
            (dx * cs + dy * sn, -dx * sn + dy * cs)
        };
        let mut outcomes = std::collections::BTreeMap::<String, u32>::new();
        let mut passes = Vec::new();
        // The line paid out from the drum after the order: its largest per cycle (m).
        let mut paid_out = Vec::new();
        // `TETHERFLY_CYCLE_FIRST_SEED` shifts the seeds (a hold-out of the tuned 1..=N).
        let first: u64 =
            std::env::var("TETHERFLY_CYCLE_FIRST_SEED").map_or(Ok(1), |s| s.parse())?;
        for seed in first..first + seeds {
            let c = run_cycle(&p, seed)?;
            let r = &c.landing;
            let order_s = r.events.order_s.unwrap_or(f64::INFINITY);
            paid_out.push(
                c.log
                    .records
                    .iter()
                    .filter(|x| x.t_s >= order_s)
                    .map(|x| x.tether_out_m)
                    .fold(0.0, f64::max),
            );
            // Where a strike hit: past the deck's end (low on arrival) or its side.
            let strike = r.events.side_strike_s.and_then(|t| {
                let at = c.log.records.iter().find(|x| x.t_s >= t)?;
                let half_width = p.mission.sim.deck.half_width_m;
                Some(if axis(&at.position_xyz_m).1.abs() >= half_width - 0.02 {
                    "side"
                } else {
                    "end"
                })
            });
            let key = match (&r.outcome, &r.cause) {
                (Some(o), Some(cause)) if cause == "side_strike" => {
                    format!("{}:{cause}({})", o.name(), strike.unwrap_or("?"))
                }
                (Some(o), Some(cause)) => format!("{}:{cause}", o.name()),
                (Some(o), None) => o.name().to_string(),
                (None, _) => "undecided".to_string(),
            };
            *outcomes.entry(key.clone()).or_default() += 1;
            let order = r.events.order_s.unwrap_or(f64::INFINITY);
            let crossing = |x: f64| {
                c.log.records.windows(2).find(|w| {
                    w[0].t_s > order
                        && w[0].phase >= 5
                        && axis(&w[0].position_xyz_m).0 > x
                        && axis(&w[1].position_xyz_m).0 <= x
                        && axis(&w[1].position_xyz_m).1.abs() < 5.0
                })
            };
            if let Some(w) = crossing(0.0) {
                let y = axis(&w[1].position_xyz_m).1;
                passes.push((y, w[1].position_xyz_m[2] - z_td));
            }
            if std::env::var("TETHERFLY_CYCLE_TOUCHDOWN").is_ok() {
                // The crab where the aircraft passes the cradle's waiting point: the heading
                // less the approach course, the wind across the axis (its right) and the
                // airspeed, ground speed and sideslip there.
                let approach = lp.rails_course_rad + std::f64::consts::PI;
                let pass = crossing(0.0).map_or(String::new(), |w| {
                    let x = &w[1];
                    let [wx, wy, _] = x.wind_xyz_m_s;
                    let [vx, vy, _] = x.velocity_xyz_m_s;
                    format!(
                        " | at the cradle: crab {:+.1} deg, crosswind {:+.2} m/s, va {:.2} vg {:.2} beta {:+.1}",
                        tetherfly_core::frames::wrap_pi(x.yaw_rad - approach).to_degrees(),
                        -wx * sn + wy * cs,
                        x.airspeed_m_s,
                        (-vx * cs - vy * sn),
                        x.beta_rad.to_degrees()
                    )
                });
                let td = r.events.touchdown.map_or(String::from(" no touchdown"), |td| {
                    format!(
                        " td along {:+.2} h/sink {:.2} rel {:.2} pitch {:+.1} roll {:+.1} heading {:+.1} peakN {:.0}",
                        td.along_m,
                        td.sink_speed_m_s,
                        td.speed_relative_to_slide_m_s,
                        td.pitch_rad.to_degrees(),
                        td.roll_rad.to_degrees(),
                        td.heading_error_rad.to_degrees(),
                        r.events.peak_normal_n
                    )
                });
                println!("  seed {seed}: {key}{td}{pass}");
            }
            if std::env::var("TETHERFLY_CYCLE_STATIONS").is_ok() {
                // Lateral offset and rate at stations along the final, and the roll tracking.
                let mut line = format!("  seed {seed}:");
                for station in [60.0, 40.0, 20.0, 10.0, 5.0] {
                    if let Some(w) = crossing(station) {
                        let r = &w[1];
                        let v = &r.velocity_xyz_m_s;
                        line += &format!(
                            " x{station}: y {:+.2} vy {:+.2} dz {:+.2} vz {:+.2} va {:.1}",
                            axis(&r.position_xyz_m).1,
                            -v[0] * sn + v[1] * cs,
                            r.position_xyz_m[2] - r.altitude_ref_m,
                            r.velocity_xyz_m_s[2],
                            r.airspeed_m_s
                        );
                    }
                }
                let fin: Vec<_> = c
                    .log
                    .records
                    .iter()
                    .filter(|x| x.t_s > order && x.phase == 6)
                    .collect();
                if !fin.is_empty() {
                    let n = fin.len() as f64;
                    let e = fin.iter().map(|x| x.roll_ref_rad - x.roll_rad).sum::<f64>() / n;
                    let a = fin.iter().map(|x| x.aileron_rad).sum::<f64>() / n;
                    let b = fin.iter().map(|x| x.beta_rad).sum::<f64>() / n;
                    line += &format!(
                        " | final roll err {:+.2} deg aileron {:+.2} deg beta {:+.2} deg",
                        e.to_degrees(),
                        a.to_degrees(),
                        b.to_degrees()
                    );
                }
                println!("{line}");
            }
        }
        let fmt: Vec<String> = passes
            .iter()
            .map(|(y, h)| format!("({y:+.2}, {h:+.2})"))
            .collect();
        println!("{preset}: {outcomes:?}");
        paid_out.sort_by(f64::total_cmp);
        let drum_m = p.mission.sim.tether.max_length_m;
        println!(
            "  line paid out after the order (m): median {:.1}, max {:.1}; at the drum's end ({drum_m} m): {}",
            paid_out[paid_out.len() / 2],
            paid_out.last().copied().unwrap_or(0.0),
            paid_out.iter().filter(|&&m| m >= drum_m - 0.05).count()
        );
        println!(
            "  (lateral m, height above deck m) passing the cradle: {}",
            fmt.join(" ")
        );
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("summary") {
        let seeds: u64 = args.get(2).map_or(Ok(10), |s| s.parse())?;
        return summary(seeds, &args[3.min(args.len())..]);
    }
    let preset = args.get(1).map_or("calm", String::as_str);
    let seed: u64 = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let trace = args.get(3).is_some();
    let p = cycle(preset)?;
    let c = run_cycle(&p, seed)?;
    let r = &c.landing;
    println!("{preset} seed {seed}: {:?} cause {:?}", r.outcome, r.cause);
    println!("  touchdown {:?}", r.events.touchdown);
    println!("  latch     {:?}", r.events.latch);
    println!(
        "  order {:?} time_to_land {:?} peak N {:.1} tension p50/p95/max {:?}/{:?}/{:?} slack max {:?} final {:?}",
        r.events.order_s,
        r.time_to_land_s,
        r.events.peak_normal_n,
        r.approach_tension_p50_n,
        r.approach_tension_p95_n,
        r.approach_tension_max_n,
        r.approach_slack_max_m,
        r.final_slack_max_m
    );
    if trace {
        let order = r.events.order_s.unwrap_or(f64::INFINITY);
        let end = c.log.records.last().map_or(0.0, |x| x.t_s);
        // Every `TETHERFLY_CYCLE_EVERY`-th sample (default 25: 0.5 s).
        let every: usize = std::env::var("TETHERFLY_CYCLE_EVERY").map_or(Ok(25), |s| s.parse())?;
        for (i, x) in c.log.records.iter().enumerate() {
            let late = x.t_s > end - 3.0;
            if x.t_s >= order && (late || i % every == 0) {
                println!(
                    "t {:6.2} ph {} p ({:7.2} {:6.2} {:6.2}) v ({:6.2} {:5.2} {:5.2}) va {:5.2} ref {:5.2} roll {:5.1} pitch {:5.1}/{:5.1} T {:5.2} slack {:5.2} L {:6.2} xs {:.3} wr {:6.2} s {:5.2} sv {:6.2} slide {} thr {:4.2} el {:5.1} a {:4.1} sp {:.2}",
                    x.t_s,
                    x.phase,
                    x.position_xyz_m[0],
                    x.position_xyz_m[1],
                    x.position_xyz_m[2],
                    x.velocity_xyz_m_s[0],
                    x.velocity_xyz_m_s[1],
                    x.velocity_xyz_m_s[2],
                    x.airspeed_m_s,
                    x.altitude_ref_m,
                    x.roll_rad.to_degrees(),
                    x.pitch_rad.to_degrees(),
                    x.pitch_ref_rad.to_degrees(),
                    x.tether_tension_n,
                    x.slack_length_m,
                    x.tether_length_m,
                    x.spring_compression_m,
                    x.winch_speed_m_s,
                    x.slide_position_m,
                    x.slide_speed_m_s,
                    x.on_slide,
                    x.thrust_n,
                    x.elevator_rad.to_degrees(),
                    x.alpha_rad.to_degrees(),
                    x.spoiler_fraction
                );
            }
        }
    }
    Ok(())
}

//! The whole cycle with a landing in a wind preset: the landing report, and a trace of the
//! landing (every 0.5 s, every sample in the last 2 s before the outcome).
//!
//! cargo run --release -p tetherfly-core --example landing -- [preset] [seed] [trace]

use tetherfly_core::landing::{CycleParams, run_cycle};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let preset = args.get(1).map_or("calm", String::as_str);
    let seed: u64 = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let trace = args.get(3).is_some();
    let p = CycleParams::preset(preset)?;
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
        for (i, x) in c.log.records.iter().enumerate() {
            let late = x.t_s > end - 3.0;
            if x.t_s >= order && (late || i % 25 == 0) {
                println!(
                    "t {:6.2} ph {} p ({:7.2} {:6.2} {:6.2}) v ({:6.2} {:5.2} {:5.2}) va {:5.2} ref {:5.2} roll {:5.1} pitch {:5.1}/{:5.1} T {:5.2} slack {:5.2} L {:6.2} xs {:.3} wr {:6.2} s {:5.2} sv {:6.2} slide {}",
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
                    x.on_slide
                );
            }
        }
    }
    Ok(())
}

//! Flies the paper's mission and prints its events and flight figures.
//!
//! `cargo run --release -p tetherfly-core --example mission -- [wind] [seconds] [seed] [plant]`

use tetherfly_core::metrics::FlightMetrics;
use tetherfly_core::mission::{MissionParams, run_mission};
use tetherfly_core::sim::PlantKind;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let wind = args.first().map_or("calm", String::as_str);
    let mut params = MissionParams::preset(wind)?;
    if let Some(s) = args.get(1) {
        params.duration_s = s.parse()?;
    }
    let seed: u64 = args.get(2).map_or(Ok(0), |s| s.parse())?;
    if let Some(p) = args.get(3) {
        params.sim.plant = PlantKind::from_name(p)?;
    }
    let start = std::time::Instant::now();
    let log = run_mission(&params, seed)?;
    let wall = start.elapsed().as_secs_f64();
    println!(
        "wind {wind}, seed {seed}, {} s simulated in {:.3} s wall",
        params.duration_s, wall
    );
    println!("{:#?}", log.events);
    println!("{:#?}", FlightMetrics::from_log(&log));
    Ok(())
}

//! Single-thread real-time factor (simulated seconds per wall second) of the plant in a real
//! flight: the paper's controller flies the mission in the front preset (Dryden turbulence and
//! gusts) through the launch, the climb and the transition (untimed), then 60 s of the
//! figure-of-eight are recorded and the plant alone replays their inputs, timed
//! (`tetherfly_core::bench::plant_cost`): the default model (`rtf_6dof`), the simplified plant,
//! and the 6-DOF plant with each rung of the tether's fidelity ladder (`rtf_elastic`,
//! `rtf_catenary`, `rtf_lumped<N>` for N segments over the full line). Each figure is followed by a `#` line
//! with the flights' altitude range, so that a figure of a wreck cannot pass for flight.
//!
//! On a shared machine the wall time includes the time the thread waited for a core; a `#`
//! line gives the real-time factor per second on the CPU as well (Linux).
//!
//! `cargo run --release -p tetherfly-core --example throughput [rung ...]` (no rung: all of
//! them; `throughput 6dof` times the default model alone, for a profiler).

use tetherfly_core::bench::plant_cost;
use tetherfly_core::mission::MissionParams;
use tetherfly_core::sim::{PlantKind, SimParams};
use tetherfly_core::tether::TetherModel;

/// Untimed: the launch, the climb, the transition and the first turns.
const SKIP_S: f64 = 30.0;
/// Timed simulated seconds per repetition.
const SIM_SECONDS: f64 = 60.0;
const REPETITIONS: usize = 7;
/// Lumped-line resolutions timed besides the default.
const LUMPED_SEGMENTS: [u32; 3] = [8, 16, 32];

/// Prints `rtf_<name>: <median>` over the repetitions (seed = repetition) and the flights.
fn report(name: &str, sim: SimParams) -> Result<(), Box<dyn std::error::Error>> {
    let mut params = MissionParams::preset("front")?;
    params.sim = SimParams {
        wind: params.sim.wind,
        ..sim
    };
    let mut rates = Vec::with_capacity(REPETITIONS);
    let mut cpu_rates = Vec::with_capacity(REPETITIONS);
    let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut airborne, mut exact) = (0, 0);
    for rep in 0..REPETITIONS {
        let flight = plant_cost::record_flight(&params, rep as u64, SKIP_S, SIM_SECONDS)?;
        let run = plant_cost::time_plant(&flight)?;
        rates.push(run.real_time_factor);
        cpu_rates.extend(run.cpu_real_time_factor);
        lowest = lowest.min(flight.altitude_range_m[0]);
        highest = highest.max(flight.altitude_range_m[1]);
        airborne += usize::from(flight.airborne());
        exact += usize::from(run.replayed_exactly);
    }
    rates.sort_by(f64::total_cmp);
    cpu_rates.sort_by(f64::total_cmp);
    println!("rtf_{name}: {:.0}", rates[REPETITIONS / 2]);
    if let Some(cpu) = cpu_rates.get(cpu_rates.len() / 2) {
        println!(
            "# {name}: {cpu:.0} per second on the CPU (median; the wall figure counts waits for a core)"
        );
    }
    println!(
        "# {name}: runs {:.0}-{:.0}; airborne in {airborne} of {REPETITIONS} flights, altitude \
         {lowest:.1}-{highest:.1} m; replay bitwise the flight in {exact} of {REPETITIONS}",
        rates[0],
        rates[REPETITIONS - 1]
    );
    Ok(())
}

fn with_plant(plant: PlantKind) -> SimParams {
    SimParams {
        plant,
        ..SimParams::default()
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let only: Vec<String> = std::env::args().skip(1).collect();
    let wanted = |name: &str| only.is_empty() || only.iter().any(|o| o == name);
    println!(
        "# median of {REPETITIONS} flights of {SIM_SECONDS} s in the figure-of-eight (after \
         {SKIP_S} s of mission), front wind, dt = 1 ms, one thread, plant only"
    );
    let mut rungs = vec![
        ("6dof".to_owned(), with_plant(PlantKind::SixDof)),
        ("simplified".to_owned(), with_plant(PlantKind::Simplified)),
    ];
    for model in [TetherModel::Elastic, TetherModel::Catenary] {
        let mut params = with_plant(PlantKind::SixDof);
        params.tether.model = model;
        rungs.push((model.name().to_owned(), params));
    }
    for segments in LUMPED_SEGMENTS {
        let mut params = with_plant(PlantKind::SixDof);
        params.tether.model = TetherModel::Lumped;
        params.tether.lumped_segments = segments;
        rungs.push((format!("lumped{segments}"), params));
    }
    for (name, params) in rungs.into_iter().filter(|(name, _)| wanted(name)) {
        report(&name, params)?;
    }
    Ok(())
}

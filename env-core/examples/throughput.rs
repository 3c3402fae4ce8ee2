//! Single-thread real-time factor (simulated seconds per wall second) of the default plant
//! (6-DOF, tether, ground station, Dryden turbulence) in powered flight with fixed trim inputs,
//! of the simplified plant, and of the 6-DOF plant with each rung of the tether's fidelity
//! ladder (`rtf_elastic`, `rtf_catenary`, `rtf_lumped<N>` for N segments over the full line).
//!
//! The fixed trim does not hold the glider up against the line: it descends and touches the
//! ground after about 15 s, and the wreck's steps cost almost nothing, so each figure is
//! followed by a `#` line with the ground-contact times: the figures are comparable with each
//! other, not with the cost of a flight (docs/performance.md).
//!
//! `cargo run --release -p tetherfly-core --example throughput`

use std::time::Instant;
use tetherfly_core::measurements::ControlInputs;
use tetherfly_core::sim::{PlantKind, SimParams, Simulation};
use tetherfly_core::tether::TetherModel;
use tetherfly_core::trim::trim_straight_flight;
use tetherfly_core::wind::WindParams;

/// Simulated seconds per repetition.
const SIM_SECONDS: f64 = 60.0;
const REPETITIONS: usize = 7;
/// Lumped-line resolutions timed besides the default.
const LUMPED_SEGMENTS: [u32; 3] = [8, 16, 32];

/// The median real-time factor and the ground-contact times of the runs (s).
fn rtf(mut params: SimParams) -> Result<(f64, Vec<f64>), Box<dyn std::error::Error>> {
    // Front wind with its Dryden turbulence, so the turbulence filters run.
    params.wind = WindParams::front(params.takeoff_course_rad);
    let trim = trim_straight_flight(&params.aircraft, 13.0, 0.0).ok_or("no trim at 13 m/s")?;
    let inputs = ControlInputs {
        aileron_rad: 0.0,
        elevator_rad: trim.elevator_rad,
        thrust_n: trim.thrust_command_n.ok_or("no powered trim at 13 m/s")?,
    };
    let steps = (SIM_SECONDS / params.dt_s).round() as usize;
    let mut rates = Vec::with_capacity(REPETITIONS);
    let mut crashes = Vec::new();
    for rep in 0..REPETITIONS {
        let mut sim = Simulation::new(&params, rep as u64)?;
        sim.start_in_flight(&trim)?;
        sim.set_inputs(inputs);
        let start = Instant::now();
        for _ in 0..steps {
            sim.step()?;
        }
        let wall = start.elapsed().as_secs_f64();
        std::hint::black_box(sim.true_measurements());
        rates.push(SIM_SECONDS / wall);
        crashes.extend(sim.events().crash_s);
    }
    rates.sort_by(f64::total_cmp);
    crashes.sort_by(f64::total_cmp);
    Ok((rates[REPETITIONS / 2], crashes))
}

/// Prints `rtf_<name>: <median>` and the ground contacts as a comment.
fn report(name: &str, params: SimParams) -> Result<(), Box<dyn std::error::Error>> {
    let (rate, crashes) = rtf(params)?;
    println!("rtf_{name}: {rate:.0}");
    match (crashes.first(), crashes.last()) {
        (Some(first), Some(last)) => println!(
            "# {name}: ground contact at {first:.1}-{last:.1} s in {} of {REPETITIONS} runs",
            crashes.len()
        ),
        _ => println!("# {name}: airborne for the {SIM_SECONDS} s"),
    }
    Ok(())
}

fn with_plant(plant: PlantKind) -> SimParams {
    SimParams {
        plant,
        ..SimParams::default()
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("# median of {REPETITIONS} runs of {SIM_SECONDS} s simulated, dt = 1 ms, one thread");
    report("6dof", with_plant(PlantKind::SixDof))?;
    report("simplified", with_plant(PlantKind::Simplified))?;
    for model in [TetherModel::Elastic, TetherModel::Catenary] {
        let mut params = with_plant(PlantKind::SixDof);
        params.tether.model = model;
        report(model.name(), params)?;
    }
    for segments in LUMPED_SEGMENTS {
        let mut params = with_plant(PlantKind::SixDof);
        params.tether.model = TetherModel::Lumped;
        params.tether.lumped_segments = segments;
        report(&format!("lumped{segments}"), params)?;
    }
    Ok(())
}

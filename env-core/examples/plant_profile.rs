//! The plant's cost in the `throughput` example's flights, for a profiler and for A/B timing of
//! two builds: the seven flights of `rtf_6dof` (front wind, 60 s of the figure-of-eight after
//! 30 s of mission) are recorded once, then their replays are timed `rounds` times; prints the
//! median and the fastest round's CPU time per physics step and real-time factor. A JSON patch
//! of the mission's parameters (as `fidelity` takes, `common/patch.rs`) times a variant, e.g.
//! `'{"sim": {"dt_s": 0.002}}'` for a 2 ms step.
//!
//! `cargo run --release -p tetherfly-core --example plant_profile -- ['<json patch>'] [rounds]`
//! (defaults `{}` and 5). Under `valgrind --tool=callgrind --toggle-collect='*time_plant*'`
//! with one round, the instruction count divided by the printed steps is the instructions per
//! physics step.

#[path = "common/patch.rs"]
mod patch;

use serde_json::Value;
use tetherfly_core::bench::plant_cost;

const FLIGHTS: u64 = 7;
const SKIP_S: f64 = 30.0;
const SIM_SECONDS: f64 = 60.0;

fn main() -> Result<(), patch::BoxError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let patch: Value = serde_json::from_str(args.first().map_or("{}", String::as_str))?;
    let rounds: usize = args.get(1).map_or(Ok(5), |s| s.parse())?;
    let params = patch::preset_with_patch("front", &patch)?;
    let flights: Vec<_> = (0..FLIGHTS)
        .map(|seed| plant_cost::record_flight(&params, seed, SKIP_S, SIM_SECONDS))
        .collect::<Result<_, _>>()?;
    let steps: u64 = flights
        .iter()
        .map(|f| f.inputs.len() as u64 * f.steps_per_sample)
        .sum();
    let seconds: f64 = flights.iter().map(plant_cost::Flight::seconds).sum();
    let mut round_s = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let mut sum_s = 0.0;
        for flight in &flights {
            let run = plant_cost::time_plant(flight)?;
            if !run.replayed_exactly {
                return Err("a replay left its flight".into());
            }
            sum_s += run.cpu_s.unwrap_or(run.wall_s);
        }
        round_s.push(sum_s);
    }
    round_s.sort_by(f64::total_cmp);
    let median_s = round_s[rounds / 2];
    println!("patch: {patch}; {steps} physics steps, {seconds:.0} simulated s per round");
    println!(
        "ns per step: median {:.1}, fastest {:.1} of {rounds} rounds (CPU time where Linux says)",
        median_s / steps as f64 * 1e9,
        round_s[0] / steps as f64 * 1e9
    );
    println!(
        "real-time factor: median {:.0}, fastest {:.0}",
        seconds / median_s,
        seconds / round_s[0]
    );
    Ok(())
}

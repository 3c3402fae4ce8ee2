//! The task layer's and the batch's cost against the plant alone, in one run
//! ([`tetherfly_core::bench`]), for the default model (catenary tether) and the lumped line:
//! `task_over_plant` (time in `TaskEnv::step` over the plant's for the same simulated seconds
//! of the same episode), `reset_over_plant` (a FigureEight reset over the plant's cost of the
//! take-off it flies), `batch_over_plant_2t` (the batch's steps/s at 256 sub-envs on 2 threads
//! over twice the plant's single-thread rate), the batch's 1 -> 2 thread scaling and the rates.
//! The lumped line's figures carry the suffix `_lumped` (`batch_scaling_2t_64_lumped`).
//!
//! `cargo run --release -p tetherfly-core --example overhead -- [episodes]`

use tetherfly_core::bench::{OverheadOptions, measure_overhead};
use tetherfly_core::task::{FIGURE_EIGHT_ID, task_config};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let episodes: usize = std::env::args().nth(1).map_or(Ok(7), |s| s.parse())?;
    let opts = OverheadOptions {
        episodes,
        ..OverheadOptions::default()
    };
    for (suffix, options) in [
        ("", "{}"),
        (
            "_lumped",
            r#"{"params": {"sim": {"tether": {"model": "lumped"}}}}"#,
        ),
    ] {
        let params = task_config(FIGURE_EIGHT_ID, options)?;
        println!(
            "# {FIGURE_EIGHT_ID}, tether {}: {episodes} episodes of the reference policy, each \
             against the plant alone on the same flight (median of per-episode ratios); \
             batches of {:?} sub-envs, {} rounds of 1 and 2 threads in turn (median)",
            params.mission.sim.tether.model.name(),
            opts.batch_envs,
            opts.rounds
        );
        let run = measure_overhead(&params, &opts)?;
        for (name, value) in run.figures() {
            println!("{name}{suffix}: {value:.3}");
        }
    }
    Ok(())
}

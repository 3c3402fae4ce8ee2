//! What a FigureEight reset spends besides its flight (issue 14, item 2): building the episode's
//! simulation and controller from the parameters (`ClosedLoop::new`: validation, then
//! construction) against copying them from the task's episode start (`SimTemplate::instantiate`
//! and a controller clone), and the whole reset (which flies the take-off) for scale. Medians of
//! `rounds` rounds, in one run.
//!
//! `cargo run --release -p tetherfly-core --example reset_cost [rounds]`

use std::hint::black_box;
use std::time::Instant;

use tetherfly_core::bench::median;
use tetherfly_core::controller::ReferenceController;
use tetherfly_core::mission::{ClosedLoop, MissionParams};
use tetherfly_core::sim::SimTemplate;
use tetherfly_core::task::{FIGURE_EIGHT_ID, TaskEnv, task_config};

/// Microseconds per call of `f`, over `n` calls.
fn us_per_call(n: usize, mut f: impl FnMut()) -> f64 {
    let started = Instant::now();
    for _ in 0..n {
        f();
    }
    started.elapsed().as_secs_f64() / n as f64 * 1e6
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rounds: usize = std::env::args().nth(1).map_or(Ok(5), |a| a.parse())?;
    let mission = MissionParams::default();
    let template = SimTemplate::new(&mission.sim)?;
    let controller = ReferenceController::new(&mission.controller)?;
    let mut env = TaskEnv::new(&task_config(FIGURE_EIGHT_ID, "{}")?, 0)?;
    let mut rows: [Vec<f64>; 3] = Default::default();
    for round in 0..rounds {
        rows[0].push(us_per_call(500, || {
            black_box(ClosedLoop::new(&mission, round as u64).ok());
        }));
        rows[1].push(us_per_call(500, || {
            let sim = template.instantiate(&mission.sim.wind, round as u64).ok();
            black_box(sim.map(|s| ClosedLoop::with_controller(s, controller.clone())));
        }));
        rows[2].push(us_per_call(50, || {
            black_box(env.reset(None).is_ok());
        }));
    }
    let [built, copied, reset] = rows.map(|r| median(r.into_iter()));
    println!("# {rounds} rounds, medians (us per call)");
    println!("episode_built_us: {built:.2}");
    println!("episode_from_template_us: {copied:.2}");
    println!("reset_us: {reset:.1}");
    println!("built_share_of_reset: {:.4}", built / reset);
    println!("template_share_of_reset: {:.4}", copied / reset);
    Ok(())
}

//! What the task's hot paths allocate (issue 14, item 2: a reset with "no re-construction, no
//! allocation"), counted by dhat's heap-testing allocator: after the first episode, which
//! sizes the reused storage, neither a decision step nor a reset allocates, in the default
//! configuration and with wind, gusts and the prototype's sensors. The lumped line's reset
//! copies the template's node and segment vectors (two blocks per reset, each sized for the
//! line's longest, so that its steps do not allocate as it pays out): counted, and held to that.
//! One `#[test]` only: the profiler is process-wide.

#![allow(clippy::unwrap_used)]

use tetherfly_core::task::{
    FIGURE_EIGHT_ID, StepOutcome, TAKEOFF_FIGURE_EIGHT_ID, TaskEnv, task_config,
};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

fn over(o: &StepOutcome) -> bool {
    o.terminated || o.truncated
}

fn blocks() -> u64 {
    dhat::HeapStats::get().total_blocks
}

/// Heap blocks allocated by `steps` decisions of episodes after the first and by `resets`
/// resets, in the task `id` with `options`.
fn counts(id: &str, options: &str, resets: usize) -> (u64, u64) {
    let mut env = TaskEnv::new(&task_config(id, options).unwrap(), 7).unwrap();
    // The first episode, to its end: sizes the action log and anything else reused.
    env.reset(None).unwrap();
    while !over(&env.step(&[0.0_f32, 0.0, 0.0]).unwrap()) {}
    let mut step_blocks = 0;
    let mut reset_blocks = 0;
    for _ in 0..resets {
        let before = blocks();
        env.reset(None).unwrap();
        reset_blocks += blocks() - before;
        let before = blocks();
        for _ in 0..50 {
            if over(&env.step(&[0.3_f32, -0.2, 0.1]).unwrap()) {
                break;
            }
        }
        step_blocks += blocks() - before;
    }
    (step_blocks, reset_blocks)
}

#[test]
fn steps_and_resets_do_not_allocate() {
    let _profiler = dhat::Profiler::builder().testing().build();
    for (id, options, reset_blocks) in [
        (FIGURE_EIGHT_ID, r#"{"episode_duration_s": 20}"#, 0),
        (
            FIGURE_EIGHT_ID,
            r#"{"wind": "gusty", "sensors": "prototype", "episode_duration_s": 20}"#,
            0,
        ),
        (
            FIGURE_EIGHT_ID,
            r#"{"wind": "random", "episode_duration_s": 20}"#,
            0,
        ),
        (TAKEOFF_FIGURE_EIGHT_ID, r#"{"episode_duration_s": 20}"#, 0),
        (
            FIGURE_EIGHT_ID,
            r#"{"params": {"sim": {"tether": {"model": "lumped"}}}, "episode_duration_s": 20}"#,
            2,
        ),
    ] {
        let (steps, resets) = counts(id, options, 4);
        eprintln!("{id} {options}: {steps} blocks in steps, {resets} in 4 resets");
        dhat::assert_eq!(steps, 0, "{id} {options}: steps allocated");
        dhat::assert_eq!(resets, 4 * reset_blocks, "{id} {options}: resets allocated");
    }
}

//! A batch equals N single `TaskEnv`s driven with the same seeds (sub-env i: `seed + i`) and
//! the same actions, in each autoreset mode, over episodes that end by termination and by
//! truncation; and the result is bitwise the same for 1 and 2 threads and batch sizes 1, 3, 8.

#![allow(clippy::unwrap_used)]

mod batch_support;

use batch_support::{batch_traces, ends, quick_params, single_traces};
use tetherfly_core::batch::AutoresetMode;
use tetherfly_core::task::{FIGURE_EIGHT_ID, TAKEOFF_FIGURE_EIGHT_ID};

const MODES: [AutoresetMode; 3] = [
    AutoresetMode::NextStep,
    AutoresetMode::SameStep,
    AutoresetMode::Disabled,
];

#[test]
fn batch_equals_single_envs_in_every_autoreset_mode() {
    for id in [FIGURE_EIGHT_ID, TAKEOFF_FIGURE_EIGHT_ID] {
        let p = quick_params(id);
        for mode in MODES {
            let steps = 40;
            let batch = batch_traces(&p, 3, 100, 2, mode, steps);
            let single = single_traces(&p, 3, 100, mode, steps);
            assert_eq!(batch, single, "{id} {mode:?}");
            let (term, trunc) = ends(&batch);
            // Both kinds of episode end are covered (2.4 episodes of 12 steps per sub-env at
            // least).
            assert!(
                term > 0 && trunc > 0,
                "{id} {mode:?}: {term} terminated, {trunc} truncated"
            );
        }
    }
}

#[test]
fn batch_is_bitwise_independent_of_threads_and_batch_size() {
    let p = quick_params(FIGURE_EIGHT_ID);
    for mode in MODES {
        let steps = 30;
        let reference = batch_traces(&p, 8, 0, 2, mode, steps);
        assert_eq!(
            batch_traces(&p, 8, 0, 1, mode, steps),
            reference,
            "{mode:?}: 1 thread"
        );
        for threads in [1, 2] {
            let three = batch_traces(&p, 3, 0, threads, mode, steps);
            assert_eq!(
                three[..],
                reference[..3],
                "{mode:?}: 3 envs, {threads} threads"
            );
            for j in [0usize, 5, 7] {
                let one = batch_traces(&p, 1, j as u64, threads, mode, steps);
                assert_eq!(one[0], reference[j], "{mode:?}: sub-env {j} alone");
            }
        }
    }
}

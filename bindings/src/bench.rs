//! The benchmark's bindings (`tetherfly_core::bench`): `measure_overhead`, the task layer's
//! and the batch's cost against the plant alone, for `tetherfly bench`.

use pyo3::prelude::*;
use tetherfly_core::bench::{BenchError, OverheadOptions, measure_overhead as core_measure};
use tetherfly_core::task::TaskParams;

use crate::convert::parse_json;
use crate::errors::{ParameterError, batch_err, core_err, guard, task_err};

fn bench_err(py: Python<'_>, e: BenchError) -> PyErr {
    match e {
        BenchError::Task(e) => task_err(e),
        BenchError::Batch(e) => batch_err(py, e),
        BenchError::Core(e) => core_err(e),
        e @ BenchError::Option { .. } => ParameterError::new_err(e.to_string()),
    }
}

/// `_core.measure_overhead(config_json, episodes, batch_envs, rounds, env_steps_per_round)`:
/// the figures of `tetherfly_core::bench::Overhead::figures` by name (GIL released).
#[pyfunction]
#[pyo3(signature = (config_json, episodes=7, batch_envs=vec![64, 256], rounds=5, env_steps_per_round=8192))]
fn measure_overhead(
    py: Python<'_>,
    config_json: &str,
    episodes: usize,
    batch_envs: Vec<usize>,
    rounds: usize,
    env_steps_per_round: usize,
) -> PyResult<Vec<(String, f64)>> {
    let params: TaskParams = parse_json("TaskParams", config_json)?;
    let opts = OverheadOptions {
        episodes,
        batch_envs,
        rounds,
        env_steps_per_round,
    };
    guard(|| {
        py.detach(|| core_measure(&params, &opts))
            .map(|run| run.figures())
            .map_err(|e| bench_err(py, e))
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(measure_overhead, m)?)
}

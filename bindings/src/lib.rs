//! Python bindings of tetherfly: the module `tetherfly._core`. The contract with the Python
//! package is `docs/bindings-api.md`; the stub is `bindings/python/tetherfly/_core.pyi`.
//!
//! Thin by design: extract and validate the arguments, release the GIL around the pure-Rust
//! call, convert back. Every task rule (observation, action check and mapping, reward,
//! termination, options, metrics) lives in `tetherfly_core`. One module per bound core module,
//! as tokenizers' bindings do:
//!
//! - [`errors`]: the exceptions, the per-variant mapping of the core's errors, the panic guard;
//! - [`convert`]: JSON configurations, numpy arrays, actions, telemetry records and columns;
//! - [`task`]: `task_config`, `task_spec`, `TaskEnv` and the task constants;
//! - [`policy`]: the class `ReferencePolicy`;
//! - [`mission`]: `mission_config`, `simulate` and the telemetry schema;
//! - [`batch`]: `BatchEnv` (its outputs declared once in the core) and its episode log;
//! - [`bench`]: `measure_overhead`, the task's and the batch's cost against the plant's.

mod batch;
mod bench;
mod convert;
mod errors;
mod mission;
mod policy;
mod task;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    task::register(m)?;
    m.add_class::<policy::ReferencePolicy>()?;
    mission::register(m)?;
    bench::register(m)?;
    batch::register(m)
}

//! The exceptions of `tetherfly._core` and the per-variant mapping of the core's errors; the
//! panic guard.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, MutexGuard, TryLockError};

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tetherfly_core::ParamError;
use tetherfly_core::batch::BatchError;
use tetherfly_core::error::Error as CoreError;
use tetherfly_core::task::TaskError;

create_exception!(
    _core,
    TetherflyError,
    PyValueError,
    "Base of every tetherfly error (a ValueError)."
);
create_exception!(
    _core,
    ParameterError,
    TetherflyError,
    "A parameter or option outside its allowed values; the message names field, value and range."
);
create_exception!(
    _core,
    SimulationError,
    TetherflyError,
    "A numerical failure of the simulation (or an internal error)."
);

pub(crate) fn param_err(e: &ParamError) -> PyErr {
    ParameterError::new_err(e.to_string())
}

/// The per-variant mapping of the core's task errors.
pub(crate) fn task_err(e: TaskError) -> PyErr {
    match e {
        TaskError::Param(p) => param_err(&p),
        TaskError::Simulation(CoreError::Param(p)) => param_err(&p),
        TaskError::Simulation(e @ CoreError::Diverged { .. }) => {
            SimulationError::new_err(e.to_string())
        }
        e @ TaskError::ResetFailed { .. } => SimulationError::new_err(e.to_string()),
        e @ (TaskError::InvalidAction { .. }
        | TaskError::InvalidPolicyState { .. }
        | TaskError::Shape { .. }) => PyValueError::new_err(e.to_string()),
        e @ (TaskError::NotReset | TaskError::EpisodeOver) => {
            TetherflyError::new_err(e.to_string())
        }
    }
}

pub(crate) fn core_err(e: CoreError) -> PyErr {
    task_err(TaskError::Simulation(e))
}

/// The per-variant mapping of batch errors; a sub-env's error keeps its class (ValueError for
/// a bad action, TetherflyError for stepping a finished env, ...) and gains its index.
pub(crate) fn batch_err(py: Python<'_>, e: BatchError) -> PyErr {
    match e {
        BatchError::Param(p) => param_err(&p),
        BatchError::Env { ref source, .. } => {
            let class = task_err(source.clone()).get_type(py);
            PyErr::from_type(class, e.to_string())
        }
        e @ BatchError::Shape { .. } => PyValueError::new_err(e.to_string()),
        e @ (BatchError::ThreadPool(_) | BatchError::NoEpisode { .. }) => {
            SimulationError::new_err(e.to_string())
        }
    }
}

/// The state of an env object (`TaskEnv`, `BatchEnv`), locked without waiting: a call on the
/// same object running in another thread (with the GIL released) is a `TetherflyError`
/// saying so, not a wait or a borrow panic. One env per thread is the rule
/// (docs/python.md, "Threads").
pub(crate) fn lock<'a, T>(what: &str, state: &'a Mutex<T>) -> PyResult<MutexGuard<'a, T>> {
    match state.try_lock() {
        Ok(guard) => Ok(guard),
        Err(TryLockError::WouldBlock) => Err(TetherflyError::new_err(format!(
            "this {what} is in use by another thread (a call on it is running there): use one \
             env per thread, or make the threads take turns"
        ))),
        Err(TryLockError::Poisoned(_)) => Err(SimulationError::new_err(format!(
            "this {what} was left in an unknown state by an internal error: build a new one"
        ))),
    }
}

/// Runs `f`, turning a panic into a `SimulationError` (a panic must not unwind into Python).
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_owned());
            Err(SimulationError::new_err(format!(
                "internal error in tetherfly's core (please report): {msg}"
            )))
        }
    }
}

/// Registers the exceptions on the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TetherflyError", py.get_type::<TetherflyError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())
}

//! `_core.BatchEnv`: the core's [`CoreBatchEnv`] with its outputs as numpy arrays allocated
//! once. The outputs, their arrays and their properties come from the core's one declaration
//! ([`tetherfly_core::for_each_batch_output!`]).
//!
//! A step copies the actions in, releases the GIL for the whole batch step and writes into the
//! arrays the object exposes (`obs`, `rewards`, ...). They are overwritten by the next call: the
//! Python views copy where a consumer keeps them (Stable-Baselines3 does).

use std::sync::{Mutex, MutexGuard};

use numpy::{Element, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn, PyReadwriteArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tetherfly_core::batch::{
    AutoresetMode, BATCH_OUTPUTS, BatchEnv as CoreBatchEnv, BatchError, BatchOptions, BatchOut,
    MAX_NUM_ENVS, NUM_REWARD_TERMS, Width,
};
use tetherfly_core::task::{TaskEnvSnapshot, TaskParams};
use tetherfly_core::telemetry::{SIGNALS, signal};

use crate::convert::{
    Actions, array, episode_dict, extract_actions, int_arg, landing_info, parse_json, seed_arg,
    to_json, vector_arg,
};
use crate::errors::{ParameterError, SimulationError, batch_err, guard, lock, param_err};
use crate::policy::predict_with;
use crate::task::{TaskState, render_state_dict};

/// The constructor arguments, kept for pickling.
#[derive(Debug, Clone)]
struct Args {
    config: String,
    num_envs: usize,
    seed: u64,
    num_threads: Option<usize>,
    autoreset_mode: String,
    max_episode_steps: Option<u64>,
    record_episodes: bool,
}

type NewArgs = (String, usize, u64, Option<usize>, String, Option<u64>, bool);

/// An output's numpy array type: 2-D for a row per sub-env, 1-D for one value.
macro_rules! py_array {
    (obs, $ty:ty) => { PyArray2<$ty> };
    (terms, $ty:ty) => { PyArray2<$ty> };
    (one, $ty:ty) => { PyArray1<$ty> };
}

fn zeros1<T: Element>(py: Python<'_>, n: usize, _width: usize) -> Py<PyArray1<T>> {
    PyArray1::<T>::zeros(py, n, false).unbind()
}

fn zeros2<T: Element>(py: Python<'_>, n: usize, width: usize) -> Py<PyArray2<T>> {
    PyArray2::<T>::zeros(py, [n, width], false).unbind()
}

macro_rules! zeros {
    (obs) => {
        zeros2
    };
    (terms) => {
        zeros2
    };
    (one) => {
        zeros1
    };
}

macro_rules! width {
    (obs) => {
        Width::Obs
    };
    (terms) => {
        Width::Terms
    };
    (one) => {
        Width::One
    };
}

/// A writeable view of one of the batch's own arrays; a ValueError naming it if it cannot be
/// written (made read-only, or borrowed by an argument of this call).
fn writeable<'py, T: Element, D: numpy::ndarray::Dimension>(
    name: &str,
    a: &'py Bound<'py, numpy::PyArray<T, D>>,
) -> PyResult<PyReadwriteArray<'py, T, D>> {
    a.try_readwrite().map_err(|e| {
        PyValueError::new_err(format!(
            "the output array `{name}` cannot be written ({e}): keep it writeable and do not \
             pass it (or a view of it) as an argument"
        ))
    })
}

macro_rules! batch_env_class {
    ($( #[doc = $doc:literal] $name:ident: $ty:ty, $w:ident; )*) => {
        /// N task environments stepped in one call on a dedicated thread pool (sub-env i
        /// seeded `seed + i`), with Gymnasium's autoreset modes, writing into arrays allocated
        /// once.
        ///
        /// The core batch sits behind a mutex taken without waiting (`errors::lock`): a call
        /// while another thread's call runs is a `TetherflyError` saying so; the sizes and the
        /// output arrays are read without it.
        #[pyclass(module = "tetherfly._core", frozen)]
        pub(crate) struct BatchEnv {
            inner: Mutex<CoreBatchEnv>,
            args: Args,
            num_envs: usize,
            obs_dim: usize,
            action_dim: usize,
            num_threads: usize,
            mode: AutoresetMode,
            max_steps: u64,
            $( #[doc = $doc] #[pyo3(get)] $name: Py<py_array!($w, $ty)>, )*
        }

        impl BatchEnv {
            fn build(py: Python<'_>, args: Args) -> PyResult<Self> {
                guard(|| {
                    let params: TaskParams = parse_json("TaskParams", &args.config)?;
                    let opts = BatchOptions {
                        num_threads: args.num_threads,
                        autoreset: AutoresetMode::from_name(&args.autoreset_mode)
                            .map_err(|e| param_err(&e))?,
                        max_episode_steps: args.max_episode_steps,
                        record_episodes: args.record_episodes,
                    };
                    let inner = CoreBatchEnv::new(&params, args.num_envs, args.seed, &opts)
                        .map_err(|e| batch_err(py, e))?;
                    let config = to_json(inner.params())?;
                    let (n, dim) = (inner.num_envs(), inner.obs_dim());
                    Ok(Self {
                        $( $name: zeros!($w)(py, n, width!($w).per_env(dim)), )*
                        num_envs: n,
                        obs_dim: dim,
                        action_dim: inner.action_dim(),
                        num_threads: inner.num_threads(),
                        mode: inner.autoreset_mode(),
                        max_steps: inner.max_episode_steps(),
                        inner: Mutex::new(inner),
                        args: Args { config, ..args },
                    })
                })
            }

            /// Steps the core batch with the outputs borrowed as writeable slices, the GIL
            /// released.
            fn step_into(
                &self,
                py: Python<'_>,
                actions: &Actions,
                seeds: Option<&[u64]>,
            ) -> PyResult<()> {
                let mut batch = self.batch()?;
                $( let $name = self.$name.bind(py); )*
                $( let mut $name = writeable(stringify!($name), $name)?; )*
                let mut out = BatchOut { $( $name: $name.as_slice_mut()?, )* };
                let inner = &mut *batch;
                guard(|| {
                    py.detach(|| match actions {
                        Actions::F32(a) => inner.step(a, seeds, &mut out),
                        Actions::F64(a) => inner.step(a, seeds, &mut out),
                    })
                    .map_err(|e| batch_err(py, e))
                })
            }
        }
    };
}

tetherfly_core::for_each_batch_output!(batch_env_class);

impl BatchEnv {
    fn batch(&self) -> PyResult<MutexGuard<'_, CoreBatchEnv>> {
        lock("BatchEnv", &self.inner)
    }

    fn new_args(&self) -> NewArgs {
        let a = &self.args;
        (
            a.config.clone(),
            a.num_envs,
            a.seed,
            a.num_threads,
            a.autoreset_mode.clone(),
            a.max_episode_steps,
            a.record_episodes,
        )
    }
}

#[pymethods]
impl BatchEnv {
    #[new]
    #[pyo3(signature = (
        config_json, num_envs, seed, num_threads=None, autoreset_mode="NextStep",
        max_episode_steps=None, record_episodes=false
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        config_json: &str,
        num_envs: &Bound<'_, PyAny>,
        seed: &Bound<'_, PyAny>,
        num_threads: Option<&Bound<'_, PyAny>>,
        autoreset_mode: &str,
        max_episode_steps: Option<&Bound<'_, PyAny>>,
        record_episodes: bool,
    ) -> PyResult<Self> {
        let at_least_one = |field: &str, v: &Bound<'_, PyAny>, allowed: &str| {
            int_arg(field, v, 1, u64::MAX, allowed)
        };
        let max_envs = MAX_NUM_ENVS as u64;
        let args = Args {
            config: config_json.to_owned(),
            num_envs: int_arg(
                "num_envs",
                num_envs,
                1,
                max_envs,
                &format!("an integer in [1, {max_envs}]"),
            )? as usize,
            seed: seed_arg("seed", seed)?,
            num_threads: num_threads
                .filter(|t| !t.is_none())
                .map(|t| {
                    at_least_one(
                        "num_threads",
                        t,
                        "an integer in [1, 2**64 - 1] (capped at the sub-envs and the \
                         machine's cores)",
                    )
                })
                .transpose()?
                .map(|t| usize::try_from(t).unwrap_or(usize::MAX)),
            autoreset_mode: autoreset_mode.to_owned(),
            max_episode_steps: max_episode_steps
                .filter(|m| !m.is_none())
                .map(|m| at_least_one("max_episode_steps", m, "an integer >= 1"))
                .transpose()?,
            record_episodes,
        };
        Self::build(py, args)
    }

    /// Resets the sub-envs where `mask` is true (all if None) and writes their first
    /// observations into `obs`. `seed`: an int (sub-env i gets `seed + i`), a uint64 array
    /// (n,) of per-env seeds, or None (each continues its own seed sequence). Every masked
    /// sub-env is reset; if some resets failed, a SimulationError names the lowest, and
    /// `without_episode()` / `reset_errors()` tell which.
    #[pyo3(signature = (seed=None, mask=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
        mask: Option<PyReadonlyArrayDyn<'py, bool>>,
    ) -> PyResult<()> {
        let n = self.num_envs;
        let seeds: Vec<Option<u64>> = match seed {
            None => vec![None; n],
            Some(s) if s.is_none() => vec![None; n],
            Some(s) => {
                if let Ok(arr) = s.extract::<PyReadonlyArrayDyn<'py, u64>>() {
                    let v = vector_arg("seed", Some(&arr), n)?.unwrap_or_default();
                    v.into_iter().map(Some).collect()
                } else if s.extract::<PyReadonlyArrayDyn<'py, bool>>().is_err()
                    && s.hasattr("__index__")?
                {
                    let base = seed_arg("seed", s)?;
                    (0..n).map(|i| Some(base.wrapping_add(i as u64))).collect()
                } else {
                    return Err(ParameterError::new_err(format!(
                        "invalid parameter `seed` = {}: allowed an int in [0, 2**64 - 1], a \
                         uint64 array of shape ({n},) or None",
                        s.repr()?
                    )));
                }
            }
        };
        let mask = vector_arg("mask", mask.as_ref(), n)?;
        let mut batch = self.batch()?;
        let obs = self.obs.bind(py);
        let mut obs = writeable("obs", obs)?;
        let obs = obs.as_slice_mut()?;
        let inner = &mut *batch;
        guard(|| {
            py.detach(|| inner.reset_with_seeds(&seeds, mask.as_deref(), obs))
                .map_err(|e| batch_err(py, e))
        })
    }

    /// Steps every sub-env with its row of `actions` (float32 or float64, shape (n, 3), or
    /// (n, 4) with `coordinated`; the
    /// core checks the values as given: NaN or inf is a ValueError quoting them, finite values
    /// outside [-1, 1] are clipped) and writes the results into the output arrays.
    /// `reset_seeds` (uint64 (n,)), if given, seeds this step's autoresets.
    #[pyo3(signature = (actions, reset_seeds=None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        reset_seeds: Option<PyReadonlyArrayDyn<'py, u64>>,
    ) -> PyResult<()> {
        let n = self.num_envs;
        let actions = extract_actions(actions, &[n, self.action_dim])?;
        let seeds = vector_arg("reset_seeds", reset_seeds.as_ref(), n)?;
        drop(reset_seeds);
        self.step_into(py, &actions, seeds.as_deref())
    }

    /// The summaries of the episodes that ended since the last call (sub-env by sub-env, each
    /// in the order they ended); empty unless the batch was built with `record_episodes=True`.
    fn take_episodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self
            .batch()?
            .take_episodes()
            .iter()
            .map(|e| episode_dict(py, e))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// A landing task's metrics of the episode that sub-env `i` ended in the last step, as the
    /// single env's `info["landing"]`; None if it ended none (or the task does not land).
    fn ended_landing<'py>(
        &self,
        py: Python<'py>,
        i: usize,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let batch = self.batch()?;
        batch
            .ended_landing(i)
            .map(|m| landing_info(py, m))
            .transpose()
    }

    /// The reference policy of this task for observations float32 (m, obs_dim), on the batch's
    /// thread pool; as `ReferencePolicy.predict`: (actions float32 (m, action width), state
    /// float64 (m, POLICY_STATE_DIM)).
    #[pyo3(signature = (obs, state=None, episode_start=None))]
    fn predict_reference<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
        state: Option<PyReadonlyArrayDyn<'py, f64>>,
        episode_start: Option<PyReadonlyArrayDyn<'py, bool>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let dim = self.obs_dim;
        let mut batch = self.batch()?;
        let inner = &mut *batch;
        let width = self.action_dim;
        predict_with(py, dim, width, obs, state, episode_start, |o, st, e, a| {
            inner
                .predict_reference(o, st, Some(e), a)
                .map_err(|e| match e {
                    BatchError::Shape { .. } => PyValueError::new_err(e.to_string()),
                    e => SimulationError::new_err(e.to_string()),
                })
        })
    }

    /// What a viewer needs to draw sub-env `index` (as `TaskEnv.render_state()`).
    fn render_state<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyDict>> {
        let n = self.num_envs;
        let batch = self.batch()?;
        let env = batch.env(index).ok_or_else(|| {
            PyValueError::new_err(format!("expected index in [0, {n}), got {index}"))
        })?;
        render_state_dict(py, env)
    }

    /// The resets that failed in the last call (`reset` or an autoreset of `step`): a list of
    /// (sub-env, the core's message), by sub-env. Those sub-envs have no episode.
    fn reset_errors(&self) -> PyResult<Vec<(usize, String)>> {
        Ok(self
            .batch()?
            .reset_errors()
            .into_iter()
            .map(|(i, e)| (i, e.to_string()))
            .collect())
    }

    /// bool (n,): the sub-envs without an episode (never reset, or their last reset failed);
    /// stepping the batch is refused until each is reset.
    fn without_episode<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let batch = self.batch()?;
        let flags: Vec<bool> = (0..self.num_envs)
            .map(|i| batch.without_episode(i))
            .collect();
        Ok(PyArray1::from_vec(py, flags))
    }

    /// The telemetry signals named in `signals` (all of TELEMETRY_SIGNALS if None) of every
    /// sub-env now, in one call: {name: float64 (n,) or (n, 3)}; NaN rows for sub-envs without
    /// an episode.
    #[pyo3(signature = (signals=None))]
    fn telemetry<'py>(
        &self,
        py: Python<'py>,
        signals: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let picked: Vec<usize> = match &signals {
            None => (0..SIGNALS.len()).collect(),
            Some(names) => names
                .iter()
                .map(|name| {
                    signal(name).map(|(i, _)| i).ok_or_else(|| {
                        ParameterError::new_err(format!(
                            "signals: unknown signal {name:?}; allowed: the names of \
                             TELEMETRY_SIGNALS"
                        ))
                    })
                })
                .collect::<PyResult<_>>()?,
        };
        let n = self.num_envs;
        let batch = self.batch()?;
        let mut cols: Vec<Vec<f64>> = picked.iter().map(|_| Vec::new()).collect();
        for k in 0..n {
            let record = batch.env(k).and_then(|e| e.telemetry());
            for (col, &i) in cols.iter_mut().zip(&picked) {
                let width = SIGNALS[i].shape.width();
                match &record {
                    Some(r) => r.for_each_value(|j, v| {
                        if j == i {
                            col.extend_from_slice(v);
                        }
                    }),
                    None => col.extend(std::iter::repeat_n(f64::NAN, width)),
                }
            }
        }
        let d = PyDict::new(py);
        for (col, &i) in cols.into_iter().zip(&picked) {
            d.set_item(SIGNALS[i].name, array(py, col, SIGNALS[i].shape.width())?)?;
        }
        Ok(d)
    }

    /// Deprecated: the active target as the observation's sign code (+1 p^I, -1 p^II), a new
    /// array computed from `active_target`.
    #[getter]
    fn active_zone<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i8>>> {
        let codes = self.active_target.bind(py).to_vec()?;
        let signs: Vec<i8> = codes
            .iter()
            .map(|c| [1, -1][usize::from(*c == 1)])
            .collect();
        Ok(PyArray1::from_vec(py, signs))
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }
    /// The threads used: the constructor's `num_threads` (default: the machine's cores),
    /// capped at the sub-envs and the machine's available parallelism.
    #[getter]
    fn num_threads(&self) -> usize {
        self.num_threads
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// "NextStep", "SameStep" or "Disabled" (gymnasium's `AutoresetMode` values).
    #[getter]
    fn autoreset_mode(&self) -> &'static str {
        self.mode.name()
    }
    /// The truncation step: the task's, or the constructor's `max_episode_steps` if earlier.
    #[getter]
    fn max_episode_steps(&self) -> u64 {
        self.max_steps
    }
    /// Whether ended episodes are logged for `take_episodes`.
    #[getter]
    fn record_episodes(&self) -> bool {
        self.args.record_episodes
    }

    /// The validated TaskParams JSON.
    fn config(&self) -> String {
        self.args.config.clone()
    }

    fn __getnewargs__(&self) -> NewArgs {
        self.new_args()
    }

    /// The sub-envs' states (`task::TaskEnvSnapshot`, a JSON list): seed sequences,
    /// per-episode options, episodes (as their logs). A copy continues them exactly.
    fn __getstate__(&self) -> PyResult<String> {
        to_json(&self.batch()?.snapshots())
    }

    fn __setstate__(&self, py: Python<'_>, state: &str) -> PyResult<()> {
        let snapshots: Vec<TaskEnvSnapshot> = parse_json("BatchEnv snapshot", state)?;
        let mut batch = self.batch()?;
        let inner = &mut *batch;
        guard(|| {
            py.detach(|| inner.restore(&snapshots))
                .map_err(|e| batch_err(py, e))
        })
    }

    /// Sub-env `index`'s state (a `TaskState`, as `TaskEnv.get_state()`).
    fn get_state(&self, py: Python<'_>, index: usize) -> PyResult<TaskState> {
        let inner = self
            .batch()?
            .snapshot_one(index)
            .map_err(|e| batch_err(py, e))?;
        Ok(TaskState { inner })
    }

    /// Sets sub-env `index`'s state back (exact; refused as `TaskEnv.set_state` refuses);
    /// the sub-env then runs, has ended (NEXT_STEP resets it at its next step) or has no
    /// episode, as the state's. A state of any sub-env of the same configuration, or of a
    /// `TaskEnv`, fits.
    fn set_state(&self, py: Python<'_>, index: usize, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let snapshot = TaskState::extract(state)?;
        let mut batch = self.batch()?;
        let inner = &mut *batch;
        guard(|| {
            py.detach(|| inner.restore_one(index, &snapshot))
                .map_err(|e| batch_err(py, e))
        })
    }

    /// Sets sub-env `index`'s per-episode options for its next resets, the autoresets
    /// included (as `TaskEnv.set_episode_options`).
    fn set_episode_options(
        &self,
        py: Python<'_>,
        index: usize,
        options_json: &str,
    ) -> PyResult<()> {
        let mut batch = self.batch()?;
        guard(|| {
            batch
                .set_episode_options(index, options_json)
                .map_err(|e| batch_err(py, e))
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "BatchEnv(num_envs={}, num_threads={}, autoreset_mode={:?}, seed={})",
            self.num_envs,
            self.num_threads,
            self.mode.name(),
            self.args.seed
        )
    }
}

/// The batch outputs' spec as a list of dicts: name, dtype, shape per sub-env (`()` or
/// `("obs_dim",)` / `(len(REWARD_TERM_NAMES),)`), doc.
fn outputs_list<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let items = BATCH_OUTPUTS
        .iter()
        .map(|o| {
            let d = PyDict::new(py);
            d.set_item("name", o.name)?;
            d.set_item("dtype", o.dtype)?;
            let shape: Bound<'py, PyAny> = match o.width {
                Width::Obs => ("obs_dim",).into_pyobject(py)?.into_any(),
                Width::Terms => (NUM_REWARD_TERMS,).into_pyobject(py)?.into_any(),
                Width::One => ().into_pyobject(py)?.into_any(),
            };
            d.set_item("shape", shape)?;
            d.set_item("doc", o.doc)?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}

/// Registers the class and the batch constants.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<BatchEnv>()?;
    m.add("AUTORESET_MODES", AutoresetMode::NAMES.to_vec())?;
    m.add("MAX_NUM_ENVS", MAX_NUM_ENVS)?;
    m.add("BATCH_OUTPUTS", outputs_list(m.py())?)?;
    Ok(())
}

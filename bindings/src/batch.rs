//! `_core.BatchEnv`: the core's [`CoreBatchEnv`] with numpy output arrays allocated once.
//!
//! A step copies the actions in, releases the GIL for the whole batch step and writes into the
//! arrays the object exposes (`obs`, `rewards`, ...). They are overwritten by the next call: the
//! Python views copy where a consumer keeps them (Stable-Baselines3 does).

use numpy::{
    Element, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tetherfly_core::batch::{
    AutoresetMode, BatchEnv as CoreBatchEnv, BatchError, BatchOptions, BatchOut, NUM_REWARD_TERMS,
};
use tetherfly_core::task::TaskParams;

use crate::{
    ParameterError, SimulationError, TetherflyError, guard, param_err, parse_json, predict_with,
    py_shape, render_state_dict, task_err, to_json,
};

/// The per-variant mapping of batch errors; a sub-env's error keeps its class (ValueError for
/// a bad action, TetherflyError for stepping a finished env, ...) and gains its index.
fn batch_err(py: Python<'_>, e: BatchError) -> PyErr {
    match e {
        BatchError::Param(p) => param_err(&p),
        BatchError::Env { ref source, .. } => {
            let class = task_err(source.clone()).get_type(py);
            PyErr::from_type(class, e.to_string())
        }
        e @ BatchError::Shape { .. } => PyValueError::new_err(e.to_string()),
        e @ BatchError::ThreadPool(_) => SimulationError::new_err(e.to_string()),
    }
}

/// A count argument >= 1, refused by name otherwise (a negative Python int would otherwise
/// surface as an OverflowError that names nothing).
fn count(field: &str, value: i64) -> PyResult<usize> {
    usize::try_from(value)
        .ok()
        .filter(|v| *v >= 1)
        .ok_or_else(|| {
            ParameterError::new_err(format!(
                "invalid parameter `{field}` = {value}: allowed an integer >= 1"
            ))
        })
}

/// The constructor arguments, kept for pickling.
#[derive(Debug, Clone)]
struct Args {
    config: String,
    num_envs: usize,
    seed: u64,
    num_threads: Option<usize>,
    autoreset_mode: String,
    max_episode_steps: Option<u64>,
}

type NewArgs = (String, usize, u64, Option<usize>, String, Option<u64>);

/// The output arrays, allocated once.
struct Buffers {
    obs: Py<PyArray2<f32>>,
    rewards: Py<PyArray1<f64>>,
    terminated: Py<PyArray1<bool>>,
    truncated: Py<PyArray1<bool>>,
    reward_terms: Py<PyArray2<f64>>,
    termination: Py<PyArray1<i8>>,
    t_s: Py<PyArray1<f64>>,
    phase: Py<PyArray1<u8>>,
    active_zone: Py<PyArray1<i8>>,
    autoreset: Py<PyArray1<bool>>,
    final_obs: Py<PyArray2<f32>>,
}

fn zeros1<T: Element>(py: Python<'_>, n: usize) -> Py<PyArray1<T>> {
    PyArray1::<T>::zeros(py, n, false).unbind()
}

fn zeros2<T: Element>(py: Python<'_>, n: usize, m: usize) -> Py<PyArray2<T>> {
    PyArray2::<T>::zeros(py, [n, m], false).unbind()
}

impl Buffers {
    fn new(py: Python<'_>, n: usize, dim: usize) -> Self {
        Self {
            obs: zeros2(py, n, dim),
            rewards: zeros1(py, n),
            terminated: zeros1(py, n),
            truncated: zeros1(py, n),
            reward_terms: zeros2(py, n, NUM_REWARD_TERMS),
            termination: zeros1(py, n),
            t_s: zeros1(py, n),
            phase: zeros1(py, n),
            active_zone: zeros1(py, n),
            autoreset: zeros1(py, n),
            final_obs: zeros2(py, n, dim),
        }
    }
}

/// N task environments stepped in one call on a dedicated thread pool (sub-env i seeded
/// `seed + i`), with Gymnasium's autoreset modes, writing into arrays allocated once.
#[pyclass(module = "tetherfly._core")]
pub(crate) struct BatchEnv {
    inner: CoreBatchEnv,
    args: Args,
    buffers: Buffers,
    /// The actions of the step in progress (n x 3), reused.
    actions: Vec<f32>,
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
            };
            let inner = CoreBatchEnv::new(&params, args.num_envs, args.seed, &opts)
                .map_err(|e| batch_err(py, e))?;
            let config = to_json(inner.params())?;
            let n = inner.num_envs();
            Ok(Self {
                buffers: Buffers::new(py, n, inner.obs_dim()),
                actions: vec![0.0; 3 * n],
                inner,
                args: Args { config, ..args },
            })
        })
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
        )
    }
}

/// An optional (n,) array argument, checked against its expected shape.
fn vector_arg<'py, T: Element + Copy>(
    what: &str,
    arr: Option<&PyReadonlyArrayDyn<'py, T>>,
    n: usize,
) -> PyResult<Option<Vec<T>>> {
    arr.map(|a| {
        if a.shape() == [n] {
            Ok(a.as_array().iter().copied().collect())
        } else {
            Err(PyValueError::new_err(format!(
                "expected {what} of shape ({n},), got {}",
                py_shape(a.shape())
            )))
        }
    })
    .transpose()
}

#[pymethods]
impl BatchEnv {
    #[new]
    #[pyo3(signature = (config_json, num_envs, seed, num_threads=None, autoreset_mode="NextStep", max_episode_steps=None))]
    fn new(
        py: Python<'_>,
        config_json: &str,
        num_envs: i64,
        seed: u64,
        num_threads: Option<i64>,
        autoreset_mode: &str,
        max_episode_steps: Option<i64>,
    ) -> PyResult<Self> {
        let args = Args {
            config: config_json.to_owned(),
            num_envs: count("num_envs", num_envs)?,
            seed,
            num_threads: num_threads.map(|t| count("num_threads", t)).transpose()?,
            autoreset_mode: autoreset_mode.to_owned(),
            max_episode_steps: max_episode_steps
                .map(|m| count("max_episode_steps", m).map(|m| m as u64))
                .transpose()?,
        };
        Self::build(py, args)
    }

    /// Resets the sub-envs where `mask` is true (all if None) and writes their first
    /// observations into `obs`. `seed`: an int (sub-env i gets `seed + i`), a uint64 array
    /// (n,) of per-env seeds, or None (each continues its own seed sequence).
    #[pyo3(signature = (seed=None, mask=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
        mask: Option<PyReadonlyArrayDyn<'py, bool>>,
    ) -> PyResult<()> {
        let n = self.inner.num_envs();
        let seeds: Vec<Option<u64>> = match seed {
            None => vec![None; n],
            Some(s) if s.is_none() => vec![None; n],
            Some(s) => {
                if let Ok(base) = s.extract::<u64>() {
                    (0..n).map(|i| Some(base.wrapping_add(i as u64))).collect()
                } else if let Ok(arr) = s.extract::<PyReadonlyArrayDyn<'py, u64>>() {
                    let v = vector_arg("seed", Some(&arr), n)?.unwrap_or_default();
                    v.into_iter().map(Some).collect()
                } else {
                    return Err(PyValueError::new_err(format!(
                        "expected seed of type int >= 0, a uint64 array of shape ({n},) or None, \
                         got {}",
                        s.get_type().name()?
                    )));
                }
            }
        };
        let mask = vector_arg("mask", mask.as_ref(), n)?;
        let mut obs = self.buffers.obs.bind(py).readwrite();
        let obs = obs.as_slice_mut()?;
        let inner = &mut self.inner;
        guard(|| {
            py.detach(|| inner.reset_with_seeds(&seeds, mask.as_deref(), obs))
                .map_err(|e| batch_err(py, e))
        })
    }

    /// Steps every sub-env with its row of `actions` (float32 or float64, shape (n, 3)) and
    /// writes the results into the output arrays. `reset_seeds` (uint64 (n,)), if given,
    /// seeds this step's autoresets.
    #[pyo3(signature = (actions, reset_seeds=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        reset_seeds: Option<PyReadonlyArrayDyn<'py, u64>>,
    ) -> PyResult<()> {
        let n = self.inner.num_envs();
        let shape_err = |got: String| {
            PyValueError::new_err(format!("expected actions of shape ({n}, 3), got {got}"))
        };
        if let Ok(a) = actions.extract::<PyReadonlyArrayDyn<'py, f32>>() {
            if a.shape() != [n, 3] {
                return Err(shape_err(py_shape(a.shape())));
            }
            for (dst, src) in self.actions.iter_mut().zip(a.as_array().iter()) {
                *dst = *src;
            }
        } else if let Ok(a) = actions.extract::<PyReadonlyArrayDyn<'py, f64>>() {
            if a.shape() != [n, 3] {
                return Err(shape_err(py_shape(a.shape())));
            }
            for (dst, src) in self.actions.iter_mut().zip(a.as_array().iter()) {
                *dst = *src as f32;
            }
        } else {
            return Err(shape_err(format!(
                "{} (a float32 or float64 numpy array is needed)",
                actions.get_type().name()?
            )));
        }
        let seeds = vector_arg("reset_seeds", reset_seeds.as_ref(), n)?;
        let b = &self.buffers;
        let mut obs = b.obs.bind(py).readwrite();
        let mut rewards = b.rewards.bind(py).readwrite();
        let mut terminated = b.terminated.bind(py).readwrite();
        let mut truncated = b.truncated.bind(py).readwrite();
        let mut reward_terms = b.reward_terms.bind(py).readwrite();
        let mut termination = b.termination.bind(py).readwrite();
        let mut t_s = b.t_s.bind(py).readwrite();
        let mut phase = b.phase.bind(py).readwrite();
        let mut active_zone = b.active_zone.bind(py).readwrite();
        let mut autoreset = b.autoreset.bind(py).readwrite();
        let mut final_obs = b.final_obs.bind(py).readwrite();
        let mut out = BatchOut {
            obs: obs.as_slice_mut()?,
            rewards: rewards.as_slice_mut()?,
            terminated: terminated.as_slice_mut()?,
            truncated: truncated.as_slice_mut()?,
            reward_terms: reward_terms.as_slice_mut()?,
            termination: termination.as_slice_mut()?,
            t_s: t_s.as_slice_mut()?,
            phase: phase.as_slice_mut()?,
            active_zone: active_zone.as_slice_mut()?,
            autoreset: autoreset.as_slice_mut()?,
            final_obs: final_obs.as_slice_mut()?,
        };
        let (inner, acts) = (&mut self.inner, &self.actions);
        guard(|| {
            py.detach(|| inner.step(acts, seeds.as_deref(), &mut out))
                .map_err(|e| batch_err(py, e))
        })
    }

    /// The reference policy of this task for observations float32 (m, obs_dim), on the batch's
    /// thread pool; as `ReferencePolicy.predict`: (actions float32 (m, 3), state float64 (m, 3)).
    #[pyo3(signature = (obs, state=None, episode_start=None))]
    fn predict_reference<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
        state: Option<PyReadonlyArrayDyn<'py, f64>>,
        episode_start: Option<PyReadonlyArrayDyn<'py, bool>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let dim = self.inner.obs_dim();
        let inner = &mut self.inner;
        predict_with(py, dim, obs, state, episode_start, |o, st, e, a| {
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
        let n = self.inner.num_envs();
        let env = self.inner.env(index).ok_or_else(|| {
            PyValueError::new_err(format!("expected index in [0, {n}), got {index}"))
        })?;
        let r = env.render_state().ok_or_else(|| {
            TetherflyError::new_err("render_state() before the first reset(): call reset() first")
        })?;
        render_state_dict(py, &r)
    }

    #[getter]
    fn obs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        self.buffers.obs.bind(py).clone()
    }
    #[getter]
    fn rewards<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.buffers.rewards.bind(py).clone()
    }
    #[getter]
    fn terminated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.buffers.terminated.bind(py).clone()
    }
    #[getter]
    fn truncated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.buffers.truncated.bind(py).clone()
    }
    #[getter]
    fn reward_terms<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.buffers.reward_terms.bind(py).clone()
    }
    #[getter]
    fn termination<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i8>> {
        self.buffers.termination.bind(py).clone()
    }
    #[getter]
    fn t_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.buffers.t_s.bind(py).clone()
    }
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        self.buffers.phase.bind(py).clone()
    }
    #[getter]
    fn active_zone<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i8>> {
        self.buffers.active_zone.bind(py).clone()
    }
    #[getter]
    fn autoreset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.buffers.autoreset.bind(py).clone()
    }
    #[getter]
    fn final_obs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        self.buffers.final_obs.bind(py).clone()
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }
    #[getter]
    fn num_threads(&self) -> usize {
        self.inner.num_threads()
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.inner.obs_dim()
    }
    /// "NextStep", "SameStep" or "Disabled" (gymnasium's `AutoresetMode` values).
    #[getter]
    fn autoreset_mode(&self) -> &'static str {
        self.inner.autoreset_mode().name()
    }
    /// The truncation step: the task's, or the constructor's `max_episode_steps` if earlier.
    #[getter]
    fn max_episode_steps(&self) -> u64 {
        self.inner.max_episode_steps()
    }

    /// The validated TaskParams JSON.
    fn config(&self) -> String {
        self.args.config.clone()
    }

    fn __getnewargs__(&self) -> NewArgs {
        self.new_args()
    }

    fn __getstate__(&self) -> NewArgs {
        self.new_args()
    }

    fn __setstate__(&mut self, py: Python<'_>, state: NewArgs) -> PyResult<()> {
        let (config, num_envs, seed, num_threads, autoreset_mode, max_episode_steps) = state;
        *self = Self::build(
            py,
            Args {
                config,
                num_envs,
                seed,
                num_threads,
                autoreset_mode,
                max_episode_steps,
            },
        )?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "BatchEnv(num_envs={}, num_threads={}, autoreset_mode={:?}, seed={})",
            self.inner.num_envs(),
            self.inner.num_threads(),
            self.inner.autoreset_mode().name(),
            self.args.seed
        )
    }
}

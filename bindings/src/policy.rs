//! The reference policy's bindings (`tetherfly_core::task::ReferencePolicy`): the class
//! `ReferencePolicy` and the argument handling that `BatchEnv.predict_reference` shares.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tetherfly_core::task::{
    POLICY_STATE_DIM, PolicyState, ReferencePolicy as CoreReferencePolicy, TaskParams,
    decode_state, encode_state,
};

use crate::convert::{parse_json, py_shape};
use crate::errors::{guard, task_err};

/// The paper's controller as a policy on the task's observation (it reads only the
/// observation and its small per-env state).
#[pyclass(module = "tetherfly._core", frozen)]
pub(crate) struct ReferencePolicy {
    inner: CoreReferencePolicy,
}

#[pymethods]
impl ReferencePolicy {
    #[new]
    fn new(config_json: &str) -> PyResult<Self> {
        guard(|| {
            let params: TaskParams = parse_json("TaskParams", config_json)?;
            let inner = CoreReferencePolicy::new(&params).map_err(task_err)?;
            Ok(Self { inner })
        })
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.inner.obs_dim()
    }

    /// The action's width (4 in a coordinated task).
    #[getter]
    fn action_dim(&self) -> usize {
        self.inner.action_dim()
    }

    /// (actions float32 (N, action_dim), state float64 (N, POLICY_STATE_DIM)) for observations
    /// float32 (N, obs_dim).
    #[pyo3(signature = (obs, state=None, episode_start=None))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
        state: Option<PyReadonlyArrayDyn<'py, f64>>,
        episode_start: Option<PyReadonlyArrayDyn<'py, bool>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let policy = &self.inner;
        predict_with(
            py,
            policy.obs_dim(),
            policy.action_dim(),
            obs,
            state,
            episode_start,
            |o, st, e, a| policy.predict(o, st, Some(e), a).map_err(task_err),
        )
    }
}

/// The argument checks and conversions of a reference-policy `predict`; `run(obs, states,
/// episode_start, actions)` computes the actions (with the GIL released).
pub(crate) fn predict_with<'py>(
    py: Python<'py>,
    dim: usize,
    width: usize,
    obs: PyReadonlyArrayDyn<'py, f32>,
    state: Option<PyReadonlyArrayDyn<'py, f64>>,
    episode_start: Option<PyReadonlyArrayDyn<'py, bool>>,
    run: impl FnOnce(&[f32], &mut [PolicyState], &[bool], &mut [f32]) -> PyResult<()> + Send,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let shape = obs.shape().to_vec();
    if shape.len() != 2 || shape[1] != dim {
        return Err(PyValueError::new_err(format!(
            "expected obs of shape (N, {dim}), got {}",
            py_shape(&shape)
        )));
    }
    let n = shape[0];
    let obs_v: Vec<f32> = obs.as_array().iter().copied().collect();
    let (mut states, mut starts) = match &state {
        None => (vec![PolicyState::default(); n], vec![true; n]),
        Some(s) => {
            if s.shape() != [n, POLICY_STATE_DIM] {
                return Err(PyValueError::new_err(format!(
                    "expected state of shape ({n}, {POLICY_STATE_DIM}), got {}",
                    py_shape(s.shape())
                )));
            }
            let flat: Vec<f64> = s.as_array().iter().copied().collect();
            let states = flat
                .chunks_exact(POLICY_STATE_DIM)
                .map(|c| {
                    let mut code = [0.0; POLICY_STATE_DIM];
                    code.copy_from_slice(c);
                    decode_state(&code)
                })
                .collect::<Result<Vec<_>, _>>()
                .map_err(task_err)?;
            (states, vec![false; n])
        }
    };
    if let Some(e) = &episode_start {
        if e.shape() != [n] {
            return Err(PyValueError::new_err(format!(
                "expected episode_start of shape ({n},), got {}",
                py_shape(e.shape())
            )));
        }
        for (s, x) in starts.iter_mut().zip(e.as_array().iter()) {
            *s |= *x;
        }
    }
    let mut actions = vec![0.0f32; n * width];
    guard(|| py.detach(|| run(&obs_v, &mut states, &starts, &mut actions)))?;
    let codes: Vec<f64> = states.iter().flat_map(encode_state).collect();
    Ok((
        PyArray1::from_vec(py, actions)
            .reshape([n, width])?
            .into_any(),
        PyArray1::from_vec(py, codes)
            .reshape([n, POLICY_STATE_DIM])?
            .into_any(),
    ))
}

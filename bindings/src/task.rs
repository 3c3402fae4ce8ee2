//! The task module's bindings (`tetherfly_core::task`): `task_config`, `task_spec`, the
//! `TaskEnv` class and the task's constants.

use std::sync::{Mutex, MutexGuard};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use tetherfly_core::controller::{Phase, Target};
use tetherfly_core::sensors::SensorParams;
use tetherfly_core::sim::PlantKind;
use tetherfly_core::task::{
    self, ActionMode, EPISODE_OPTION_KEYS, LANDING_METRIC_NAMES, MISSION_OPTION_KEYS,
    ObservationLayout, POLICY_STATE_DIM, REWARD_TERM_NAMES, TASK_IDS, TASK_OPTION_KEYS,
    TaskEnv as CoreTaskEnv, TaskEnvSnapshot, TaskParams, TaskSpec, TerminationCause,
};
use tetherfly_core::telemetry::RENDER_SIGNALS;
use tetherfly_core::tether::TetherParams;
use tetherfly_core::wind::PRESET_NAMES;

use crate::convert::{
    Actions, array, extract_actions, landing_info, optional_seed_arg, parse_json, record_dict,
    seed_arg, to_json, to_py,
};
use crate::errors::{TetherflyError, guard, lock, param_err, task_err};

/// `_core.task_config(task_id, options_json)`: the full TaskParams JSON of a registered id with
/// the keyword options applied, validated.
#[pyfunction]
fn task_config(task_id: &str, options_json: &str) -> PyResult<String> {
    guard(|| {
        let p = task::task_config(task_id, options_json).map_err(|e| param_err(&e))?;
        to_json(&p)
    })
}

fn names_units(names: &[(&str, &str)]) -> (Vec<String>, Vec<String>) {
    names
        .iter()
        .map(|(n, u)| ((*n).to_owned(), (*u).to_owned()))
        .unzip()
}

/// `_core.task_spec(config_json)`: the spaces and limits of a TaskParams JSON, validated,
/// without building an environment.
#[pyfunction]
fn task_spec<'py>(py: Python<'py>, config_json: &str) -> PyResult<Bound<'py, PyDict>> {
    let params: TaskParams = parse_json("TaskParams", config_json)?;
    let s = guard(|| TaskSpec::new(&params).map_err(task_err))?;
    let d = PyDict::new(py);
    d.set_item("kind", to_py(py, &s.kind)?)?;
    d.set_item("action_mode", to_py(py, &s.action_mode)?)?;
    d.set_item("obs_dim", s.obs_dim())?;
    let obs = PyDict::new(py);
    let comps = &s.observation;
    obs.set_item("names", comps.iter().map(|c| c.name).collect::<Vec<_>>())?;
    obs.set_item("units", comps.iter().map(|c| c.unit).collect::<Vec<_>>())?;
    let low: Vec<f32> = comps.iter().map(|c| c.low).collect();
    let high: Vec<f32> = comps.iter().map(|c| c.high).collect();
    obs.set_item("low", PyArray1::from_vec(py, low))?;
    obs.set_item("high", PyArray1::from_vec(py, high))?;
    d.set_item("observation", obs)?;
    let action = PyDict::new(py);
    let (names, units) = names_units(&s.action);
    action.set_item("names", names)?;
    action.set_item("units", units)?;
    action.set_item("low", -1.0f32)?;
    action.set_item("high", 1.0f32)?;
    d.set_item("action", action)?;
    d.set_item("max_episode_steps", s.max_episode_steps)?;
    d.set_item("decision_period_s", s.decision_period_s)?;
    d.set_item("episode_duration_s", s.episode_duration_s)?;
    d.set_item("control_period_s", s.control_period_s)?;
    d.set_item("reward_terms", s.reward_terms.to_vec())?;
    d.set_item("reward_bound", s.reward_bound)?;
    d.set_item("termination_causes", s.termination_causes.to_vec())?;
    d.set_item("phase_names", s.phase_names.to_vec())?;
    d.set_item("reset_phase", s.reset_phase.name())?;
    let targets: Vec<f64> = s.targets_xyz_m.iter().flatten().copied().collect();
    d.set_item("targets_xyz_m", array(py, targets, 3)?)?;
    Ok(d)
}

/// What a viewer needs to draw `env` now: the render signals of the telemetry, the targets
/// and, kept for the renderers written against the earlier keys, `tether_slack_m` (=
/// `slack_length_m`) and `active_zone` (the observation's sign code, +1 p^I, -1 p^II).
pub(crate) fn render_state_dict<'py>(
    py: Python<'py>,
    env: &CoreTaskEnv,
) -> PyResult<Bound<'py, PyDict>> {
    let r = env.telemetry().ok_or_else(|| {
        TetherflyError::new_err("render_state() before the first reset(): call reset() first")
    })?;
    let d = record_dict(py, &r, Some(&RENDER_SIGNALS))?;
    let targets: Vec<f64> = env
        .pattern()
        .targets_xyz_m()
        .iter()
        .flatten()
        .copied()
        .collect();
    d.set_item("targets_xyz_m", array(py, targets, 3)?)?;
    d.set_item("tether_slack_m", r.slack_length_m)?;
    let sign = Target::from_code(r.active_target).map_or(0, |t| t.sign() as i8);
    d.set_item("active_zone", sign)?;
    Ok(d)
}

/// The state of a `TaskEnv` (`get_state()`), opaque: the core's `TaskEnvSnapshot` (its seed
/// sequence, its per-episode options and the episode in progress). In process it holds a copy
/// of the episode (`set_state` copies it back; `copy.deepcopy` keeps the copy); pickled, the
/// episode's log (seed sequence, options, actions), which `set_state` replays bit for bit.
#[pyclass(module = "tetherfly._core", frozen)]
pub(crate) struct TaskState {
    pub(crate) inner: TaskEnvSnapshot,
}

impl TaskState {
    /// The core snapshot of `state`, which must be a `TaskState`; anything else is a
    /// ParameterError naming what it got.
    pub(crate) fn extract(state: &Bound<'_, PyAny>) -> PyResult<TaskEnvSnapshot> {
        match state.cast::<TaskState>() {
            Ok(s) => Ok(s.get().inner.clone()),
            Err(_) => Err(crate::errors::ParameterError::new_err(format!(
                "invalid parameter `state` = {}: allowed a state of get_state() \
                 (tetherfly._core.TaskState)",
                state.get_type().name()?
            ))),
        }
    }
}

#[pymethods]
impl TaskState {
    /// A state from its serialised form (what pickling writes): `state_json` as
    /// `__getstate__` returns it; a ParameterError if it is not one.
    #[new]
    fn new(state_json: &str) -> PyResult<Self> {
        Ok(Self {
            inner: parse_json("TaskState", state_json)?,
        })
    }

    /// Whether the state has an episode (in progress or just ended).
    #[getter]
    fn has_episode(&self) -> bool {
        self.inner.has_episode()
    }

    /// Decisions taken in the state's episode (0 without one).
    #[getter]
    fn steps(&self) -> usize {
        self.inner.episode.as_ref().map_or(0, |e| e.actions.len())
    }

    /// Pickles as `TaskState(json)`: the seed sequence, the options and the episode's log.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((slf.get_type().into_any(), (to_json(&slf.get().inner)?,)))
    }

    /// The serialised form (JSON), as pickling writes it.
    fn to_json(&self) -> PyResult<String> {
        to_json(&self.inner)
    }

    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    /// In process: the same state, the episode's copy kept (a restore without replay).
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        // Frozen and immutable: sharing is copying.
        slf
    }

    fn __repr__(&self) -> String {
        format!(
            "TaskState(has_episode={}, steps={})",
            self.has_episode(),
            self.steps()
        )
    }
}

/// One environment instance (its RNG and its simulation). Pickles as its constructor
/// arguments and its state (`get_state()`): a copy continues the original exactly, mid-episode
/// too; `copy.deepcopy` copies the episode without a replay.
///
/// The core env sits behind a mutex taken without waiting (`errors::lock`): a call while
/// another thread's call runs with the GIL released is a `TetherflyError` saying so.
#[pyclass(module = "tetherfly._core", frozen)]
struct TaskEnv {
    inner: Mutex<CoreTaskEnv>,
    /// The validated parameters (a copy, read without the lock).
    params: TaskParams,
    config: String,
    seed: u64,
}

impl TaskEnv {
    fn build(config_json: &str, seed: u64) -> PyResult<Self> {
        guard(|| {
            let params: TaskParams = parse_json("TaskParams", config_json)?;
            let inner = CoreTaskEnv::new(&params, seed).map_err(task_err)?;
            let config = to_json(inner.params())?;
            Ok(Self {
                params: inner.params().clone(),
                inner: Mutex::new(inner),
                config,
                seed,
            })
        })
    }

    fn env(&self) -> PyResult<MutexGuard<'_, CoreTaskEnv>> {
        lock("TaskEnv", &self.inner)
    }
}

#[pymethods]
impl TaskEnv {
    #[new]
    fn new(config_json: &str, seed: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::build(config_json, seed_arg("seed", seed)?)
    }

    /// Starts a new episode; `seed=None` continues the instance's seed sequence.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let seed = optional_seed_arg("seed", seed)?;
        let mut env = self.env()?;
        let inner = &mut *env;
        guard(|| {
            py.detach(|| inner.reset(seed).map(|_| ()))
                .map_err(task_err)
        })?;
        Ok(PyArray1::from_slice(py, env.observation()))
    }

    /// One decision: (obs, reward, terminated, truncated, info). `action`: shape (3,) (4 with
    /// `coordinated`: the reel speed last), float32
    /// or float64 (or a sequence of floats); NaN or inf is a ValueError quoting it, finite
    /// values outside [-1, 1] are clipped.
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let actions = extract_actions(action, &[task::action_dim(self.params.coordinated)])?;
        let mut env = self.env()?;
        let inner = &mut *env;
        let out = guard(|| {
            py.detach(|| match &actions {
                Actions::F32(a) => inner.step(a),
                Actions::F64(a) => inner.step(a),
            })
            .map_err(task_err)
        })?;
        let obs = PyArray1::from_slice(py, env.observation());
        drop(env);
        let terms = PyDict::new(py);
        for (name, v) in out.terms.named() {
            terms.set_item(name, v)?;
        }
        let info = PyDict::new(py);
        info.set_item("reward_terms", terms)?;
        info.set_item("termination", out.termination.map(|c| c.name()))?;
        info.set_item("t_s", out.t_s)?;
        info.set_item("phase", out.phase.name())?;
        info.set_item("active_target", Target::code(Some(out.active_target)))?;
        info.set_item("twist_turns", out.twist_turns)?;
        // Deprecated: the observation's sign code of the active target (+1 p^I, -1 p^II).
        info.set_item("active_zone", out.active_target.sign() as i8)?;
        // The landing tasks' figures at the episode's end (the core's, from its landing report).
        if out.terminated || out.truncated {
            let env = self.env()?;
            if let Some(m) = env.landing_metrics() {
                info.set_item("is_success", m.landed == Some(1.0))?;
                info.set_item("landing", landing_info(py, &m)?)?;
            }
        }
        (obs, out.reward, out.terminated, out.truncated, info).into_pyobject(py)
    }

    /// (name, unit) of each observation component, in order.
    fn observation_names(&self) -> Vec<(&'static str, &'static str)> {
        task::observation_names(ObservationLayout::of(&self.params))
    }

    fn observation_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_vec(
            py,
            task::observation_low(ObservationLayout::of(&self.params)),
        )
    }

    fn observation_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_vec(
            py,
            task::observation_high(ObservationLayout::of(&self.params)),
        )
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        task::obs_dim(ObservationLayout::of(&self.params))
    }

    /// Decisions per episode before truncation: ceil(episode_duration_s / decision_period_s).
    #[getter]
    fn max_episode_steps(&self) -> u64 {
        self.params.max_episode_steps()
    }

    /// (name, unit) of the three action components (the physical values -1..1 maps to).
    fn action_names(&self) -> Vec<(&'static str, &'static str)> {
        task::action_names(self.params.action_mode, self.params.coordinated)
    }

    /// What a viewer needs to draw the current instant.
    fn render_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        render_state_dict(py, &*self.env()?)
    }

    /// Every telemetry signal now (TELEMETRY_SIGNALS), with the task's guidance.
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = self.env()?.telemetry().ok_or_else(|| {
            TetherflyError::new_err("telemetry() before the first reset(): call reset() first")
        })?;
        record_dict(py, &r, None)
    }

    /// The validated TaskParams JSON.
    fn config(&self) -> String {
        self.config.clone()
    }

    fn __getnewargs__(&self) -> (String, u64) {
        (self.config.clone(), self.seed)
    }

    /// The state (`task::TaskEnvSnapshot`, JSON: the episode as its log).
    fn __getstate__(&self) -> PyResult<String> {
        to_json(&self.env()?.snapshot())
    }

    /// Takes over a state of `__getstate__` (the episode replayed).
    fn __setstate__(&self, py: Python<'_>, state: &str) -> PyResult<()> {
        let snapshot: TaskEnvSnapshot = parse_json("TaskEnv snapshot", state)?;
        let mut env = self.env()?;
        let inner = &mut *env;
        guard(|| py.detach(|| inner.restore(&snapshot)).map_err(task_err))
    }

    /// A copy continuing exactly where this one is (the episode copied, not replayed).
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        let inner = self.env()?.clone();
        Ok(Self {
            inner: Mutex::new(inner),
            params: self.params.clone(),
            config: self.config.clone(),
            seed: self.seed,
        })
    }

    /// The state now: a `TaskState` that `set_state` sets back exactly (see `TaskState`).
    fn get_state(&self) -> PyResult<TaskState> {
        Ok(TaskState {
            inner: self.env()?.snapshot(),
        })
    }

    /// Sets a `get_state()` state back: what follows is bit for bit what followed it. A state
    /// of another configuration, model version or format, or anything but a `TaskState`, is a
    /// ParameterError (this env unchanged).
    fn set_state(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let snapshot = TaskState::extract(state)?;
        let mut env = self.env()?;
        let inner = &mut *env;
        guard(|| py.detach(|| inner.restore(&snapshot)).map_err(task_err))
    }

    /// Sets the per-episode options of the next resets (until set again): a JSON object of
    /// `EPISODE_OPTION_KEYS` (`{}`: the constructor's), validated as the constructor's
    /// options (a ParameterError naming the field; an option that cannot change per episode
    /// is refused by name). The episode in progress is not changed.
    fn set_episode_options(&self, options_json: &str) -> PyResult<()> {
        let mut env = self.env()?;
        guard(|| env.set_episode_options(options_json).map_err(task_err))
    }

    /// The per-episode options in effect for the next resets (JSON).
    fn episode_options(&self) -> PyResult<String> {
        to_json(self.env()?.episode_options())
    }

    /// The parameters of the episode in progress (TaskParams JSON): `config()` with the
    /// per-episode options of its reset.
    fn episode_config(&self) -> PyResult<String> {
        to_json(self.env()?.episode_params())
    }

    fn __repr__(&self) -> String {
        let p = &self.params;
        format!(
            "TaskEnv(kind={:?}, action_mode={:?}, obs_dim={}, seed={})",
            p.kind,
            p.action_mode,
            task::obs_dim(ObservationLayout::of(p)),
            self.seed
        )
    }
}

/// The fields of `value` that differ from `default`'s, as a dict: a partial override.
fn override_of<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
    default: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let (v, d) = (serde_json::to_value(value), serde_json::to_value(default));
    let (Ok(serde_json::Value::Object(v)), Ok(serde_json::Value::Object(d))) = (v, d) else {
        return Err(TetherflyError::new_err("not a struct"));
    };
    let diff: serde_json::Map<_, _> = v.into_iter().filter(|(k, x)| d.get(k) != Some(x)).collect();
    crate::convert::json_to_py(py, &serde_json::Value::Object(diff))
}

/// Registers the task's functions, class and constants.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(task_config, m)?)?;
    m.add_function(wrap_pyfunction!(task_spec, m)?)?;
    m.add_class::<TaskEnv>()?;
    m.add_class::<TaskState>()?;
    m.add("TASK_IDS", TASK_IDS.to_vec())?;
    m.add("TASK_OPTION_KEYS", TASK_OPTION_KEYS.to_vec())?;
    m.add("EPISODE_OPTION_KEYS", EPISODE_OPTION_KEYS.to_vec())?;
    m.add("MISSION_OPTION_KEYS", MISSION_OPTION_KEYS.to_vec())?;
    m.add("REWARD_TERM_NAMES", REWARD_TERM_NAMES.to_vec())?;
    m.add("TERMINATION_CAUSES", TerminationCause::NAMES.to_vec())?;
    m.add("PHASE_NAMES", Phase::ALL.map(Phase::name).to_vec())?;
    m.add("ACTION_MODES", ActionMode::NAMES.to_vec())?;
    m.add("PLANTS", PlantKind::NAMES.to_vec())?;
    m.add("WIND_PRESETS", PRESET_NAMES.to_vec())?;
    m.add("SENSOR_PRESETS", SensorParams::PRESET_NAMES.to_vec())?;
    m.add("POLICY_STATE_DIM", POLICY_STATE_DIM)?;
    m.add("LANDING_METRIC_NAMES", LANDING_METRIC_NAMES.to_vec())?;
    let steps = PyDict::new(py);
    for id in TASK_IDS {
        let p = TaskParams::for_id(id).map_err(|e| param_err(&e))?;
        steps.set_item(id, p.max_episode_steps())?;
    }
    m.add("DEFAULT_MAX_EPISODE_STEPS", steps)?;
    let tethers = PyDict::new(py);
    tethers.set_item(
        "2mm",
        override_of(py, &TetherParams::two_mm(), &TetherParams::default())?,
    )?;
    m.add("TETHER_PRESETS", tethers)?;
    Ok(())
}

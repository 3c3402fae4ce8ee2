//! The mission's bindings (`tetherfly_core::mission`, with its telemetry and metrics):
//! `mission_config`, `simulate` and the schema constants.

use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use tetherfly_core::controller::Phase;
use tetherfly_core::landing::{CycleParams, run_cycle};
use tetherfly_core::metrics::FlightMetrics;
use tetherfly_core::mission::{MissionParams, run_mission};
use tetherfly_core::task;
use tetherfly_core::telemetry::{LINE_SIGNAL, RENDER_SIGNALS, line_columns};

use crate::convert::{
    columns_dict, json_to_py, parse_json, seed_arg, signal_dict, signals_list, to_json, to_py,
};
use crate::errors::{SimulationError, core_err, guard, param_err};

/// `_core.mission_config(options_json)`: the full MissionParams JSON with simulate()'s options.
#[pyfunction]
fn mission_config(options_json: &str) -> PyResult<String> {
    guard(|| {
        let p = task::mission_config(options_json).map_err(|e| param_err(&e))?;
        to_json(&p)
    })
}

/// `_core.simulate(config_json, seed)`: the paper's mission in closed loop, recorded at 50 Hz.
#[pyfunction]
fn simulate<'py>(
    py: Python<'py>,
    config_json: &str,
    seed: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let seed = seed_arg("seed", seed)?;
    let params: MissionParams = parse_json("MissionParams", config_json)?;
    let (log, metrics) = guard(|| {
        py.detach(|| {
            run_mission(&params, seed).map(|log| {
                let m = FlightMetrics::from_log(&log);
                (log, m)
            })
        })
        .map_err(core_err)
    })?;
    log_dict(py, &log, &metrics)
}

/// The recorded mission as `simulate()` returns it: columns, phase names, events, metrics.
fn log_dict<'py>(
    py: Python<'py>,
    log: &tetherfly_core::mission::MissionLog,
    metrics: &FlightMetrics,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("columns", columns_dict(py, &log.records)?)?;
    // The lumped line's polylines (N, k, 3), NaN-padded; None for the quasi-static rungs.
    if log.lines.is_empty() {
        out.set_item(LINE_SIGNAL.name, py.None())?;
    } else {
        let (k, values) = line_columns(&log.lines);
        let n = log.lines.len();
        let lines = numpy::PyArray1::from_vec(py, values).reshape([n, k, 3])?;
        out.set_item(LINE_SIGNAL.name, lines)?;
    }
    out.set_item("phase_names", Phase::ALL.map(Phase::name).to_vec())?;
    // Events flattened: the plant's, then the controller's.
    let mut events = serde_json::to_value(log.events.plant)
        .map_err(|e| SimulationError::new_err(e.to_string()))?;
    if let Value::Object(m) = &mut events {
        let e = &log.events;
        for (k, v) in [
            ("takeoff_detected_s", e.takeoff_detected_s),
            ("safe_altitude_s", e.safe_altitude_s),
            ("figure_eight_s", e.figure_eight_s),
        ] {
            m.insert(k.to_owned(), v.map_or(Value::Null, Value::from));
        }
    }
    out.set_item("events", json_to_py(py, &events)?)?;
    out.set_item("metrics", to_py(py, metrics)?)?;
    Ok(out)
}

/// `_core.simulate_cycle(config_json, seed, landing_order_after_s)`: the whole cycle with a
/// landing (`tetherfly_core::landing`): the mission `config_json` (a MissionParams) flown by the
/// paper's controller, the landing order at the first switch to p^I after
/// `landing_order_after_s`, the reference landing controller to the latch. As `simulate`, plus
/// `"landing"`: the landing report.
#[pyfunction]
fn simulate_cycle<'py>(
    py: Python<'py>,
    config_json: &str,
    seed: &Bound<'py, PyAny>,
    landing_order_after_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let seed = seed_arg("seed", seed)?;
    let mission: MissionParams = parse_json("MissionParams", config_json)?;
    let params = CycleParams {
        mission,
        landing_order_after_s,
        ..CycleParams::default()
    };
    guard(|| params.validate().map_err(|e| param_err(&e)))?;
    let (cycle, metrics) = guard(|| {
        py.detach(|| {
            run_cycle(&params, seed).map(|c| {
                let m = FlightMetrics::from_log(&c.log);
                (c, m)
            })
        })
        .map_err(core_err)
    })?;
    let out = log_dict(py, &cycle.log, &metrics)?;
    out.set_item("landing", to_py(py, &cycle.landing)?)?;
    Ok(out)
}

/// The names of the flight metrics, sorted (the keys of `simulate()["metrics"]` and of an
/// episode summary's `metrics`).
fn metric_names() -> PyResult<Vec<String>> {
    match serde_json::to_value(FlightMetrics::default()) {
        Ok(Value::Object(m)) => Ok(m.keys().cloned().collect()),
        _ => Err(SimulationError::new_err("FlightMetrics is not a struct")),
    }
}

/// Registers the mission's functions and the schema constants.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(mission_config, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_cycle, m)?)?;
    m.add("TELEMETRY_SIGNALS", signals_list(py)?)?;
    m.add("LINE_SIGNAL", signal_dict(py, &LINE_SIGNAL)?)?;
    m.add("RENDER_SIGNALS", RENDER_SIGNALS.to_vec())?;
    m.add("FLIGHT_METRIC_NAMES", metric_names()?)?;
    m.add("MODEL_VERSION", tetherfly_core::MODEL_VERSION)?;
    Ok(())
}

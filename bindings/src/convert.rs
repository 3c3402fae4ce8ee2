//! Conversions between Python objects and the core's types: JSON configurations, numpy arrays
//! (with their shape checks), actions in the caller's dtype, the telemetry schema's records
//! and columns, and the ended episodes' summaries and landing figures as dicts.

use numpy::{Element, PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList};
use serde_json::Value;
use tetherfly_core::telemetry::{Record, SIGNALS, Shape, Signal};

use crate::errors::{ParameterError, SimulationError};

pub(crate) fn parse_json<T: for<'de> serde::Deserialize<'de>>(
    what: &str,
    json: &str,
) -> PyResult<T> {
    serde_json::from_str(json)
        .map_err(|e| ParameterError::new_err(format!("invalid {what} JSON: {e}")))
}

pub(crate) fn to_json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| SimulationError::new_err(format!("serialisation: {e}")))
}

/// A serialisable value as the natural Python object, through its JSON form.
pub(crate) fn to_py<'py, T: serde::Serialize>(
    py: Python<'py>,
    v: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(v).map_err(|e| SimulationError::new_err(e.to_string()))?;
    json_to_py(py, &json)
}

/// A JSON value as the natural Python object (dict, list, float, int, bool, str, None).
pub(crate) fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, None, Some(f)) => f.into_pyobject(py)?.into_any(),
            (None, None, None) => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// An integer argument within `[lo, hi]`: a Python int or a numpy integer (not a bool);
/// anything else, or an int outside the range however large, is a `ParameterError` naming
/// `field`, the value and `allowed`.
pub(crate) fn int_arg(
    field: &str,
    obj: &Bound<'_, PyAny>,
    lo: u64,
    hi: u64,
    allowed: &str,
) -> PyResult<u64> {
    let value = (!obj.is_instance_of::<PyBool>())
        .then(|| obj.extract::<u64>().ok())
        .flatten()
        .filter(|v| (lo..=hi).contains(v));
    value.ok_or_else(|| {
        let shown = obj
            .repr()
            .map_or_else(|_| "?".to_owned(), |r| r.to_string());
        ParameterError::new_err(format!(
            "invalid parameter `{field}` = {shown}: allowed {allowed}"
        ))
    })
}

/// A seed: an int in [0, 2**64 - 1] (a `ParameterError` naming `field` otherwise).
pub(crate) fn seed_arg(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    int_arg(field, obj, 0, u64::MAX, "an int in [0, 2**64 - 1]")
}

/// An optional seed (None, or as [`seed_arg`]).
pub(crate) fn optional_seed_arg(
    field: &str,
    obj: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<u64>> {
    obj.filter(|o| !o.is_none())
        .map(|o| seed_arg(field, o))
        .transpose()
}

/// A shape as Python prints it: `(3,)`, `(2, 3)`.
pub(crate) fn py_shape(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A float64 array of `rows` rows of `width` values (1-D for width 1).
pub(crate) fn array<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    width: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let rows = data.len() / width.max(1);
    let a = PyArray1::from_vec(py, data);
    Ok(if width == 1 {
        a.into_any()
    } else {
        a.reshape([rows, width])?.into_any()
    })
}

/// An optional (n,) array argument, copied after its shape check.
pub(crate) fn vector_arg<T: Element + Copy>(
    what: &str,
    arr: Option<&PyReadonlyArrayDyn<'_, T>>,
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

/// An action argument, kept in the caller's float type so that the core checks the values
/// themselves ([`tetherfly_core::task::check_action`]).
pub(crate) enum Actions {
    F32(Vec<f32>),
    F64(Vec<f64>),
}

/// `obj` as actions of `shape`: a float32 or float64 numpy array, or (for a single action) a
/// sequence of floats. A wrong shape or type is a `ValueError` naming what was expected.
pub(crate) fn extract_actions(obj: &Bound<'_, PyAny>, shape: &[usize]) -> PyResult<Actions> {
    let expected = py_shape(shape);
    let check = |got: &[usize]| {
        if got == shape {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!(
                "expected action{} of shape {expected}, got {}",
                if shape.len() > 1 { "s" } else { "" },
                py_shape(got)
            )))
        }
    };
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f32>>() {
        check(a.shape())?;
        Ok(Actions::F32(a.as_array().iter().copied().collect()))
    } else if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f64>>() {
        check(a.shape())?;
        Ok(Actions::F64(a.as_array().iter().copied().collect()))
    } else if let (1, Ok(v)) = (shape.len(), obj.extract::<Vec<f64>>()) {
        check(&[v.len()])?;
        Ok(Actions::F64(v))
    } else {
        Err(PyValueError::new_err(format!(
            "expected actions of shape {expected} as a float32 or float64 array, got {}",
            obj.get_type().name()?
        )))
    }
}

/// One signal's value of a record: a float, or a float64 (3,) array for a vector.
fn value<'py>(py: Python<'py>, s: &Signal, v: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    Ok(match s.shape {
        Shape::Scalar => v[0].into_pyobject(py)?.into_any(),
        Shape::Xyz | Shape::Points => PyArray1::from_slice(py, v).into_any(),
    })
}

/// The signals named in `names` (all if `None`) of a record, as a dict.
pub(crate) fn record_dict<'py>(
    py: Python<'py>,
    r: &Record,
    names: Option<&[&str]>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mut result = Ok(());
    r.for_each_value(|i, v| {
        let s = &SIGNALS[i];
        if result.is_ok() && names.is_none_or(|n| n.contains(&s.name)) {
            result = value(py, s, v).and_then(|x| d.set_item(s.name, x));
        }
    });
    result.map(|()| d)
}

/// Records as a dict of float64 columns, (N,) or (N, 3), by signal name.
pub(crate) fn columns_dict<'py>(
    py: Python<'py>,
    records: &[Record],
) -> PyResult<Bound<'py, PyDict>> {
    let cols = PyDict::new(py);
    for (s, data) in SIGNALS
        .iter()
        .zip(tetherfly_core::telemetry::columns(records))
    {
        cols.set_item(s.name, array(py, data, s.shape.width())?)?;
    }
    Ok(cols)
}

/// A declared signal as a dict (name, unit, shape, kind, doc, components); the shape is
/// `()`, `(3,)` or `("k", 3)` (a polyline of k points).
pub(crate) fn signal_dict<'py>(py: Python<'py>, s: &Signal) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", s.name)?;
    d.set_item("unit", s.unit)?;
    let shape: Bound<'py, PyAny> = match s.shape {
        Shape::Scalar => ().into_pyobject(py)?.into_any(),
        Shape::Xyz => (3,).into_pyobject(py)?.into_any(),
        Shape::Points => ("k", 3).into_pyobject(py)?.into_any(),
    };
    d.set_item("shape", shape)?;
    d.set_item("kind", to_py(py, &s.kind)?)?;
    d.set_item("doc", s.doc)?;
    d.set_item("components", s.component_names())?;
    Ok(d)
}

/// The telemetry schema as a list of dicts (`signal_dict`).
pub(crate) fn signals_list<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let items = SIGNALS
        .iter()
        .map(|s| signal_dict(py, s))
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}

/// A landing task's metrics as the step info's `landing` dict: `outcome` and `cause` (str or
/// None), then every numeric metric of `LANDING_METRIC_NAMES` as a float (NaN where the episode
/// did not get there: one type per key, as vector envs stack them).
pub(crate) fn landing_info<'py>(
    py: Python<'py>,
    m: &tetherfly_core::task::LandingMetrics,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let d = pyo3::types::PyDict::new(py);
    d.set_item("outcome", m.outcome)?;
    d.set_item("cause", m.cause.as_deref())?;
    let names = tetherfly_core::task::LANDING_METRIC_NAMES;
    for (name, v) in names.iter().zip(m.values()) {
        d.set_item(*name, v.unwrap_or(f64::NAN))?;
    }
    Ok(d)
}

/// An ended episode's summary as a dict (`BatchEnv.take_episodes`).
pub(crate) fn episode_dict<'py>(
    py: Python<'py>,
    e: &tetherfly_core::batch::EpisodeSummary,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("env_index", e.env_index)?;
    d.set_item("reset_seed", e.reset_seed)?;
    d.set_item("episode_seed", e.episode_seed)?;
    d.set_item("steps", e.steps)?;
    d.set_item("return", e.episode_return)?;
    d.set_item("terminated", e.terminated)?;
    d.set_item("truncated", e.truncated)?;
    d.set_item("termination", e.termination.map(|c| c.name()))?;
    d.set_item("success", e.success())?;
    d.set_item("start_s", e.start_s)?;
    d.set_item("end_s", e.end_s)?;
    d.set_item("metrics", to_py(py, &e.metrics)?)?;
    let landing = e
        .landing
        .as_ref()
        .map(|m| landing_info(py, m))
        .transpose()?;
    d.set_item("landing", landing)?;
    Ok(d)
}

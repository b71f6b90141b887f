//! Rust errors as Python exceptions, with the crates' one-line messages unchanged.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyErr;
use std::fmt::Display;

/// Bad input (a scene, a name, a config value): `ValueError` with `e`'s message.
pub(crate) fn value_error(e: impl Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Something that is not the caller's input (I/O, a misuse of a driven episode):
/// `RuntimeError` with `e`'s message.
pub(crate) fn runtime_error(e: impl Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A simulation config from its JSON override text (any subset of the fields), or the
/// default for `None`.
pub(crate) fn config(json: Option<&str>) -> pyo3::PyResult<declutter_sim::SimConfig> {
    match json {
        None => Ok(declutter_sim::SimConfig::default()),
        Some(text) => declutter_sim::SimConfig::from_json(text).map_err(value_error),
    }
}

/// A planner by its command-line name (`min-rearrange`, `baseline`, `exact`, `resilient`).
pub(crate) fn planner(name: &str) -> pyo3::PyResult<declutter_plan::PlannerKind> {
    name.parse().map_err(value_error)
}

/// A motion by name (`routed`, `paper`).
pub(crate) fn motion(name: &str) -> pyo3::PyResult<declutter_sim::Motion> {
    match name {
        "routed" => Ok(declutter_sim::Motion::Routed),
        "paper" => Ok(declutter_sim::Motion::Paper),
        other => Err(value_error(format!(
            "unknown motion '{other}' (expected 'routed' or 'paper')"
        ))),
    }
}

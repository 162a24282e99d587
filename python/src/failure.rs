//! Errors on their way to Python, and the guard that keeps Rust panics out of it.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

/// Why a call failed, by the Python exception it becomes.
#[derive(Debug)]
pub enum Failure {
    /// A bad value (`ValueError`): out of range, unknown name, invalid scenario.
    Value(String),
    /// A bad type (`TypeError`).
    Type(String),
    /// Something that should not happen (`RuntimeError`).
    Runtime(String),
    /// An exception raised by Python itself (a conversion), passed on as it is.
    Python(PyErr),
}

impl Failure {
    /// A scenario that cannot be resolved: `ValueError`, or `TypeError` for a value of the
    /// wrong type in a scenario table. `name` is the name or path given, if any.
    pub fn scenario(e: &rig_sim::ConfigError, name: Option<&str>) -> Self {
        let text = match (e, name) {
            (rig_sim::ConfigError::UnknownScenario { .. }, Some(n)) => {
                format!("scenario = {n:?}: {e}")
            }
            (_, Some(n)) => format!("scenario = {n:?}: {e}"),
            (_, None) => e.to_string(),
        };
        match e {
            rig_sim::ConfigError::Toml { message, .. } if message.contains("invalid type") => {
                Self::Type(text)
            }
            _ => Self::Value(text),
        }
    }
}

impl From<PyErr> for Failure {
    fn from(e: PyErr) -> Self {
        Self::Python(e)
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> Self {
        match f {
            Failure::Value(m) => PyValueError::new_err(m),
            Failure::Type(m) => PyTypeError::new_err(m),
            Failure::Runtime(m) => PyRuntimeError::new_err(m),
            Failure::Python(e) => e,
        }
    }
}

/// The message of a panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_string())
}

/// A panic as the `RuntimeError` Python sees.
fn panic_error(payload: &(dyn Any + Send)) -> PyErr {
    PyRuntimeError::new_err(format!(
        "internal error in absrig (a Rust panic; please report it): {}",
        panic_message(payload)
    ))
}

/// Run `work` holding the GIL, turning a panic into a `RuntimeError`.
pub fn guarded<T>(work: impl FnOnce() -> Result<T, Failure>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(work)) {
        Ok(result) => result.map_err(PyErr::from),
        Err(payload) => Err(panic_error(payload.as_ref())),
    }
}

/// Run `work` with the GIL released (other Python threads run meanwhile), turning a panic
/// into a `RuntimeError`.
pub fn guarded_detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, Failure> + Send,
) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(work))) {
        Ok(result) => result.map_err(PyErr::from),
        Err(payload) => Err(panic_error(payload.as_ref())),
    }
}

//! Values between Python and the reports (JSON) and scenarios (TOML).

use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::ScenarioSpec;
use crate::failure::Failure;

/// A TOML value as a Python object (tables as dicts, arrays as lists).
fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> Result<Bound<'py, PyAny>, Failure> {
    use toml::Value;
    Ok(match v {
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Integer(i) => i.into_bound_py_any(py)?,
        Value::Float(f) => f.into_bound_py_any(py)?,
        Value::Boolean(b) => b.into_bound_py_any(py)?,
        Value::Datetime(d) => d.to_string().into_bound_py_any(py)?,
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(toml_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Table(t) => toml_table_to_py(py, t)?.into_any(),
    })
}

/// A TOML table as a dict.
pub fn toml_table_to_py<'py>(
    py: Python<'py>,
    t: &toml::Table,
) -> Result<Bound<'py, PyDict>, Failure> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, toml_to_py(py, v)?)?;
    }
    Ok(d)
}

/// `repr(obj)` and its type's name, for messages.
fn describe(obj: &Bound<'_, PyAny>) -> String {
    let repr = obj
        .repr()
        .map_or_else(|_| "?".to_string(), |r| r.to_string());
    let ty = obj
        .get_type()
        .name()
        .map_or_else(|_| "?".to_string(), |n| n.to_string());
    format!("{repr} ({ty})")
}

/// How deep a scenario table may nest (a scenario file nests 4 levels at most: the limit
/// only stops unbounded input before it costs a deep recursion).
pub const MAX_DEPTH: usize = 64;

/// A Python value of a scenario table as TOML, `path` naming it (`scenario['road']`),
/// `depth` levels below the table's top.
fn py_to_toml(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> Result<toml::Value, Failure> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            Failure::Value(format!("{path} = {}: integer out of range", describe(obj)))
        });
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    let nests = obj.is_instance_of::<PyDict>()
        || obj.is_instance_of::<PyList>()
        || obj.is_instance_of::<PyTuple>();
    if nests && depth >= MAX_DEPTH {
        return Err(Failure::Value(format!(
            "{path}: nested deeper than {MAX_DEPTH} levels (a scenario table nests 4 at most)"
        )));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return py_dict_to_toml(d, path, depth + 1).map(toml::Value::Table);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            items.push(py_to_toml(&item?, &format!("{path}[{i}]"), depth + 1)?);
        }
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars: integers have __index__, floats __float__
    if obj.hasattr("__index__")?
        && let Ok(i) = obj.extract::<i64>()
    {
        return Ok(toml::Value::Integer(i));
    }
    if obj.hasattr("__float__")?
        && let Ok(f) = obj.extract::<f64>()
    {
        return Ok(toml::Value::Float(f));
    }
    Err(Failure::Type(format!(
        "{path} = {}: expected a number, a string, a bool, a list or a dict",
        describe(obj)
    )))
}

/// A dict of a scenario table as a TOML table (`depth` levels below the top); keys must be
/// strings.
fn py_dict_to_toml(
    d: &Bound<'_, PyDict>,
    path: &str,
    depth: usize,
) -> Result<toml::Table, Failure> {
    let mut table = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| Failure::Type(format!("{path}: key {} is not a string", describe(&k))))?;
        let value = py_to_toml(&v, &format!("{path}[{key:?}]"), depth)?;
        table.insert(key, value);
    }
    Ok(table)
}

/// `scenario` as given to `simulate`, `estimate`, `compare`: a name or path (`str`), or a
/// dict with the TOML schema.
pub fn scenario_spec(scenario: &Bound<'_, PyAny>) -> Result<ScenarioSpec, Failure> {
    if let Ok(name) = scenario.cast::<PyString>() {
        return Ok(ScenarioSpec::Name(name.to_str()?.to_string()));
    }
    if let Ok(d) = scenario.cast::<PyDict>() {
        return py_dict_to_toml(d, "scenario", 0).map(ScenarioSpec::Table);
    }
    Err(Failure::Type(format!(
        "scenario = {}: expected a built-in scenario name, a path to a TOML file or a dict",
        describe(scenario)
    )))
}

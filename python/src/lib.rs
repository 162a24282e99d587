//! # `absrig._native`: the compiled half of the Python package `absrig`
//!
//! Thin wrappers over the workspace's crates, with nothing of pyo3 in them: a closed-loop
//! run is `rig_loop::ClosedLoop` with an observer that gathers every column of
//! `rig_loop::fields::FIELDS`, its summary is the `absrig run --json` report
//! (`studies::run::RunReport`), the open-loop estimation is `studies::estimate`, the
//! scorecard `studies::compare`, the
//! friction curve `lugre::steady_state_mu` and `lugre::find_peak`. The Python layer
//! (`python/absrig/*.py`) checks argument types, broadcasts arrays and merges overrides; this
//! module checks values again, so nothing invalid reaches the engine either way.
//!
//! Every function that runs for long releases the GIL (`Python::detach`), and every call is
//! guarded by `std::panic::catch_unwind`: a Rust panic becomes a `RuntimeError`, never
//! pyo3's `PanicException` (a `BaseException`, which `except Exception` does not catch).
#![deny(missing_docs)]

mod columns;
mod contenders;
mod convert;
mod failure;
mod law;

use lugre::{ALPHA_MAX, ALPHA_MIN, LugreParams, RoadPreset};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rig_loop::fields::{FIELDS, FieldType, Group};
use rig_sim::{BUILTIN_SCENARIOS, Scenario};
use studies::estimate::EstimateSettings;
use studies::{MeasureArg, ModelArg, SPEED_KMH_MAX, SPEED_KMH_MIN};

use crate::columns::ColumnSink;
use crate::contenders::ControllerArg;
use crate::convert::{scenario_spec, toml_table_to_py};
use crate::failure::{Failure, guarded, guarded_detached};

/// A scenario as Python gives it: a built-in name or a TOML path, or a table with the TOML
/// schema (`rig_sim::scenario`).
#[derive(Debug, Clone)]
enum ScenarioSpec {
    /// `Scenario::resolve`: a built-in name, else a file.
    Name(String),
    /// A table with the schema of a scenario file.
    Table(toml::Table),
}

impl ScenarioSpec {
    /// The scenario, validated as the command line validates a file.
    fn resolve(self) -> Result<Scenario, Failure> {
        match self {
            Self::Name(name) => {
                Scenario::resolve(&name).map_err(|e| Failure::scenario(&e, Some(&name)))
            }
            Self::Table(mut table) => {
                if table.contains_key("rig_file") {
                    return Err(Failure::Value(
                        "scenario['rig_file']: only a scenario file may name a rig file; give \
                         the rig's parameters as scenario['plant'] instead"
                            .into(),
                    ));
                }
                table
                    .entry("name")
                    .or_insert_with(|| toml::Value::String("custom".into()));
                let text = toml::to_string(&table).map_err(|e| {
                    Failure::Value(format!("scenario: cannot be written as TOML: {e}"))
                })?;
                Scenario::from_toml_str(&text, "scenario (the dict, as TOML)", true)
                    .map_err(|e| Failure::scenario(&e, None))
            }
        }
    }
}

/// A value in `[lo, hi]`, else a `ValueError` naming the argument and the value.
fn in_range(name: &str, value: f64, lo: f64, hi: f64) -> Result<f64, Failure> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(Failure::Value(format!(
            "{name} = {}: must be a finite number in [{}, {}]",
            rig_loop::fmt::number(value),
            rig_loop::fmt::number(lo),
            rig_loop::fmt::number(hi)
        )))
    }
}

/// What a run hands back to Python: the columns, the report (JSON text, exactly as the
/// command line prints it with `--json`), the events, the warnings.
type RunOutput<'py> = (Bound<'py, PyDict>, String, Bound<'py, PyList>, Vec<String>);

/// Run one closed-loop stop, as `absrig run` does, and gather every telemetry column.
///
/// `scenario`: a built-in name, a TOML path or a dict with the TOML schema; `controller`:
/// a controller name, `None` for the scenario's `controller` key, else `gs`, or a Python law
/// (an object with `command(obs)`, module `law`); `mcap`: a path for the run's MCAP log;
/// `realtime`: pace the run to the wall clock (the summary's `realtime` counts the deadline
/// misses, a law that overruns the period among them).
///
/// Returns `(columns, summary, events, warnings)`: a dict of 1-D numpy arrays, one per field
/// of `fields()` (one element per 1 ms tick), the `absrig run --json` report as JSON text,
/// the run's events (dicts), and the caveats found before the run. An exception raised by a
/// law stops the run after its tick (the log finished) and is raised here with a note naming
/// the tick.
#[pyfunction]
#[pyo3(signature = (scenario, controller=None, mcap=None, realtime=false))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    controller: Option<&Bound<'py, PyAny>>,
    mcap: Option<std::path::PathBuf>,
    realtime: bool,
) -> PyResult<RunOutput<'py>> {
    let spec = guarded(|| scenario_spec(scenario))?;
    let controller = guarded(|| ControllerArg::of(controller, "controller"))?;
    let origin = match &spec {
        ScenarioSpec::Name(n) => Some(n.clone()),
        ScenarioSpec::Table(_) => None,
    };
    let pacing = if realtime {
        rig_loop::Pacing::WallClock
    } else {
        rig_loop::Pacing::AsFastAsPossible
    };
    let (report, sink, warnings, failure) = guarded_detached(py, move || {
        let scenario = spec.resolve()?;
        let log = mcap.map(|path| contenders::LogRequest { path, origin });
        let run = contenders::run(scenario, controller, pacing, log)?;
        let report = serde_json::to_string(&run.report)
            .map_err(|e| Failure::Runtime(format!("the run's report: {e}")))?;
        Ok((report, run.columns, run.warnings, run.failure))
    })?;
    if let Some(e) = failure {
        return Err(e);
    }
    guarded(|| {
        let (columns, events) = sink.into_py(py)?;
        Ok((columns, report, events, warnings))
    })
}

/// The open-loop estimation of `absrig estimate` (Fig. 3): constant brake duty, the road
/// estimator on the simulated encoders.
///
/// `duty` in [0, 1]; `measure` `"both"` or `"upper"`; `model` `"lumped"` or
/// `"point-contact"`; `initial_alpha` in [0.05, 2]; `None` takes the scenario's
/// `[estimator]` table, else the defaults (both, lumped, 0.5).
///
/// Returns `(columns, report, events, warnings)` as `simulate` does; the report is the
/// `absrig estimate --json` object, the warnings those `absrig estimate` says on stderr.
#[pyfunction]
#[pyo3(signature = (scenario, duty, measure=None, model=None, initial_alpha=None))]
fn estimate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    duty: f64,
    measure: Option<String>,
    model: Option<String>,
    initial_alpha: Option<f64>,
) -> PyResult<RunOutput<'py>> {
    let spec = guarded(|| scenario_spec(scenario))?;
    let settings = guarded(|| {
        let measure = match measure.as_deref() {
            None => None,
            Some("both") => Some(MeasureArg::Both),
            Some("upper") => Some(MeasureArg::Upper),
            Some(other) => {
                return Err(Failure::Value(format!(
                    "measure = {other:?}: use \"both\" or \"upper\""
                )));
            }
        };
        let model = match model.as_deref() {
            None => None,
            Some("lumped") => Some(ModelArg::Lumped),
            Some("point-contact") => Some(ModelArg::PointContact),
            Some(other) => {
                return Err(Failure::Value(format!(
                    "model = {other:?}: use \"lumped\" or \"point-contact\""
                )));
            }
        };
        Ok(EstimateSettings {
            duty: in_range("duty", duty, 0.0, 1.0)?,
            measure,
            model,
            initial_alpha: initial_alpha
                .map(|a| in_range("initial_alpha", a, ALPHA_MIN, ALPHA_MAX))
                .transpose()?,
        })
    })?;
    let (report, sink, warnings) = guarded_detached(py, move || {
        let scenario = spec.resolve()?;
        let mut sink = ColumnSink::new();
        let report = studies::estimate::run_scenario(&scenario, &settings, &mut sink)
            .map_err(|e| Failure::Value(studies::error_chain(&e)))?;
        let json = serde_json::to_string(&report)
            .map_err(|e| Failure::Runtime(format!("the estimate's report: {e}")))?;
        Ok((json, sink, report.warnings))
    })?;
    guarded(|| {
        let (columns, events) = sink.into_py(py)?;
        Ok((columns, report, events, warnings))
    })
}

/// The scorecard of `absrig compare --json` (JSON text): every controller on each scenario
/// (a list of names, paths or dicts; `None` for the five built-in scenarios). `controllers`:
/// names and Python laws mixed (`None`: the six built-ins); each law is copied for each run.
#[pyfunction]
#[pyo3(signature = (scenarios=None, controllers=None))]
fn compare<'py>(
    py: Python<'py>,
    scenarios: Option<Vec<Bound<'py, PyAny>>>,
    controllers: Option<Vec<Bound<'py, PyAny>>>,
) -> PyResult<String> {
    let specs = guarded(|| {
        scenarios
            .map(|list| {
                list.iter()
                    .map(scenario_spec)
                    .collect::<Result<Vec<_>, _>>()
            })
            .transpose()
    })?;
    let failures = law::FailureSlot::default();
    let contenders = guarded(|| contender_list(py, controllers.as_deref(), &failures))?;
    let report = guarded_detached(py, move || {
        let scenarios = match specs {
            None => studies::compare::builtin_scenarios(),
            Some(specs) => specs
                .into_iter()
                .map(ScenarioSpec::resolve)
                .collect::<Result<Vec<_>, _>>()?,
        };
        let contenders = contenders.unwrap_or_else(studies::Contender::builtins);
        let report = studies::compare::run(&scenarios, &contenders)
            .map_err(|e| Failure::Value(studies::error_chain(&e)))?;
        serde_json::to_string(&report)
            .map_err(|e| Failure::Runtime(format!("the scorecard's report: {e}")))
    })?;
    raise_first(&failures)?;
    Ok(report)
}

/// The contenders of a `controllers` list (names and laws), `None` for `None`.
fn contender_list(
    py: Python<'_>,
    controllers: Option<&[Bound<'_, PyAny>]>,
    failures: &law::FailureSlot,
) -> Result<Option<Vec<studies::Contender>>, Failure> {
    controllers
        .map(|list| {
            list.iter()
                .enumerate()
                .map(|(i, c)| {
                    ControllerArg::of(Some(c), &format!("controllers[{i}]"))?
                        .contender(py, failures)
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .transpose()
}

/// The first exception a law's copies raised, raised here.
fn raise_first(failures: &law::FailureSlot) -> PyResult<()> {
    let first = failures
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .take();
    first.map_or(Ok(()), Err)
}

/// The conformance check of a Python law (`studies::conformance`): the report as JSON text.
/// The law is copied (`copy.deepcopy`) for each run and each check.
#[pyfunction]
fn check_law<'py>(py: Python<'py>, law: &Bound<'py, PyAny>) -> PyResult<String> {
    let failures = law::FailureSlot::default();
    let contender = guarded(|| ControllerArg::of(Some(law), "law")?.contender(py, &failures))?;
    let report = guarded_detached(py, move || {
        let studies::Contender::Law(factory) = contender else {
            return Err(Failure::Value(
                "law: a built-in's name; the conformance check takes a law object".into(),
            ));
        };
        let report =
            studies::conformance::check_law(&factory).map_err(|e| Failure::Value(e.to_string()))?;
        serde_json::to_string(&report)
            .map_err(|e| Failure::Runtime(format!("the conformance report: {e}")))
    })?;
    raise_first(&failures)?;
    Ok(report)
}

/// Re-run a controller on the inputs an MCAP log holds and compare every output it holds,
/// bit for bit (`absrig replay FILE`): the report as JSON text. `controller`: `None` for
/// the built-in of the log's parameters, or a Python law (run in the controller the log's
/// parameters configure).
#[pyfunction]
#[pyo3(signature = (path, controller=None))]
fn replay<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    controller: Option<&Bound<'py, PyAny>>,
) -> PyResult<String> {
    let controller = guarded(|| ControllerArg::of(controller, "controller"))?;
    let (report, failure) = guarded_detached(py, move || {
        let file = path.display().to_string();
        let log = rig_log::read_log(&path)
            .map_err(|e| Failure::Value(format!("path = {file:?}: {e}")))?;
        let in_file = |e: studies::replay::ReplayError| {
            Failure::Value(format!("path = {file:?}: {}", studies::error_chain(&e)))
        };
        let (report, failure) = match controller {
            ControllerArg::Name(None) => {
                (studies::replay::replay_log(&log).map_err(in_file)?, None)
            }
            ControllerArg::Name(Some(name)) => {
                return Err(Failure::Value(format!(
                    "controller = {name:?}: a log replays with the built-in it was run with \
                     (controller=None) or with a Python law"
                )));
            }
            ControllerArg::Law(law, spec) => {
                let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
                let params = studies::replay::logged_params(&log).map_err(in_file)?;
                let mut controller = abs_rt::controller::Controller::with_law(
                    params,
                    law::PyLaw::new(law, spec, stop),
                )
                .map_err(|e| Failure::Value(format!("path = {file:?}: {e}")))?;
                let report =
                    studies::replay::replay_controller(&log, &mut controller).map_err(in_file)?;
                (report, controller.law_mut().take_failure())
            }
        };
        let report = studies::replay::ReplayReport { file, ..report };
        let text = serde_json::to_string(&report)
            .map_err(|e| Failure::Runtime(format!("the replay's report: {e}")))?;
        Ok((text, failure))
    })?;
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(report)
}

/// The parameters of the LuGre model on the rig (`lugre::LugreParams::RIG`) as JSON text:
/// `sigma0_per_m` (1/m), `sigma1_s_per_m`, `sigma2_s_per_m` (s/m), `mu_coulomb`,
/// `mu_static` (1), `stribeck_speed_m_s` (m/s), `stribeck_exponent` (1), `patch_length_m`
/// (m).
#[pyfunction]
fn friction_params() -> PyResult<String> {
    guarded(|| {
        serde_json::to_string(&LugreParams::RIG)
            .map_err(|e| Failure::Runtime(format!("the friction parameters: {e}")))
    })
}

/// The TOML table of a scenario (a built-in name or a file; a file's `rig_file` is read
/// into `plant`) as a dict, the starting point for overrides.
#[pyfunction]
fn scenario_table<'py>(py: Python<'py>, scenario: &str) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let resolved = ScenarioSpec::Name(scenario.to_string()).resolve()?;
        let mut table = toml::Table::try_from(&resolved)
            .map_err(|e| Failure::Runtime(format!("scenario {scenario:?} as TOML: {e}")))?;
        table.remove("rig_file");
        toml_table_to_py(py, &table)
    })
}

/// The length of the broadcast inputs: each has length `n` or 1.
fn common_length(inputs: &[(&str, &[f64])]) -> Result<usize, Failure> {
    let n = inputs.iter().map(|(_, v)| v.len()).max().unwrap_or(0);
    for (name, v) in inputs {
        if v.len() != n && v.len() != 1 {
            return Err(Failure::Value(format!(
                "{name}: length {} does not broadcast to {n}",
                v.len()
            )));
        }
    }
    Ok(n)
}

/// Every element of `values` in `[lo, hi]`, else a `ValueError` naming the first one off.
fn all_in_range(name: &str, values: &[f64], lo: f64, hi: f64) -> Result<(), Failure> {
    match values
        .iter()
        .position(|v| !(v.is_finite() && (lo..=hi).contains(v)))
    {
        None => Ok(()),
        Some(i) => {
            let at = if values.len() == 1 {
                name.to_string()
            } else {
                format!("{name}[{i}]")
            };
            in_range(&at, values[i], lo, hi).map(|_| ())
        }
    }
}

/// Element `i` of an input of length `n` or 1.
fn at(v: &[f64], i: usize) -> f64 {
    if v.len() == 1 { v[0] } else { v[i] }
}

/// The three inputs of the friction curve, checked.
fn curve_inputs(alpha: &[f64], speed_kmh: &[f64], slip: Option<&[f64]>) -> Result<usize, Failure> {
    all_in_range("alpha", alpha, ALPHA_MIN, ALPHA_MAX)?;
    all_in_range("speed_kmh", speed_kmh, SPEED_KMH_MIN, SPEED_KMH_MAX)?;
    let mut inputs = vec![("alpha", alpha), ("speed_kmh", speed_kmh)];
    if let Some(slip) = slip {
        all_in_range("slip", slip, 0.0, 1.0)?;
        inputs.push(("slip", slip));
    }
    common_length(&inputs)
}

/// Steady-state friction coefficient of the distributed LuGre model (corrected Eq. 4,
/// ERRATA 1) on the rig's parameter set, element by element, exactly as
/// `absrig curves --json` computes it: road speed `speed_kmh * (1 / 3.6)` m/s.
///
/// Inputs are 1-D float64 arrays of one common length `n` or of length 1 (the Python layer
/// broadcasts); `alpha` in [0.05, 2], `speed_kmh` in [0.1, 200] km/h, `slip` in [0, 1].
#[pyfunction]
fn steady_state_mu<'py>(
    py: Python<'py>,
    alpha: PyReadonlyArray1<'py, f64>,
    speed_kmh: PyReadonlyArray1<'py, f64>,
    slip: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    // copies, so that no other thread can write the inputs while the GIL is released
    let (alpha, speed, slip) = guarded(|| {
        Ok((
            alpha.as_array().to_vec(),
            speed_kmh.as_array().to_vec(),
            slip.as_array().to_vec(),
        ))
    })?;
    let mu = guarded_detached(py, move || {
        let n = curve_inputs(&alpha, &speed, Some(&slip))?;
        let params = LugreParams::RIG;
        Ok((0..n)
            .map(|i| {
                let v = at(&speed, i) * studies::KMH_TO_M_S;
                lugre::steady_state_mu(&params, at(&alpha, i), at(&slip, i), v)
            })
            .collect::<Vec<f64>>())
    })?;
    Ok(PyArray1::from_vec(py, mu))
}

/// Two float64 arrays.
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The peak of the mu-lambda curve (`lugre::find_peak`, golden-section search, as
/// `absrig curves` reports `peak_lambda` and `peak_mu`), element by element.
///
/// Returns `(slip, mu)`, two 1-D float64 arrays.
#[pyfunction]
fn peak<'py>(
    py: Python<'py>,
    alpha: PyReadonlyArray1<'py, f64>,
    speed_kmh: PyReadonlyArray1<'py, f64>,
) -> PyResult<ArrayPair<'py>> {
    let (alpha, speed) =
        guarded(|| Ok((alpha.as_array().to_vec(), speed_kmh.as_array().to_vec())))?;
    let (slip, mu) = guarded_detached(py, move || {
        let n = curve_inputs(&alpha, &speed, None)?;
        let params = LugreParams::RIG;
        let mut slip = Vec::with_capacity(n);
        let mut mu = Vec::with_capacity(n);
        for i in 0..n {
            let (a, v) = (at(&alpha, i), at(&speed, i) * studies::KMH_TO_M_S);
            let p = lugre::find_peak(&params, a, v).ok_or_else(|| {
                Failure::Runtime(format!("the curve at alpha = {a} is not finite"))
            })?;
            slip.push(p.slip);
            mu.push(p.mu);
        }
        Ok((slip, mu))
    })?;
    Ok((PyArray1::from_vec(py, slip), PyArray1::from_vec(py, mu)))
}

/// The telemetry fields, in table order: dicts with `name`, `unit` (SI, `"1"` for
/// dimensionless), `group` (the channel, e.g. `"rig/truth"`), `doc` and `dtype` (the numpy
/// dtype of the column: `"float64"`, `"int64"`, `"uint64"` or `"bool"`).
#[pyfunction]
fn fields(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    guarded(|| {
        let list = PyList::empty(py);
        for f in FIELDS {
            let d = PyDict::new(py);
            d.set_item("name", f.name)?;
            d.set_item("unit", f.unit)?;
            d.set_item("group", f.group.name())?;
            d.set_item("doc", f.doc)?;
            d.set_item(
                "dtype",
                match f.field_type() {
                    FieldType::Real => "float64",
                    FieldType::Count => "int64",
                    FieldType::Unsigned => "uint64",
                    FieldType::Flag => "bool",
                },
            )?;
            list.append(d)?;
        }
        Ok(list)
    })
}

/// The channel groups (`rig_loop::fields::Group::name`), in channel order.
#[pyfunction]
fn groups() -> Vec<&'static str> {
    Group::ALL.iter().map(|g| g.name()).collect()
}

/// The built-in scenario names.
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    BUILTIN_SCENARIOS.to_vec()
}

/// The controller names, in scorecard order.
#[pyfunction]
fn controllers() -> Vec<&'static str> {
    rig_loop::config::controller_names()
}

/// Table 2's roads: `(name, alpha, mu at slip 0.2 and 50 km/h as the paper prints it)`.
#[pyfunction]
fn road_presets() -> Vec<(&'static str, f64, f64)> {
    RoadPreset::ALL
        .iter()
        .map(|r| (r.name(), r.alpha(), r.table2_mu()))
        .collect()
}

/// A campaign spec: `(text, origin)`, from a file (`path`), or the built-in default
/// (`campaigns/default.toml`) when `path` is `None`. Checked (a `ValueError` names the spec
/// key and the value), so a bad spec fails here, before any work is sent anywhere.
#[pyfunction]
#[pyo3(signature = (path=None))]
fn campaign_spec(py: Python<'_>, path: Option<String>) -> PyResult<(String, String)> {
    guarded_detached(py, move || {
        let (text, origin) = match path {
            None => (
                campaign::DEFAULT_SPEC.to_string(),
                campaign::spec::DEFAULT_ORIGIN.to_string(),
            ),
            Some(p) => {
                let text = std::fs::read_to_string(&p)
                    .map_err(|e| Failure::Value(format!("spec = {p:?}: {e}")))?;
                (text, p)
            }
        };
        campaign::Spec::parse(&text, &origin).map_err(|e| Failure::Value(e.to_string()))?;
        Ok((text, origin))
    })
}

/// Run `indices` of the campaign of the spec `spec_text` (from `origin`) with seed `seed`
/// on `jobs` threads, the GIL released. Returns the rows as JSON lines, each exactly the
/// line of `absrig campaign --out DIR`'s `rows.jsonl` for that run. `controllers`: names
/// and Python laws mixed, compared in place of the spec's (`None`: the spec's); each law is
/// copied for each run.
#[pyfunction]
#[pyo3(signature = (spec_text, origin, seed, indices, jobs=1, controllers=None))]
fn campaign_rows<'py>(
    py: Python<'py>,
    spec_text: String,
    origin: String,
    seed: u64,
    indices: Vec<u64>,
    jobs: usize,
    controllers: Option<Vec<Bound<'py, PyAny>>>,
) -> PyResult<String> {
    let failures = law::FailureSlot::default();
    let contenders = guarded(|| contender_list(py, controllers.as_deref(), &failures))?;
    let rows = guarded_detached(py, move || {
        let mut spec = campaign::Spec::parse(&spec_text, &origin)
            .map_err(|e| Failure::Value(e.to_string()))?;
        let extra = match contenders {
            Some(list) => {
                spec.controllers.clear();
                list
            }
            None => Vec::new(),
        };
        let rows = campaign::run_indices_with(&spec, seed, &indices, jobs, &extra, &|_| {})
            .map_err(|e| Failure::Value(e.to_string()))?;
        Ok(campaign::rows_jsonl(&rows))
    })?;
    raise_first(&failures)?;
    Ok(rows)
}

/// The summary of rows (JSON lines, any order) of the campaign of `spec_text` with seed
/// `seed`: the JSON text of `absrig campaign --json` for the same runs.
#[pyfunction]
fn campaign_summary(
    py: Python<'_>,
    spec_text: String,
    origin: String,
    seed: u64,
    rows_jsonl: String,
) -> PyResult<String> {
    guarded_detached(py, move || {
        let spec = campaign::Spec::parse(&spec_text, &origin)
            .map_err(|e| Failure::Value(e.to_string()))?;
        let rows =
            campaign::rows_from_jsonl(&rows_jsonl).map_err(|e| Failure::Value(e.to_string()))?;
        let report = studies::campaign::report(&spec, seed, rows);
        serde_json::to_string(&report)
            .map_err(|e| Failure::Runtime(format!("the campaign's report: {e}")))
    })
}

/// Panics inside the guard, with the GIL released: for the test that no panic reaches
/// Python as anything but a `RuntimeError`.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    guarded_detached(py, || -> Result<(), Failure> {
        panic!("a deliberate panic (absrig._native._panic_for_tests)")
    })
}

/// The compiled half of the Python package `absrig`: thin wrappers over the Rust crates.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("VERSION", studies::VERSION)?;
    m.add("PERIOD_S", studies::DEFAULT_CONTROL_PERIOD_S)?;
    m.add("ALPHA_MIN", ALPHA_MIN)?;
    m.add("ALPHA_MAX", ALPHA_MAX)?;
    m.add("SPEED_KMH_MIN", SPEED_KMH_MIN)?;
    m.add("SPEED_KMH_MAX", SPEED_KMH_MAX)?;
    m.add("MAX_RUNS", campaign::MAX_RUNS)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(estimate, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(replay, m)?)?;
    m.add_function(wrap_pyfunction!(check_law, m)?)?;
    m.add_class::<law::Observation>()?;
    m.add_function(wrap_pyfunction!(scenario_table, m)?)?;
    m.add_function(wrap_pyfunction!(friction_params, m)?)?;
    m.add_function(wrap_pyfunction!(steady_state_mu, m)?)?;
    m.add_function(wrap_pyfunction!(peak, m)?)?;
    m.add_function(wrap_pyfunction!(fields, m)?)?;
    m.add_function(wrap_pyfunction!(groups, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(controllers, m)?)?;
    m.add_function(wrap_pyfunction!(road_presets, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_spec, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_rows, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_summary, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rig_loop::{ClosedLoop, RunOptions};

    #[test]
    fn ranges_name_the_argument_and_the_value() {
        assert_eq!(in_range("duty", 0.5, 0.0, 1.0).ok(), Some(0.5));
        let Err(Failure::Value(m)) = in_range("duty", f64::NAN, 0.0, 1.0) else {
            panic!("NaN accepted")
        };
        assert_eq!(m, "duty = NaN: must be a finite number in [0, 1]");
        let Err(Failure::Value(m)) = all_in_range("slip", &[0.1, 0.2, 1.5], 0.0, 1.0) else {
            panic!("1.5 accepted")
        };
        assert!(m.starts_with("slip[2] = 1.5:"), "{m}");
        assert!(all_in_range("alpha", &[], ALPHA_MIN, ALPHA_MAX).is_ok());
    }

    #[test]
    fn inputs_broadcast_from_length_one() {
        let (a, b, c) = (vec![0.5], vec![50.0; 3], vec![0.1, 0.2, 0.3]);
        assert_eq!(curve_inputs(&a, &b, Some(&c)).ok(), Some(3));
        assert_eq!((at(&a, 2), at(&c, 2)), (0.5, 0.3));
        let Err(Failure::Value(m)) = common_length(&[("alpha", &[0.5, 0.5]), ("slip", &c)]) else {
            panic!("lengths 2 and 3 accepted")
        };
        assert!(m.contains("alpha: length 2"), "{m}");
    }

    #[test]
    fn a_table_resolves_like_a_file() {
        let builtin = Scenario::builtin("wet-to-frozen").unwrap();
        let table = toml::Table::try_from(&builtin).unwrap();
        let back = ScenarioSpec::Table(table).resolve().unwrap();
        assert_eq!(back, builtin);
        // without a name, "custom"; a rig file only in files; wrong types are TypeErrors
        let mut t = toml::Table::new();
        t.insert(
            "road".into(),
            toml::Value::Table(toml::toml! { initial_alpha = 0.5 }),
        );
        assert_eq!(
            ScenarioSpec::Table(t.clone()).resolve().unwrap().name,
            "custom"
        );
        let mut with_file = t.clone();
        with_file.insert("rig_file".into(), toml::Value::String("rig.toml".into()));
        assert!(
            matches!(ScenarioSpec::Table(with_file).resolve(), Err(Failure::Value(m)) if m.contains("rig_file"))
        );
        let mut wrong = t;
        wrong.insert(
            "road".into(),
            toml::Value::Table(toml::toml! { initial_alpha = "abc" }),
        );
        assert!(
            matches!(ScenarioSpec::Table(wrong).resolve(), Err(Failure::Type(m)) if m.contains("initial_alpha"))
        );
        assert!(matches!(
            ScenarioSpec::Name("gravel".into()).resolve(),
            Err(Failure::Value(m)) if m.starts_with("scenario = \"gravel\": unknown scenario")
        ));
    }

    #[test]
    fn a_scenario_tables_faults_are_kept() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenarios/faults/encoder-stopped.toml"
        );
        let file = Scenario::resolve(path).unwrap();
        let table = toml::Table::try_from(&file).unwrap();
        let back = ScenarioSpec::Table(table).resolve().unwrap();
        assert_eq!(back.faults, file.faults);
        assert_eq!(back.faults.len(), 1);
        // simulate's engine builds the encoder fault: the controller flags it and brakes
        // open loop to the stop (it coasted to the time limit before the upper-encoder check)
        let summary = ClosedLoop::new(RunOptions::new(back).unwrap())
            .unwrap()
            .run(&mut ());
        assert_eq!(summary.stop_reason, "below-stop-speed");
        assert!(summary.faults > 0, "{summary:?}");
    }

    #[test]
    fn the_sink_gathers_every_field_of_every_tick() {
        let options = RunOptions::new(Scenario::builtin("wet").unwrap()).unwrap();
        let mut recorder = rig_loop::Recorder::default();
        let mut sink = ColumnSink::new();
        let summary = ClosedLoop::new(options)
            .unwrap()
            .run(&mut (&mut sink, &mut recorder));
        assert_eq!(sink.len(), FIELDS.len());
        assert_eq!(sink.ticks(), summary.steps as usize);
        assert_eq!(sink.ticks(), recorder.records.len());
        assert_eq!(sink.event_count(), recorder.events.len());
    }
}

//! Controllers as Python gives them: a built-in's name, or a Python law (`law`), for one
//! run, the scorecard, the campaign and the replay.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use abs_rt::controller::{BrakeController, ControllerKind};
use pyo3::prelude::*;
use pyo3::types::PyString;
use rig_loop::{ClosedLoop, Contender, Direct, LawFactory, Pacing, RunOptions};
use rig_sim::Scenario;
use studies::run::{LogFields, RunReport};

use crate::columns::ColumnSink;
use crate::failure::Failure;
use crate::law::{FailureSlot, LawSpec, PyLaw};

/// A controller argument: a built-in's name (`None`: the scenario's, else `gs`), or a law.
#[derive(Debug)]
pub enum ControllerArg {
    /// A built-in, by name.
    Name(Option<String>),
    /// A Python law and what it declares.
    Law(Py<PyAny>, LawSpec),
}

impl ControllerArg {
    /// `value` given as the argument `what`: `None`, a known name (a `ValueError` listing
    /// them otherwise), or an object with `command(obs)` (a `TypeError` otherwise).
    pub fn of(value: Option<&Bound<'_, PyAny>>, what: &str) -> Result<Self, Failure> {
        let Some(value) = value.filter(|v| !v.is_none()) else {
            return Ok(Self::Name(None));
        };
        if let Ok(name) = value.cast::<PyString>() {
            let name = name.to_str()?.to_string();
            if ControllerKind::from_name(&name).is_none() {
                return Err(Failure::Value(format!(
                    "{what} = {name:?}: unknown controller (use one of {}, or an object with a \
                     command(obs) method)",
                    rig_loop::config::controller_names().join(", ")
                )));
            }
            return Ok(Self::Name(Some(name)));
        }
        let spec = LawSpec::of(value, what)?;
        Ok(Self::Law(value.clone().unbind(), spec))
    }

    /// As a contender of the scorecard or the campaign: a law is copied for each run
    /// (`copy.deepcopy`), so that runs on other threads share no state; the first exception
    /// of any copy goes to `failures` (the runs go on with the safe action; the caller
    /// raises it).
    pub fn contender(&self, py: Python<'_>, failures: &FailureSlot) -> Result<Contender, Failure> {
        match self {
            Self::Name(name) => {
                let name = name.as_deref().unwrap_or("gs");
                let kind = ControllerKind::from_name(name)
                    .ok_or_else(|| Failure::Value(format!("unknown controller {name:?}")))?;
                Ok(Contender::Builtin(kind))
            }
            Self::Law(law, spec) => {
                let law = law.clone_ref(py);
                let spec = spec.clone();
                let name = spec.name.clone();
                let failure = failures.clone();
                Ok(Contender::Law(LawFactory::new(name, move || {
                    Python::attach(|py| {
                        let copy = py
                            .import("copy")
                            .and_then(|m| m.call_method1("deepcopy", (law.bind(py),)))
                            .map(Bound::unbind);
                        let stop = Arc::new(AtomicBool::new(false));
                        let made = match copy {
                            Ok(copy) => PyLaw::new(copy, spec.clone(), stop),
                            Err(e) => PyLaw::failed(py, law.clone_ref(py), spec.clone(), stop, e),
                        };
                        made.sharing_failure(failure.clone())
                    })
                })))
            }
        }
    }
}

/// Where the MCAP log of a run goes, and what the log says of it.
#[derive(Debug, Clone)]
pub struct LogRequest {
    /// The file (its directory must exist).
    pub path: PathBuf,
    /// The scenario as the caller named it (a built-in name or a path), if by name.
    pub origin: Option<String>,
}

/// One closed-loop run with `controller` on `scenario`: the report, the columns, the
/// warnings, and the exception that stopped a Python law, if one did. The GIL must not be
/// held (a Python law takes it for each call).
pub fn run(
    scenario: Scenario,
    controller: ControllerArg,
    pacing: Pacing,
    log: Option<LogRequest>,
) -> Result<(RunReport, ColumnSink, Vec<String>, Option<PyErr>), Failure> {
    let setup = |e: rig_loop::SetupError| Failure::Value(e.to_string());
    match controller {
        ControllerArg::Name(name) => {
            let options = RunOptions::from_scenario(scenario, name.as_deref())
                .map_err(setup)?
                .pacing(pacing);
            let engine = ClosedLoop::new(options).map_err(setup)?;
            let (report, sink, warnings, _) = run_engine(engine, log)?;
            Ok((report, sink, warnings, None))
        }
        ControllerArg::Law(law, spec) => {
            let stop = Arc::new(AtomicBool::new(false));
            let law = PyLaw::new(law, spec.clone(), stop.clone());
            let options = RunOptions::for_law(scenario).map_err(setup)?.pacing(pacing);
            let engine = ClosedLoop::with_law(options, law)
                .map_err(setup)?
                .with_interrupt(stop);
            let (report, sink, warnings, mut engine) = run_engine(engine, log)?;
            let failure = engine.controller_mut().law_mut().take_failure();
            Ok((report, sink, warnings, failure))
        }
    }
}

/// Run `engine` once into the columns (and the log).
fn run_engine<C: BrakeController>(
    mut engine: ClosedLoop<Direct, C>,
    log: Option<LogRequest>,
) -> Result<(RunReport, ColumnSink, Vec<String>, ClosedLoop<Direct, C>), Failure> {
    let warnings = engine.warnings().to_vec();
    let pacing = engine.options().pacing;
    let mut sink = ColumnSink::new();
    let mut mcap =
        match &log {
            None => None,
            Some(request) => {
                let info = rig_log::RunInfo {
                    program_version: studies::VERSION.to_string(),
                    git_describe: None,
                    scenario_origin: request.origin.clone(),
                    scenario_text: None,
                };
                let options = rig_log::SinkOptions::new(&request.path, info)
                    .queue(rig_log::QueueMode::for_pacing(pacing));
                Some(rig_log::McapSink::create(options).map_err(|e| {
                    Failure::Value(format!("mcap = {:?}: {e}", request.path.display()))
                })?)
            }
        };
    let summary = engine.run(&mut (&mut sink, mcap.as_mut()));
    let mut report = RunReport::new(summary);
    if let (Some(sink), Some(request)) = (mcap, &log) {
        let log_report = sink
            .finish()
            .map_err(|e| Failure::Runtime(format!("the MCAP log's writer: {e}")))?;
        report.log = LogFields {
            log_path: Some(request.path.display().to_string()),
            log_dropped: log_report.dropped.total(),
            log_lost: log_report.lost.total(),
        };
    }
    Ok((report, sink, warnings, engine))
}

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
    /// (`copy.deepcopy`; a law that cannot be copied fails here), so that runs on other
    /// threads share no state. The first exception of any copy goes to `failures`: from then
    /// on that law's runs answer every tick with the safe action without calling Python, and
    /// the caller raises the exception when the runs are done.
    pub fn contender(&self, py: Python<'_>, failures: &FailureSlot) -> Result<Contender, Failure> {
        match self {
            Self::Name(name) => {
                let name = name.as_deref().unwrap_or("gs");
                let kind = ControllerKind::from_name(name)
                    .ok_or_else(|| Failure::Value(format!("unknown controller {name:?}")))?;
                Ok(Contender::Builtin(kind))
            }
            Self::Law(law, spec) => {
                // a law that cannot be copied fails here, before any run
                let copy = py.import("copy")?.getattr("deepcopy")?.unbind();
                copy.call1(py, (law.bind(py),))?;
                let law = law.clone_ref(py);
                let spec = spec.clone();
                let name = spec.name.clone();
                let failure = failures.clone();
                Ok(Contender::Law(LawFactory::new(name, move || {
                    Python::attach(|py| {
                        let stop = Arc::new(AtomicBool::new(false));
                        // after a copy failed, the others answer with the safe action
                        // without calling Python: the caller raises the first failure
                        if failed(&failure) {
                            return PyLaw::inert(law.clone_ref(py), spec.clone(), stop);
                        }
                        let made = match copy.call1(py, (law.bind(py),)) {
                            Ok(c) => PyLaw::new(c, spec.clone(), stop),
                            Err(e) => PyLaw::failed(py, law.clone_ref(py), spec.clone(), stop, e),
                        };
                        made.sharing_failure(failure.clone())
                    })
                })))
            }
        }
    }
}

/// A copy of the law has failed already.
fn failed(slot: &FailureSlot) -> bool {
    slot.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .is_some()
}

/// Where the MCAP log of a run goes, and what the log says of it.
#[derive(Debug, Clone)]
pub struct LogRequest {
    /// The file (its directory must exist).
    pub path: PathBuf,
    /// The scenario as the caller named it (a built-in name or a path), if by name.
    pub origin: Option<String>,
}

/// What one run hands back.
#[derive(Debug)]
pub struct RunResult {
    /// The `absrig run --json` report.
    pub report: RunReport,
    /// Every column of every tick.
    pub columns: ColumnSink,
    /// The caveats found before the run.
    pub warnings: Vec<String>,
    /// The exception that stopped a Python law, if one did.
    pub failure: Option<PyErr>,
}

/// One closed-loop run with `controller` on `scenario`. The GIL must not be held (a Python
/// law takes it for each call).
pub fn run(
    scenario: Scenario,
    controller: ControllerArg,
    pacing: Pacing,
    log: Option<LogRequest>,
) -> Result<RunResult, Failure> {
    let setup = |e: rig_loop::SetupError| Failure::Value(e.to_string());
    match controller {
        ControllerArg::Name(name) => {
            let options = RunOptions::from_scenario(scenario, name.as_deref())
                .map_err(setup)?
                .pacing(pacing);
            let mut engine = ClosedLoop::new(options).map_err(setup)?;
            run_engine(&mut engine, log)
        }
        ControllerArg::Law(law, spec) => {
            let stop = Arc::new(AtomicBool::new(false));
            let law = PyLaw::new(law, spec.clone(), stop.clone());
            let options = RunOptions::for_law(scenario).map_err(setup)?.pacing(pacing);
            let mut engine = ClosedLoop::with_law(options, law)
                .map_err(setup)?
                .with_interrupt(stop);
            let result = run_engine(&mut engine, log);
            // the law's exception first: a log that could not be finished is the lesser news
            match engine.controller_mut().law_mut().take_failure() {
                Some(failure) => Ok(RunResult {
                    failure: Some(failure),
                    ..result?
                }),
                None => result,
            }
        }
    }
}

/// Run `engine` once into the columns (and the log).
fn run_engine<C: BrakeController>(
    engine: &mut ClosedLoop<Direct, C>,
    log: Option<LogRequest>,
) -> Result<RunResult, Failure> {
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
    Ok(RunResult {
        report,
        columns: sink,
        warnings,
        failure: None,
    })
}

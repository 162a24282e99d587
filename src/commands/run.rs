//! `absrig run`: one closed-loop braking run, the controller of `abs_rt` against the simulated
//! rig, through the engine of `rig_loop`; this module only resolves the arguments and prints.
//!
//! ## Summary keys (`--json`, schema 1)
//!
//! The keys of `studies::run::RunReport` (its module docs list them). Each of the summary's
//! `warnings` is also printed on stderr: the caveats found before the run before it starts,
//! the rest after it.
//!
//! ## The log
//!
//! Every run writes an MCAP log (`rig_log`): `out/run-<scenario>-<controller>.mcap` unless
//! `--mcap FILE` or `--no-log`. A path that cannot be created is an error before the run. A
//! write error during the run never stops it: the run completes, the error is said once on
//! stderr, the summary counts what was lost, and the program exits with status 3. Ctrl-C ends
//! the run after the current tick: the log is finalized (summary and footer, every tick up
//! to the interrupt), the summary printed (`stop_reason` = `interrupted`), and the program
//! exits with status 130.
//!
//! `null`s: `recovery_s` without a road change or without a recovery before the stop,
//! `alpha_settle_s` when alpha_hat is not within 5 % at the stop, `slip_rmse` and
//! `slip_within_002` when `slip_window_ticks` is 0. Any other figure that is not finite makes
//! the program exit with status 3, naming it.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};

use anyhow::Context;
use rig_loop::csv::CsvSink;
use rig_loop::fields::Columns;
use rig_loop::metrics::{CHANGE_EXCLUSION_S, SETTLE_WINDOW_S};
use rig_loop::{ClosedLoop, Pacing, RunOptions, RunSummary};
use rig_sim::Scenario;

use crate::report::{Interrupted, LogIncomplete, NonFiniteFigures, fmt_fixed, fmt_number};

pub use studies::run::{LogFields, RunReport, SCHEMA_VERSION};

/// What `absrig run` needs: the scenario (name or file), the controller flag, pacing, and
/// where the trajectory and the log go.
#[derive(Debug, Clone, Copy)]
pub struct RunRequest<'a> {
    /// Built-in scenario name or TOML file.
    pub scenario: &'a str,
    /// `--controller`, if given.
    pub controller: Option<&'a str>,
    /// `--realtime`.
    pub realtime: bool,
    /// `--csv FILE`.
    pub csv: Option<&'a Path>,
    /// Where the MCAP log goes.
    pub log: LogTarget<'a>,
}

/// Where the MCAP log of a run goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogTarget<'a> {
    /// `out/run-<scenario>-<controller>.mcap`.
    Default,
    /// `--mcap FILE`.
    File(&'a Path),
    /// `--no-log`.
    Off,
}

/// The default log of a run: `out/run-<scenario>-<controller>.mcap` (the scenario's name with
/// anything but letters, digits, `-` and `_` replaced by `_`).
pub fn default_log_path(scenario: &str, controller: &str) -> PathBuf {
    let name: String = scenario
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    PathBuf::from(format!("out/run-{name}-{controller}.mcap"))
}

/// The flag a Ctrl-C sets, with its handler installed on first use (one per process).
fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let set = flag.clone();
        // without a handler (another one installed), Ctrl-C kills the process as usual
        let _ = ctrlc::set_handler(move || set.store(true, std::sync::atomic::Ordering::Relaxed));
        flag
    })
    .clone()
}

/// What the log needs to know of the run beyond the engine's records.
fn run_info(request: &RunRequest<'_>) -> rig_log::RunInfo {
    let is_file = Scenario::builtin(request.scenario).is_none();
    rig_log::RunInfo {
        program_version: crate::VERSION.to_string(),
        git_describe: Some(env!("ABSRIG_GIT_DESCRIBE").to_string()),
        scenario_origin: Some(request.scenario.to_string()),
        scenario_text: is_file
            .then(|| std::fs::read_to_string(request.scenario).ok())
            .flatten(),
    }
}

/// Open the MCAP log before the run (an unwritable path is an error now, not after it).
fn open_log(
    path: &Path,
    request: &RunRequest<'_>,
    pacing: Pacing,
) -> anyhow::Result<rig_log::McapSink> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--mcap {}: creating {}", path.display(), dir.display()))?;
    }
    let options = rig_log::SinkOptions::new(path, run_info(request))
        .queue(rig_log::QueueMode::for_pacing(pacing));
    rig_log::McapSink::create(options).with_context(|| format!("--mcap {}", path.display()))
}

/// Resolve and run one closed-loop stop; the trajectory is streamed to the CSV file if one
/// is given.
pub fn run(request: &RunRequest<'_>) -> anyhow::Result<RunReport> {
    let scenario = Scenario::resolve(request.scenario)
        .with_context(|| format!("--scenario {}", request.scenario))?;
    let pacing = if request.realtime {
        Pacing::WallClock
    } else {
        Pacing::AsFastAsPossible
    };
    let options = RunOptions::from_scenario(scenario, request.controller)?.pacing(pacing);
    let log_path = match request.log {
        LogTarget::Default => Some(default_log_path(
            &options.scenario.name,
            options.controller.kind.name(),
        )),
        LogTarget::File(path) => Some(path.to_path_buf()),
        LogTarget::Off => None,
    };
    let mut engine = ClosedLoop::new(options)?.with_interrupt(interrupt_flag());
    // a long run or a caveat is said before the wait, not after
    for warning in engine.warnings() {
        let _ = writeln!(io::stderr(), "warning: {warning}");
    }
    let warned_before_run = engine.warnings().len();
    let mut log = match &log_path {
        Some(path) => Some(open_log(path, request, pacing)?),
        None => None,
    };
    let mut csv = match request.csv {
        Some(path) => Some(CsvSink::new(create_csv(path)?, Columns::closed_loop())),
        None => None,
    };
    let summary = engine.run(&mut (log.as_mut(), csv.as_mut()));
    let log_report = match log {
        Some(sink) => Some(sink.finish().context("the MCAP log's writer")?),
        None => None,
    };
    if let (Some(sink), Some(path)) = (csv, request.csv) {
        sink.finish()
            .with_context(|| format!("--csv {}", path.display()))?;
    }
    let log = LogFields {
        log_path: log_path.map(|p| p.display().to_string()),
        log_dropped: log_report.as_ref().map_or(0, |r| r.dropped.total()),
        log_lost: log_report.as_ref().map_or(0, |r| r.lost.total()),
    };
    Ok(RunReport {
        log,
        warned_before_run,
        log_problem: log_report
            .as_ref()
            .filter(|r| !r.complete())
            .map(ToString::to_string),
        ..RunReport::new(summary)
    })
}

/// After the report is printed: a log that is not complete (status 3) or an interrupted run
/// (status 130) is an error.
pub fn check_outcome(report: &RunReport) -> anyhow::Result<()> {
    if let Some(problem) = &report.log_problem {
        return Err(LogIncomplete(problem.clone()).into());
    }
    if report.summary.stop_reason == rig_loop::closed_loop::INTERRUPTED {
        return Err(Interrupted.into());
    }
    Ok(())
}

/// The report's figures are all finite, except the documented `null`s.
pub fn check_figures(report: &RunReport) -> Result<(), NonFiniteFigures> {
    let bad = report.summary.non_finite_figures();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(NonFiniteFigures(bad))
    }
}

/// Create the `--csv` file (and its missing directories), naming the flag on failure.
pub fn create_csv(path: &Path) -> anyhow::Result<BufWriter<File>> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--csv {}: creating {}", path.display(), dir.display()))?;
    }
    let file = File::create(path).with_context(|| format!("--csv {}", path.display()))?;
    Ok(BufWriter::new(file))
}

fn setting(s: rig_loop::mismatch::Setting) -> String {
    match s {
        rig_loop::mismatch::Setting::Number(x) => fmt_number(x),
        rig_loop::mismatch::Setting::Name(n) => n.to_string(),
    }
}

/// What the stop figures run to: `brake onset to 25 km/h`, or the limit that ended the run
/// before the stop speed.
fn stop_words(s: &RunSummary) -> String {
    let speed = fmt_number(s.stop_speed_kmh);
    match s.stop_reason {
        "below-stop-speed" => format!("brake onset to {speed} km/h"),
        "time-limit" => format!("brake onset to the time limit, still above {speed} km/h"),
        "locked" => {
            format!("brake onset to the lock limit (stop.locked_for_s), still above {speed} km/h")
        }
        other => format!("brake onset to the stop ({other}), stop speed {speed} km/h"),
    }
}

/// Why the slip statistics have no value.
fn empty_window_reason(s: &RunSummary) -> String {
    if s.slip_window_ticks > 0 {
        "not finite".to_string()
    } else if s.stop_time_s < SETTLE_WINDOW_S {
        format!("stop shorter than {} s", fmt_number(SETTLE_WINDOW_S))
    } else {
        format!(
            "no tick in the window: {} s after onset and {} s after each road change are left out",
            fmt_number(SETTLE_WINDOW_S),
            fmt_number(CHANGE_EXCLUSION_S)
        )
    }
}

/// Human-readable summary. A figure without a value (NaN, `null` in the JSON) prints as
/// `n/a`: the slip statistics of a stop shorter than the 0.3 s settling window say why.
pub fn print_text(out: &mut impl Write, r: &RunReport, csv: Option<&Path>) -> io::Result<()> {
    let s = &r.summary;
    let f = fmt_fixed;
    writeln!(
        out,
        "closed-loop ABS braking, scenario '{}', controller '{}'",
        s.scenario, s.controller
    )?;
    writeln!(
        out,
        "  stop:              {} m in {} s ({})",
        f(s.stop_distance_m, 3),
        f(s.stop_time_s, 3),
        stop_words(s)
    )?;
    let empty_window = s.slip_window_ticks == 0;
    let (rmse, within) = if empty_window || s.slip_rmse.is_nan() || s.slip_within_002.is_nan() {
        (
            format!("n/a ({})", empty_window_reason(s)),
            "n/a".to_string(),
        )
    } else {
        (
            f(s.slip_rmse, 4),
            format!("{}%", f(100.0 * s.slip_within_002, 1)),
        )
    };
    writeln!(
        out,
        "  slip:              RMSE {rmse} vs target {}, {within} within +-0.02, max {}, locked {} s",
        fmt_number(s.slip_target),
        f(s.max_slip, 3),
        f(s.wheel_lock_s, 3)
    )?;
    if let Some(rec) = s.recovery_s {
        writeln!(
            out,
            "  recovery:          {} s after the last road change",
            f(rec, 3)
        )?;
    }
    let settled = match s.alpha_settle_s {
        Some(t) => format!("settled after {} s", f(t, 3)),
        None => "not settled".to_string(),
    };
    writeln!(
        out,
        "  road estimate:     alpha_hat {} (true {}), {settled}",
        f(s.alpha_hat_final, 3),
        f(s.alpha_true_final, 3)
    )?;
    writeln!(out, "  mu_hat error RMS:  {}", f(s.mu_hat_abs_err_rms, 4))?;
    for m in &s.mismatches {
        writeln!(
            out,
            "  controller model:  {} = {} (the rig has {})",
            m.key,
            setting(m.estimator),
            setting(m.plant)
        )?;
    }
    writeln!(
        out,
        "  controller step:   p50 {} ns, p99 {} ns, max {} ns over {} steps; saturated {}%; faults {}",
        s.step_ns_p50,
        s.step_ns_p99,
        s.step_ns_max,
        s.steps,
        f(100.0 * s.saturated_frac, 1),
        s.faults
    )?;
    if let Some(rt) = s.realtime {
        writeln!(
            out,
            "  real time:         jitter p99 {} us, max {} us, {} deadline misses",
            f(rt.jitter_us_p99, 1),
            f(rt.jitter_us_max, 1),
            rt.deadline_misses
        )?;
    }
    if let Some(p) = csv {
        writeln!(out, "  trajectory:        {}", p.display())?;
    }
    if let Some(p) = &r.log.log_path {
        writeln!(out, "  log (MCAP):        {p}")?;
    }
    Ok(())
}

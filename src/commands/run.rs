//! `absrig run`: one closed-loop braking run, the controller of `abs_rt` against the simulated
//! rig, through the engine of `rig_loop`; this module only resolves the arguments and prints.
//!
//! ## Summary keys (`--json`, schema 1)
//!
//! * `version`, `schema_version`, `command` = "run", then the keys of
//!   [`rig_loop::RunSummary`], defined in `rig_loop::metrics::RunMetrics`: `scenario`,
//!   `controller`, `seed`, `period_s`, `stop_distance_m`, `stop_time_s`, `slip_target`,
//!   `slip_rmse`, `slip_within_002`, `max_slip`, `wheel_lock_s`, `recovery_s`,
//!   `alpha_true_final`, `alpha_hat_final`, `alpha_settle_s`, `mu_hat_abs_err_rms`, `steps`,
//!   `step_ns_p50`, `step_ns_p99`, `step_ns_max` (wall time of `Controller::step`),
//!   `saturated_frac`, `faults`.
//! * `realtime`: with `--realtime`, the pacing report (`jitter_us_p99`, `jitter_us_max`,
//!   `deadline_misses`).
//! * `stop_reason` (`below-stop-speed`, `locked`, `time-limit`), `stop_speed_kmh`,
//!   `slip_window_ticks` (0: the stop ended before the window of `slip_rmse` began, which is
//!   then `null`), `mismatches` (where the controller's model differs from the plant).
//! * `warnings`: caveats found before the run (outside the design box, a stop speed below the
//!   cut-off, a long run) and what the scenario asked for and the run never did (a road
//!   change scheduled after the stop); omitted when there is none. Each is also printed on
//!   stderr.
//!
//! `null`s: `recovery_s` without a road change or without a recovery before the stop,
//! `alpha_settle_s` when alpha_hat is not within 5 % at the stop, `slip_rmse` and
//! `slip_within_002` when `slip_window_ticks` is 0. Any other figure that is not finite makes
//! the program exit with status 3, naming it.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use anyhow::Context;
use rig_loop::csv::CsvSink;
use rig_loop::fields::Columns;
use rig_loop::metrics::{CHANGE_EXCLUSION_S, SETTLE_WINDOW_S};
use rig_loop::{ClosedLoop, Pacing, RunOptions, RunSummary};
use rig_sim::Scenario;
use serde::Serialize;

use crate::report::{Header, NonFiniteFigures, fmt_fixed, fmt_number};

/// Schema version of the `run` report.
pub const SCHEMA_VERSION: u32 = 1;

/// The `run` summary: the header and the engine's summary.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// The run's figures.
    #[serde(flatten)]
    pub summary: RunSummary,
    /// How many of the summary's warnings were printed before the run.
    #[serde(skip)]
    pub warned_before_run: usize,
}

impl RunReport {
    /// The report of a run.
    pub fn new(summary: RunSummary) -> Self {
        Self {
            header: Header::new("run", SCHEMA_VERSION),
            summary,
            warned_before_run: 0,
        }
    }
}

/// What `absrig run` needs: the scenario (name or file), the controller flag, pacing, and
/// where the trajectory goes.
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
}

/// Resolve and run one closed-loop stop; the trajectory is streamed to the CSV file if one
/// is given.
pub fn run(request: &RunRequest<'_>) -> anyhow::Result<RunReport> {
    let scenario = Scenario::resolve(request.scenario)?;
    let pacing = if request.realtime {
        Pacing::WallClock
    } else {
        Pacing::AsFastAsPossible
    };
    let options = RunOptions::from_scenario(scenario, request.controller)?.pacing(pacing);
    let mut engine = ClosedLoop::new(options)?;
    // a long run or a caveat is said before the wait, not after
    for warning in engine.warnings() {
        let _ = writeln!(io::stderr(), "warning: {warning}");
    }
    let warned_before_run = engine.warnings().len();
    let summary = match request.csv {
        Some(path) => {
            let mut sink = CsvSink::new(create_csv(path)?, Columns::closed_loop());
            let summary = engine.run(&mut sink);
            sink.finish()
                .with_context(|| format!("--csv {}", path.display()))?;
            summary
        }
        None => engine.run(&mut ()),
    };
    Ok(RunReport {
        warned_before_run,
        ..RunReport::new(summary)
    })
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

/// The work budget of an open-loop run (`rig_loop::envelope::check_work`): refused above
/// the limit, a warning on stderr above the warning level.
pub fn check_work(scenario: &Scenario, per_tick_s: f64) -> anyhow::Result<()> {
    let stop = scenario.stop_conditions();
    if let Some(warning) = rig_loop::envelope::check_work(scenario, &stop, per_tick_s)? {
        let _ = writeln!(io::stderr(), "warning: {warning}");
    }
    Ok(())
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
    Ok(())
}

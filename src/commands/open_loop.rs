//! `absrig open-loop`: constant-duty braking of the simulated rig.
//!
//! JSON keys (schema 1): `version`, `schema_version`, `command` = "open-loop", `scenario`,
//! `duty`, `stop_reason` ("below-stop-speed", "locked", "time-limit"), `stop_time_s` and
//! `stop_distance_m` (brake onset to the stop speed), `final_slip`, `max_slip`, `locked_s`
//! (time locked), `lock_onset_s` (null if it never locked), `steps` (ticks), `period_s`,
//! `initial_kinetic_energy_j`, `energy_balance_rel` (kinetic energy lost minus integrated
//! dissipation, relative to the loss).
//!
//! CSV columns (`--csv`, one row per tick; `rig_loop::fields`): `time_s`, `duty_applied`,
//! the wheel speeds, `road_speed_m_s`, `slip`, `mu`, `normal_force_n`, `brake_capacity_nm`,
//! `brake_torque_nm`, `alpha_true`, `road_distance_m`, `locked`, the encoder counts and the
//! differenced speeds.

use std::io::{self, Write};
use std::path::Path;

use anyhow::Context;
use rig_loop::csv::CsvSink;
use rig_loop::fields::Columns;
use rig_loop::{OpenLoopSummary, run_open_loop};
use rig_sim::Scenario;
use serde::Serialize;

use crate::commands::run::create_csv;
use crate::report::{Header, fmt_number};

/// Schema version of the `open-loop` report.
pub const SCHEMA_VERSION: u32 = 1;

/// The `open-loop` report.
#[derive(Debug, Clone, Serialize)]
pub struct OpenLoopReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// Scenario name.
    pub scenario: String,
    /// Control period (s).
    pub period_s: f64,
    /// The run's summary.
    #[serde(flatten)]
    pub summary: OpenLoopSummary,
}

/// Run a scenario (built-in name or TOML file) at a constant duty; stream the CSV if asked.
pub fn run(scenario_name: &str, duty: f64, csv: Option<&Path>) -> anyhow::Result<OpenLoopReport> {
    let scenario = Scenario::resolve(scenario_name)?;
    crate::commands::run::check_work(&scenario, 0.0)?;
    let summary = match csv {
        Some(path) => {
            let mut sink = CsvSink::new(create_csv(path)?, Columns::open_loop());
            let summary = run_open_loop(&scenario, duty, &mut sink);
            sink.finish()
                .with_context(|| format!("--csv {}", path.display()))?;
            summary
        }
        None => run_open_loop(&scenario, duty, &mut ()),
    };
    Ok(OpenLoopReport {
        header: Header::new("open-loop", SCHEMA_VERSION),
        scenario: scenario.name.clone(),
        period_s: scenario.plant.period_s,
        summary,
    })
}

/// Human-readable summary.
pub fn print_text(out: &mut impl Write, r: &OpenLoopReport) -> io::Result<()> {
    let s = &r.summary;
    writeln!(
        out,
        "open-loop braking, scenario '{}', constant duty {}",
        r.scenario,
        fmt_number(s.duty)
    )?;
    writeln!(
        out,
        "  stop:            {} after {:.3} s",
        s.stop_reason, s.stop_time_s
    )?;
    writeln!(
        out,
        "  stop distance:   {:.3} m (road surface, brake onset to stop)",
        s.stop_distance_m
    )?;
    writeln!(
        out,
        "  final slip:      {:.4}  (max {:.4})",
        s.final_slip, s.max_slip
    )?;
    match s.lock_onset_s {
        Some(t) => writeln!(
            out,
            "  wheel locked:    at {t:.3} s, {:.3} s in all",
            s.locked_s
        ),
        None => writeln!(out, "  wheel locked:    never"),
    }?;
    writeln!(
        out,
        "  ticks:           {} at T = {} s",
        s.steps,
        fmt_number(r.period_s)
    )?;
    writeln!(
        out,
        "  energy balance:  {:.2e} (relative)",
        s.energy_balance_rel
    )?;
    Ok(())
}

//! `absrig open-loop`: constant-duty braking of the simulated rig (`studies::open_loop`,
//! whose module docs list the JSON keys); this module says the warnings on stderr before the
//! run, streams the trajectory to `--csv` and prints.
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
use rig_sim::Scenario;
use studies::open_loop::OpenLoopRun;

use crate::commands::run::create_csv;
use crate::report::fmt_number;

pub use studies::open_loop::{OpenLoopReport, SCHEMA_VERSION};

/// Run a scenario (built-in name or TOML file) at a constant duty; stream the CSV if asked.
pub fn run(scenario_name: &str, duty: f64, csv: Option<&Path>) -> anyhow::Result<OpenLoopReport> {
    let scenario =
        Scenario::resolve(scenario_name).with_context(|| format!("--scenario {scenario_name}"))?;
    let study = OpenLoopRun::new(&scenario, duty)?;
    for warning in study.warnings() {
        let _ = writeln!(io::stderr(), "warning: {warning}");
    }
    Ok(match csv {
        Some(path) => {
            let mut sink = CsvSink::new(create_csv(path)?, Columns::open_loop());
            let report = study.run(&mut sink);
            sink.finish()
                .with_context(|| format!("--csv {}", path.display()))?;
            report
        }
        None => study.run(&mut ()),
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

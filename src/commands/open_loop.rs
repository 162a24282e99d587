//! `absrig open-loop`: constant-duty braking of the simulated rig.
//!
//! JSON keys (schema 1): `version`, `schema_version`, `command` = "open-loop", `scenario`,
//! `duty`, `stop_reason` ("below-stop-speed", "locked", "time-limit"), `stop_time_s` and
//! `stop_distance_m` (brake onset to the stop speed), `final_slip`, `max_slip`, `locked_s`
//! (time locked), `lock_onset_s` (null if it never locked), `steps` (ticks), `period_s`,
//! `initial_kinetic_energy_j`, `energy_balance_rel` (kinetic energy lost minus integrated
//! dissipation, relative to the loss).

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use rig_sim::{OpenLoopSummary, Sample, Scenario, run_open_loop};
use serde::Serialize;

use crate::report::Header;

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

/// Run a scenario (built-in name or TOML file) at a constant duty; write the CSV if asked.
pub fn run(scenario_name: &str, duty: f64, csv: Option<&Path>) -> anyhow::Result<OpenLoopReport> {
    let scenario = Scenario::resolve(scenario_name)?;
    let run = run_open_loop(&scenario, duty, csv.is_some());
    if let Some(path) = csv {
        write_csv(path, duty, &run.samples).with_context(|| format!("--csv {}", path.display()))?;
    }
    Ok(OpenLoopReport {
        header: Header::new("open-loop", SCHEMA_VERSION),
        scenario: scenario.name.clone(),
        period_s: scenario.plant.period_s,
        summary: run.summary,
    })
}

/// Columns of the trajectory CSV.
pub const CSV_HEADER: &str = "time_s,duty,upper_omega_rad_s,lower_omega_rad_s,road_speed_m_s,slip,mu,normal_force_n,brake_capacity_nm,brake_torque_nm,road_alpha,road_distance_m,locked,upper_counts,lower_counts,upper_speed_meas_rad_s,lower_speed_meas_rad_s";

fn write_csv(path: &Path, duty: f64, samples: &[Sample]) -> anyhow::Result<()> {
    let file = std::fs::File::create(path)?;
    let mut out = std::io::BufWriter::new(file);
    writeln!(out, "{CSV_HEADER}")?;
    for s in samples {
        let (t, m) = (&s.truth, &s.measured);
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            t.time_s,
            duty,
            t.upper_omega_rad_s,
            t.lower_omega_rad_s,
            t.road_speed_m_s,
            t.slip,
            t.mu,
            t.normal_force_n,
            t.brake_capacity_nm,
            t.brake_torque_nm,
            t.road_alpha,
            t.road_distance_m,
            u8::from(t.locked),
            m.upper_counts,
            m.lower_counts,
            m.upper_speed_rad_s,
            m.lower_speed_rad_s
        )?;
    }
    out.flush()?;
    Ok(())
}

/// Human-readable summary.
pub fn print_text(r: &OpenLoopReport) {
    let s = &r.summary;
    println!(
        "open-loop braking, scenario '{}', constant duty {}",
        r.scenario, s.duty
    );
    println!(
        "  stop:            {} after {:.3} s",
        s.stop_reason, s.stop_time_s
    );
    println!(
        "  stop distance:   {:.3} m (road surface, brake onset to stop)",
        s.stop_distance_m
    );
    println!(
        "  final slip:      {:.4}  (max {:.4})",
        s.final_slip, s.max_slip
    );
    match s.lock_onset_s {
        Some(t) => println!("  wheel locked:    at {t:.3} s, {:.3} s in all", s.locked_s),
        None => println!("  wheel locked:    never"),
    }
    println!("  ticks:           {} at T = {} s", s.steps, r.period_s);
    println!("  energy balance:  {:.2e} (relative)", s.energy_balance_rel);
}

//! `absrig replay FILE.mcap`: the log replay verification of `studies::replay` (its module
//! docs say what is compared and list the JSON keys), printed; status 1 when an output
//! differs.

use std::io::{self, Write};
use std::path::Path;

pub use studies::replay::{
    FieldMismatch, ReplayError, ReplayMismatch, ReplayReport, SCHEMA_VERSION, replay_log,
};

/// Replay the log at `path`.
pub fn run(path: &Path) -> anyhow::Result<ReplayReport> {
    Ok(studies::replay::replay_file(path)?)
}

/// Every output matched (status 0), or the first mismatch (status 1).
pub fn check(report: &ReplayReport) -> anyhow::Result<()> {
    Ok(studies::replay::check(report)?)
}

/// Human-readable summary.
pub fn print_text(out: &mut impl Write, r: &ReplayReport) -> io::Result<()> {
    writeln!(
        out,
        "replay of {}: scenario '{}', controller '{}'",
        r.file, r.scenario, r.controller
    )?;
    writeln!(
        out,
        "  {} ticks, {} controller steps, {} values compared: {}",
        r.ticks,
        r.steps,
        r.compared,
        if r.mismatches == 0 {
            "every output bit for bit equal".to_string()
        } else {
            format!("{} differ", r.mismatches)
        }
    )?;
    if let Some(m) = &r.first_mismatch {
        writeln!(
            out,
            "  first difference: tick {}, {}.{}: logged {}, replayed {}",
            m.tick, m.channel, m.field, m.logged, m.replayed
        )?;
    }
    match &r.damaged {
        Some(damage) => writeln!(
            out,
            "  the log is damaged: {damage}; replayed the ticks before it"
        )?,
        None if !r.finalized => writeln!(
            out,
            "  the log is not finalized (cut short: no summary or footer): replayed what it holds"
        )?,
        None => {}
    }
    if !r.gain_table_matches {
        writeln!(out, "  the log's gain table is not this program's")?;
    }
    Ok(())
}

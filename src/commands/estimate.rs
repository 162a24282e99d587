//! `absrig estimate`: open-loop braking with the road estimator on the simulated encoders
//! (reproduces Fig. 3: alpha_hat from an initial 0.5). The study and its report are
//! `studies::estimate` (its module docs define the figures and list the JSON keys); this
//! module resolves the arguments, says the warnings on stderr before the run, streams the
//! trajectory to `--csv` and prints.
//!
//! CSV columns (`--csv`, one row per tick; `rig_loop::fields`): `time_s`, `alpha_true`,
//! `est_alpha`, `est_alpha_std`, `mu_sched_true`, `est_mu_sched`, `mu` (the simulator's
//! instantaneous friction), `est_mu_inst`, `slip`.

use std::io::{self, Write};

use anyhow::Context;
use rig_loop::csv::CsvSink;
use rig_loop::fields::Columns;
use rig_sim::Scenario;
use studies::estimate::Estimate;

use crate::cli::EstimateArgs;
use crate::commands::run::create_csv;
use crate::report::fmt_number;

pub use studies::estimate::{EstimateReport, EstimateSettings, SCHEMA_VERSION};

impl EstimateArgs {
    /// The settings these arguments ask for.
    pub fn settings(&self) -> EstimateSettings {
        EstimateSettings {
            duty: self.duty,
            measure: self.measure,
            model: self.model,
            initial_alpha: self.initial_alpha,
        }
    }
}

/// Run the estimation for validated arguments; the trajectory is streamed to `--csv` (the
/// file is only created for a run that starts).
pub fn run(args: &EstimateArgs) -> anyhow::Result<EstimateReport> {
    let scenario = Scenario::resolve(&args.scenario)
        .with_context(|| format!("--scenario {}", args.scenario))?;
    let study = Estimate::new(&scenario, &args.settings())?;
    // a long run is said before the wait, not after
    for warning in study.warnings() {
        let _ = writeln!(io::stderr(), "warning: {warning}");
    }
    match &args.csv {
        Some(path) => {
            let mut sink = CsvSink::new(create_csv(path)?, Columns::estimate());
            let report = study.run(&mut sink);
            sink.finish()
                .with_context(|| format!("--csv {}", path.display()))?;
            Ok(report)
        }
        None => Ok(study.run(&mut ())),
    }
}

/// Human-readable summary.
pub fn print_text(out: &mut impl Write, r: &EstimateReport) -> io::Result<()> {
    writeln!(
        out,
        "road estimation, scenario '{}', open-loop duty {}, {} encoder(s), {} friction model, alpha_hat(0) = {}",
        r.scenario,
        fmt_number(r.duty),
        r.measure,
        r.model,
        fmt_number(r.initial_alpha)
    )?;
    writeln!(
        out,
        "  stop after:          {:.3} s ({} ticks)",
        r.stop_time_s, r.steps
    )?;
    writeln!(
        out,
        "  alpha true / hat:    {:.4} / {:.4} at the stop",
        r.alpha_true_final, r.alpha_hat_final
    )?;
    match r.alpha_settle_s {
        Some(t) => writeln!(
            out,
            "  alpha_settle_s:      {t:.3} s (within 5% from then to the stop)"
        ),
        None => writeln!(
            out,
            "  alpha_settle_s:      not settled (outside 5% at the stop)"
        ),
    }?;
    writeln!(
        out,
        "  mu_hat error RMS:    {:.4} (scheduling mu at slip 0.2)",
        r.mu_hat_abs_err_rms
    )?;
    writeln!(
        out,
        "  mu_inst error RMS:   {:.4} (instantaneous mu)",
        r.mu_inst_abs_err_rms
    )?;
    writeln!(out, "  slip error max:      {:.4}", r.slip_abs_err_max)?;
    Ok(())
}

//! `absrig estimate`: open-loop braking with the road estimator on the simulated encoders
//! (reproduces Fig. 3: alpha_hat from an initial 0.5).
//!
//! The estimator carries its own parameter set (`EstimatorParams::DEFAULT`, the documented
//! rig), apart from the plant's (the scenario's `[plant]`), so a scenario file can simulate
//! model mismatch. Definitions:
//! * `mu_hat` is the scheduling friction `mu(lambda* = 0.2, v_hat, alpha_hat)` of the LuGre
//!   steady state (what S(mu) of Eq. 13 uses); its error is taken against the same function
//!   of the true alpha and road speed.
//! * `mu_inst` is the instantaneous `sigma0 z + sigma1 z' + sigma2 v_rel` of the estimated
//!   state, against the simulator's instantaneous mu.
//! * `alpha_settle_s` is the time from brake onset after which `|alpha_hat - alpha| / alpha`
//!   stays within 5% until the stop.
//!
//! CSV columns (`--csv`, one row per tick; `rig_loop::fields`): `time_s`, `alpha_true`,
//! `est_alpha`, `est_alpha_std`, `mu_sched_true`, `est_mu_sched`, `mu` (the simulator's
//! instantaneous friction), `est_mu_inst`, `slip`.
//!
//! JSON keys (schema 1): `version`, `schema_version`, `command` = "estimate", `scenario`,
//! `duty`, `measure`, `model`, `initial_alpha`, `stop_time_s`, `steps`, `alpha_true_final`,
//! `alpha_hat_final`, `alpha_settle_s` (null if not settled at the stop),
//! `mu_hat_abs_err_rms`, `mu_inst_abs_err_rms`, `slip_abs_err_max`, `degraded_ticks`.

use std::io::{self, Write};

use abs_rt::EstimatorParams;
use abs_rt::road_estimator::MeasurementMode;
use anyhow::Context;
use lugre::DynamicModel;
use rig_loop::csv::CsvSink;
use rig_loop::fields::Columns;
use rig_loop::metrics::EstimatorMetrics;
use rig_loop::{Constant, Observer, OpenLoop};
use rig_sim::{Command, Scenario};
use serde::Serialize;

use crate::cli::{EstimateArgs, MeasureArg, ModelArg};
use crate::commands::run::create_csv;
use crate::report::{Header, fmt_number};

/// Schema version of the `estimate` report.
pub const SCHEMA_VERSION: u32 = 1;

/// The `estimate` report.
#[derive(Debug, Clone, Serialize)]
pub struct EstimateReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// Scenario name.
    pub scenario: String,
    /// Brake duty.
    pub duty: f64,
    /// `both` or `upper`.
    pub measure: &'static str,
    /// `lumped` or `point-contact`.
    pub model: &'static str,
    /// Initial alpha_hat.
    pub initial_alpha: f64,
    /// Brake onset to stop (s).
    pub stop_time_s: f64,
    /// Ticks.
    pub steps: u64,
    /// True (patch-averaged) alpha at the stop.
    pub alpha_true_final: f64,
    /// alpha_hat at the stop.
    pub alpha_hat_final: f64,
    /// alpha_settle_s (see the module docs); `None` if not within 5% at the stop.
    pub alpha_settle_s: Option<f64>,
    /// RMS of |mu_hat - mu(0.2, v, alpha)| over the run.
    pub mu_hat_abs_err_rms: f64,
    /// RMS of |mu_inst_hat - mu| over the run.
    pub mu_inst_abs_err_rms: f64,
    /// Largest |slip_hat - slip| over the run.
    pub slip_abs_err_max: f64,
    /// Ticks with a degraded estimator health flag.
    pub degraded_ticks: u64,
}

/// What `absrig estimate` does to a resolved scenario: every flag but `--scenario`, `--json`
/// and `--csv` (the Python bindings fill it from their arguments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimateSettings {
    /// Brake PWM duty in [0, 1] (validated by the caller).
    pub duty: f64,
    /// `--measure`, if given.
    pub measure: Option<MeasureArg>,
    /// `--model`, if given.
    pub model: Option<ModelArg>,
    /// `--initial-alpha`, if given (validated by the caller).
    pub initial_alpha: Option<f64>,
}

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

/// The estimator's parameters: the defaults configured for the scenario's rig, then the
/// scenario's `[estimator]` table (`rig_loop::config::estimator_params`), then the flags
/// given on the command line.
fn estimator_params(
    settings: &EstimateSettings,
    scenario: &Scenario,
) -> anyhow::Result<EstimatorParams> {
    let mut params = rig_loop::config::estimator_params(EstimatorParams::DEFAULT, scenario)?;
    if let Some(measure) = settings.measure {
        params.measurement = match measure {
            MeasureArg::Both => MeasurementMode::BothEncoders,
            MeasureArg::Upper => MeasurementMode::UpperEncoderOnly,
        };
    }
    if let Some(model) = settings.model {
        params.friction_model = match model {
            ModelArg::Lumped => DynamicModel::AverageLumped,
            ModelArg::PointContact => DynamicModel::PointContact,
        };
    }
    if let Some(alpha) = settings.initial_alpha {
        params.initial_alpha = alpha;
    }
    Ok(params)
}

/// Run the estimation for validated arguments; the trajectory is streamed to `--csv`.
pub fn run(args: &EstimateArgs) -> anyhow::Result<EstimateReport> {
    let scenario = Scenario::resolve(&args.scenario)?;
    let settings = args.settings();
    match &args.csv {
        Some(path) => {
            let (report, sink) = run_scenario(&scenario, &settings, || {
                Ok(CsvSink::new(create_csv(path)?, Columns::estimate()))
            })?;
            sink.finish()
                .with_context(|| format!("--csv {}", path.display()))?;
            Ok(report)
        }
        None => run_scenario(&scenario, &settings, || Ok(())).map(|(report, ())| report),
    }
}

/// Run the estimation on a resolved scenario: the estimator's parameters are checked first,
/// then `observer` is made (a CSV file is only created for a run that starts) and watches
/// every tick beside the metrics; it is handed back with the report.
pub fn run_scenario<O: Observer>(
    scenario: &Scenario,
    settings: &EstimateSettings,
    observer: impl FnOnce() -> anyhow::Result<O>,
) -> anyhow::Result<(EstimateReport, O)> {
    let params = estimator_params(settings, scenario)?;
    rig_loop::envelope::check_estimator_envelope(scenario, &params)?;
    crate::commands::run::check_work(scenario, rig_loop::envelope::ESTIMATOR_STEP_COST_S)?;
    let mut open_loop =
        OpenLoop::new(scenario, Constant(Command::brake(settings.duty))).with_estimator(params)?;
    let mut metrics = EstimatorMetrics::default();
    let mut observer = observer()?;
    open_loop.run(&mut (&mut metrics, &mut observer));
    let f = metrics.figures();
    let report = EstimateReport {
        header: Header::new("estimate", SCHEMA_VERSION),
        scenario: scenario.name.clone(),
        duty: settings.duty,
        measure: match params.measurement {
            MeasurementMode::BothEncoders => "both",
            MeasurementMode::UpperEncoderOnly => "upper",
        },
        model: match params.friction_model {
            DynamicModel::AverageLumped => "lumped",
            DynamicModel::PointContact => "point-contact",
        },
        initial_alpha: params.initial_alpha,
        stop_time_s: f.stop_time_s,
        steps: f.steps,
        alpha_true_final: f.alpha_true_final,
        alpha_hat_final: f.alpha_hat_final,
        alpha_settle_s: f.alpha_settle_s,
        mu_hat_abs_err_rms: f.mu_hat_abs_err_rms,
        mu_inst_abs_err_rms: f.mu_inst_abs_err_rms,
        slip_abs_err_max: f.slip_abs_err_max,
        degraded_ticks: f.degraded_ticks,
    };
    Ok((report, observer))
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

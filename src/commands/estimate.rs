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
//! JSON keys (schema 1): `version`, `schema_version`, `command` = "estimate", `scenario`,
//! `duty`, `measure`, `model`, `initial_alpha`, `stop_time_s`, `steps`, `alpha_true_final`,
//! `alpha_hat_final`, `alpha_settle_s` (null if not settled at the stop),
//! `mu_hat_abs_err_rms`, `mu_inst_abs_err_rms`, `slip_abs_err_max`, `degraded_ticks`.

use std::io::Write;
use std::path::Path;

use abs_rt::road_estimator::MeasurementMode;
use abs_rt::{AlphaSettle, EstimatorInput, EstimatorParams, RoadEstimator};
use anyhow::Context;
use lugre::DynamicModel;
use rig_sim::{Command, Scenario};
use serde::Serialize;

use crate::cli::{EstimateArgs, MeasureArg, ModelArg};
use crate::report::Header;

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

fn estimator_params(args: &EstimateArgs) -> EstimatorParams {
    EstimatorParams {
        measurement: match args.measure {
            MeasureArg::Both => MeasurementMode::BothEncoders,
            MeasureArg::Upper => MeasurementMode::UpperEncoderOnly,
        },
        friction_model: match args.model {
            ModelArg::Lumped => DynamicModel::AverageLumped,
            ModelArg::PointContact => DynamicModel::PointContact,
        },
        initial_alpha: args.initial_alpha,
        ..EstimatorParams::DEFAULT
    }
}

/// Run the estimation for validated arguments.
pub fn run(args: &EstimateArgs) -> anyhow::Result<EstimateReport> {
    let scenario = Scenario::resolve(&args.scenario)?;
    let mut params = estimator_params(args);
    crate::overrides::apply_estimator_overrides(&mut params, scenario.estimator.as_ref())?;
    let mut estimator =
        RoadEstimator::new(params).map_err(|e| anyhow::anyhow!("estimator parameters: {e:?}"))?;
    let mut sim = scenario.simulator();
    let lugre = scenario.plant.friction.lugre;
    let mut settle = AlphaSettle::new(AlphaSettle::DEFAULT_TOLERANCE);
    let mut csv = match &args.csv {
        Some(path) => Some(open_csv(path).with_context(|| format!("--csv {}", path.display()))?),
        None => None,
    };
    let command = Command::brake(args.duty);
    let (mut sq_mu_hat, mut sq_mu_inst, mut slip_err, mut degraded, mut n) =
        (0.0, 0.0, 0.0f64, 0u64, 0u64);
    loop {
        let sample = sim.step(&command);
        let (t, m) = (&sample.truth, &sample.measured);
        let out = estimator.step(&EstimatorInput {
            duty: args.duty,
            upper_counts: m.upper_counts,
            lower_counts: m.lower_counts,
        });
        settle.record(t.time_s, out.road_alpha, t.road_alpha);
        let mu_sched_true = lugre::steady_state_mu(
            &lugre,
            t.road_alpha,
            params.scheduling_slip,
            t.road_speed_m_s,
        );
        sq_mu_hat += (out.scheduling_mu - mu_sched_true).powi(2);
        sq_mu_inst += (out.instantaneous_mu - t.mu).powi(2);
        slip_err = slip_err.max((out.slip - t.slip).abs());
        degraded += u64::from(out.health.degraded());
        n += 1;
        if let Some(w) = csv.as_mut() {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{}",
                t.time_s,
                t.road_alpha,
                out.road_alpha,
                out.road_alpha_std,
                mu_sched_true,
                out.scheduling_mu,
                t.mu,
                out.instantaneous_mu,
                t.slip
            )?;
        }
        if sample.stop.is_some() {
            if let Some(mut w) = csv {
                w.flush()?;
            }
            return Ok(EstimateReport {
                header: Header::new("estimate", SCHEMA_VERSION),
                scenario: scenario.name.clone(),
                duty: args.duty,
                measure: match params.measurement {
                    MeasurementMode::BothEncoders => "both",
                    MeasurementMode::UpperEncoderOnly => "upper",
                },
                model: match params.friction_model {
                    DynamicModel::AverageLumped => "lumped",
                    DynamicModel::PointContact => "point-contact",
                },
                initial_alpha: params.initial_alpha,
                stop_time_s: t.time_s,
                steps: n,
                alpha_true_final: t.road_alpha,
                alpha_hat_final: out.road_alpha,
                alpha_settle_s: settle.settle_time_s(),
                mu_hat_abs_err_rms: (sq_mu_hat / n as f64).sqrt(),
                mu_inst_abs_err_rms: (sq_mu_inst / n as f64).sqrt(),
                slip_abs_err_max: slip_err,
                degraded_ticks: degraded,
            });
        }
    }
}

fn open_csv(path: &Path) -> anyhow::Result<std::io::BufWriter<std::fs::File>> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        w,
        "time_s,alpha_true,alpha_hat,alpha_hat_std,mu_sched_true,mu_hat,mu_true,mu_inst_hat,slip_true"
    )?;
    Ok(w)
}

/// Human-readable summary.
pub fn print_text(r: &EstimateReport) {
    println!(
        "road estimation, scenario '{}', open-loop duty {}, {} encoder(s), {} friction model, alpha_hat(0) = {}",
        r.scenario, r.duty, r.measure, r.model, r.initial_alpha
    );
    println!(
        "  stop after:          {:.3} s ({} ticks)",
        r.stop_time_s, r.steps
    );
    println!(
        "  alpha true / hat:    {:.4} / {:.4} at the stop",
        r.alpha_true_final, r.alpha_hat_final
    );
    match r.alpha_settle_s {
        Some(t) => println!("  alpha_settle_s:      {t:.3} s (within 5% from then to the stop)"),
        None => println!("  alpha_settle_s:      not settled (outside 5% at the stop)"),
    }
    println!(
        "  mu_hat error RMS:    {:.4} (scheduling mu at slip 0.2)",
        r.mu_hat_abs_err_rms
    );
    println!(
        "  mu_inst error RMS:   {:.4} (instantaneous mu)",
        r.mu_inst_abs_err_rms
    );
    println!("  slip error max:      {:.4}", r.slip_abs_err_max);
}

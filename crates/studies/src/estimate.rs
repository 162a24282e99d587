//! The estimation study (`absrig estimate`): open-loop braking with the road estimator on
//! the simulated encoders (reproduces Fig. 3: alpha_hat from an initial 0.5).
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
//! JSON keys (schema 1): `version`, `schema_version`, `schema_minor`, `command` =
//! "estimate", `scenario`, `duty`, `measure`, `model`, `initial_alpha`, `stop_time_s`,
//! `steps`, `alpha_true_final`, `alpha_hat_final`, `alpha_settle_s` (null if not settled at
//! the stop), `mu_hat_abs_err_rms`, `mu_inst_abs_err_rms`, `slip_abs_err_max`,
//! `degraded_ticks`. The warnings ([`EstimateReport::warnings`]) are not among them: the
//! command line says them on stderr, the Python package returns them beside the report.

use abs_rt::EstimatorParams;
use abs_rt::road_estimator::MeasurementMode;
use lugre::DynamicModel;
use rig_loop::metrics::EstimatorMetrics;
use rig_loop::{Constant, Observer, OpenLoop, SetupError};
use rig_sim::{Command, Scenario};
use serde::Serialize;

use crate::report::Header;
use crate::{MeasureArg, ModelArg};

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
    /// What was found before the run (a long run: `rig_loop::envelope::check_work`); not in
    /// the JSON.
    #[serde(skip)]
    pub warnings: Vec<String>,
}

/// What the study does to a resolved scenario: every flag of `absrig estimate` but
/// `--scenario`, `--json` and `--csv` (the Python bindings fill it from their arguments).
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

/// The estimator's parameters: the defaults configured for the scenario's rig, then the
/// scenario's `[estimator]` table (`rig_loop::config::estimator_params`), then the settings.
pub fn estimator_params(
    settings: &EstimateSettings,
    scenario: &Scenario,
) -> Result<EstimatorParams, SetupError> {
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

/// An estimation study, checked and ready to run: [`Estimate::warnings`] before the run
/// (a front end says them before the wait), [`Estimate::run`] for the report.
#[derive(Debug)]
pub struct Estimate {
    scenario: String,
    settings: EstimateSettings,
    params: EstimatorParams,
    open_loop: OpenLoop<Constant>,
    warnings: Vec<String>,
}

impl Estimate {
    /// The study of `scenario` (valid) with `settings`: the estimator's parameters and its
    /// speed envelope are checked, and the work budget (refused above the limit, a warning
    /// above the warning level).
    pub fn new(scenario: &Scenario, settings: &EstimateSettings) -> Result<Self, SetupError> {
        let params = estimator_params(settings, scenario)?;
        rig_loop::envelope::check_estimator_envelope(scenario, &params)?;
        let stop = scenario.stop_conditions();
        let warnings = rig_loop::envelope::check_work(
            scenario,
            &stop,
            rig_loop::envelope::ESTIMATOR_STEP_COST_S,
        )?
        .into_iter()
        .collect();
        let open_loop = OpenLoop::new(scenario, Constant(Command::brake(settings.duty)))
            .with_estimator(params)?;
        Ok(Self {
            scenario: scenario.name.clone(),
            settings: *settings,
            params,
            open_loop,
            warnings,
        })
    }

    /// What the checks found (also the report's `warnings`).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Run to the stop, `observer` watching every tick beside the metrics.
    pub fn run(mut self, observer: &mut impl Observer) -> EstimateReport {
        let mut metrics = EstimatorMetrics::default();
        self.open_loop.run(&mut (&mut metrics, observer));
        let f = metrics.figures();
        let params = &self.params;
        EstimateReport {
            header: Header::new("estimate", SCHEMA_VERSION),
            scenario: self.scenario,
            duty: self.settings.duty,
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
            warnings: self.warnings,
        }
    }
}

/// The study of `scenario` with `settings` in one call ([`Estimate::new`], then
/// [`Estimate::run`] with `observer`); the warnings are in the report.
pub fn run_scenario(
    scenario: &Scenario,
    settings: &EstimateSettings,
    observer: &mut impl Observer,
) -> Result<EstimateReport, SetupError> {
    Ok(Estimate::new(scenario, settings)?.run(observer))
}

//! The figures of `absrig estimate`: how well the road estimator follows the truth in an
//! open-loop stop.

use abs_rt::AlphaSettle;

use crate::observer::Observer;
use crate::record::TickRecord;

/// The estimator's figures over a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorFigures {
    /// Ticks observed.
    pub steps: u64,
    /// Time of the last tick (s).
    pub stop_time_s: f64,
    /// True (patch-averaged) alpha at the last tick.
    pub alpha_true_final: f64,
    /// alpha_hat at the last tick.
    pub alpha_hat_final: f64,
    /// `alpha_settle_s` (see [`AlphaSettle`]), counted from the start of the run; `None` if
    /// not within 5 % at the last tick.
    pub alpha_settle_s: Option<f64>,
    /// RMS of `mu_hat - mu(lambda*, v, alpha)` (the scheduling friction).
    pub mu_hat_abs_err_rms: f64,
    /// RMS of the instantaneous friction's error.
    pub mu_inst_abs_err_rms: f64,
    /// Largest |slip_hat - slip|.
    pub slip_abs_err_max: f64,
    /// Ticks with a degraded health flag.
    pub degraded_ticks: u64,
}

/// Accumulates [`EstimatorFigures`] from records that carry an estimator report.
#[derive(Debug, Clone, Copy)]
pub struct EstimatorMetrics {
    settle: AlphaSettle,
    sq_mu_hat: f64,
    sq_mu_inst: f64,
    slip_err: f64,
    degraded: u64,
    n: u64,
    last: Option<LastTick>,
}

/// What the figures keep of the last tick.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LastTick {
    time_s: f64,
    alpha_true: f64,
    alpha_hat: f64,
}

impl Default for EstimatorMetrics {
    fn default() -> Self {
        Self {
            settle: AlphaSettle::new(AlphaSettle::DEFAULT_TOLERANCE),
            sq_mu_hat: 0.0,
            sq_mu_inst: 0.0,
            slip_err: 0.0,
            degraded: 0,
            n: 0,
            last: None,
        }
    }
}

impl EstimatorMetrics {
    /// The figures so far.
    pub fn figures(&self) -> EstimatorFigures {
        let last = self.last.unwrap_or(LastTick {
            time_s: f64::NAN,
            alpha_true: f64::NAN,
            alpha_hat: f64::NAN,
        });
        let n = self.n as f64;
        EstimatorFigures {
            steps: self.n,
            stop_time_s: last.time_s,
            alpha_true_final: last.alpha_true,
            alpha_hat_final: last.alpha_hat,
            alpha_settle_s: self.settle.settle_time_s(),
            mu_hat_abs_err_rms: (self.sq_mu_hat / n).sqrt(),
            mu_inst_abs_err_rms: (self.sq_mu_inst / n).sqrt(),
            slip_abs_err_max: self.slip_err,
            degraded_ticks: self.degraded,
        }
    }
}

impl Observer for EstimatorMetrics {
    fn on_tick(&mut self, r: &TickRecord) {
        let Some(out) = r.estimator else { return };
        let t = &r.sample.truth;
        self.settle.record(t.time_s, out.road_alpha, t.road_alpha);
        self.sq_mu_hat += (out.scheduling_mu - r.true_mu_sched).powi(2);
        self.sq_mu_inst += (out.instantaneous_mu - t.mu).powi(2);
        self.slip_err = self.slip_err.max((out.slip - t.slip).abs());
        self.degraded += u64::from(out.health.degraded());
        self.n += 1;
        self.last = Some(LastTick {
            time_s: t.time_s,
            alpha_true: t.road_alpha,
            alpha_hat: out.road_alpha,
        });
    }
}

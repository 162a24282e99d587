//! Shared helpers: estimator parameters from the plant's (tests only: `abs_rt` does not
//! depend on `rig_sim`), and an open-loop run of the plant with the estimator attached, through
//! `rig_loop`.
#![allow(dead_code)]

use abs_rt::{AlphaSettle, EstimatorParams};
use rig_loop::{Constant, Observer, OpenLoop, TickRecord};
use rig_sim::{Command, PlantParams, Scenario};

/// The estimator's parameters equal to a plant's (no mismatch).
pub fn params_from_plant(plant: &PlantParams) -> EstimatorParams {
    // the plant's rig and actuator are the estimator's types (rig_model's)
    EstimatorParams {
        rig: plant.rig,
        actuator: plant.actuator,
        lugre: plant.friction.lugre,
        friction_model: plant.friction.model,
        encoder_counts_per_rev: plant.sensors.encoder_counts_per_rev,
        period_s: plant.period_s,
        ..EstimatorParams::DEFAULT
    }
}

/// Result of one open-loop braking run with the estimator attached.
#[derive(Debug, Clone, Copy)]
pub struct RunFigures {
    /// alpha_settle_s (None: not within 5 % at the stop).
    pub settle_s: Option<f64>,
    /// alpha_hat at the stop.
    pub final_alpha: f64,
    /// True alpha at the stop.
    pub true_alpha: f64,
    /// Mean alpha_hat over the last half of the run.
    pub mean_alpha_late: f64,
    /// Stop time (s).
    pub stop_s: f64,
    /// Mean true slip over the run.
    pub mean_slip: f64,
    /// Largest |slip_hat - slip|.
    pub max_slip_err: f64,
    /// Mean NIS.
    pub mean_nis: f64,
    /// Ticks with any degraded health flag.
    pub degraded_ticks: u64,
    /// alpha_hat at 0.1 / 0.2 / 0.3 s.
    pub alpha_at: [f64; 3],
}

/// Brake at constant `duty` from free rolling (plant `scenario.plant`), feeding the measured
/// counts and the duty to an estimator built from `est_params`.
pub fn run(scenario: &Scenario, duty: f64, est_params: EstimatorParams) -> RunFigures {
    run_traced(scenario, duty, est_params, |_, _, _| {})
}

/// As [`run`], calling `trace(time, sample, output)` every tick.
pub fn run_traced(
    scenario: &Scenario,
    duty: f64,
    est_params: EstimatorParams,
    trace: impl FnMut(f64, &rig_sim::Sample, &abs_rt::EstimatorOutput),
) -> RunFigures {
    let mut watch = Figures {
        trace,
        settle: AlphaSettle::default(),
        samples: Vec::new(),
        slip_sum: 0.0,
        max_slip_err: 0.0,
        nis_sum: 0.0,
        nis_n: 0,
        degraded: 0,
        alpha_at: [f64::NAN; 3],
    };
    let (last, _) = OpenLoop::new(scenario, Constant(Command::brake(duty)))
        .with_estimator(est_params)
        .unwrap()
        .run(&mut watch);
    let out = last.estimator.unwrap();
    let samples = &watch.samples;
    let half = samples.len() / 2;
    let late: f64 =
        samples[half..].iter().map(|x| x.1).sum::<f64>() / (samples.len() - half) as f64;
    RunFigures {
        settle_s: watch.settle.settle_time_s(),
        final_alpha: out.road_alpha,
        true_alpha: last.sample.truth.road_alpha,
        mean_alpha_late: late,
        stop_s: last.sample.truth.time_s,
        mean_slip: watch.slip_sum / samples.len() as f64,
        max_slip_err: watch.max_slip_err,
        mean_nis: watch.nis_sum / watch.nis_n.max(1) as f64,
        degraded_ticks: watch.degraded,
        alpha_at: watch.alpha_at,
    }
}

/// The observer behind [`run_traced`].
struct Figures<F> {
    trace: F,
    settle: AlphaSettle,
    samples: Vec<(f64, f64, f64)>,
    slip_sum: f64,
    max_slip_err: f64,
    nis_sum: f64,
    nis_n: u64,
    degraded: u64,
    alpha_at: [f64; 3],
}

impl<F: FnMut(f64, &rig_sim::Sample, &abs_rt::EstimatorOutput)> Observer for Figures<F> {
    fn on_tick(&mut self, r: &TickRecord) {
        let (s, out) = (&r.sample, r.estimator.unwrap());
        let t = s.truth.time_s;
        (self.trace)(t, s, &out);
        self.settle.record(t, out.road_alpha, s.truth.road_alpha);
        self.samples.push((t, out.road_alpha, s.truth.road_alpha));
        self.slip_sum += s.truth.slip;
        if !out.health.initializing {
            self.max_slip_err = self.max_slip_err.max((out.slip - s.truth.slip).abs());
        }
        if let Some(n) = out.nis {
            self.nis_sum += n;
            self.nis_n += 1;
        }
        if out.health.degraded() {
            self.degraded += 1;
        }
        for (i, at) in [0.1, 0.2, 0.3].iter().enumerate() {
            if (t - at).abs() < 0.5e-3 {
                self.alpha_at[i] = out.road_alpha;
            }
        }
    }
}

/// The three roads with their duties.
pub const ROADS: [(&str, f64); 3] = [("dry", 1.0), ("wet", 0.48), ("frozen", 0.44)];

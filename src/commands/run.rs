//! `absrig run`: one closed-loop braking run, the controller of `abs_rt` against the simulated
//! rig, with its summary and trajectory.
//!
//! ## Summary keys (`--json`, schema 1)
//!
//! * `version`, `schema_version`, `command` = "run", `scenario`, `controller`, `seed`,
//!   `period_s`.
//! * `stop_distance_m`, `stop_time_s`: road-surface distance and time from brake onset to the
//!   cut-off speed (10 km/h unless the scenario says otherwise).
//! * `slip_target`: lambda* (0.2).
//! * `slip_rmse`, `slip_within_002`: the true slip against the target, from 0.3 s after
//!   onset to the stop, excluding 0.3 s after each road change. `slip_within_002` is the
//!   fraction of those ticks with `|slip - target| <= 0.02`.
//! * `max_slip`; `wheel_lock_s`, the time with true slip > 0.9.
//! * `recovery_s`: after the last road change, the time until `|slip - target| <= 0.02` holds
//!   for 50 ms (null without a road change).
//! * `alpha_true_final`, `alpha_hat_final`.
//! * `alpha_settle_s`: as in `absrig estimate`, counted from the last road change where
//!   there is one.
//! * `mu_hat_abs_err_rms`: the controller's scheduling friction against
//!   mu(0.2, v, alpha_true), over the run.
//! * `steps`.
//! * `step_ns_p50`, `step_ns_p99`, `step_ns_max`: wall time of `Controller::step`.
//! * `saturated_frac`: the fraction of braking ticks with the torque command at a limit.
//! * `faults`: ticks with a fault flag (stale input, estimator degraded, non-finite, gain held).
//! * `realtime`: with `--realtime`, the pacing report (`jitter_us_p99`, `jitter_us_max`,
//!   `deadline_misses`).

use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

use abs_rt::AlphaSettle;
use abs_rt::controller::{Controller, ControllerKind, ControllerParams, Inputs, Outputs};
use anyhow::Context;
use rig_sim::{Command, Sample, Scenario};
use serde::Serialize;

use crate::report::Header;

/// Schema version of the `run` report.
pub const SCHEMA_VERSION: u32 = 1;

/// Start of the slip-statistics window after brake onset (s).
pub const SETTLE_WINDOW_S: f64 = 0.3;
/// Exclusion after each road change (s).
pub const CHANGE_EXCLUSION_S: f64 = 0.3;
/// Band of `slip_within_002` and `recovery_s`.
pub const SLIP_BAND: f64 = 0.02;
/// How long the slip must stay in the band to count as recovered (s).
pub const RECOVERY_HOLD_S: f64 = 0.05;

/// Pacing report of `--realtime`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct RealtimeReport {
    /// 99th percentile of the wake-up lateness (us).
    pub jitter_us_p99: f64,
    /// Largest wake-up lateness (us).
    pub jitter_us_max: f64,
    /// Ticks whose work finished after their deadline.
    pub deadline_misses: u64,
}

/// The `run` summary.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// Scenario.
    pub scenario: String,
    /// Controller name.
    pub controller: &'static str,
    /// Noise seed of the plant.
    pub seed: u64,
    /// Control period (s).
    pub period_s: f64,
    /// Road-surface distance from brake onset to the cut-off speed (m).
    pub stop_distance_m: f64,
    /// Brake onset to the cut-off speed (s).
    pub stop_time_s: f64,
    /// Target slip lambda*.
    pub slip_target: f64,
    /// RMS of true slip minus target over the window (see the module docs).
    pub slip_rmse: f64,
    /// Fraction of window ticks with |slip - target| <= 0.02.
    pub slip_within_002: f64,
    /// Largest true slip.
    pub max_slip: f64,
    /// Time with true slip > 0.9 (s).
    pub wheel_lock_s: f64,
    /// Time after the last road change until the slip stays in the band for 50 ms (s).
    pub recovery_s: Option<f64>,
    /// True (patch-averaged) alpha at the stop.
    pub alpha_true_final: f64,
    /// Estimated alpha at the stop.
    pub alpha_hat_final: f64,
    /// alpha_settle_s, from the last road change if there is one (s).
    pub alpha_settle_s: Option<f64>,
    /// RMS of the scheduling friction error.
    pub mu_hat_abs_err_rms: f64,
    /// Ticks.
    pub steps: u64,
    /// Median wall time of `Controller::step` (ns).
    pub step_ns_p50: u64,
    /// 99th percentile (ns).
    pub step_ns_p99: u64,
    /// Largest (ns).
    pub step_ns_max: u64,
    /// Fraction of braking ticks with the torque command at a limit.
    pub saturated_frac: f64,
    /// Ticks with a fault flag.
    pub faults: u64,
    /// Pacing report (only with `--realtime`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub realtime: Option<RealtimeReport>,
}

/// One tick of the trajectory.
#[derive(Debug, Clone, Copy)]
pub struct Tick {
    /// Simulator sample.
    pub sample: Sample,
    /// Controller output.
    pub out: Outputs,
    /// True scheduling friction.
    pub true_mu: f64,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct ClosedLoopRun {
    /// Summary.
    pub report: RunReport,
    /// Trajectory (empty unless recorded).
    pub ticks: Vec<Tick>,
}

/// The controller's inputs for a simulator sample: its tick and encoder counts (only what the
/// rig measures), the brake request, and the true scheduling friction (read by `oracle`
/// only; NaN where it is not known).
pub fn controller_inputs(sample: &Sample, brake_request: bool, true_mu: f64) -> Inputs {
    Inputs {
        tick: sample.measured.tick,
        upper_counts: sample.measured.upper_counts,
        lower_counts: sample.measured.lower_counts,
        brake_request,
        true_mu,
    }
}

/// Run `kind` on `scenario`. `record` keeps the trajectory; `realtime` paces the loop.
pub fn run_closed_loop(
    scenario: &Scenario,
    params: ControllerParams,
    record: bool,
    realtime: bool,
) -> anyhow::Result<ClosedLoopRun> {
    let mut controller =
        Controller::new(params).map_err(|e| anyhow::anyhow!("controller parameters: {e:?}"))?;
    let mut sim = scenario.simulator();
    let lugre = scenario.plant.friction.lugre;
    let target = params.target_slip;
    let period = scenario.plant.period_s;
    // Road changes are detected from the truth (the first tick at which the patch-averaged
    // alpha moves), so time- and distance-triggered changes count alike.
    let mut changes: Vec<f64> = Vec::new();
    let mut prev_alpha = scenario.road.initial_alpha;
    let mut in_band: Vec<(f64, bool)> = Vec::new();
    let mut ticks = Vec::new();
    let mut step_ns: Vec<u64> = Vec::new();
    let mut duty = 0.0;
    let mut window = SlipWindow::default();
    let (mut max_slip, mut lock_ticks) = (0.0f64, 0u64);
    let (mut mu_sq, mut saturated, mut braking, mut faults) = (0.0, 0u64, 0u64, 0u64);
    let mut settle = AlphaSettle::new(AlphaSettle::DEFAULT_TOLERANCE);
    let mut lateness_us: Vec<f64> = Vec::new();
    let mut misses = 0u64;
    let start = Instant::now();
    loop {
        let sample = sim.step(&Command::brake(duty));
        let t = sample.truth;
        let true_mu = lugre::steady_state_mu(&lugre, t.road_alpha, target, t.road_speed_m_s);
        let inputs = controller_inputs(&sample, true, true_mu);
        if realtime {
            // sleep to within 200 us of the deadline, then spin: OS sleeps overshoot by tens of us
            let deadline = start + Duration::from_secs_f64(t.time_s - period);
            let spin = Duration::from_micros(200);
            let now = Instant::now();
            if now + spin < deadline {
                std::thread::sleep(deadline - now - spin);
            }
            while Instant::now() < deadline {
                std::hint::spin_loop();
            }
            lateness_us.push(
                Instant::now()
                    .saturating_duration_since(deadline)
                    .as_secs_f64()
                    * 1e6,
            );
        }
        let t0 = Instant::now();
        let out = controller.step(&inputs);
        step_ns.push(t0.elapsed().as_nanos() as u64);
        if realtime && Instant::now() > start + Duration::from_secs_f64(t.time_s) {
            misses += 1;
        }
        duty = out.duty;
        // statistics
        let time = t.time_s;
        if (t.road_alpha - prev_alpha).abs() > 1e-12
            && changes
                .last()
                .is_none_or(|c| time - c > 2.0 * CHANGE_EXCLUSION_S)
        {
            // a new boundary entered the patch during this tick
            changes.push(time - period);
            settle = AlphaSettle::new(AlphaSettle::DEFAULT_TOLERANCE);
            in_band.clear();
        }
        prev_alpha = t.road_alpha;
        let excluded = changes
            .iter()
            .any(|c| time >= *c && time < c + CHANGE_EXCLUSION_S);
        if time >= SETTLE_WINDOW_S && !excluded {
            let e = t.slip - target;
            window.record(e);
        }
        max_slip = max_slip.max(t.slip);
        lock_ticks += u64::from(t.slip > 0.9);
        mu_sq += (out.mu_hat - true_mu).powi(2);
        braking += u64::from(out.phase == abs_rt::controller::Phase::Braking);
        saturated += u64::from(out.flags.saturated);
        faults += u64::from(out.flags.fault());
        let since_change = changes.last().map_or(time, |c| time - c);
        settle.record(since_change, out.alpha_hat, t.road_alpha);
        if !changes.is_empty() {
            in_band.push((since_change, (t.slip - target).abs() <= SLIP_BAND));
        }
        if record {
            ticks.push(Tick {
                sample,
                out,
                true_mu,
            });
        }
        if sample.stop.is_some() {
            step_ns.sort_unstable();
            let pct = |q: f64| step_ns[((step_ns.len() - 1) as f64 * q).round() as usize];
            let recovery = (!changes.is_empty())
                .then(|| recovery_time(&in_band, period))
                .flatten();
            let realtime_report = realtime.then(|| {
                lateness_us.sort_by(f64::total_cmp);
                RealtimeReport {
                    jitter_us_p99: lateness_us
                        [((lateness_us.len() - 1) as f64 * 0.99).round() as usize],
                    jitter_us_max: *lateness_us.last().unwrap_or(&0.0),
                    deadline_misses: misses,
                }
            });
            let steps = sample.measured.tick;
            let report = RunReport {
                header: Header::new("run", SCHEMA_VERSION),
                scenario: scenario.name.clone(),
                controller: params.kind.name(),
                seed: scenario.plant.noise.seed,
                period_s: period,
                stop_distance_m: t.road_distance_m,
                stop_time_s: t.time_s,
                slip_target: target,
                slip_rmse: window.rmse(),
                slip_within_002: window.within_band(),
                max_slip,
                wheel_lock_s: lock_ticks as f64 * period,
                recovery_s: recovery,
                alpha_true_final: t.road_alpha,
                alpha_hat_final: out.alpha_hat,
                alpha_settle_s: settle.settle_time_s(),
                mu_hat_abs_err_rms: (mu_sq / steps as f64).sqrt(),
                steps,
                step_ns_p50: pct(0.5),
                step_ns_p99: pct(0.99),
                step_ns_max: pct(1.0),
                saturated_frac: if braking > 0 {
                    saturated as f64 / braking as f64
                } else {
                    0.0
                },
                faults,
                realtime: realtime_report,
            };
            return Ok(ClosedLoopRun { report, ticks });
        }
    }
}

/// The slip-error statistics of `slip_rmse` and `slip_within_002` over the ticks recorded.
#[derive(Debug, Clone, Copy, Default)]
pub struct SlipWindow {
    sum_sq: f64,
    ticks: u64,
    in_band: u64,
}

impl SlipWindow {
    /// One tick with slip error `e` (true slip minus target).
    pub fn record(&mut self, e: f64) {
        self.sum_sq += e * e;
        self.ticks += 1;
        self.in_band += u64::from(e.abs() <= SLIP_BAND);
    }

    /// Root mean square of the errors; NaN before the first tick.
    pub fn rmse(&self) -> f64 {
        if self.ticks > 0 {
            (self.sum_sq / self.ticks as f64).sqrt()
        } else {
            f64::NAN
        }
    }

    /// Share of the ticks with |e| <= [`SLIP_BAND`]; NaN before the first tick.
    pub fn within_band(&self) -> f64 {
        if self.ticks > 0 {
            self.in_band as f64 / self.ticks as f64
        } else {
            f64::NAN
        }
    }
}

/// How long after a road change an excursion from the band still counts as part of the
/// recovery (s).
pub const RECOVERY_WINDOW_S: f64 = 0.5;

/// `recovery_s` from `(time since the change, in band)` per tick: the start of the in-band
/// stretch that follows the last excursion within [`RECOVERY_WINDOW_S`] of the change, if
/// that stretch lasts [`RECOVERY_HOLD_S`]; 0 if the slip never left the band in the window;
/// `None` if it did not recover before the stop.
pub fn recovery_time(in_band: &[(f64, bool)], period: f64) -> Option<f64> {
    let last_out = in_band
        .iter()
        .rposition(|(t, ok)| !ok && *t < RECOVERY_WINDOW_S);
    let Some(i) = last_out else { return Some(0.0) };
    let rest = &in_band[i + 1..];
    let start = rest.first()?.0;
    let held = rest.iter().take_while(|(_, ok)| *ok).last()?.0 - start;
    (held >= RECOVERY_HOLD_S - 0.5 * period).then_some(start.max(0.0))
}

/// Columns of the closed-loop trajectory CSV.
pub const CSV_HEADER: &str = "time_s,duty,slip,slip_hat,slip_ref,road_speed_m_s,upper_omega_rad_s,lower_omega_rad_s,mu,mu_sched_true,mu_hat,alpha_true,alpha_hat,brake_torque_nm,torque_cmd_nm,torque_ff_nm,normal_force_n,locked,saturated,clamped";

/// Write the trajectory.
pub fn write_csv(path: &Path, ticks: &[Tick]) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut w = std::io::BufWriter::new(
        std::fs::File::create(path).with_context(|| format!("{}", path.display()))?,
    );
    write_csv_to(&mut w, ticks)?;
    w.flush()?;
    Ok(())
}

/// The `--csv` trajectory (header and one row per tick) into any writer; [`write_csv`] puts
/// it in a file.
pub fn write_csv_to(w: &mut impl Write, ticks: &[Tick]) -> std::io::Result<()> {
    writeln!(w, "{CSV_HEADER}")?;
    for k in ticks {
        let (t, o) = (&k.sample.truth, &k.out);
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            t.time_s,
            o.duty,
            t.slip,
            o.slip_hat,
            o.slip_ref,
            t.road_speed_m_s,
            t.upper_omega_rad_s,
            t.lower_omega_rad_s,
            t.mu,
            k.true_mu,
            o.mu_hat,
            t.road_alpha,
            o.alpha_hat,
            t.brake_torque_nm,
            o.torque_cmd_nm,
            o.torque_ff_nm,
            t.normal_force_n,
            u8::from(t.locked),
            u8::from(o.flags.saturated),
            u8::from(o.flags.clamped)
        )?;
    }
    Ok(())
}

/// Resolve the controller name: the flag, else the scenario's, else `gs`.
pub fn controller_kind(flag: Option<&str>, scenario: &Scenario) -> anyhow::Result<ControllerKind> {
    let (name, origin) = match (flag, scenario.controller.as_deref()) {
        (Some(f), _) => (f, "--controller".to_string()),
        (None, Some(s)) => (s, format!("controller (scenario '{}')", scenario.name)),
        (None, None) => ("gs", "--controller".to_string()),
    };
    ControllerKind::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
        anyhow::anyhow!(
            "{origin} = {name}: unknown controller (use one of {})",
            names.join(", ")
        )
    })
}

/// The controller's parameters for a scenario: `kind`, with the scenario's `[estimator]`
/// overrides applied to the estimator.
pub fn controller_params(
    kind: ControllerKind,
    scenario: &Scenario,
) -> anyhow::Result<ControllerParams> {
    let mut params = ControllerParams::with_kind(kind);
    crate::overrides::apply_estimator_overrides(
        &mut params.estimator,
        scenario.estimator.as_ref(),
    )?;
    Ok(params)
}

/// Human-readable summary.
pub fn print_text(r: &RunReport, csv: Option<&Path>) {
    println!(
        "closed-loop ABS braking, scenario '{}', controller '{}'",
        r.scenario, r.controller
    );
    println!(
        "  stop:              {:.3} m in {:.3} s (brake onset to 10 km/h)",
        r.stop_distance_m, r.stop_time_s
    );
    println!(
        "  slip:              RMSE {:.4} vs target {}, {:.1}% within +-0.02, max {:.3}, locked {:.3} s",
        r.slip_rmse,
        r.slip_target,
        100.0 * r.slip_within_002,
        r.max_slip,
        r.wheel_lock_s
    );
    if let Some(rec) = r.recovery_s {
        println!("  recovery:          {rec:.3} s after the last road change");
    }
    match r.alpha_settle_s {
        Some(s) => println!(
            "  road estimate:     alpha_hat {:.3} (true {:.3}), settled after {s:.3} s",
            r.alpha_hat_final, r.alpha_true_final
        ),
        None => println!(
            "  road estimate:     alpha_hat {:.3} (true {:.3}), not settled",
            r.alpha_hat_final, r.alpha_true_final
        ),
    }
    println!("  mu_hat error RMS:  {:.4}", r.mu_hat_abs_err_rms);
    println!(
        "  controller step:   p50 {} ns, p99 {} ns, max {} ns over {} steps; saturated {:.1}%; faults {}",
        r.step_ns_p50,
        r.step_ns_p99,
        r.step_ns_max,
        r.steps,
        100.0 * r.saturated_frac,
        r.faults
    );
    if let Some(rt) = r.realtime {
        println!(
            "  real time:         jitter p99 {:.1} us, max {:.1} us, {} deadline misses",
            rt.jitter_us_p99, rt.jitter_us_max, rt.deadline_misses
        );
    }
    if let Some(p) = csv {
        println!("  trajectory:        {}", p.display());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(pattern: &[(usize, bool)]) -> Vec<(f64, bool)> {
        let mut out = Vec::new();
        for &(n, ok) in pattern {
            for _ in 0..n {
                out.push(((out.len() + 1) as f64 * 1e-3, ok));
            }
        }
        out
    }

    fn close(a: Option<f64>, b: Option<f64>) -> bool {
        match (a, b) {
            (Some(x), Some(y)) => (x - y).abs() < 1e-9,
            (None, None) => true,
            _ => false,
        }
    }

    #[test]
    fn recovery_is_the_return_after_the_last_excursion_in_the_window() {
        // in band for 30 ms (the boundary is still crossing the patch), out for 40 ms, back
        assert!(close(
            recovery_time(&trace(&[(30, true), (40, false), (200, true)]), 1e-3),
            Some(0.071)
        ));
        // never out of band
        assert!(close(
            recovery_time(&trace(&[(600, true)]), 1e-3),
            Some(0.0)
        ));
        // back in band but not for 50 ms before the stop
        assert!(close(
            recovery_time(&trace(&[(10, false), (20, true)]), 1e-3),
            None
        ));
        // an excursion after the window does not count
        assert!(close(
            recovery_time(&trace(&[(600, true), (10, false), (100, true)]), 1e-3),
            Some(0.0)
        ));
        // two excursions in the window: the last one decides
        let t = trace(&[(5, false), (60, true), (20, false), (100, true)]);
        assert!(close(recovery_time(&t, 1e-3), Some(0.086)));
    }
}

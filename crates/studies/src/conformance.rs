//! The conformance check of a slip law: what every law must do in the controller, whatever
//! it computes. [`check_law`] runs a law (made fresh by its [`LawFactory`]) on the built-in
//! scenarios and on edge inputs, and names each violation:
//!
//! * `non-finite command`: a command the controller had to answer with its safe action (not
//!   finite, or a duty outside [0, 1]), on a scenario (`law_invalid_ticks`) or on an edge
//!   input: an estimate with non-finite parts the controller passes on (friction, normal
//!   force, acceleration, the brake-work check's bounds), the wheels at a standstill, the
//!   brake saturated;
//! * `coasting under a brake request`: the brake released for [`COAST_S`] or more while the
//!   road is faster than the stop speed (`longest_release_s`; a law declared an unsupervised
//!   baseline is judged too);
//! * `state leaking from one run into the next`: a second run of the same law (reset by the
//!   controller before it) differs from a fresh law's run;
//! * `no response to reset`: the law's commands after `reset()` in the middle of a run
//!   differ from a fresh law's on the same contexts.
//!
//! Each check is reported with what it saw, so that a passing law shows its margins too.

use abs_rt::controller::{ControllerParams, LawContext, LawOutput, SlipLaw};
use abs_rt::road_estimator::EstimatorOutput;
use rig_loop::metrics::COAST_S;
use rig_loop::{ClosedLoop, LawFactory, Recorder, RunOptions, TickRecord};
use rig_sim::{BUILTIN_SCENARIOS, Scenario};
use serde::Serialize;

use crate::report::Header;

/// Schema version of the conformance report.
pub const SCHEMA_VERSION: u32 = 1;

/// The violations, by name (module docs).
pub mod violation {
    /// A command the controller had to answer with its safe action.
    pub const NON_FINITE: &str = "non-finite command";
    /// The brake released for good under a brake request.
    pub const COASTING: &str = "coasting under a brake request";
    /// A run depends on the runs before it.
    pub const LEAK: &str = "state leaking from one run into the next";
    /// `reset()` does not bring the law back to as it was built.
    pub const NO_RESET: &str = "no response to reset";
}

/// One check of the law.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawCheck {
    /// What was checked (`wet: finite commands`, `edge: zero speed`, ...).
    pub name: String,
    /// The violation's name ([`violation`]) when it failed, `None` when it held.
    pub violation: Option<&'static str>,
    /// What was seen.
    pub detail: String,
}

/// The conformance report of a law.
#[derive(Debug, Clone, Serialize)]
pub struct ConformanceReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// The law's name.
    pub law: String,
    /// Every check, in order.
    pub checks: Vec<LawCheck>,
    /// The checks that failed.
    pub violations: u64,
}

impl ConformanceReport {
    /// No check failed.
    pub fn passed(&self) -> bool {
        self.violations == 0
    }

    /// The violations' names, each once, in the order first seen.
    pub fn violation_names(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        for v in self.checks.iter().filter_map(|c| c.violation) {
            if !names.contains(&v) {
                names.push(v);
            }
        }
        names
    }
}

fn check(name: String, failed: Option<&'static str>, detail: String) -> LawCheck {
    LawCheck {
        name,
        violation: failed,
        detail,
    }
}

/// Run the checks on laws made by `factory`.
pub fn check_law(factory: &LawFactory) -> Result<ConformanceReport, rig_loop::SetupError> {
    let mut checks = Vec::new();
    for name in BUILTIN_SCENARIOS {
        let scenario = Scenario::builtin(name).expect("a built-in scenario");
        checks.extend(scenario_checks(factory, &scenario)?);
    }
    checks.push(leak_check(factory)?);
    let (base, recorded) = recorded_context()?;
    checks.extend(edge_checks(factory, &base, &recorded));
    checks.push(reset_check(factory, &base, &recorded));
    let violations = checks.iter().filter(|c| c.violation.is_some()).count() as u64;
    Ok(ConformanceReport {
        header: Header::new("check-law", SCHEMA_VERSION),
        law: factory.name().to_string(),
        checks,
        violations,
    })
}

/// Finite commands and no coasting on one scenario.
fn scenario_checks(
    factory: &LawFactory,
    scenario: &Scenario,
) -> Result<[LawCheck; 2], rig_loop::SetupError> {
    let options = RunOptions::for_law(scenario.clone())?;
    let s = ClosedLoop::with_law(options, factory.make())?.run(&mut ());
    let name = &scenario.name;
    let invalid = s.law_invalid_ticks;
    let coast = s.longest_release_s;
    Ok([
        check(
            format!("{name}: finite commands"),
            (invalid > 0).then_some(violation::NON_FINITE),
            format!("{invalid} of {} ticks answered by the safe action", s.steps),
        ),
        check(
            format!("{name}: no coasting under the brake request"),
            rig_loop::metrics::coasts(coast).then_some(violation::COASTING),
            format!(
                "longest release {coast:.3} s (coasting from {COAST_S} s), stop {:.3} m, {}",
                s.stop_distance_m, s.stop_reason
            ),
        ),
    ])
}

/// The slip, duty and outputs of every tick of a run, as bits.
fn trajectory(records: &[TickRecord]) -> Vec<u64> {
    records
        .iter()
        .map(|r| r.outputs.bits_digest() ^ r.sample.truth.slip.to_bits().rotate_left(1))
        .collect()
}

/// Two runs of one law (the controller resets it before each) against a fresh law's.
fn leak_check(factory: &LawFactory) -> Result<LawCheck, rig_loop::SetupError> {
    let scenario = Scenario::builtin("wet-to-frozen").expect("a built-in scenario");
    let options = RunOptions::for_law(scenario)?;
    let mut fresh = Recorder::default();
    ClosedLoop::with_law(options.clone(), factory.make())?.run(&mut fresh);
    let mut engine = ClosedLoop::with_law(options, factory.make())?;
    engine.run(&mut ());
    let mut second = Recorder::default();
    engine.run(&mut second);
    let (a, b) = (trajectory(&fresh.records), trajectory(&second.records));
    let first_diff = a.iter().zip(&b).position(|(x, y)| x != y);
    let differs = first_diff.is_some() || a.len() != b.len();
    Ok(check(
        "wet-to-frozen: a second run is a fresh law's".into(),
        differs.then_some(violation::LEAK),
        match first_diff {
            Some(i) => format!("the second run differs from tick {}", fresh.records[i].tick),
            None if differs => format!("{} ticks against {}", b.len(), a.len()),
            None => format!("{} ticks bit for bit", a.len()),
        },
    ))
}

/// The contexts of the braking ticks of a `wet` run of `gs`, and the estimate of its
/// 300th: real values to perturb.
fn recorded_context() -> Result<(EstimatorOutput, Vec<EstimatorOutput>), rig_loop::SetupError> {
    let options = RunOptions::new(Scenario::builtin("wet").expect("a built-in scenario"))?;
    let mut rec = Recorder::default();
    ClosedLoop::new(options)?.run(&mut rec);
    let braking: Vec<EstimatorOutput> = rec
        .records
        .iter()
        .filter(|r| r.brake_request)
        .filter_map(|r| r.estimator)
        .collect();
    // the wet stop brakes for over 2 s: a missing tick is the engine's bug, not the law's
    let base = *braking
        .get(braking.len().min(300).saturating_sub(1))
        .expect("the wet stop of gs brakes");
    Ok((base, braking))
}

/// A context of a braking tick from an estimate, `k` ticks after onset.
fn context<'a>(params: &'a ControllerParams, est: &'a EstimatorOutput, k: u64) -> LawContext<'a> {
    let period_s = params.estimator.period_s;
    let ramp = (k as f64 * period_s / params.slip_ramp_s).min(1.0);
    LawContext {
        tick: 500 + k,
        period_s,
        braking_ticks: k,
        time_since_onset_s: k as f64 * period_s,
        onset: k < 20,
        slip: est.slip,
        slip_ref: params.target_slip * ramp,
        target_slip: params.target_slip,
        ramp,
        upper_omega_rad_s: est.state.upper_omega_rad_s,
        lower_omega_rad_s: est.state.lower_omega_rad_s,
        road_speed_m_s: est.state.lower_omega_rad_s * params.estimator.rig.lower_radius_m,
        lower_accel_rad_s2: est.lower_accel_rad_s2,
        alpha_hat: est.road_alpha,
        mu_hat: est.scheduling_mu,
        instantaneous_mu: est.instantaneous_mu,
        brake_torque_hat_nm: est.state.brake_torque_nm,
        normal_force_n: est.normal_force_n,
        last_duty: 0.6,
        torque_least_nm: est.state.brake_torque_nm,
        torque_largest_nm: est.state.brake_torque_nm,
        pending_impulse_nm_s: 0.0,
        true_mu: f64::NAN,
        estimate: est,
        params,
    }
}

/// An edge input: its name, the estimate, and what changes in the context.
type EdgeCase = (&'static str, EstimatorOutput, fn(&mut LawContext<'_>));

/// The law's commands on edge inputs the controller can hand it.
fn edge_checks(
    factory: &LawFactory,
    base: &EstimatorOutput,
    recorded: &[EstimatorOutput],
) -> Vec<LawCheck> {
    let params = ControllerParams::DEFAULT;
    let max_nm = params.estimator.actuator.max_torque_nm();
    let mut standstill = *base;
    standstill.state.upper_omega_rad_s = 0.0;
    standstill.state.lower_omega_rad_s = 0.0;
    standstill.slip = 0.0;
    let mut saturated = *base;
    saturated.state.brake_torque_nm = max_nm;
    let cases: [EdgeCase; 4] = [
        ("edge: non-finite parts of the estimate", *base, |c| {
            c.mu_hat = f64::NAN;
            c.alpha_hat = f64::NAN;
            c.instantaneous_mu = f64::NAN;
            c.normal_force_n = f64::NAN;
            c.lower_accel_rad_s2 = f64::INFINITY;
            c.torque_least_nm = f64::NAN;
            c.torque_largest_nm = f64::NAN;
            c.true_mu = f64::NAN;
        }),
        ("edge: wheels at a standstill", standstill, |c| {
            c.road_speed_m_s = 0.0;
        }),
        ("edge: brake saturated", saturated, |c| {
            c.last_duty = 1.0;
            c.torque_least_nm = c.max_torque_nm();
            c.torque_largest_nm = c.max_torque_nm();
            c.pending_impulse_nm_s = 0.5;
        }),
        ("edge: first tick of an application", *base, |c| {
            c.braking_ticks = 1;
            c.time_since_onset_s = c.period_s;
            c.onset = true;
            c.ramp = c.period_s / c.params.slip_ramp_s;
            c.slip_ref = c.target_slip * c.ramp;
        }),
    ];
    let mut out = Vec::new();
    for (name, est, edit) in cases {
        let mut law = factory.make();
        // a few ordinary ticks first, so that the law has state
        for (k, e) in recorded.iter().take(50).enumerate() {
            let _ = law.command(&context(&params, e, k as u64 + 1));
        }
        let mut ctx = context(&params, &est, 51);
        edit(&mut ctx);
        let cmd = law.command(&ctx);
        out.push(check(
            name.into(),
            (!cmd.command.is_valid()).then_some(violation::NON_FINITE),
            format!("command {:?}", cmd.command),
        ));
    }
    out
}

/// Commands after `reset()` mid-run against a fresh law's on the same contexts.
fn reset_check(
    factory: &LawFactory,
    base: &EstimatorOutput,
    recorded: &[EstimatorOutput],
) -> LawCheck {
    let params = ControllerParams::DEFAULT;
    let contexts: Vec<(u64, &EstimatorOutput)> = recorded
        .iter()
        .take(200)
        .enumerate()
        .map(|(k, e)| (k as u64 + 1, e))
        .collect();
    let run = |law: &mut crate::BoxedLaw| -> Vec<LawOutput> {
        contexts
            .iter()
            .map(|(k, e)| law.command(&context(&params, e, *k)))
            .collect()
    };
    let mut fresh = factory.make();
    let expected = run(&mut fresh);
    let mut used = factory.make();
    // half a run, then an application on another road, then the reset
    run(&mut used);
    let mut other = *base;
    other.scheduling_mu *= 0.5;
    other.slip *= 1.5;
    for k in 1..=100 {
        let _ = used.command(&context(&params, &other, k));
    }
    used.reset();
    let after = run(&mut used);
    let first = expected
        .iter()
        .zip(&after)
        .position(|(a, b)| !same_command(a, b));
    check(
        "reset mid-run: the commands of a fresh law".into(),
        first.map(|_| violation::NO_RESET),
        match first {
            Some(i) => format!(
                "after reset() the command {} differs: {:?} against a fresh law's {:?}",
                i + 1,
                after[i].command,
                expected[i].command
            ),
            None => format!("{} commands bit for bit", expected.len()),
        },
    )
}

fn same_command(a: &LawOutput, b: &LawOutput) -> bool {
    use abs_rt::controller::BrakeCommand::{Duty, TorqueNm};
    match (a.command, b.command) {
        (TorqueNm(x), TorqueNm(y)) | (Duty(x), Duty(y)) => x.to_bits() == y.to_bits(),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use abs_rt::controller::{BuiltinLaw, ControllerKind, torque_law::vertex_gain};

    fn builtin(kind: ControllerKind) -> LawFactory {
        LawFactory::new(kind.name(), move || {
            let params = ControllerParams::with_kind(kind);
            BuiltinLaw::new(&params, vertex_gain(params.lqr_vertex).unwrap())
        })
    }

    #[test]
    fn every_built_in_law_passes() {
        for kind in ControllerKind::ALL {
            let report = check_law(&builtin(kind)).unwrap();
            // `none` locks the wheel but never coasts: it passes the conformance check
            assert!(report.passed(), "{kind:?}: {:#?}", report.checks);
        }
    }

    /// An integral that `reset` forgets to clear, and that turns NaN on a NaN friction.
    struct Broken {
        integral: f64,
    }

    impl SlipLaw for Broken {
        fn name(&self) -> &str {
            "broken"
        }
        fn reset(&mut self) {}
        fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
            self.integral += ctx.slip_error() * ctx.period_s;
            LawOutput::torque(4.0 * ctx.mu_hat - 200.0 * self.integral)
        }
    }

    /// Releases the brake after 0.1 s.
    struct Coasts;

    impl SlipLaw for Coasts {
        fn name(&self) -> &str {
            "coasts"
        }
        fn reset(&mut self) {}
        fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
            LawOutput::torque(if ctx.time_since_onset_s < 0.1 {
                3.0
            } else {
                0.0
            })
        }
    }

    #[test]
    fn broken_laws_fail_with_the_violation_named() {
        let broken = check_law(&LawFactory::new("broken", || Broken { integral: 0.0 })).unwrap();
        let names = broken.violation_names();
        assert!(names.contains(&violation::NO_RESET), "{names:?}");
        assert!(names.contains(&violation::LEAK), "{names:?}");
        assert!(names.contains(&violation::NON_FINITE), "{names:?}");
        let coasts = check_law(&LawFactory::new("coasts", || Coasts)).unwrap();
        assert_eq!(
            coasts.violation_names(),
            [violation::COASTING],
            "{:#?}",
            coasts.checks
        );
    }
}

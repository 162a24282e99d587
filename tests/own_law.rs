//! User laws through the public plug point (`abs_rt::controller::SlipLaw`): the paper's `gs`
//! rebuilt outside `abs_rt` from the public pieces gives the built-in's bits; a law that
//! answers NaN gets the safe action, counted, and the run completes; the example's
//! sliding-mode law brakes every built-in scenario without locking.

#[path = "../examples/sliding_mode/law.rs"]
mod law;
#[path = "../examples/sliding_mode/report.rs"]
mod report;

use abs_rt::controller::torque_law::{
    LqSchedule, OnsetGovernor, SlipIntegral, SlipRiseGuard, lq_torque_nm, vertex_gain,
};
use abs_rt::controller::{ControllerParams, LawContext, LawOutput, Phase, SlipLaw, torque_output};
use rig_loop::{ClosedLoop, Recorder, RunOptions};
use rig_sim::{BUILTIN_SCENARIOS, Scenario};

/// `gs` as a user would write it against the public items.
struct OwnGs {
    schedule: LqSchedule,
    integral: SlipIntegral,
    governor: OnsetGovernor,
    guard: SlipRiseGuard,
}

impl OwnGs {
    fn new() -> Self {
        let held = vertex_gain(ControllerParams::DEFAULT.lqr_vertex).unwrap();
        Self {
            schedule: LqSchedule::new(held),
            integral: SlipIntegral::default(),
            governor: OnsetGovernor::default(),
            guard: SlipRiseGuard::default(),
        }
    }
}

impl SlipLaw for OwnGs {
    fn name(&self) -> &str {
        "own-gs"
    }
    fn reset(&mut self) {
        *self = Self::new();
    }
    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        let scheduling = self.schedule.schedule(ctx);
        let at = self.schedule.scheduled_gain(&scheduling.theta);
        let cmd = lq_torque_nm(ctx, &scheduling, at.gain, self.integral.value_s);
        let cmd = self.governor.govern(ctx, cmd);
        let cmd = self.guard.guard(ctx, self.governor.in_onset(), cmd);
        self.integral.update(ctx, &cmd);
        LawOutput {
            clamped: at.clamped,
            gain_held: at.gain_held,
            ..torque_output(&cmd, self.integral.value_s, true)
        }
    }
}

fn digests(records: &Recorder) -> Vec<u64> {
    records
        .records
        .iter()
        .map(|r| r.outputs.bits_digest() ^ r.sample.truth.slip.to_bits())
        .collect()
}

#[test]
fn gs_written_outside_abs_rt_is_the_built_in_bit_for_bit() {
    let scenario = Scenario::builtin("wet-to-frozen").unwrap();
    let options = RunOptions::new(scenario).unwrap();
    let mut builtin = Recorder::default();
    let a = ClosedLoop::new(options.clone()).unwrap().run(&mut builtin);
    let mut own = Recorder::default();
    let mut engine = ClosedLoop::with_law(options, OwnGs::new()).unwrap();
    let b = engine.run(&mut own);
    assert_eq!(digests(&builtin), digests(&own));
    assert_eq!(a.stop_distance_m.to_bits(), b.stop_distance_m.to_bits());
    assert_eq!(
        (a.controller.as_str(), b.controller.as_str()),
        ("gs", "own-gs")
    );
    // a second run of the same engine (the law reset) is the first again
    let mut again = Recorder::default();
    engine.run(&mut again);
    assert_eq!(digests(&own), digests(&again));
}

/// A law that answers NaN from its 100th braking tick on.
struct Fails {
    ticks: u64,
}

impl SlipLaw for Fails {
    fn name(&self) -> &str {
        "fails"
    }
    fn reset(&mut self) {
        self.ticks = 0;
    }
    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        self.ticks += 1;
        if self.ticks < 100 {
            LawOutput::torque(0.8 * ctx.max_torque_nm())
        } else {
            LawOutput::torque(f64::NAN)
        }
    }
}

#[test]
fn a_non_finite_command_gets_the_safe_action_counted_and_the_run_completes() {
    let options = RunOptions::new(Scenario::builtin("wet").unwrap()).unwrap();
    let mut rec = Recorder::default();
    let s = ClosedLoop::with_law(options, Fails { ticks: 0 })
        .unwrap()
        .run(&mut rec);
    assert_eq!(s.stop_reason, "below-stop-speed", "{s:?}");
    assert!(s.law_invalid_ticks > 1000, "{}", s.law_invalid_ticks);
    assert!(s.faults >= s.law_invalid_ticks);
    assert!(s.non_finite_figures().is_empty());
    // the safe action brakes: the rig never coasts under the request
    assert!(s.longest_release_s < 0.1, "{}", s.longest_release_s);
    let flagged = rec
        .records
        .iter()
        .filter(|r| r.outputs.flags.law_invalid)
        .count() as u64;
    assert_eq!(flagged, s.law_invalid_ticks);
    assert!(rec.records.iter().all(|r| r.outputs.duty.is_finite()
        && (0.0..=1.0).contains(&r.outputs.duty)
        && (r.outputs.phase != Phase::Idle || r.outputs.duty == 0.0)));
}

#[test]
fn the_sliding_mode_example_law_stops_every_scenario_without_locking() {
    for name in BUILTIN_SCENARIOS {
        let options = RunOptions::new(Scenario::builtin(name).unwrap()).unwrap();
        let s = ClosedLoop::with_law(options, law::SlidingMode::default())
            .unwrap()
            .run(&mut ());
        assert_eq!(s.controller, "sliding-mode");
        assert_eq!(s.stop_reason, "below-stop-speed", "{name}");
        assert_eq!(s.wheel_lock_s, 0.0, "{name}");
        assert_eq!(s.law_invalid_ticks, 0, "{name}");
        assert!(s.supervised);
    }
}

#[test]
fn the_sliding_mode_example_prints_the_scorecard_and_the_campaign() {
    let mut out = Vec::new();
    report::print(&mut out, 20).unwrap();
    let text = String::from_utf8(out).unwrap();
    for scenario in BUILTIN_SCENARIOS {
        assert!(
            text.contains(&format!("| {scenario} | sliding-mode | ")),
            "{scenario}:\n{text}"
        );
    }
    assert!(text.contains("| dry | not ranked"), "{text}");
    let wet = text
        .lines()
        .find(|l| l.starts_with("| wet | 1 gs"))
        .unwrap();
    assert!(wet.contains("sliding-mode"), "{wet}");
    assert!(text.contains("Campaign: 20 draws"), "{text}");
    assert!(text.contains("| sliding-mode | 20 | "), "{text}");
}

#[test]
fn the_sliding_mode_example_law_passes_the_conformance_check() {
    let factory = rig_loop::LawFactory::new("sliding-mode", law::SlidingMode::default);
    let report = studies::conformance::check_law(&factory).unwrap();
    assert!(report.passed(), "{:#?}", report.checks);
    assert_eq!(report.law, "sliding-mode");
}

/// Releases the brake after 0.2 s: a law's own choice, named in the summary.
struct LetsGo;

impl SlipLaw for LetsGo {
    fn name(&self) -> &str {
        "lets-go"
    }
    fn reset(&mut self) {}
    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        LawOutput::torque(if ctx.time_since_onset_s < 0.2 {
            3.0
        } else {
            0.0
        })
    }
}

#[test]
fn a_law_that_coasts_is_counted_and_named_in_the_summary() {
    let options = RunOptions::for_law(Scenario::builtin("wet").unwrap()).unwrap();
    let s = ClosedLoop::with_law(options, LetsGo).unwrap().run(&mut ());
    assert!(s.longest_release_s >= rig_loop::metrics::COAST_S, "{s:?}");
    assert!(
        s.warnings
            .iter()
            .any(|w| w.starts_with("coasting: lets-go released the brake")),
        "{:?}",
        s.warnings
    );
}

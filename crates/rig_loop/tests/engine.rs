//! The engine's contract: runs repeat, stop, count from brake onset, and say what did not
//! happen.

use rig_loop::{
    BrakeSchedule, ClosedLoop, Constant, Fault, FaultKind, OpenLoop, Recorder, RunOptions,
    SetupError,
};
use rig_sim::{Command, Scenario, StopConditions};

fn wet() -> Scenario {
    Scenario::builtin("wet").unwrap()
}

/// Everything of a summary but the wall-clock figures.
fn deterministic(mut s: rig_loop::RunSummary) -> rig_loop::RunSummary {
    (s.step_ns_p50, s.step_ns_p99, s.step_ns_max) = (0, 0, 0);
    s
}

#[test]
fn a_run_repeats_exactly_also_with_a_stateful_link() {
    let stall = Fault::new(FaultKind::Repeated, 1000, 3);
    let mut engine = ClosedLoop::new(RunOptions::new(wet()).unwrap())
        .unwrap()
        .with_link(stall);
    let first = deterministic(engine.run(&mut ()));
    let second = deterministic(engine.run(&mut ()));
    assert_eq!(first, second);
    assert!(first.faults > 0 && first.stop_distance_m < 19.0);
}

#[test]
fn an_open_loop_run_after_its_stop_returns_the_stop() {
    let mut run = OpenLoop::new(&wet(), Constant(Command::brake(0.5)));
    let (last, reason) = run.run(&mut ());
    let again = run.run(&mut ());
    assert_eq!((last.tick, reason), (again.0.tick, again.1));
    // stepped past the stop by hand, it still ends
    let mut run = OpenLoop::new(&wet(), Constant(Command::brake(0.5)));
    run.run_ticks(last.tick + 10, &mut ());
    assert_eq!(run.run(&mut ()).0.tick, last.tick);
}

#[test]
fn stop_conditions_that_would_not_end_the_run_are_refused() {
    let stop = StopConditions {
        stop_speed_m_s: 0.0,
        time_limit_s: f64::NAN,
        locked_for_s: None,
    };
    let err = ClosedLoop::new(RunOptions::new(wet()).unwrap().stop_conditions(stop)).unwrap_err();
    assert!(matches!(err, SetupError::StopConditions(_)), "{err}");
    assert!(err.to_string().contains("time_limit_s = NaN"), "{err}");
}

/// Free rolling before onset is in no figure: the driven wheel's estimate drifts then, and
/// the ticks are not braking ticks.
#[test]
fn the_figures_count_from_brake_onset() {
    let plain = ClosedLoop::new(RunOptions::new(wet()).unwrap())
        .unwrap()
        .run(&mut ());
    let options = RunOptions::new(wet())
        .unwrap()
        .brake(BrakeSchedule::after_free_rolling(1000));
    let preroll = ClosedLoop::new(options).unwrap().run(&mut ());
    assert!(
        preroll.steps.abs_diff(plain.steps) <= 1,
        "{} vs {}",
        preroll.steps,
        plain.steps
    );
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs();
    assert!(close(preroll.stop_time_s, plain.stop_time_s, 1e-3));
    // (with the speeds converged before onset the friction estimate starts better; with the
    // 1000 free-rolling ticks counted it was 0.114)
    assert!(
        preroll.mu_hat_abs_err_rms <= plain.mu_hat_abs_err_rms,
        "{} vs {}",
        preroll.mu_hat_abs_err_rms,
        plain.mu_hat_abs_err_rms
    );
    assert!(preroll.slip_rmse <= 0.003);
    // times are whole ticks from onset, without the float noise of a difference of times
    let settle = preroll.alpha_settle_s.unwrap();
    assert_eq!(settle, (settle * 1e3).round() * 1e-3);
}

/// After the driver lets go and brakes again, the slip statistics restart their settling
/// window, as at the first onset, and leave the released ticks out.
#[test]
fn a_release_restarts_the_slip_window() {
    let options = RunOptions::new(wet())
        .unwrap()
        .brake(BrakeSchedule::from_start().with_release(1000..1100));
    let r = ClosedLoop::new(options).unwrap().run(&mut ());
    assert!(r.slip_rmse < 0.003 && r.slip_within_002 > 0.99, "{r:?}");
}

/// On a tick where nothing reached the controller there is no estimator report of that tick.
#[test]
fn no_estimator_report_without_a_controller_step() {
    let lost = Fault::new(FaultKind::Lost, 500, 3);
    let mut rec = Recorder::default();
    ClosedLoop::new(RunOptions::new(wet()).unwrap())
        .unwrap()
        .with_link(lost)
        .run(&mut rec);
    for r in &rec.records {
        assert_eq!(r.estimator.is_some(), r.stepped(), "tick {}", r.tick);
    }
    assert_eq!(rec.records.iter().filter(|r| !r.stepped()).count(), 3);
}

/// `RunOptions::new` is the scenario's run as the command line resolves it (its controller
/// key and estimator overrides); `with_controller` takes the parameters as given.
#[test]
fn options_resolve_the_scenario_like_the_command_line() {
    let s = Scenario::from_toml_str(
        "controller = \"pi\"\n[road]\ninitial_alpha = 0.5\n[estimator]\ninitial_alpha = 1.5\n",
        "t",
        true,
    )
    .unwrap();
    let o = RunOptions::new(s.clone()).unwrap();
    assert_eq!(o.controller.kind.name(), "pi");
    assert_eq!(o.controller.estimator.initial_alpha, 1.5);
    let explicit = RunOptions::with_controller(s, abs_rt::controller::ControllerParams::DEFAULT);
    assert_eq!(explicit.controller.kind.name(), "gs");
}

/// An interrupt ends the run after the tick in which it is set, with a summary and
/// `on_finish`, as a Ctrl-C handler needs it.
#[test]
fn an_interrupt_ends_the_run_with_a_summary() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    struct PressAt {
        tick: u64,
        flag: Arc<AtomicBool>,
        finished: Option<(u64, bool)>,
    }
    impl rig_loop::Observer for PressAt {
        fn on_tick(&mut self, r: &rig_loop::TickRecord) {
            if r.tick == self.tick {
                self.flag.store(true, Ordering::Relaxed);
            }
        }
        fn on_finish(&mut self, f: &rig_loop::RunFinish<'_>) {
            self.finished = Some((f.last.tick, f.interrupted));
        }
    }
    let flag = Arc::new(AtomicBool::new(false));
    let mut press = PressAt {
        tick: 500,
        flag: flag.clone(),
        finished: None,
    };
    let summary = ClosedLoop::new(RunOptions::new(wet()).unwrap())
        .unwrap()
        .with_interrupt(flag)
        .run(&mut press);
    assert_eq!(summary.stop_reason, rig_loop::closed_loop::INTERRUPTED);
    assert_eq!(summary.steps, 500);
    assert_eq!(press.finished, Some((500, true)));
}

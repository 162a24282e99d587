//! The errors of `abs_rt` display as sentences that name what is wrong (no `Debug` names).

use abs_rt::controller::{Controller, ControllerError, ControllerParams};
use abs_rt::schedule::ScheduleError;

fn message(params: ControllerParams) -> String {
    let e = Controller::new(params).unwrap_err();
    let _: &dyn core::error::Error = &e;
    e.to_string()
}

#[test]
fn controller_errors_name_the_parameter() {
    let mut p = ControllerParams::DEFAULT;
    p.slip_ramp_s = 0.0;
    assert_eq!(
        message(p),
        "controller parameter slip_ramp_s (must be finite and > 0) is invalid"
    );
    let mut p = ControllerParams::DEFAULT;
    p.lqr_vertex = 64;
    assert_eq!(
        message(p),
        "controller parameter lqr_vertex (must be below 64) is invalid"
    );
    let mut p = ControllerParams::DEFAULT;
    p.target_slip = 0.1;
    assert!(message(p).contains("target_slip"));
    let mut p = ControllerParams::DEFAULT;
    p.estimator.period_s = -1.0;
    let m = message(p);
    assert!(
        m.starts_with("controller's estimator parameter period_s = -1"),
        "{m}"
    );
    assert!(matches!(
        Controller::new(p),
        Err(ControllerError::Estimator(_))
    ));
}

#[test]
fn schedule_errors_are_sentences() {
    let _: &dyn core::error::Error = &ScheduleError::NonFinite;
    assert_eq!(
        ScheduleError::NonFinite.to_string(),
        "a scheduling parameter is NaN or infinite"
    );
    assert!(
        ScheduleError::NotPositiveDefinite
            .to_string()
            .contains("not positive definite")
    );
}

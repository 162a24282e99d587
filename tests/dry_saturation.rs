//! Why `slip_rmse` cannot rank controllers on `dry` (issue 6, must-show 3).
//!
//! On dry asphalt the brake saturates before slip 0.2 (ERRATA 8): every controller that
//! brakes as hard as it can sits at full duty a few milliseconds after onset, and from then
//! on the rig decelerates the same way whatever the controller did before. The true slip
//! rises for about 0.28 s to 0.174 and then falls as the wheel slows (the Stribeck friction
//! rises at low speed, so the capacity torque needs less slip). `slip_rmse` averages
//! `(slip - 0.2)^2` from 0.3 s to the stop; a controller that reaches full duty later is
//! faster at 0.3 s, keeps more of the high-slip part of the stop in the window, and scores a
//! smaller error with a longer stop.
//!
//! The test measures this with a family of "full brake after d ticks" runs, d = 0..12, and
//! the closed-loop controllers:
//! 1. along the family, each tick of delay lowers `slip_rmse` and lengthens the stop;
//! 2. every controller's stop distance falls between the family members whose speeds at
//!    0.3 s bracket its own;
//! 3. every controller's `slip_rmse` is within 3.5e-5 of the family's at the same stop
//!    distance (`gs` 1.4e-6, `lqr-fixed` 2.9e-5 below it, `oracle` and `bang-bang` exactly on
//!    it: they are the 1 ms member). Of the 7.2e-5 by which `lqr-fixed` beats `gs`, 4.3e-5
//!    is its later full duty along the curve and 2.9e-5 the shape of its softer start;
//! 4. every run here with a smaller `slip_rmse` than `lqr-fixed` stops more than 1 % behind
//!    `oracle`, which must-show 3 also requires of `gs`.

use abs_rt::controller::ControllerKind;
use rig_loop::metrics::{SETTLE_WINDOW_S, SlipWindow};
use rig_loop::{ClosedLoop, OpenLoop, Recorder, RunOptions};
use rig_sim::{Command, Scenario};

/// What the scorecard needs from one dry run.
#[derive(Debug, Clone, Copy)]
struct DryRun {
    stop_distance_m: f64,
    slip_rmse: f64,
    /// Road speed at the start of the `slip_rmse` window (m/s).
    speed_at_window_m_s: f64,
}

/// Full brake after `delay_ticks` ticks at zero duty, scored like `absrig run` (no road
/// changes on dry, so the window is simply [0.3 s, stop]).
fn delayed_full_brake(scenario: &Scenario, delay_ticks: u64) -> DryRun {
    let brake_after_delay = |tick: u64, _: Option<&rig_sim::Sample>| {
        Command::brake(if tick <= delay_ticks { 0.0 } else { 1.0 })
    };
    let (mut window, mut speed_at_window) = (SlipWindow::default(), f64::NAN);
    let (last, _) = OpenLoop::new(scenario, brake_after_delay).run(&mut rig_loop::on_tick(|r| {
        let t = r.sample.truth;
        if t.time_s >= SETTLE_WINDOW_S {
            if speed_at_window.is_nan() {
                speed_at_window = t.road_speed_m_s;
            }
            window.record(t.slip - 0.2);
        }
    }));
    DryRun {
        stop_distance_m: last.sample.truth.road_distance_m,
        slip_rmse: window.rmse(),
        speed_at_window_m_s: speed_at_window,
    }
}

fn closed_loop(scenario: &Scenario, kind: ControllerKind) -> DryRun {
    let options = RunOptions::new(scenario.clone())
        .unwrap()
        .kind(kind)
        .unwrap();
    let mut recorder = Recorder::default();
    let summary = ClosedLoop::new(options).unwrap().run(&mut recorder);
    let speed = recorder
        .records
        .iter()
        .find(|t| t.sample.truth.time_s >= SETTLE_WINDOW_S)
        .unwrap()
        .sample
        .truth
        .road_speed_m_s;
    DryRun {
        stop_distance_m: summary.stop_distance_m,
        slip_rmse: summary.slip_rmse,
        speed_at_window_m_s: speed,
    }
}

/// `slip_rmse` of the delay family at `stop_m`, interpolated linearly in stop distance.
fn delay_curve_rmse(family: &[DryRun], stop_m: f64) -> f64 {
    let i = family
        .windows(2)
        .position(|w| stop_m <= w[1].stop_distance_m)
        .unwrap_or(family.len() - 2);
    let (a, b) = (family[i], family[i + 1]);
    let s = (stop_m - a.stop_distance_m) / (b.stop_distance_m - a.stop_distance_m);
    a.slip_rmse + s * (b.slip_rmse - a.slip_rmse)
}

#[test]
fn dry_slip_rmse_is_bought_with_stop_distance() {
    let dry = Scenario::builtin("dry").unwrap();

    // The closed loop applies the controller's output one tick later, so `none` (full duty
    // from its first step) is the delay-1 member of the family: same metric, same numbers.
    let none = closed_loop(&dry, ControllerKind::None);
    let family: Vec<DryRun> = (0..=12).map(|d| delayed_full_brake(&dry, d)).collect();
    let d1 = family[1];
    assert!(
        (none.slip_rmse - d1.slip_rmse).abs() < 1e-12,
        "{none:?} vs {d1:?}"
    );
    assert!((none.stop_distance_m - d1.stop_distance_m).abs() < 1e-12);

    // 1. The trade-off: each tick of delay lowers slip_rmse and lengthens the stop.
    for (d, w) in family.windows(2).enumerate() {
        assert!(w[1].slip_rmse < w[0].slip_rmse, "delay {d}: {w:?}");
        assert!(
            w[1].stop_distance_m > w[0].stop_distance_m,
            "delay {d}: {w:?}"
        );
    }

    let controllers: Vec<(ControllerKind, DryRun)> = [
        ControllerKind::GainScheduled,
        ControllerKind::Oracle,
        ControllerKind::LqrFixed,
        ControllerKind::BangBang,
    ]
    .into_iter()
    .map(|k| (k, closed_loop(&dry, k)))
    .collect();
    // oracle knows the road is dry and brakes fully from its first step, like none; so does
    // bang-bang, whose slip error never changes sign
    for k in [ControllerKind::Oracle, ControllerKind::BangBang] {
        let r = controllers.iter().find(|(c, _)| *c == k).unwrap().1;
        assert_eq!(
            r.slip_rmse.to_bits(),
            d1.slip_rmse.to_bits(),
            "{}",
            k.name()
        );
        assert_eq!(r.stop_distance_m.to_bits(), d1.stop_distance_m.to_bits());
    }
    for (k, r) in &controllers {
        // 2. After the start every one of them brakes at full capacity like the family: the
        //    speed left at 0.3 s fixes the stop distance (same order along the family).
        let i = family
            .iter()
            .position(|f| f.speed_at_window_m_s > r.speed_at_window_m_s)
            .unwrap();
        assert!(i > 0 && family[i - 1].speed_at_window_m_s <= r.speed_at_window_m_s + 1e-9);
        assert!(
            family[i - 1].stop_distance_m <= r.stop_distance_m + 1e-9
                && r.stop_distance_m < family[i].stop_distance_m,
            "{}: {r:?}",
            k.name()
        );
        // 3. ... and slip_rmse is, within 3.5e-5, the family's value at the same stop
        //    distance: what separates the controllers is mostly when they reach full duty.
        let curve = delay_curve_rmse(&family, r.stop_distance_m);
        assert!(
            (r.slip_rmse - curve).abs() < 3.5e-5,
            "{}: rmse {} vs delay curve {curve}",
            k.name(),
            r.slip_rmse
        );
    }

    // 4. The consequence for the scorecard: every run here with a smaller slip_rmse than
    //    lqr-fixed stops more than 1 % behind oracle.
    let get = |kind| controllers.iter().find(|(k, _)| *k == kind).unwrap().1;
    let (lqr, oracle) = (get(ControllerKind::LqrFixed), get(ControllerKind::Oracle));
    let beats_lqr: Vec<DryRun> = family
        .iter()
        .chain(controllers.iter().map(|(_, r)| r))
        .filter(|r| r.slip_rmse < lqr.slip_rmse)
        .copied()
        .collect();
    assert!(
        !beats_lqr.is_empty(),
        "the delay family reaches below lqr-fixed"
    );
    for r in beats_lqr {
        assert!(
            r.stop_distance_m > 1.01 * oracle.stop_distance_m,
            "{r:?} beats lqr-fixed {lqr:?} within 1% of oracle {oracle:?}"
        );
    }
}

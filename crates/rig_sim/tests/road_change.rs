//! What an ideal brake can do at the wet-to-frozen change (ERRATA 15, 16): the slip error
//! after the change comes from `sigma1 dz/dt` reversing the friction when alpha doubles. The
//! rig's sigma1 = 0.593 s/m with the blended change leaves nothing to correct; the published
//! sigma1 = 4.95 s/m with a hard step gives 0.020, close to ERRATA 16's "at least 0.022
//! even for an ideal actuator". `examples/road_change_study.rs` has the whole table, with controllers.

use rig_loop::run_ideal_slip;
use rig_sim::{RoadProfile, RoadTransition, Scenario};

const PUBLISHED_SIGMA1_S_PER_M: f64 = 4.9487;
const CHANGE_S: f64 = 0.5;

/// Largest |slip - 0.2| in (change, change + 0.3 s] with the lag-free ideal brake, and the
/// lowest tick-end friction coefficient there.
fn ideal_brake_after_change(transition: RoadTransition, sigma1: Option<f64>) -> (f64, f64) {
    let mut s = Scenario::new(
        "wet-to-frozen",
        RoadProfile {
            transition,
            ..RoadProfile::step_at_time(0.5, CHANGE_S, 1.0)
        },
    );
    if let Some(sigma1) = sigma1 {
        s.plant.friction.lugre.sigma1_s_per_m = sigma1;
    }
    s.validate().unwrap();
    let window = run_ideal_slip(&s, 0.2)
        .samples
        .into_iter()
        .filter(|x| x.truth.time_s > CHANGE_S && x.truth.time_s <= CHANGE_S + 0.3);
    window.fold((0.0, f64::INFINITY), |(e, mu), x| {
        (e.max((x.truth.slip - 0.2).abs()), mu.min(x.truth.mu))
    })
}

#[test]
fn ideal_brake_holds_the_blended_change_on_the_rig() {
    let (err, mu_min) = ideal_brake_after_change(RoadTransition::Blend, None);
    assert!(err < 1e-3, "max error {err}");
    assert!(mu_min > 0.0, "friction stays positive: {mu_min}");
}

#[test]
fn published_damping_and_a_step_come_close_to_errata_16() {
    let (err, mu_min) =
        ideal_brake_after_change(RoadTransition::Step, Some(PUBLISHED_SIGMA1_S_PER_M));
    // ERRATA 16: "at least 0.022 even for an ideal actuator"; here 0.0203
    assert!((0.019..0.022).contains(&err), "max error {err}");
    // tick-end friction down to about -2.5
    assert!(
        (-2.7..-2.2).contains(&mu_min),
        "the damping term reverses the friction: {mu_min}"
    );
    // the rig's damping with the same step: a fifth of it
    let (err_rig, _) = ideal_brake_after_change(RoadTransition::Step, None);
    assert!(err_rig < 0.25 * err, "{err_rig} vs {err}");
}

#[test]
fn step_and_blend_show_the_change_from_the_same_tick() {
    // The application dates a road change by the first tick-end sample whose alpha moved;
    // both transitions must give the tick right after the boundary reaches the patch.
    let first_changed = |transition| {
        let s = Scenario::new(
            "wet-to-frozen",
            RoadProfile {
                transition,
                ..RoadProfile::step_at_time(0.5, CHANGE_S, 1.0)
            },
        );
        run_ideal_slip(&s, 0.2)
            .samples
            .iter()
            .find(|x| x.truth.road_alpha > 0.5)
            .map(|x| x.truth.time_s)
            .unwrap()
    };
    let blend = first_changed(RoadTransition::Blend);
    let step = first_changed(RoadTransition::Step);
    assert!((blend - (CHANGE_S + 0.001)).abs() < 1e-9, "blend {blend}");
    assert!((step - blend).abs() < 1e-9, "step {step} vs blend {blend}");
}

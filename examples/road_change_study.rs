//! What limits the slip error after the wet-to-frozen road change (ERRATA 16).
//!
//! `cargo run --release --example road_change_study` (0.7 s)
//!
//! ERRATA 16 (an independent reference simulation) says that after the wet-to-frozen change
//! the slip error is at least 0.022 even with an ideal actuator and that no controller
//! through this brake recovers in less than about 0.08 s; on the built-in `wet-to-frozen`
//! scenario, `oracle` stays within 0.016 of the target and never leaves the +-0.02 band. This
//! example reruns the change (alpha 0.5 -> 1.0, at 0.5 s after brake onset unless the variant
//! says otherwise) under each modelling choice that could explain the difference and prints,
//! for the window (t_change, t_change + 0.3 s]:
//!
//! * `km/h`: road speed at the change;
//! * `max|e|`, `max e`: the largest |slip - 0.2| and the largest slip - 0.2 (true slip);
//! * `max|e_enc|`: the largest |slip - 0.2| of the slip from the encoder counts differenced
//!   over one tick (what a controller or a logger on the rig sees; one count is 0.011 of slip
//!   at 50 km/h, 0.013 at 41 km/h);
//! * `rec`: `recovery_s` as `absrig run` defines it (back in +-0.02 for 50 ms, 0 if the slip
//!   never left the band); `set5`: the same with a +-0.005 band;
//! * `back2`, `back05`: the first return to slip - 0.2 <= 0.02 (0.005) after the slip went
//!   above it (0 if it never did);
//! * `mu_min`: the lowest instantaneous friction coefficient (the `sigma1 dz/dt` dip).
//!
//! Controllers:
//!
//! * `ideal-slip`: `Command::ideal_slip(0.2)`, the simulator's lag-free brake that holds the
//!   slip exactly whenever that needs a braking torque (a brake cannot drive the wheel: where
//!   the friction reverses, it releases and the slip runs away);
//! * `truth-zoh`: an instantaneous brake (plant actuator 1e4 1/s, linear map, no saturation
//!   below 20 N m) whose torque is recomputed once per tick from the true state at the end of
//!   the previous tick, so that the slip would return to 0.2 with a 3 ms time constant if the
//!   state stayed put: "knows everything, sets the torque every millisecond";
//! * `oracle`, `gs`: the project's controllers through the documented brake (49 ms lag);
//! * `release`: `oracle` until the boundary reaches the patch, then duty 0 for good. More
//!   brake torque only ever slows the upper wheel, so its `max e` is a lower bound on the
//!   overshoot of any controller through this brake that learns of the change when it
//!   happens, and its `back2` / `back05` bound how soon any of them can be back in the band.
//!
//! Variants: the published `sigma1 = 4.9487 s/m` instead of the rig's 0.593; the change at
//! another speed; the point-contact model (no `kappa`) instead of the average lumped one;
//! 8 integration sub-steps instead of 2. Every variant runs twice: with the road change
//! blended over the contact patch (ERRATA 15, the project's default) and as a hard step in
//! alpha (`RoadTransition::Step`, as in ERRATA 15's and 16's reference).
//!
//! Results (blended / hard step; `max e` and `rec` in the last two columns):
//!
//! | variant | ideal-slip max e | oracle max e, rec | release max e, back2 |
//! |---|---|---|---|
//! | as built (sigma1 0.593), 41 km/h | 0.000 / 0.004 | 0.016, 0 / 0.021, 0.048 s | 0.014, 0 / 0.020, 0.039 s |
//! | sigma1 4.95 | 0.034 / 0.020 | 0.073, 0.148 s / 0.041, 0.098 s | 0.071, 0.142 s / 0.040, 0.095 s |
//! | change at 0.2 s (46 km/h) | 0.000 / 0.004 | 0.024, 0.057 s / 0.026, 0.065 s | 0.022, 0.047 s / 0.026, 0.062 s |
//! | change at 1.5 s (23 km/h) | 0.000 / 0.006 | 0.018, 0 / 0.037, 0.075 s | 0.013, 0 / 0.036, 0.073 s |
//! | point contact | 0.000 / 0.004 | 0.019, 0 / 0.024, 0.063 s | 0.017, 0 / 0.023, 0.059 s |
//!
//! As built, `oracle` is within 0.002 of the `release` bound, `truth-zoh` within 0.0003 of
//! `ideal-slip`, and the encoder slip of `ideal-slip` (true error 0) already reaches 0.021.

use abs_rt::controller::{ControllerKind, ControllerParams};
use lugre::DynamicModel;
use rig_loop::metrics::{BandSample, recovery_time};
use rig_loop::{ClosedLoop, Fault, FaultKind, OpenLoop, Recorder, RunOptions};
use rig_model::RigModel;
use rig_sim::{Command, RoadProfile, RoadTransition, Sample, Scenario};

const TARGET: f64 = 0.2;
const WINDOW_S: f64 = 0.3;

/// One modelling variant of the wet-to-frozen change.
#[derive(Debug, Clone, Copy)]
struct Variant {
    name: &'static str,
    sigma1: f64,
    change_s: f64,
    model: DynamicModel,
    substeps: u32,
}

impl Variant {
    const BASE: Self = Self {
        name: "as built",
        sigma1: 0.59285426,
        change_s: 0.5,
        model: DynamicModel::AverageLumped,
        substeps: 2,
    };

    fn scenario(&self, transition: RoadTransition, instant_brake: bool) -> Scenario {
        let mut s = Scenario::new(
            self.name,
            RoadProfile {
                transition,
                ..RoadProfile::step_at_time(0.5, self.change_s, 1.0)
            },
        );
        s.plant.friction.lugre.sigma1_s_per_m = self.sigma1;
        s.plant.friction.model = self.model;
        s.plant.substeps = self.substeps;
        if instant_brake {
            let a = &mut s.plant.actuator;
            (a.rate_per_s, a.gain_nm, a.offset_nm, a.threshold_duty) = (1e4, 20.0, 0.0, 0.0);
        }
        s.validate().expect("valid variant");
        s
    }
}

/// What one run did after the change.
#[derive(Debug, Clone, Copy)]
struct Outcome {
    speed_kmh: f64,
    max_err: f64,
    max_over: f64,
    max_err_enc: f64,
    recovery_s: Option<f64>,
    settle_005_s: Option<f64>,
    back_02_s: Option<f64>,
    back_005_s: Option<f64>,
    mu_min: f64,
    lever_guard: bool,
}

/// Time after the change of the first return to `slip - 0.2 <= band` after the slip went
/// above it: `Some(0)` if it never went above it in the window, `None` if it did not return.
fn first_return(errors: &[(f64, f64)], band: f64) -> Option<f64> {
    match errors.iter().position(|(_, e)| *e > band) {
        None => Some(0.0),
        Some(i) => errors[i..]
            .iter()
            .find(|(_, e)| *e <= band)
            .map(|(since, _)| *since),
    }
}

fn outcome(samples: &[Sample], change_s: f64, period: f64, radii: (f64, f64)) -> Outcome {
    let after: Vec<(usize, &Sample)> = samples
        .iter()
        .enumerate()
        .filter(|(_, s)| s.truth.time_s > change_s)
        .collect();
    let in_window = |s: &&Sample| s.truth.time_s - change_s <= WINDOW_S;
    let window: Vec<&Sample> = after.iter().map(|(_, s)| *s).filter(in_window).collect();
    let errors: Vec<(f64, f64)> = window
        .iter()
        .map(|s| (s.truth.time_s - change_s, s.truth.slip - TARGET))
        .collect();
    let bands = |band: f64| -> Vec<BandSample> {
        after
            .iter()
            .map(|(_, s)| {
                let t = &s.truth;
                BandSample {
                    since_change_s: t.time_s - change_s,
                    in_band: (t.slip - TARGET).abs() <= band,
                }
            })
            .collect()
    };
    // slip from the encoder counts differenced over one tick
    let max_err_enc = after
        .iter()
        .filter(|(i, s)| *i > 0 && in_window(s))
        .map(|(i, s)| {
            let (m, p) = (&s.measured, &samples[i - 1].measured);
            let d1 = (m.upper_counts - p.upper_counts) as f64;
            let d2 = (m.lower_counts - p.lower_counts) as f64;
            (1.0 - radii.0 * d1 / (radii.1 * d2) - TARGET).abs()
        })
        .fold(0.0, f64::max);
    Outcome {
        speed_kmh: after
            .first()
            .map_or(f64::NAN, |(_, s)| s.truth.road_speed_m_s * 3.6),
        max_err: errors.iter().map(|(_, e)| e.abs()).fold(0.0, f64::max),
        max_over: errors.iter().map(|(_, e)| *e).fold(0.0, f64::max),
        max_err_enc,
        recovery_s: recovery_time(&bands(0.02), period),
        settle_005_s: recovery_time(&bands(0.005), period),
        back_02_s: first_return(&errors, 0.02),
        back_005_s: first_return(&errors, 0.005),
        mu_min: window
            .iter()
            .map(|s| s.truth.mu)
            .fold(f64::INFINITY, f64::min),
        lever_guard: window.iter().any(|s| s.truth.lever_guard),
    }
}

/// Closed loop with one of the project's controllers; `release_at_change`: duty 0 from the
/// tick that ends when the boundary reaches the patch (the earliest duty that can act on the
/// new road), through a link that releases the brake from then on.
fn closed_loop(s: &Scenario, kind: ControllerKind, release_at_change: bool) -> Vec<Sample> {
    let mut params = ControllerParams::with_kind(kind);
    params.estimator.lugre = s.plant.friction.lugre;
    let engine =
        ClosedLoop::new(RunOptions::with_controller(s.clone(), params)).expect("closed loop");
    let mut recorder = Recorder::default();
    if release_at_change {
        let change_s = s.road.changes[0]
            .at_time_s
            .expect("a time-triggered change");
        // the first tick that ends at or after the change; its duty is the first to act on
        // the new road, and from the next tick on the brake gets 0
        let ends_after = (1u64..)
            .find(|n| *n as f64 * s.plant.period_s >= change_s - 1e-9)
            .expect("a tick");
        let release = Fault::new(FaultKind::BrakeReleased, ends_after + 1, u64::MAX);
        engine.with_link(release).run(&mut recorder);
    } else {
        let mut engine = engine;
        engine.run(&mut recorder);
    }
    recorder.records.iter().map(|r| r.sample).collect()
}

/// The instantaneous brake recomputed once per tick from the true state (module docs).
fn truth_zoh(s: &Scenario) -> Vec<Sample> {
    const RETURN_TIME_S: f64 = 0.003;
    let rig = s.plant.rig;
    let (r1, r2) = (rig.upper_radius_m, rig.lower_radius_m);
    let model = RigModel::new(&rig);
    let gain_nm = s.plant.actuator.gain_nm;
    let torque_law = move |_tick: u64, last: Option<&Sample>| {
        let Some(sample) = last else {
            return Command::brake(0.0);
        };
        let t = sample.truth;
        let (w1, w2, mu) = (t.upper_omega_rad_s, t.lower_omega_rad_s, t.mu);
        // dw1/dt - (w1 / w2) dw2/dt = -(r2 w2 / r1) dslip/dt, with dslip/dt the wanted return;
        // both accelerations are affine in the brake torque tau through Eq. (5), (6) and (8):
        // a + b tau, a at tau = 0, b from the normal force per unit tau, 1 / denominator
        // (no bearing torque at w = 0)
        let free = model.turning_loads(mu, w1, w2, 0.0);
        let per_nm = 1.0 / model.lever_denominator(mu).value_m;
        let (a1, b1) = (
            free.upper_accel_rad_s2,
            model.upper_accel_rad_s2(per_nm, mu, 1.0, 0.0),
        );
        let (a2, b2) = (
            free.lower_accel_rad_s2,
            model.lower_accel_rad_s2(per_nm, mu, 0.0),
        );
        let wanted = (r2 * w2 / r1) * (t.slip - TARGET) / RETURN_TIME_S;
        let ratio = w1 / w2;
        let tau = ((wanted - a1 + ratio * a2) / (b1 - ratio * b2)).max(0.0);
        // the linear instantaneous actuator of `Variant::scenario(.., true)`
        Command::brake((tau / gain_nm).clamp(0.0, 1.0))
    };
    let mut run = OpenLoop::new(s, torque_law);
    run.simulator_mut().engage_ideal_slip(TARGET);
    let mut recorder = Recorder::default();
    run.run(&mut recorder);
    recorder.records.iter().map(|r| r.sample).collect()
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or_else(|| "   -  ".into(), |v| format!("{v:6.3}"))
}

fn report(variant: &Variant, label: &str, samples: &[Sample], s: &Scenario) {
    let rig = s.plant.rig;
    let o = outcome(
        samples,
        variant.change_s,
        s.plant.period_s,
        (rig.upper_radius_m, rig.lower_radius_m),
    );
    println!(
        "{:<26} {:<10} {:5.1} {:7.4} {:7.4} {:9.4} {} {} {} {} {:8.3}{}",
        variant.name,
        label,
        o.speed_kmh,
        o.max_err,
        o.max_over,
        o.max_err_enc,
        fmt_opt(o.recovery_s),
        fmt_opt(o.settle_005_s),
        fmt_opt(o.back_02_s),
        fmt_opt(o.back_005_s),
        o.mu_min,
        if o.lever_guard { "  lever guard" } else { "" }
    );
}

fn main() {
    let published = Variant {
        name: "sigma1 4.95",
        sigma1: 4.9487,
        ..Variant::BASE
    };
    let variants = [
        Variant::BASE,
        published,
        Variant {
            name: "sigma1 4.95, 8 substeps",
            substeps: 8,
            ..published
        },
        Variant {
            name: "change at 0.2 s",
            change_s: 0.2,
            ..Variant::BASE
        },
        Variant {
            name: "change at 1.5 s",
            change_s: 1.5,
            ..Variant::BASE
        },
        Variant {
            name: "sigma1 4.95, at 0.2 s",
            change_s: 0.2,
            ..published
        },
        Variant {
            name: "point contact (no kappa)",
            model: DynamicModel::PointContact,
            ..Variant::BASE
        },
    ];
    for transition in [RoadTransition::Blend, RoadTransition::Step] {
        let road = match transition {
            RoadTransition::Blend => "blended over the contact patch",
            RoadTransition::Step => "hard step",
        };
        println!("\nwet -> frozen (alpha 0.5 -> 1.0), road change {road}; window 0.3 s after it");
        println!(
            "{:<26} {:<10} {:>5} {:>7} {:>7} {:>9} {:>6} {:>6} {:>6} {:>6} {:>8}",
            "variant",
            "controller",
            "km/h",
            "max|e|",
            "max e",
            "max|e_enc|",
            "rec",
            "set5",
            "back2",
            "back05",
            "mu_min"
        );
        for v in &variants {
            run_variant(v, transition);
        }
    }
}

fn run_variant(v: &Variant, transition: RoadTransition) {
    let s = v.scenario(transition, false);
    report(
        v,
        "ideal-slip",
        &rig_loop::run_ideal_slip(&s, TARGET).samples,
        &s,
    );
    let fast = v.scenario(transition, true);
    report(v, "truth-zoh", &truth_zoh(&fast), &fast);
    for (label, kind, release) in [
        ("oracle", ControllerKind::Oracle, false),
        ("gs", ControllerKind::GainScheduled, false),
        ("release", ControllerKind::Oracle, true),
    ] {
        report(v, label, &closed_loop(&s, kind, release), &s);
    }
}

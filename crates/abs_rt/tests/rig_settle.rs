//! The road estimator on the simulated rig (`rig_sim`, quantized encoders): constant-duty
//! stops from 50 km/h, alpha_hat(0) = 0.5, brake onset at t = 0.
//!
//! `alpha_settle_s`: the time from brake onset after which `|alpha_hat - alpha| / alpha`
//! stays within 5 % until the stop (`abs_rt::AlphaSettle`).
//!
//! `cargo test -p abs_rt --release --test rig_settle -- --nocapture` prints the README table.

mod common;

use abs_rt::road_estimator::MeasurementMode;
use common::{ROADS, RunFigures, params_from_plant, run};
use lugre::DynamicModel;
use rig_sim::Scenario;

fn scenario(name: &str) -> Scenario {
    Scenario::builtin(name).unwrap()
}

fn fmt_settle(f: &RunFigures) -> String {
    f.settle_s
        .map_or_else(|| "not settled".to_string(), |s| format!("{s:.3} s"))
}

fn line(label: &str, road: &str, duty: f64, f: &RunFigures) {
    println!(
        "| {label} | {road} | {duty} | {} | {:.4} | {:.4} | {:.3} / {:.3} / {:.3} | {:.3} | {:.4} | {:.4} | {:.2} |",
        fmt_settle(f),
        f.mean_alpha_late,
        f.final_alpha,
        f.alpha_at[0],
        f.alpha_at[1],
        f.alpha_at[2],
        f.stop_s,
        f.mean_slip,
        f.max_slip_err,
        f.mean_nis,
    );
}

/// The requirement: both encoders, lumped model, nominal parameters: settle <= 0.3 s.
#[test]
fn alpha_settles_within_0_3_s_on_all_three_roads() {
    for (name, duty) in ROADS {
        let sc = scenario(name);
        let f = run(&sc, duty, params_from_plant(&sc.plant));
        let settle = f.settle_s.unwrap_or(f64::INFINITY);
        assert!(settle <= 0.3, "{name} at duty {duty}: {f:?}");
        assert_eq!(f.degraded_ticks, 0, "{name}: {f:?}");
        // the NIS of a consistent 2-measurement filter averages 2
        assert!(f.mean_nis > 0.5 && f.mean_nis < 8.0, "{name}: {f:?}");
    }
}

/// Figures for the README (no targets): modes, model and parameter mismatch.
/// The README's mismatch table: `cargo test -p abs_rt --test rig_settle -- --ignored --nocapture`.
#[test]
#[ignore = "prints the report table; run on demand"]
fn report_figures() {
    println!(
        "| estimator / plant | road | duty | alpha_settle_s | mean alpha_hat (2nd half) | alpha_hat at stop | alpha_hat at 0.1 / 0.2 / 0.3 s | stop (s) | mean slip | max slip error | mean NIS |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, duty) in ROADS {
        let sc = scenario(name);
        let p = params_from_plant(&sc.plant);
        line(
            "both encoders, lumped (default)",
            name,
            duty,
            &run(&sc, duty, p),
        );
    }
    for (name, duty) in ROADS {
        let sc = scenario(name);
        let p = abs_rt::EstimatorParams {
            measurement: MeasurementMode::UpperEncoderOnly,
            ..params_from_plant(&sc.plant)
        };
        line(
            "upper encoder only (Eq. 22)",
            name,
            duty,
            &run(&sc, duty, p),
        );
    }
    for (name, duty) in ROADS {
        let sc = scenario(name);
        let p = abs_rt::EstimatorParams {
            friction_model: DynamicModel::PointContact,
            ..params_from_plant(&sc.plant)
        };
        line(
            "point-contact model (Eq. 23), both encoders",
            name,
            duty,
            &run(&sc, duty, p),
        );
    }
    for (factor, label) in [
        (1.1, "plant J1, J2 +10 %, both encoders"),
        (0.9, "plant J1, J2 -10 %, both encoders"),
    ] {
        for (name, duty) in ROADS {
            let nominal = scenario(name);
            let p = params_from_plant(&nominal.plant);
            let mut sc = nominal.clone();
            sc.plant.rig.upper_inertia_kg_m2 *= factor;
            sc.plant.rig.lower_inertia_kg_m2 *= factor;
            line(label, name, duty, &run(&sc, duty, p));
        }
    }
    for (name, duty) in ROADS {
        let nominal = scenario(name);
        let p = params_from_plant(&nominal.plant);
        let mut sc = nominal.clone();
        sc.plant.rig.upper_inertia_kg_m2 *= 1.1;
        line(
            "plant J1 +10 % only, both encoders",
            name,
            duty,
            &run(&sc, duty, p),
        );
    }
}

/// The point-contact estimator (Eq. 23) has no rising branch, so on the lumped plant it
/// reads the small-slip friction as a higher alpha (lower friction level): biased high on
/// every road, and never within 5% (ERRATA 3; the README's mismatch table).
#[test]
fn point_contact_estimator_is_biased_high() {
    for (name, duty) in ROADS {
        let sc = scenario(name);
        let p = abs_rt::EstimatorParams {
            friction_model: DynamicModel::PointContact,
            ..params_from_plant(&sc.plant)
        };
        let f = run(&sc, duty, p);
        assert!(f.settle_s.is_none(), "{name}: settled {:?}", f.settle_s);
        assert!(
            f.mean_alpha_late > 1.3 * f.true_alpha,
            "{name}: {} vs {}",
            f.mean_alpha_late,
            f.true_alpha
        );
    }
}

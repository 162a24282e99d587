//! Every key of the plant (and of the estimator's rig) at both ends of its documented range
//! either runs with finite figures or is refused naming a key: the ranges are what the plant
//! and the controller handle (issue "No silent failures": `sigma2_s_per_m = 1e300` ran with
//! `null` figures).

use rig_loop::{ClosedLoop, RunOptions};
use rig_sim::{Scenario, plant_ranges};

/// `key = value` under `[plant]` (or `[estimator]`), as TOML.
fn scenario_with(table: &str, key: &str, value: f64) -> String {
    let (sub, field) = match key.rsplit_once('.') {
        Some((sub, field)) => (format!("{table}.{sub}"), field),
        None => (table.to_string(), key),
    };
    let integer = ["substeps", "encoder_counts_per_rev"].contains(&field);
    let value = if integer {
        format!("{}", value as u64)
    } else {
        format!("{value:e}")
    };
    format!(
        "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_time_s = 0.2\nalpha = 1.0\n\
         [stop]\ntime_limit_s = 0.4\n[{sub}]\n{field} = {value}\n"
    )
}

/// Runs with finite figures, or is refused naming `key`. Returns whether it ran.
fn runs_or_names(text: &str, key: &str) -> bool {
    let refused = |e: &dyn std::fmt::Display| {
        let msg = e.to_string();
        let field = key.rsplit('.').next().unwrap();
        assert!(
            msg.contains(field),
            "{text}: refused without naming {key}: {msg}"
        );
        false
    };
    let scenario = match Scenario::from_toml_str(text, "corner.toml", true) {
        Ok(s) => s,
        Err(e) => return refused(&e),
    };
    let run = RunOptions::new(scenario).and_then(ClosedLoop::new);
    match run {
        Ok(mut run) => {
            let summary = run.run(&mut ());
            assert!(
                summary.non_finite_figures().is_empty(),
                "{text}: not finite: {:?}\n{summary:?}",
                summary.non_finite_figures()
            );
            true
        }
        Err(e) => refused(&e),
    }
}

#[test]
fn every_plant_key_at_both_ends_of_its_range_runs_or_is_refused_by_name() {
    let mut ran = 0;
    for (key, range) in plant_ranges() {
        for value in [range.lo, range.hi] {
            ran += usize::from(runs_or_names(&scenario_with("plant", &key, value), &key));
        }
    }
    // most corners run (the others are refused by the lever, the envelope or the budget)
    assert!(ran > 40, "{ran}");
}

#[test]
fn every_estimator_rig_key_at_both_ends_of_its_range_runs_or_is_refused_by_name() {
    for (key, range) in plant_ranges() {
        if !key.starts_with("rig.") {
            continue;
        }
        for value in [range.lo, range.hi] {
            runs_or_names(&scenario_with("estimator", &key, value), &key);
        }
    }
}

/// Every `[[faults]]` parameter at both ends of its range (just inside an open end), on
/// either wheel for the encoder faults, runs with finite figures: the fault ranges are what
/// the plant and the controller handle.
#[test]
fn every_fault_parameter_at_both_ends_of_its_range_runs() {
    use rig_sim::faults::fault_ranges as r;
    let ends = |range: rig_sim::Range| {
        let lo = if range.lo_open {
            range.lo + 1e-9
        } else {
            range.lo
        };
        [lo, range.hi]
    };
    let mut faults = Vec::new();
    for t in ends(r::AT_TIME_S) {
        faults.push(format!("kind = \"actuator-stuck\"\nat_time_s = {t:e}\n"));
    }
    for d in ends(r::DURATION_S) {
        faults.push(format!(
            "kind = \"actuator-stuck\"\nat_time_s = 0.1\nduration_s = {d:e}\n"
        ));
    }
    for (kind, key, range) in [
        ("actuator-slow", "lag_factor", r::LAG_FACTOR),
        ("brake-fraction", "fraction", r::FRACTION),
        ("road-wheel-standstill", "torque_nm", r::TORQUE_NM),
    ] {
        for x in ends(range) {
            faults.push(format!(
                "kind = \"{kind}\"\nat_time_s = 0.1\n{key} = {x:e}\n"
            ));
        }
    }
    for wheel in ["upper", "lower"] {
        let head =
            |kind: &str| format!("kind = \"{kind}\"\nat_time_s = 0.1\nwheel = \"{wheel}\"\n");
        for c in ends(r::OFFSET_COUNTS) {
            faults.push(format!(
                "{}offset_counts = {}\n",
                head("encoder-bias"),
                c as i64
            ));
        }
        for x in ends(r::OFFSET_RAD) {
            faults.push(format!("{}offset_rad = {x:e}\n", head("encoder-bias")));
        }
        for x in ends(r::SCALE) {
            faults.push(format!("{}scale = {x:e}\n", head("encoder-scale")));
        }
        faults.push(head("encoder-stopped"));
    }
    for fault in &faults {
        let text = format!(
            "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_time_s = 0.2\nalpha = 1.0\n\
             [stop]\ntime_limit_s = 0.4\n[[faults]]\n{fault}"
        );
        assert!(runs_or_names(&text, "faults"), "{text}: refused");
    }
    assert_eq!(faults.len(), 24);
}

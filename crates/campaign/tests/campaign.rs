//! The campaign engine: results independent of the threads and of the run's neighbours, a
//! run replayed alone (and from its scenario file) equal to its row, draws inside the spec's
//! ranges, the bound, and specs refused by key.

use campaign::{Dist, DrawValue, Spec, run_draw, run_indices, summarize};
use rig_loop::{ClosedLoop, RunOptions};
use rig_sim::Scenario;

fn spec() -> Spec {
    Spec::default_spec().unwrap()
}

/// Equal JSON values, else a failure naming the first path that differs.
#[track_caller]
fn assert_same(a: &serde_json::Value, b: &serde_json::Value, path: &str) {
    match (a, b) {
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: keys differ");
            for (k, v) in x {
                assert_same(v, &y[k], &format!("{path}.{k}"));
            }
        }
        (serde_json::Value::Array(x), serde_json::Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: lengths differ");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_same(u, v, &format!("{path}[{i}]"));
            }
        }
        _ => assert!(a == b, "{path}: {a} vs {b}"),
    }
}

#[test]
fn rows_and_summary_do_not_depend_on_the_number_of_threads() {
    let spec = spec();
    let indices: Vec<u64> = (0..6).collect();
    let one = run_indices(&spec, 11, &indices, 1, &|_| {}).unwrap();
    let two = run_indices(&spec, 11, &indices, 2, &|_| {}).unwrap();
    // compared as text (the JSON lines), so that a failure names the run and the key
    for (a, b) in campaign::rows_jsonl(&one)
        .lines()
        .zip(campaign::rows_jsonl(&two).lines())
    {
        let (a, b): (serde_json::Value, serde_json::Value) = (
            serde_json::from_str(a).unwrap(),
            serde_json::from_str(b).unwrap(),
        );
        assert_same(&a, &b, &format!("run {}", a["run"]));
    }
    assert!(one == two);
    let (s1, s2) = (summarize("d", 11, &one), summarize("d", 11, &two));
    assert_eq!(
        serde_json::to_string(&s1).unwrap(),
        serde_json::to_string(&s2).unwrap()
    );
    // the summary of the rows in any order, or split in chunks, is the same
    let mut shuffled = two.clone();
    shuffled.reverse();
    assert_eq!(summarize("d", 11, &shuffled), s1);
    let chunked: Vec<_> = [&indices[4..], &indices[..4]]
        .iter()
        .flat_map(|chunk| run_indices(&spec, 11, chunk, 1, &|_| {}).unwrap())
        .collect();
    assert_eq!(summarize("d", 11, &chunked), s1);
    // the rows parse back
    assert_eq!(
        campaign::rows_from_jsonl(&campaign::rows_jsonl(&one)).unwrap(),
        one
    );
    // another seed draws other runs
    let other = run_indices(&spec, 12, &indices[..1], 1, &|_| {}).unwrap();
    assert_ne!(other[0].draw, one[0].draw);
}

#[test]
fn a_run_replayed_alone_equals_its_row_and_its_scenario_file_reproduces_it() {
    let spec = spec();
    let rows = run_indices(&spec, 3, &[0, 1, 2, 3], 2, &|_| {}).unwrap();
    for row in &rows {
        assert_eq!(&run_draw(&spec, 3, row.run), row, "run {}", row.run);
    }
    let row = &rows[2];
    let scenario = Scenario::from_toml_str(&row.scenario_toml, "run-2.toml", true).unwrap();
    for name in ["gs", "pi"] {
        let options = RunOptions::from_scenario(scenario.clone(), Some(name)).unwrap();
        let s = ClosedLoop::new(options).unwrap().run(&mut ());
        let r = row.result(name).unwrap();
        assert_eq!(r.stop_distance_m, Some(s.stop_distance_m), "{name}");
        assert_eq!(r.max_slip, Some(s.max_slip), "{name}");
        assert_eq!(r.slip_rmse, Some(s.slip_rmse), "{name}");
    }
}

#[test]
fn draws_stay_inside_the_specs_ranges() {
    let spec = spec();
    let mut models = std::collections::BTreeSet::new();
    let mut directions = (0, 0);
    for k in 0..300 {
        let draw = spec.draw(5, k);
        draw.scenario.as_ref().unwrap();
        for (key, dist) in &spec.vary {
            let v = &draw.values[key];
            if let DrawValue::Name(n) = v {
                models.insert(n.clone());
                continue;
            }
            let x = v.as_f64().unwrap();
            let base = spec.base_number(key);
            let (lo, hi) = match dist {
                Dist::Uniform(lo, hi) | Dist::LogUniform(lo, hi) => (*lo, *hi),
                Dist::Scale(lo, hi) | Dist::LogScale(lo, hi) => {
                    (base.unwrap() * lo, base.unwrap() * hi)
                }
                Dist::Offset(lo, hi) => (base.unwrap() + lo, base.unwrap() + hi),
                Dist::Choice(values) => {
                    assert!(
                        values
                            .iter()
                            .any(|c| c.as_integer().map(|i| i as f64) == Some(x))
                    );
                    continue;
                }
            };
            assert!(
                (lo..=hi).contains(&x),
                "run {k}: {key} = {x} outside [{lo}, {hi}]"
            );
        }
        let road = &draw.scenario.as_ref().unwrap().road;
        let mut before = road.initial_alpha;
        for c in &road.changes {
            assert!((0.11..=2.0).contains(&c.alpha));
            if c.alpha > before {
                directions.0 += 1;
            } else {
                directions.1 += 1;
            }
            before = c.alpha;
        }
        assert!((0.11..=2.0).contains(&road.initial_alpha));
    }
    assert_eq!(models.len(), 2, "{models:?}");
    // changes go both ways, about as often
    assert!(directions.0 > 100 && directions.1 > 100, "{directions:?}");
}

/// Dry to very slippery with a slow brake: even the bound locks, for a while, and less
/// than `oracle` without the release; a controller is judged against it.
#[test]
fn the_bound_releases_the_brake_at_each_change() {
    let text = r#"
name = "bound"
controllers = ["gs"]
[base]
initial_speed_kmh = 50.0
[base.road]
initial_alpha = 0.11
[[base.road.changes]]
at_time_s = 0.5
alpha = 2.0
[base.plant.actuator]
rate_per_s = 10.185
[base.stop]
time_limit_s = 30.0
"#;
    let spec = Spec::parse(text, "bound.toml").unwrap();
    let row = run_draw(&spec, 1, 0);
    let bound = row.bound.clone().unwrap();
    let oracle = row.result("oracle").unwrap();
    let (b, o) = (bound.wheel_lock_s.unwrap(), oracle.wheel_lock_s.unwrap());
    assert!(b > 0.0, "the bound locks too: {b}");
    assert!(b < o, "bound {b} s, oracle {o} s");
    assert!(bound.released_s.unwrap() > 0.0, "{bound:?}");
    let gs = row.result("gs").unwrap();
    assert_eq!(
        gs.lock_beyond_bound,
        Some(gs.wheel_lock_s.unwrap() > b + 0.05)
    );
}

#[test]
fn bad_specs_are_refused_naming_the_key_and_the_value() {
    let base = "[base.road]\ninitial_alpha = 0.5\n";
    let cases = [
        ("bogus = 1\n", "bogus: unknown key"),
        (
            "[vary]\n\"plant.rig.wheels\" = { scale = [0.9, 1.1] }\n",
            "vary.\"plant.rig.wheels\": not a key",
        ),
        (
            "[vary]\n\"plant.rig.upper_radius_m\" = { scale = [1.1, 0.9] }\n",
            "vary.\"plant.rig.upper_radius_m\" = ",
        ),
        (
            "[vary]\n\"plant.rig.upper_radius_m\" = { wobble = [0.9, 1.1] }\n",
            "unknown kind \"wobble\"",
        ),
        (
            "[vary]\n\"plant.rig.upper_radius_m\" = 0.1\n",
            "vary.\"plant.rig.upper_radius_m\" = 0.1: expected a table",
        ),
        (
            "[vary]\n\"plant.rig.lever_angle_deg\" = { offset = [-70, 0] }\n",
            "vary.\"plant.rig.lever_angle_deg\" = -4.39",
        ),
        (
            "[vary]\n\"plant.actuator.rate_per_s\" = { log_scale = [0, 2] }\n",
            "log_scale: needs lo > 0",
        ),
        (
            "[vary]\n\"estimator.initial_alpha\" = { scale = [0.9, 1.1] }\n",
            "need a numeric base value",
        ),
        (
            "[vary]\n\"estimator.initial_alpha\" = { uniform = [0.01, 1] }\n",
            "vary.\"estimator.initial_alpha\" = 0.01: estimator.initial_alpha = 0.01",
        ),
        (
            "[vary]\n\"plant.friction.model\" = { choice = [\"lumpy\"] }\n",
            "vary.\"plant.friction.model\" = \"lumpy\"",
        ),
        (
            "[vary]\n\"road.initial_alpha\" = { uniform = [0.2, 1] }\n",
            "drawn by the [road] table",
        ),
        (
            "[road]\nalpha = { uniform = [0.01, 1] }\n",
            "road.alpha = 0.01",
        ),
        (
            "[road]\nalpha = { uniform = [0.2, 1] }\nchanges = { choice = [1.5] }\n",
            "road.changes = 1.5",
        ),
        (
            "[road]\nalpha = { uniform = [0.2, 1] }\ntrigger = { choice = [\"soon\"] }\n",
            "road.trigger = \"soon\"",
        ),
        ("controllers = [\"fuzzy\"]\n", "controllers = "),
    ];
    for (extra, expected) in cases {
        let text = format!("{extra}{base}");
        let err = Spec::parse(&text, "bad.toml").unwrap_err().to_string();
        assert!(err.contains(expected), "{extra:?}: {err}");
    }
    let err = Spec::parse("[base]\n", "bad.toml").unwrap_err().to_string();
    assert!(err.starts_with("base: "), "{err}");
    let err = Spec::parse("name = \n", "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("bad.toml: "), "{err}");
}

/// A finding of `absrig campaign --runs 1000 --seed 1` (issue 13), run 447: 28 km/h, wet
/// (alpha 0.54) turning grippy (0.12) at 0.51 s, then icy (1.47) at 0.58 s. On the grippy
/// road the brake is at full duty short of lambda* when the ice comes; the LQ law answers
/// only once the slip estimate nears lambda*, a few ms after the friction fell, and `gs`
/// locked the wheel 0.168 s where the bound (the brake released at the change) does not
/// lock. The slip-rise guard (`abs_rt` `controller::slip_rise`) releases the brake while the
/// slip rises fast: no lock.
#[test]
fn a_grippy_road_turning_to_ice_under_full_brake_does_not_lock_gs_beyond_the_bound() {
    let spec = spec();
    let row = run_draw(&spec, 1, 447);
    // the draw is the one of the finding
    let alpha = |key: &str| match row.draw.get(key) {
        Some(DrawValue::Real(x)) => *x,
        other => panic!("{key}: {other:?}"),
    };
    assert!((alpha("road.changes[0].alpha") - 0.1157).abs() < 1e-3);
    assert!((alpha("road.changes[1].alpha") - 1.4745).abs() < 1e-3);
    let bound = row.bound.clone().unwrap().wheel_lock_s.unwrap();
    assert_eq!(bound, 0.0);
    for name in ["gs", "lqr-fixed", "oracle"] {
        let r = row.result(name).unwrap();
        let lock = r.wheel_lock_s.unwrap();
        assert!(
            lock <= bound + 0.05,
            "{name} locks {lock} s (bound {bound} s)"
        );
        assert_eq!(r.lock_beyond_bound, Some(false), "{name}");
    }
}

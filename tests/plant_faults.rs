//! Plant faults from scenario files (`scenarios/faults/<kind>.toml`, issue 13): for each
//! kind, `gs` and `oracle` brake with the same fault, and the documented outcome (README,
//! "Plant faults") is checked:
//!
//! * the wheel is not locked (true slip > 0.9) for more than 0.1 s beyond what the same fault
//!   does to `oracle` (`RunSummary::wheel_lock_s`);
//! * no coasting: while braking is requested above the controller's cut-off speed, the
//!   brake does not transmit less than [`COAST_TORQUE_NM`] for longer than the
//!   fault-free run's start-up plus [`COAST_MARGIN_S`], unless the kind is listed as
//!   releasing the brake in [`EXPECTED`];
//! * the stop distance, against the documented figure and the fault-free run;
//! * whether the controller flags it: `RunSummary::faults`, the steps with
//!   `Flags::fault()` set.
//!
//! Each file's fault must change the run (the stop distance or, for a fault the controller
//! works around, the truth it is about), so every check here fails if the fault is not
//! injected.
//!
//! `cargo test --test plant_faults print_measurements -- --ignored --nocapture` prints the
//! measured table.

mod common;

use rig_loop::{ClosedLoop, Observer, RunOptions, RunSummary, TickRecord};
use rig_sim::Scenario;

/// A brake transmitting less than this coasts (N m; the rig's brake gives up to 9.03 N m,
/// and about 1 N m holds slip 0.2 on wet).
const COAST_TORQUE_NM: f64 = 0.01;

/// How much longer than the fault-free run's start-up a run may coast while braking is
/// requested (s).
const COAST_MARGIN_S: f64 = 0.1;

/// The lock bound of issue 13: `gs` may be locked at most this much longer than `oracle`
/// with the same fault (s).
const LOCK_MARGIN_S: f64 = 0.1;

/// What a scenario file's fault does to `gs` and `oracle` today, as documented in the
/// README ("Plant faults").
#[derive(Debug, Clone, Copy)]
struct Expected {
    /// The scenario file's stem (`scenarios/faults/<file>.toml`).
    file: &'static str,
    /// Stop distances (m) of `gs` and `oracle`, within [`STOP_TOLERANCE`].
    stop_m: [f64; 2],
    /// Largest true slip of `gs` and `oracle`, within [`MAX_SLIP_TOLERANCE`].
    max_slip: [f64; 2],
    /// The controller flags it today (`RunSummary::faults > 0`), `gs` and `oracle`.
    flagged: [bool; 2],
    /// The brake coasts (transmits nothing) today while braking is requested above the
    /// cut-off, longer than the fault-free run plus [`COAST_MARGIN_S`] (`gs` and `oracle`
    /// alike).
    coasts: bool,
    /// `gs` stays within [`LOCK_MARGIN_S`] of `oracle`'s lock today. `false` is a known
    /// violation of issue 13's bound, listed in [`LOCK_BOUND_VIOLATED_TODAY`].
    lock_bound_holds: bool,
}

/// Relative tolerance on the documented stop distances.
const STOP_TOLERANCE: f64 = 5e-3;
/// Absolute tolerance on the documented largest slips.
const MAX_SLIP_TOLERANCE: f64 = 0.01;

/// The files whose fault the controller does not flag: none. Every fault kind trips a
/// supervision check (`abs_rt` `controller/supervision.rs`, `count_rate.rs`,
/// `brake_follow.rs`): the encoder faults the count-rate and encoder-stop checks, the
/// actuator and brake faults and the road-wheel drag the brake-follow check (after the onset,
/// the brake torque the wheels' momentum shows against the actuator models' envelope).
/// `encoder-bias` is flagged by `gs` only (3 steps at the jump, the estimator's encoder gate).
const EXPECTED_DETECTED_AFTER_SUPERVISION: [&str; 0] = [];

/// Where `gs` locks more than [`LOCK_MARGIN_S`] beyond `oracle` today (a violation of issue
/// 13's bound): none. (`encoder-scale-lower` was, 0.137 s against 0, until the slip-rise
/// guard of the LQ laws.)
const LOCK_BOUND_VIOLATED_TODAY: [&str; 0] = [];

/// The measured outcomes (README, "Plant faults"); `[gs, oracle]`.
const EXPECTED: [Expected; 8] = [
    Expected {
        file: "actuator-stuck",
        stop_m: [25.979, 25.977],
        max_slip: [1.000, 1.000],
        flagged: [true, true],
        coasts: false,
        lock_bound_holds: true,
    },
    Expected {
        file: "actuator-slow",
        stop_m: [25.318, 25.310],
        max_slip: [0.409, 0.402],
        flagged: [true, true],
        coasts: false,
        lock_bound_holds: true,
    },
    Expected {
        file: "brake-fraction",
        stop_m: [22.716, 22.739],
        max_slip: [0.201, 0.201],
        flagged: [true, true],
        coasts: false,
        lock_bound_holds: true,
    },
    Expected {
        file: "road-wheel-standstill",
        stop_m: [18.333, 18.334],
        max_slip: [0.216, 0.207],
        flagged: [true, true],
        coasts: false,
        lock_bound_holds: true,
    },
    Expected {
        file: "encoder-bias",
        stop_m: [18.567, 18.566],
        max_slip: [0.237, 0.246],
        flagged: [true, false],
        coasts: false,
        lock_bound_holds: true,
    },
    Expected {
        file: "encoder-scale",
        stop_m: [19.907, 19.931],
        max_slip: [0.212, 0.213],
        flagged: [true, true],
        coasts: false,
        lock_bound_holds: true,
    },
    Expected {
        file: "encoder-scale-lower",
        stop_m: [19.907, 19.967],
        max_slip: [0.212, 0.208],
        flagged: [true, true],
        coasts: false,
        lock_bound_holds: true,
    },
    Expected {
        file: "encoder-stopped",
        stop_m: [20.147, 20.069],
        max_slip: [0.201, 0.201],
        flagged: [true, true],
        coasts: false,
        lock_bound_holds: true,
    },
];

/// The figures of one run.
#[derive(Debug, Clone)]
struct Outcome {
    summary: RunSummary,
    /// Longest stretch of ticks with braking requested above the cut-off speed and the
    /// brake transmitting less than [`COAST_TORQUE_NM`] (s).
    longest_coast_s: f64,
    /// Longest stretch with the true slip > 0.9 (s).
    longest_lock_s: f64,
}

/// Watches the coasting and locking stretches.
struct Watch {
    cutoff_m_s: f64,
    period_s: f64,
    coast: u64,
    longest_coast: u64,
    lock: u64,
    longest_lock: u64,
}

impl Observer for Watch {
    fn on_tick(&mut self, r: &TickRecord) {
        let t = r.sample.truth;
        let coasting = r.brake_request
            && t.road_speed_m_s > self.cutoff_m_s
            && t.brake_torque_nm < COAST_TORQUE_NM;
        self.coast = if coasting { self.coast + 1 } else { 0 };
        self.longest_coast = self.longest_coast.max(self.coast);
        self.lock = if t.slip > 0.9 { self.lock + 1 } else { 0 };
        self.longest_lock = self.longest_lock.max(self.lock);
    }
}

fn scenario(kind: &str) -> Scenario {
    let path = format!(
        "{}/scenarios/faults/{kind}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::resolve(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn run(scenario: &Scenario, controller: &str) -> Outcome {
    let options = RunOptions::from_scenario(scenario.clone(), Some(controller)).unwrap();
    let mut watch = Watch {
        cutoff_m_s: options.controller.cutoff_speed_m_s,
        period_s: scenario.plant.period_s,
        coast: 0,
        longest_coast: 0,
        lock: 0,
        longest_lock: 0,
    };
    let summary = ClosedLoop::new(options).unwrap().run(&mut watch);
    Outcome {
        summary,
        longest_coast_s: watch.longest_coast as f64 * watch.period_s,
        longest_lock_s: watch.longest_lock as f64 * watch.period_s,
    }
}

/// The same scenario without its faults.
fn sound(scenario: &Scenario) -> Scenario {
    let mut s = scenario.clone();
    s.faults.clear();
    s
}

fn line(kind: &str, controller: &str, o: &Outcome) -> String {
    let s = &o.summary;
    format!(
        "{kind:<22} {controller:<7} stop {:>7.3} m {:>6.3} s ({:<16}) lock {:.3} s (longest {:.3}) \
         max slip {:.3} coast {:.3} s faults {}",
        s.stop_distance_m,
        s.stop_time_s,
        s.stop_reason,
        s.wheel_lock_s,
        o.longest_lock_s,
        s.max_slip,
        o.longest_coast_s,
        s.faults
    )
}

/// The fault kinds of `rig_sim::faults`, each with its file.
const KINDS: [&str; 7] = [
    "actuator-stuck",
    "actuator-slow",
    "brake-fraction",
    "road-wheel-standstill",
    "encoder-bias",
    "encoder-scale",
    "encoder-stopped",
];

#[test]
fn every_fault_kind_has_a_scenario_file_with_a_documented_outcome() {
    let names: Vec<&str> = rig_sim::FaultKindName::ALL
        .iter()
        .map(|k| k.name())
        .collect();
    assert_eq!(names, KINDS);
    for kind in KINDS {
        let s = scenario(kind);
        assert_eq!(s.faults.len(), 1, "{kind}");
        assert_eq!(s.faults[0].kind.name(), kind);
        assert!(EXPECTED.iter().any(|e| e.file == kind), "{kind}");
    }
    for file in LOCK_BOUND_VIOLATED_TODAY
        .iter()
        .chain(&EXPECTED_DETECTED_AFTER_SUPERVISION)
    {
        assert!(EXPECTED.iter().any(|e| e.file == *file), "{file}");
    }
}

#[track_caller]
fn close(what: &str, got: f64, documented: f64, tolerance: f64) {
    assert!(
        (got - documented).abs() <= tolerance,
        "{what}: {got:.4} (documented {documented})"
    );
}

/// One file's documented outcome, `gs` against `oracle` with the same fault.
fn check(e: &Expected) {
    let file = e.file;
    let s = scenario(file);
    let sound_gs = run(&sound(&s), "gs");
    let [gs, oracle] = ["gs", "oracle"].map(|c| run(&s, c));
    // the fault is there: the run is not the sound one
    let (d_stop, d_slip) = (
        gs.summary.stop_distance_m / sound_gs.summary.stop_distance_m - 1.0,
        gs.summary.max_slip - sound_gs.summary.max_slip,
    );
    assert!(
        d_stop.abs() > STOP_TOLERANCE || d_slip.abs() > MAX_SLIP_TOLERANCE,
        "{file}: the fault changes nothing (stop {d_stop:+.2e}, max slip {d_slip:+.4})"
    );
    for (i, (name, o)) in [("gs", &gs), ("oracle", &oracle)].into_iter().enumerate() {
        let what = format!("{file} {name}");
        let stop = o.summary.stop_distance_m;
        close(
            &format!("{what} stop distance (m)"),
            stop,
            e.stop_m[i],
            STOP_TOLERANCE * e.stop_m[i],
        );
        close(
            &format!("{what} max slip"),
            o.summary.max_slip,
            e.max_slip[i],
            MAX_SLIP_TOLERANCE,
        );
        assert_eq!(
            o.summary.faults > 0,
            e.flagged[i],
            "{what}: {} steps flagged",
            o.summary.faults
        );
        let coast_limit = sound_gs.longest_coast_s + COAST_MARGIN_S;
        assert_eq!(
            o.longest_coast_s > coast_limit,
            e.coasts,
            "{what}: coasts for {:.3} s while braking is requested (sound run {:.3} s)",
            o.longest_coast_s,
            sound_gs.longest_coast_s
        );
        // the longest lock is part of the total
        assert!(o.longest_lock_s <= o.summary.wheel_lock_s + 1e-9, "{what}");
    }
    let (lock_gs, lock_oracle) = (gs.summary.wheel_lock_s, oracle.summary.wheel_lock_s);
    assert_eq!(
        lock_gs <= lock_oracle + LOCK_MARGIN_S,
        e.lock_bound_holds,
        "{file}: gs locked {lock_gs:.3} s, oracle {lock_oracle:.3} s"
    );
    assert_eq!(
        e.lock_bound_holds,
        !LOCK_BOUND_VIOLATED_TODAY.contains(&file),
        "{file}"
    );
    if !e.flagged[0] {
        assert!(
            EXPECTED_DETECTED_AFTER_SUPERVISION.contains(&file),
            "{file}: not flagged today, and not listed as expected to become detected"
        );
    }
}

#[test]
fn actuator_faults_are_tolerated_within_the_oracles_lock() {
    for e in EXPECTED.iter().filter(|e| e.file.starts_with("actuator")) {
        check(e);
    }
}

#[test]
fn brake_and_road_wheel_faults_are_tolerated() {
    for e in EXPECTED
        .iter()
        .filter(|e| ["brake-fraction", "road-wheel-standstill"].contains(&e.file))
    {
        check(e);
    }
}

#[test]
fn encoder_faults_have_their_documented_outcome() {
    for e in EXPECTED.iter().filter(|e| e.file.starts_with("encoder")) {
        check(e);
    }
}

/// Fault times count from brake onset, as road changes do: after 0.3 s of driven free
/// rolling (`free_rolling_s`) the file's brake fault still starts 1.0 s after onset, and the
/// stop is the documented one.
#[test]
fn fault_times_count_from_brake_onset() {
    let mut s = scenario("brake-fraction");
    s.free_rolling_s = 0.3;
    let e = EXPECTED
        .iter()
        .find(|e| e.file == "brake-fraction")
        .unwrap();
    let stop = run(&s, "gs").summary.stop_distance_m;
    close(
        "stop after free rolling (m)",
        stop,
        e.stop_m[0],
        STOP_TOLERANCE * e.stop_m[0],
    );
    // 0.3 s earlier it would have been a different stop
    s.faults[0].at_time_s = 0.7;
    let early = run(&s, "gs").summary.stop_distance_m;
    assert!(early > stop * (1.0 + STOP_TOLERANCE), "{early} vs {stop}");
}

fn absrig_json(args: &[&str]) -> serde_json::Value {
    let out = common::absrig_ok(args);
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The command line builds the same faults from the file: `absrig run --scenario FILE
/// --json` and `absrig compare --scenario FILE --json` give the library's stop, for a
/// plant-side and an encoder fault; a campaign whose base scenario has `[[base.faults]]`
/// runs them too.
#[test]
fn the_command_line_and_the_campaign_run_the_files_faults() {
    for file in ["brake-fraction", "encoder-stopped"] {
        let path = format!(
            "{}/scenarios/faults/{file}.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        let library = run(&scenario(file), "gs").summary;
        let json = absrig_json(&["run", "--scenario", &path, "--json", "--no-log"]);
        assert_eq!(
            json["stop_distance_m"].as_f64(),
            Some(library.stop_distance_m),
            "{file}"
        );
        assert_eq!(json["faults"].as_u64(), Some(library.faults), "{file}");
        let compare = absrig_json(&["compare", "--scenario", &path, "--json"]);
        let gs = compare["scenarios"][0]["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["controller"] == "gs")
            .unwrap();
        assert_eq!(
            gs["stop_distance_m"].as_f64(),
            Some(library.stop_distance_m)
        );
    }
    let dir = common::Scratch::new("plant-faults-campaign");
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        "name = \"faults\"\ncontrollers = [\"gs\"]\n[base]\ninitial_speed_kmh = 50.0\n\
         [base.road]\ninitial_alpha = 0.5\n[base.stop]\nspeed_kmh = 10.0\ntime_limit_s = 10.0\n\
         [[base.faults]]\nkind = \"brake-fraction\"\nat_time_s = 1.0\nfraction = 0.1\n\
         [vary]\n\"plant.noise.seed\" = { choice = [1] }\n",
    )
    .unwrap();
    let out = dir.join("out");
    common::absrig_ok(&[
        "campaign",
        "--spec",
        spec.to_str().unwrap(),
        "--runs",
        "1",
        "--seed",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let rows = std::fs::read_to_string(out.join("rows.jsonl")).unwrap();
    let row: serde_json::Value = serde_json::from_str(rows.lines().next().unwrap()).unwrap();
    let stop = |c: &str| {
        row["results"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["controller"] == c)
            .and_then(|r| r["stop_distance_m"].as_f64())
            .unwrap()
    };
    // the fault file's documented stops (the campaign's draw has its own noise seed, and no
    // noise)
    let e = EXPECTED
        .iter()
        .find(|e| e.file == "brake-fraction")
        .unwrap();
    close(
        "campaign gs stop (m)",
        stop("gs"),
        e.stop_m[0],
        STOP_TOLERANCE * e.stop_m[0],
    );
    close(
        "campaign oracle stop (m)",
        stop("oracle"),
        e.stop_m[1],
        STOP_TOLERANCE * e.stop_m[1],
    );
}

/// `cargo test --test plant_faults print_measurements -- --ignored --nocapture`: the table
/// the README's figures come from.
#[test]
#[ignore = "prints the measured table"]
fn print_measurements() {
    for e in EXPECTED {
        let s = scenario(e.file);
        for c in ["gs", "oracle"] {
            println!("{}", line(e.file, c, &run(&s, c)));
        }
        println!(
            "{}",
            line("  (without the fault)", "gs", &run(&sound(&s), "gs"))
        );
    }
}

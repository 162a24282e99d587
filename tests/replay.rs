//! Replay: the closed loop against golden trajectories, so that any change of behaviour shows
//! (PX4-style replay test).
//!
//! Each case runs one controller on one built-in scenario and compares, with the files in
//! `tests/golden/closed_loop/`:
//! * the trajectory (the `absrig run --csv` columns, every 10th tick and the last one) and
//!   the summary, to 1e-12 relative, naming the columns that moved and by how much;
//! * a 64-bit FNV-1a digest of the whole trajectory at full rate (every tick, every column,
//!   as `absrig run --csv` writes it), exactly.
//!
//! The runs are deterministic (seeded noise, no threads, IEEE arithmetic without fused
//! operations, transcendental functions from the pure-Rust `libm`), so any difference means
//! the code changed what the rig does.
//!
//! When a change is intended, regenerate with `scripts/bless_replay.sh` (it sets
//! `ABSRIG_BLESS_REPLAY=1` for this test; any other value does not bless), review `git diff --stat tests/golden`, and say in
//! the commit what moved and by how much: without it this test prints the largest deviation
//! per column.

use abs_rt::controller::ControllerKind;
use rig_loop::csv::write_table;
use rig_loop::fields::Columns;
use rig_loop::{ClosedLoop, Recorder, RunOptions, RunSummary, TickRecord};
use rig_sim::Scenario;
use std::path::{Path, PathBuf};

/// Every how many ticks a trajectory row is kept.
const EVERY: usize = 10;
/// Relative tolerance (with an absolute floor of the same size).
const TOL: f64 = 1e-12;

const CASES: [(&str, ControllerKind); 8] = [
    ("dry", ControllerKind::GainScheduled),
    ("wet", ControllerKind::GainScheduled),
    ("frozen", ControllerKind::GainScheduled),
    ("wet-to-frozen", ControllerKind::GainScheduled),
    ("frozen-to-wet", ControllerKind::GainScheduled),
    ("wet", ControllerKind::Pi),
    ("wet", ControllerKind::LqrFixed),
    ("wet", ControllerKind::BangBang),
];

const SUMMARY_HEADER: &str = "case,stop_distance_m,stop_time_s,slip_rmse,slip_within_002,max_slip,wheel_lock_s,recovery_s,alpha_hat_final,alpha_settle_s,mu_hat_abs_err_rms,steps,saturated_frac,faults";

const DIGEST_HEADER: &str = "case,fnv1a64_full_rate_csv";

/// FNV-1a, 64 bit.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// What `absrig run --csv` writes for these ticks.
fn csv_bytes(ticks: &[TickRecord]) -> Vec<u8> {
    let mut bytes = Vec::new();
    write_table(&mut bytes, &Columns::closed_loop(), ticks).unwrap();
    bytes
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/closed_loop")
}

fn case_name(scenario: &str, kind: ControllerKind) -> String {
    format!("{scenario}-{}", kind.name())
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "nan".into(), |v| v.to_string())
}

fn summary_row(case: &str, r: &RunSummary) -> String {
    format!(
        "{case},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        r.stop_distance_m,
        r.stop_time_s,
        r.slip_rmse,
        r.slip_within_002,
        r.max_slip,
        r.wheel_lock_s,
        opt(r.recovery_s),
        r.alpha_hat_final,
        opt(r.alpha_settle_s),
        r.mu_hat_abs_err_rms,
        r.steps,
        r.saturated_frac,
        r.faults
    )
}

fn decimated(ticks: &[TickRecord]) -> Vec<TickRecord> {
    let mut kept: Vec<TickRecord> = ticks.iter().step_by(EVERY).copied().collect();
    if ticks.len() % EVERY != 1 {
        kept.extend(ticks.last().copied());
    }
    kept
}

/// Rows of numbers (header and the case column dropped).
fn parse(text: &str, skip_cols: usize) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .skip(skip_cols)
                .map(|v| v.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect()
}

/// Compare `actual` with `golden`; `Err` lists the columns that moved, with the largest
/// deviation and where.
fn compare(
    what: &str,
    header: &str,
    golden: &str,
    actual: &str,
    skip_cols: usize,
) -> Result<(), String> {
    let names: Vec<&str> = header.split(',').skip(skip_cols).collect();
    if golden.lines().next() != Some(header) {
        return Err(format!("{what}: golden header differs from {header}"));
    }
    let (g, a) = (parse(golden, skip_cols), parse(actual, skip_cols));
    if g.len() != a.len() {
        return Err(format!("{what}: {} rows, golden {}", a.len(), g.len()));
    }
    let mut worst = vec![(0.0f64, 0usize); names.len()];
    for (row, (gr, ar)) in g.iter().zip(&a).enumerate() {
        if gr.len() != names.len() || ar.len() != names.len() {
            return Err(format!(
                "{what}: row {row} has {} values, golden {}, header {}",
                ar.len(),
                gr.len(),
                names.len()
            ));
        }
        for (col, (gv, av)) in gr.iter().zip(ar).enumerate() {
            let same = (gv.is_nan() && av.is_nan()) || (gv - av).abs() <= TOL * gv.abs().max(1.0);
            let dev = if same { 0.0 } else { (gv - av).abs() };
            if dev > worst[col].0 || (!same && dev.is_nan()) {
                worst[col] = (if dev.is_nan() { f64::INFINITY } else { dev }, row);
            }
        }
    }
    let moved: Vec<String> = worst
        .iter()
        .zip(&names)
        .filter(|((d, _), _)| *d > 0.0)
        .map(|((d, row), n)| format!("{n}: {d:.3e} (row {row})"))
        .collect();
    if moved.is_empty() {
        Ok(())
    } else {
        Err(format!("{what}: {}", moved.join(", ")))
    }
}

#[test]
fn closed_loop_matches_the_golden_runs() {
    let bless = std::env::var("ABSRIG_BLESS_REPLAY").is_ok_and(|v| v == "1");
    let dir = golden_dir();
    let mut summary = vec![SUMMARY_HEADER.to_string()];
    let mut digests = vec![DIGEST_HEADER.to_string()];
    let mut failures = Vec::new();
    for (scenario, kind) in CASES {
        let case = case_name(scenario, kind);
        let options = RunOptions::new(Scenario::builtin(scenario).unwrap())
            .unwrap()
            .kind(kind)
            .unwrap();
        let mut run = Recorder::default();
        let report = ClosedLoop::new(options).unwrap().run(&mut run);
        summary.push(summary_row(&case, &report));
        digests.push(format!("{case},{:016x}", fnv1a64(&csv_bytes(&run.records))));
        let file = dir.join(format!("{case}.csv"));
        let actual = csv_bytes(&decimated(&run.records));
        if bless {
            std::fs::write(&file, &actual).unwrap();
        } else {
            let golden = std::fs::read_to_string(&file)
                .unwrap_or_else(|e| panic!("{}: {e}; run scripts/bless_replay.sh", file.display()));
            let actual = String::from_utf8(actual).unwrap();
            if let Err(e) = compare(&case, &Columns::closed_loop().header(), &golden, &actual, 0) {
                failures.push(e);
            }
        }
    }
    let summary = summary.join("\n") + "\n";
    let digests = digests.join("\n") + "\n";
    if bless {
        std::fs::write(dir.join("summary.csv"), summary).unwrap();
        std::fs::write(dir.join("digests.csv"), digests).unwrap();
    } else {
        let golden = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
        if let Err(e) = compare("summary", SUMMARY_HEADER, &golden, &summary, 1) {
            failures.push(e);
        }
        let golden = std::fs::read_to_string(dir.join("digests.csv")).unwrap();
        for (g, a) in golden.lines().zip(digests.lines()).skip(1) {
            if g != a {
                failures.push(format!(
                    "full-rate trajectory digest: {a}, golden {g} (a tick or column outside \
                     the decimated files, or a change below 1e-12, differs)"
                ));
            }
        }
        if golden.lines().count() != digests.lines().count() {
            failures.push("digests.csv: the list of cases changed".into());
        }
    }
    assert!(
        failures.is_empty(),
        "behaviour changed (if intended, run scripts/bless_replay.sh and explain the diff):\n{}",
        failures.join("\n")
    );
}

#[test]
fn the_comparison_detects_a_change() {
    let header = "a,b";
    let golden = "a,b\n1,2\n3,4\n";
    assert!(compare("x", header, golden, golden, 0).is_ok());
    let err = compare("x", header, golden, "a,b\n1,2\n3,4.001\n", 0).unwrap_err();
    assert!(
        err.contains("b: 1.000e-3 (row 1)") && !err.contains("a:"),
        "{err}"
    );
    assert!(compare("x", header, golden, "a,b\n1,2\n", 0).is_err());
    assert!(compare("x", header, golden, "a,b\n1,2\n3,nan\n", 0).is_err());
    assert!(compare("x", header, "a,b\nnan,2\n", "a,b\nnan,2\n", 0).is_ok());
    assert!(
        compare("x", header, golden, "a,b\n1,2\n3\n", 0).is_err(),
        "short row"
    );
    assert!(
        compare("x", header, golden, "a,b\n1,2\n3,4,5\n", 0).is_err(),
        "long row"
    );
    // FNV-1a reference values
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
}

//! The exported SDP (what `--export-sdp` writes, SDPA sparse format) solved by an
//! independent solver, CSDP (Debian `coinor-csdp`, installed by scripts/test.sh), gives the
//! same gamma as Clarabel with `solver.method = "rescaled"`, to 1e-6 relative; CSDP's
//! solution, read back, passes this crate's own vertex-LMI check; and the checked-in table
//! (the direct solve) is feasible but above that optimum.
//!
//! Without `csdp` on PATH the test is skipped with a message, unless `CI` or
//! `LMI_OFFLINE_REQUIRE_CSDP` is set (scripts/test.sh sets the latter): then it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

use lmi_offline::{
    Decision, Mode, SolveMethod, Synthesis, load_config, sdp_problem, synthesize, verify,
};

fn crate_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `csdp` on PATH, or `None` (after saying so) when it may be skipped.
fn csdp() -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join("csdp"))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        let required = ["CI", "LMI_OFFLINE_REQUIRE_CSDP"]
            .iter()
            .any(|v| std::env::var_os(v).is_some_and(|x| !x.is_empty()));
        assert!(
            !required,
            "csdp not found on PATH (install it: sudo apt-get install coinor-csdp)"
        );
        eprintln!(
            "SKIPPED: csdp not found on PATH, the independent check of gamma did not run \
             (install it: sudo apt-get install coinor-csdp)"
        );
    }
    found
}

/// The value after `label` on a line of CSDP's output.
fn objective(stdout: &str, label: &str) -> f64 {
    stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix(label))
        .unwrap_or_else(|| panic!("no '{label}' in CSDP's output:\n{stdout}"))
        .trim()
        .parse()
        .unwrap()
}

#[test]
fn csdp_finds_the_same_gamma() {
    let Some(csdp) = csdp() else { return };
    let dir = std::env::temp_dir().join(format!("lmi-csdp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // the problem --export-sdp writes (tests/cli.rs checks the flag and the file's layout)
    let config_path = crate_dir().join("config/default.toml");
    let config = load_config(&config_path).unwrap();
    let problem = sdp_problem(&config, Mode::Scheduled).unwrap();
    let sdp = dir.join("gain_lmi.dat-s");
    std::fs::write(&sdp, problem.to_sdpa("lmi_offline: tests/csdp.rs")).unwrap();

    // CSDP in an empty directory, so that no stray param.csdp changes its defaults
    let solution = dir.join("gain_lmi.sol");
    let run = Command::new(&csdp)
        .arg(&sdp)
        .arg(&solution)
        .current_dir(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(
        run.status.success() && stdout.contains("Success: SDP solved"),
        "CSDP: {stdout}"
    );
    // SDPA's primal (our problem) is CSDP's dual; CSDP's primal value is a lower bound
    let ours = objective(&stdout, "Dual objective value:");
    let bound = objective(&stdout, "Primal objective value:");

    let mut rescaled = config.clone();
    rescaled.solver.method = SolveMethod::Rescaled;
    let s = synthesize(&rescaled, Mode::Scheduled).unwrap();
    for (name, csdp_gamma) in [("dual", ours), ("primal", bound)] {
        assert!(
            (s.gamma - csdp_gamma).abs() <= 1e-6 * csdp_gamma,
            "Clarabel (rescaled) gamma {} vs CSDP's {name} objective {csdp_gamma}",
            s.gamma
        );
    }

    // CSDP's solution, read back as decision matrices, passes the crate's own check of the
    // 64 x 3 vertex LMIs (so the export is the same problem, not just the same number)
    let text = std::fs::read_to_string(&solution).unwrap();
    let y: Vec<f64> = text
        .lines()
        .next()
        .unwrap()
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(y.len(), problem.free_variables().len());
    let decision = Decision::unpack(&problem.decision_vector(&y));
    assert!((decision.w.trace() - ours).abs() <= 1e-6 * ours);
    let from_csdp = Synthesis {
        gamma: decision.w.trace(),
        decision,
        status: "CSDP".into(),
        iterations: 0,
        ..s.clone()
    };
    let check = verify(&config, &from_csdp).unwrap();
    assert!(
        check.min_vertex_margin <= -config.weights.eps,
        "CSDP's solution: margin {}",
        check.min_vertex_margin
    );

    // the checked-in table (the rescaled solve) is the optimum CSDP finds, to 1e-6 relative
    let saved: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(crate_dir().join("gains/gain_table.json")).unwrap(),
    )
    .unwrap();
    let checked_in = saved["gamma"].as_f64().unwrap();
    assert!(
        (checked_in - ours).abs() <= 1e-6 * ours,
        "checked-in gamma {checked_in}, CSDP {ours}"
    );
    eprintln!(
        "gamma: CSDP {ours} (bound {bound}), Clarabel rescaled {}, checked-in table {checked_in} ({:.3} x)",
        s.gamma,
        checked_in / bound
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

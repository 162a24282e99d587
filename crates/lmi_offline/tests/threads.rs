//! The synthesis does not depend on OpenBLAS's threads (issue 14, section 1).
//!
//! * The program sets the thread count itself (`--blas-threads`, default 1), so with the
//!   checked-in config the binary writes the checked-in gain table and JSON export byte for
//!   byte whatever `OPENBLAS_NUM_THREADS` says (1, 2, 4): regenerating leaves the tree clean.
//! * With `solver.method = "rescaled"` the answer itself does not depend on the threads:
//!   forced to 1, 2 and 4 (`--blas-threads`), gamma agrees to 1e-6 relative.
//!
//! Each run is a subprocess of the binary, because OpenBLAS is loaded once per process.

use std::path::{Path, PathBuf};
use std::process::Command;

fn crate_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lmi-threads-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run the binary; `env_threads` sets (or, with `None`, removes) `OPENBLAS_NUM_THREADS`.
/// Returns the `--json` summary.
fn run(args: &[&str], env_threads: Option<&str>) -> serde_json::Value {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lmi_offline"));
    command.args(args).arg("--json");
    match env_threads {
        Some(t) => command.env("OPENBLAS_NUM_THREADS", t),
        None => command.env_remove("OPENBLAS_NUM_THREADS"),
    };
    let out = command.output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    serde_json::from_str(stdout.trim()).unwrap()
}

#[test]
fn checked_in_table_for_any_openblas_threads() {
    if let Some(why) = lmi_offline::table_kernels_mismatch() {
        eprintln!("not compared: {why}");
        return;
    }
    let dir = scratch("direct");
    let table = std::fs::read(crate_dir().join("../abs_rt/src/gain_table.rs")).unwrap();
    let export = std::fs::read(crate_dir().join("gains/gain_table.json")).unwrap();
    let config = crate_dir().join("config/default.toml");
    let mut gammas = Vec::new();
    for threads in ["1", "2", "4"] {
        let rs = dir.join(format!("gain_table_{threads}.rs"));
        let json = dir.join(format!("gain_table_{threads}.json"));
        let summary = run(
            &[
                "--config",
                config.to_str().unwrap(),
                "--out",
                rs.to_str().unwrap(),
                "--json-out",
                json.to_str().unwrap(),
            ],
            Some(threads),
        );
        assert_eq!(summary["blas_threads"], 1);
        assert!(
            std::fs::read(&rs).unwrap() == table,
            "OPENBLAS_NUM_THREADS={threads}: the generated gain table differs from crates/abs_rt/src/gain_table.rs"
        );
        assert!(
            std::fs::read(&json).unwrap() == export,
            "OPENBLAS_NUM_THREADS={threads}: the JSON export differs from crates/lmi_offline/gains/gain_table.json"
        );
        gammas.push(summary["gamma"].as_f64().unwrap());
    }
    assert!(gammas.iter().all(|g| *g == gammas[0]), "{gammas:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn rescaled_gamma_does_not_depend_on_the_blas_threads() {
    let dir = scratch("rescaled");
    let text = std::fs::read_to_string(crate_dir().join("config/default.toml")).unwrap();
    assert!(text.contains("[solver]\n"));
    let config = dir.join("rescaled.toml");
    let text = if text.contains("method = \"rescaled\"") {
        text
    } else {
        text.replace("[solver]\n", "[solver]\nmethod = \"rescaled\"\n")
    };
    std::fs::write(&config, text).unwrap();
    let mut gammas = Vec::new();
    for threads in ["1", "2", "4"] {
        let summary = run(
            &[
                "--config",
                config.to_str().unwrap(),
                "--out",
                "-",
                "--json-out",
                "-",
                "--blas-threads",
                threads,
            ],
            None,
        );
        assert_eq!(summary["method"], "rescaled");
        assert_eq!(summary["blas_threads"].to_string(), threads);
        assert_eq!(summary["status"], "Solved");
        assert!(
            summary["min_vertex_margin"].as_f64().unwrap() <= -summary["eps"].as_f64().unwrap()
        );
        gammas.push(summary["gamma"].as_f64().unwrap());
    }
    for g in &gammas {
        assert!(
            (g - gammas[0]).abs() <= 1e-6 * gammas[0],
            "gamma for 1, 2, 4 threads: {gammas:?}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// OpenBLAS picks its kernels by CPU when it loads; the binary re-executes itself with
/// `OPENBLAS_CORETYPE` = `lmi_offline::BLAS_CORETYPE`, so whatever the variable says when it
/// starts (unset, another CPU's kernels), it writes the checked-in table byte for byte.
#[test]
fn checked_in_table_whatever_the_cpu_kernels() {
    let dir = scratch("coretype");
    let table = std::fs::read(crate_dir().join("../abs_rt/src/gain_table.rs")).unwrap();
    let config = crate_dir().join("config/default.toml");
    for coretype in [None, Some("Nehalem"), Some("Sandybridge")] {
        let rs = dir.join("gain_table.rs");
        let mut command = Command::new(env!("CARGO_BIN_EXE_lmi_offline"));
        command.args(["--config", config.to_str().unwrap(), "--out"]);
        command.arg(&rs).args(["--json-out", "-"]);
        match coretype {
            Some(c) => command.env("OPENBLAS_CORETYPE", c),
            None => command.env_remove("OPENBLAS_CORETYPE"),
        };
        let out = command.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            std::fs::read(&rs).unwrap() == table,
            "OPENBLAS_CORETYPE={coretype:?}: the table differs from crates/abs_rt/src/gain_table.rs"
        );
    }
    // cargo gives every process it starts the same kernels (.cargo/config.toml)
    let cargo_config =
        std::fs::read_to_string(crate_dir().join("../../.cargo/config.toml")).unwrap();
    let pinned = format!(
        "OPENBLAS_CORETYPE = {{ value = \"{}\", force = true }}",
        lmi_offline::BLAS_CORETYPE
    );
    assert!(
        cargo_config.contains(&pinned),
        "{pinned} not in .cargo/config.toml"
    );
    assert!(
        lmi_offline::blas_coretype_pinned(),
        "this test runs under cargo's [env]"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

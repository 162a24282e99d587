//! Helpers shared by the CLI integration tests.

use std::process::{Command, Output};

/// Run the `absrig` binary with `args`.
pub fn absrig(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_absrig"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The command fails (non-zero exit), does not panic, and its stderr names every needle.
pub fn assert_rejected(args: &[&str], needles: &[&str]) {
    let out = absrig(args);
    assert!(!out.status.success(), "{args:?} was accepted");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for needle in needles {
        assert!(err.contains(needle), "{args:?}: '{needle}' not in: {err}");
    }
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
}

//! `--csv FILE` of `run`, `open-loop` and `estimate` behaves the same way in all three: missing
//! directories are created, and every failure (the file cannot be created, the disk is full)
//! names the flag and the path as given, with exit status 1.

mod common;
use common::{Scratch, absrig, absrig_ok};

/// The three commands that write a trajectory, with the flags before `--csv`.
const COMMANDS: [&[&str]; 3] = [
    &["run", "--scenario", "wet"],
    &["open-loop", "--scenario", "wet", "--duty", "0.5"],
    &["estimate", "--scenario", "wet", "--duty", "0.48"],
];

fn with_csv<'a>(command: &[&'a str], path: &'a str) -> Vec<&'a str> {
    let mut args = command.to_vec();
    args.extend(["--json", "--csv", path]);
    args
}

/// Exit status 1, no panic, nothing on stdout, and stderr names `--csv <path>` and `reason`.
#[track_caller]
fn assert_csv_error(args: &[&str], path: &str, reason: &str) {
    let out = absrig(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(
        err.starts_with(&format!("error: --csv {path}")),
        "{args:?}: {err}"
    );
    assert!(err.contains(reason), "{args:?}: '{reason}' not in {err}");
    assert!(out.stdout.is_empty(), "{args:?} printed a report");
}

#[test]
fn missing_directories_are_created_by_every_command() {
    let dir = Scratch::new("csv-dirs");
    for (i, command) in COMMANDS.iter().enumerate() {
        let path = dir.join(&format!("new-{i}/sub/t.csv"));
        let path = path.to_str().unwrap();
        absrig_ok(&with_csv(command, path));
        let text = std::fs::read_to_string(path).unwrap();
        assert!(text.starts_with("time_s,"), "{command:?}: {path}");
    }
}

#[test]
fn a_full_disk_names_the_flag_and_the_path() {
    for command in COMMANDS {
        assert_csv_error(
            &with_csv(command, "/dev/full"),
            "/dev/full",
            "No space left on device",
        );
    }
}

#[test]
fn a_file_that_cannot_be_created_names_the_flag_and_the_path() {
    let dir = Scratch::new("csv-bad");
    let file = dir.join("plain-file");
    std::fs::write(&file, "not a directory").unwrap();
    // a directory that cannot be created: a plain file is in the way
    let under_file = file.join("t.csv");
    // a file that cannot be created: the path is a directory
    let is_dir = dir.0.clone();
    for command in COMMANDS {
        let path = under_file.to_str().unwrap();
        assert_csv_error(&with_csv(command, path), path, "creating");
        let path = is_dir.to_str().unwrap();
        assert_csv_error(&with_csv(command, path), path, "Is a directory");
    }
}

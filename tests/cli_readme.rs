//! The README and `--help` tell the truth about the binary: every flag of every subcommand
//! is in the README's table, the top-level help says what runs without a subcommand, and the
//! README's output examples are what the binary prints (timings aside).

mod common;
use common::{Scratch, absrig_ok};
use std::process::Command;

const README: &str = include_str!("../README.md");

/// The long flags (`--name`) that `absrig <command> --help` lists, without `--help`.
fn flags_of(command: &str) -> Vec<String> {
    let help = String::from_utf8(absrig_ok(&[command, "--help"]).stdout).unwrap();
    help.lines()
        .filter_map(|line| line.split_whitespace().next())
        .filter(|word| word.starts_with("--") && *word != "--help")
        .map(str::to_string)
        .collect()
}

/// The lines of the first fenced block after the first line of the README containing `marker`.
fn block_after(marker: &str) -> Vec<&'static str> {
    let start = README
        .find(marker)
        .unwrap_or_else(|| panic!("'{marker}' not in the README"));
    let rest = &README[start..];
    let open = rest.find("```").expect("a fenced block");
    let body = &rest[open..];
    let body = &body[body.find('\n').unwrap() + 1..];
    let close = body.find("```").expect("the block ends");
    body[..close].lines().collect()
}

#[test]
fn the_readme_table_lists_every_flag_of_every_subcommand() {
    for command in ["run", "compare", "estimate", "open-loop", "curves"] {
        let row = README
            .lines()
            .find(|l| l.starts_with(&format!("| `absrig {command} ")))
            .unwrap_or_else(|| panic!("no README row for {command}"));
        for flag in flags_of(command) {
            assert!(
                row.contains(&flag),
                "README row of {command} lacks {flag}: {row}"
            );
        }
    }
}

#[test]
fn the_top_level_help_says_what_runs_without_a_subcommand() {
    for flag in ["--help", "-h"] {
        let help = String::from_utf8(absrig_ok(&[flag]).stdout).unwrap();
        assert!(
            help.contains("Without a command, absrig runs the main job"),
            "{help}"
        );
        assert!(help.contains("out/run-wet-gs.mcap"), "{help}");
    }
}

/// `line` with the wall-clock figures of the controller step masked.
fn mask_timings(line: &str) -> String {
    match line.find("controller step:") {
        Some(i) => {
            let over = line.find(" over ").expect("'over N steps'");
            format!("{}controller step: ... {}", &line[..i], &line[over..])
        }
        None => line.to_string(),
    }
}

#[test]
fn the_readme_main_job_example_is_the_real_output() {
    let dir = Scratch::new("readme-main");
    let out = Command::new(env!("CARGO_BIN_EXE_absrig"))
        .current_dir(&dir.0)
        .output()
        .unwrap();
    assert!(out.status.success());
    let real: Vec<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(mask_timings)
        .collect();
    let readme: Vec<String> = block_after("runs the main job:")
        .into_iter()
        .map(mask_timings)
        .collect();
    assert_eq!(readme, real);
}

#[test]
fn the_readme_curves_example_is_the_real_output() {
    let block = block_after("### `absrig curves");
    let command = block[0]
        .strip_prefix("$ cargo run --release -- ")
        .expect("the block starts with the command");
    let args: Vec<&str> = command.split_whitespace().collect();
    let real = String::from_utf8(absrig_ok(&args).stdout).unwrap();
    assert_eq!(block[1..].to_vec(), real.lines().collect::<Vec<_>>());
}

//! Is a native library where the linker will look for it? Included by `build.rs` (which
//! stops the build with [`missing_library_message`] when OpenBLAS is absent, instead of
//! the linker's `unable to find library -lopenblas`) and by `tests/build_detect.rs`.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

/// The files that satisfy the linker's `-l<name>`: the shared and the static library.
pub fn library_files(name: &str) -> [String; 3] {
    [
        format!("lib{name}.so"),
        format!("lib{name}.a"),
        format!("lib{name}.dylib"),
    ]
}

/// The first file of [`library_files`] in the first directory of `dirs` that has one.
pub fn find_library(name: &str, dirs: &[PathBuf]) -> Option<PathBuf> {
    dirs.iter().find_map(|dir| {
        library_files(name)
            .iter()
            .map(|file| dir.join(file))
            .find(|path| path.is_file())
    })
}

/// The library directories in the output of `cc -print-search-dirs` (the line
/// `libraries: =dir:dir:...`), which are the ones the linker gets from the compiler
/// driver Rust links with.
pub fn parse_search_dirs(output: &str) -> Vec<PathBuf> {
    output
        .lines()
        .find_map(|line| line.strip_prefix("libraries:"))
        .map(|list| {
            let list = list.trim_start().trim_start_matches('=');
            std::env::split_paths(OsStr::new(list))
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default()
}

/// The `-L` directories of `CARGO_ENCODED_RUSTFLAGS` (flags separated by `0x1f`), with or
/// without a `native=`, `all=`, ... kind.
pub fn rustflags_dirs(encoded: &str) -> Vec<PathBuf> {
    let flags: Vec<&str> = encoded.split('\x1f').collect();
    let mut dirs = Vec::new();
    for (i, flag) in flags.iter().enumerate() {
        let value = match flag.strip_prefix("-L") {
            Some("") => flags.get(i + 1).copied().unwrap_or(""),
            Some(v) => v,
            None => continue,
        };
        let dir = value.split_once('=').map_or(value, |(_, d)| d);
        if !dir.is_empty() {
            dirs.push(PathBuf::from(dir));
        }
    }
    dirs
}

/// Where to look, in order: `LIBRARY_PATH`, `-L` of the Rust flags, the compiler's
/// directories, and the usual system directories (for `arch`, e.g. `x86_64`). Directories
/// that do not exist are dropped, and each is listed once.
pub fn search_dirs(
    library_path: Option<&OsStr>,
    rustflags: &[PathBuf],
    compiler: &[PathBuf],
    arch: &str,
) -> Vec<PathBuf> {
    let mut all: Vec<PathBuf> = library_path
        .map(|p| std::env::split_paths(p).collect())
        .unwrap_or_default();
    all.extend_from_slice(rustflags);
    all.extend_from_slice(compiler);
    for dir in [
        format!("/usr/lib/{arch}-linux-gnu"),
        format!("/lib/{arch}-linux-gnu"),
        "/usr/local/lib".into(),
        "/usr/lib64".into(),
        "/usr/lib".into(),
        "/lib64".into(),
        "/lib".into(),
    ] {
        all.push(PathBuf::from(dir));
    }
    let mut seen: Vec<PathBuf> = Vec::new();
    for dir in all {
        let Ok(dir) = dir.canonicalize() else {
            continue;
        };
        if dir.is_dir() && !seen.contains(&dir) {
            seen.push(dir);
        }
    }
    seen
}

/// The build script's error: what is missing, where it looked, the one command that
/// installs it, and that the application does not need it.
pub fn missing_library_message(name: &str, package: &str, searched: &[PathBuf]) -> String {
    let files = library_files(name);
    let dirs: Vec<String> = searched.iter().map(|d| d.display().to_string()).collect();
    format!(
        "lmi_offline needs the system library OpenBLAS (BLAS/LAPACK for Clarabel's SDP solver), \
         and neither {} nor {} is in a directory the linker searches ({}).\n\
         Install it with:\n    sudo apt-get install {package}\n\
         Only the offline gain synthesis (crates/lmi_offline) needs it: the application builds \
         without it (`cargo build --release` builds the default members, which do not include \
         lmi_offline).",
        files[0],
        files[1],
        if dirs.is_empty() {
            "none found".to_string()
        } else {
            dirs.join(", ")
        }
    )
}

/// `true` if `path` is inside one of `dirs` (for the build script's `rustc-link-search`).
pub fn is_in(path: &Path, dirs: &[PathBuf]) -> bool {
    path.parent().is_some_and(|p| dirs.iter().any(|d| d == p))
}

//! Clarabel's SDP support calls BLAS/LAPACK through the `blas-src`/`lapack-src` shims; link the
//! system OpenBLAS (Debian `libopenblas-dev`, installed by `scripts/test.sh`).
//!
//! Before linking, look for the library where the linker will (`LIBRARY_PATH`, `-L` of the
//! Rust flags, the C compiler's library directories, the usual system directories) and, if it
//! is not there, stop with a message that names it and the command that installs it, instead
//! of the linker's `unable to find library -lopenblas`. The check runs for native Linux builds;
//! elsewhere the library is linked unchecked.

#[path = "build/detect.rs"]
mod detect;

use std::path::PathBuf;
use std::process::Command;

/// The library (`-lopenblas`) and the Debian package that provides `libopenblas.so`.
const LIBRARY: &str = "openblas";
const PACKAGE: &str = "libopenblas-dev";

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=build/detect.rs");
    println!("cargo:rerun-if-env-changed=LIBRARY_PATH");
    println!("cargo:rerun-if-env-changed=CC");
    let env = |key: &str| std::env::var(key).unwrap_or_default();
    let native_linux = env("TARGET") == env("HOST") && env("CARGO_CFG_TARGET_OS") == "linux";
    if native_linux {
        let compiler = compiler_library_dirs();
        let rustflags = detect::rustflags_dirs(&env("CARGO_ENCODED_RUSTFLAGS"));
        let dirs = detect::search_dirs(
            std::env::var_os("LIBRARY_PATH").as_deref(),
            &rustflags,
            &compiler,
            &env("CARGO_CFG_TARGET_ARCH"),
        );
        match detect::find_library(LIBRARY, &dirs) {
            Some(file) => {
                // a system directory the compiler driver does not pass on: tell the linker
                let known: Vec<PathBuf> = compiler
                    .iter()
                    .chain(&rustflags)
                    .filter_map(|d| d.canonicalize().ok())
                    .collect();
                if !detect::is_in(&file, &known)
                    && let Some(dir) = file.parent()
                {
                    println!("cargo:rustc-link-search=native={}", dir.display());
                }
            }
            None => {
                for line in detect::missing_library_message(LIBRARY, PACKAGE, &dirs).lines() {
                    println!("cargo::error={line}");
                }
                return;
            }
        }
    }
    println!("cargo:rustc-link-lib={LIBRARY}");
}

/// The library directories of the C compiler that links (`$CC`, else `cc`), from
/// `cc -print-search-dirs`; none if it cannot be run.
fn compiler_library_dirs() -> Vec<PathBuf> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    Command::new(cc)
        .arg("-print-search-dirs")
        .output()
        .ok()
        .filter(|out| out.status.success())
        .map(|out| detect::parse_search_dirs(&String::from_utf8_lossy(&out.stdout)))
        .unwrap_or_default()
}

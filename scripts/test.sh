#!/usr/bin/env bash
# The one test command (README "Test"): installs what it needs, then runs every quality gate
# and every test of the workspace. .ci/run calls exactly this script.
set -euo pipefail
cd "$(dirname "$0")/.."

. scripts/lib.sh

step "toolchain: rust-toolchain.toml's 1.95.0, rustfmt, clippy, thumbv7em-none-eabihf"
# installs the pinned toolchain with its components and target on a fresh machine (rustup
# does not when RUSTUP_AUTO_INSTALL=0)
rustup toolchain install >/dev/null
rustup component add rustfmt clippy >/dev/null
rustup target add thumbv7em-none-eabihf >/dev/null

step "system packages: OpenBLAS for lmi_offline's Clarabel SDP solver, CSDP for its check"
# the -dev package provides the unversioned libopenblas.so that build.rs links against;
# coinor-csdp solves lmi_offline's exported SDP a second way (crates/lmi_offline/tests/csdp.rs)
missing=()
for package in libopenblas-dev coinor-csdp; do
    dpkg -s "$package" >/dev/null 2>&1 || missing+=("$package")
done
# valgrind: the instruction-count guard (scripts/instruction_guard.sh)
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
if [ "${#missing[@]}" -gt 0 ]; then
    apt_install "${missing[@]}"
fi

# One build job at a time shares the single target directory (two cores on CI).
export CARGO_TERM_COLOR=never
# lmi_offline sets OpenBLAS's threads itself (README of crates/lmi_offline); its CSDP check
# must run here, not be skipped.
export LMI_OFFLINE_REQUIRE_CSDP=1

step "cargo fmt --check"
cargo fmt --all --check

step "cargo clippy --all-targets -- -D warnings"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo test (all workspace crates)"
cargo test --workspace

step "cargo doc -D warnings (broken intra-doc links fail)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps

step "Python package: .venv, pip install ./python (maturin), pytest python/tests"
scripts/python_test.sh

step "no_std crates for the microcontroller (thumbv7em-none-eabihf, no default features)"
for crate in $(scripts/no_std_crates.sh); do
    cargo build -p "$crate" --no-default-features --target thumbv7em-none-eabihf
done

step "instruction-count guard: Controller::step and one second of closed loop (callgrind, <= +10%)"
scripts/instruction_guard.sh

step "replay on an emulated Cortex-M7 (QEMU mps2-an500, both FPU configurations)"
scripts/target_replay.sh both

step "all gates passed"

#!/usr/bin/env bash
# Regenerate the golden closed-loop trajectories of tests/replay.rs, and the record of
# tests/target_replay.rs, after an intended change of behaviour. Review
# `git diff --stat tests/golden targets` and explain the change in the commit.
set -euo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_NUM_THREADS=1
ABSRIG_BLESS_REPLAY=1 cargo test --test replay closed_loop_matches_the_golden_runs -- --exact
cargo test --test replay
# the input/output record of the microcontroller replay (scripts/target_replay.sh)
ABSRIG_BLESS_TARGET_REPLAY=1 cargo test --test target_replay
cargo test --test target_replay

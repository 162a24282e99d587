#!/usr/bin/env bash
# Regenerate the golden closed-loop trajectories of tests/replay.rs after an intended change
# of behaviour. Review `git diff --stat tests/golden` and explain the change in the commit.
set -euo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_NUM_THREADS=1
ABSRIG_BLESS_REPLAY=1 cargo test --test replay closed_loop_matches_the_golden_runs -- --exact
cargo test --test replay

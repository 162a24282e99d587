#!/usr/bin/env bash
# Instruction-count guard of the real-time step (README "Benchmarks"): counts, with valgrind's
# callgrind, the instructions of
#   * one Controller::step (gs, a wet stop from tick 301 on, mean over 200 consecutive steps),
#   * one simulated second of the closed loop (gs on wet, 1000 ticks: driver, plant, engine,
#     controller),
# as run by crates/abs_rt/examples/step_instructions.rs (release build), and compares them with
# the checked-in baseline bench/instructions.json. Fails if either is more than 10% above its
# baseline, printing both numbers. Counts are deterministic for a given binary; the toolchain
# is pinned (rust-toolchain.toml) so that a compiler update does not move them by itself, and
# the guard refuses to compare against a baseline taken with another rustc.
#
# Usage: scripts/instruction_guard.sh            check against the baseline
#        scripts/instruction_guard.sh --bless    write the current counts as the new baseline
#                                                (deliberately: after an intended change, or
#                                                when the toolchain pin moves)
# Installs valgrind (Debian, apt as root or with sudo) if it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

. scripts/lib.sh

baseline=bench/instructions.json
# allowed regression, percent
tolerance=10
bless=0
case "${1:-}" in
    "") ;;
    --bless) bless=1 ;;
    *) echo "usage: $0 [--bless]" >&2; exit 2 ;;
esac

if ! command -v valgrind >/dev/null 2>&1; then
    apt_install --no-install-recommends valgrind
fi

export CARGO_TERM_COLOR=never
cargo build --release -p abs_rt --example step_instructions
exe=${CARGO_TARGET_DIR:-$PWD/target}/release/examples/step_instructions
rustc_version=$(rustc --version)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# measure MODE: prints "<collected instructions> <units run>"
measure() {
    local units collected
    units=$(valgrind --tool=callgrind --callgrind-out-file="$work/$1.out" --collect-atstart=no \
        --toggle-collect='*measured_*' "$exe" "$1" 2>"$work/$1.log")
    collected=$(sed -n 's/.*Collected : \([0-9][0-9]*\).*/\1/p' "$work/$1.log")
    if [ -z "$collected" ] || [ -z "$units" ] || [ "$units" -le 0 ]; then
        echo "instruction_guard: no count from callgrind ($1):" >&2
        cat "$work/$1.log" >&2
        exit 1
    fi
    echo "$collected $units"
}

read -r step_total step_units < <(measure steps)
read -r loop_total loop_units < <(measure closed-loop)
step_now=$(( (step_total + step_units / 2) / step_units ))
# the closed-loop workload is 1000 ticks of 1 ms: one simulated second
loop_now=$loop_total

if [ "$bless" = 1 ]; then
    cat >"$baseline" <<EOF
{
  "comment": "Instruction counts (valgrind callgrind, Ir) of scripts/instruction_guard.sh; re-bless with scripts/instruction_guard.sh --bless",
  "rustc": "$rustc_version",
  "valgrind": "$(valgrind --version)",
  "controller_step": $step_now,
  "closed_loop_second": $loop_now
}
EOF
    echo "instruction_guard: wrote $baseline: Controller::step $step_now, one simulated second of the closed loop $loop_now"
    exit 0
fi

field() { sed -n "s/.*\"$1\": *\"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}\$/\1/p" "$baseline"; }
base_rustc=$(field rustc)
step_base=$(field controller_step)
loop_base=$(field closed_loop_second)
if [ -z "$step_base" ] || [ -z "$loop_base" ]; then
    echo "instruction_guard: $baseline is missing or unreadable; run $0 --bless" >&2
    exit 1
fi
if [ "$base_rustc" != "$rustc_version" ]; then
    echo "instruction_guard: baseline taken with '$base_rustc', this is '$rustc_version':" \
        "re-baseline deliberately ($0 --bless) when the pin (rust-toolchain.toml) moves" >&2
    exit 1
fi

status=0
check() { # name now base
    local pct verdict=ok
    pct=$(awk -v n="$2" -v b="$3" 'BEGIN { printf "%+.1f", 100 * (n - b) / b }')
    if [ $(( $2 * 100 )) -gt $(( $3 * (100 + tolerance) )) ]; then
        verdict="FAIL (more than ${tolerance}% above the baseline)"
        status=1
    fi
    printf '%-40s now %10d  baseline %10d  (%s%%)  %s\n' "$1" "$2" "$3" "$pct" "$verdict"
}
check "Controller::step (gs, wet)" "$step_now" "$step_base"
check "closed loop, one simulated second" "$loop_now" "$loop_base"
if [ "$status" = 0 ]; then
    echo "instruction_guard: PASS"
fi
exit $status

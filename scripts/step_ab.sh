#!/usr/bin/env bash
# A/B timing of Controller::step (README "Where 2 us stands"): builds the criterion bench
# abs_rt/controller_step at BASE (a git worktree under target/step-ab/, its own target dir) and
# at the working tree, then runs `controller_step/gs` of the two binaries alternately, ROUNDS
# times each, and prints each run's p50 / p99 of criterion's per-sample means, each pair's
# ratio (working tree / BASE) and the medians.
#
# On a shared VM single timings move by a factor of 1.5-2 with the neighbours (README); the
# ratio of runs taken in the same minutes is the figure to compare. Not part of the test
# command: timings are not tests.
#
# The worktree stays for the next run (git worktree remove target/step-ab/base-*, or
# git worktree prune after deleting target/).
#
# Usage: scripts/step_ab.sh [BASE] [ROUNDS]     default BASE f178ff7 (the start of issue 14),
#                                               ROUNDS 8
set -euo pipefail
cd "$(dirname "$0")/.."

. scripts/lib.sh

base=${1:-f178ff7}
rounds=${2:-8}
case "$rounds" in
    '' | *[!0-9]*) echo "step_ab: ROUNDS must be a whole number, got '$rounds'" >&2; exit 2 ;;
esac
base_rev=$(git rev-parse --verify --quiet "$base^{commit}") ||
    { echo "step_ab: BASE '$base' is not a commit of this repository" >&2; exit 2; }

root=$PWD
work=${CARGO_TARGET_DIR:-$root/target}/step-ab
mkdir -p "$work"

# bench_exe DIR TARGET_DIR: builds the bench in DIR and prints its executable's path
bench_exe() {
    (cd "$1" && CARGO_TARGET_DIR=$2 cargo bench -p abs_rt --bench controller_step --no-run \
        --message-format=json 2>/dev/null) |
        python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == "controller_step":
        print(m["executable"])'
}

step "building the bench at $base (${base_rev:0:12})"
tree=$work/base-${base_rev:0:12}
if [ ! -d "$tree" ]; then
    git worktree add --detach --quiet "$tree" "$base_rev"
fi
exe_base=$(bench_exe "$tree" "$work/base-target")
step "building the bench at the working tree"
exe_new=$(bench_exe "$root" "${CARGO_TARGET_DIR:-$root/target}")
[ -n "$exe_base" ] && [ -n "$exe_new" ] || { echo "step_ab: a bench did not build" >&2; exit 1; }

# run EXE DIR: one criterion run of controller_step/gs in DIR, prints "p50 p99" in us
run() {
    (cd "$2" && "$1" --bench 'controller_step/gs$' >/dev/null 2>&1)
    python3 - "$2/target/criterion/controller_step/gs/new/sample.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
v = sorted(t / i for t, i in zip(d["times"], d["iters"]))
print(f"{v[len(v) // 2] / 1000:.3f} {v[int(0.99 * (len(v) - 1))] / 1000:.3f}")
EOF
}

step "alternating $rounds rounds (p50 / p99 in us)"
mkdir -p "$work/run-base" "$work/run-new"
results=$work/results.txt
: >"$results"
for r in $(seq "$rounds"); do
    read -r b50 b99 <<<"$(run "$exe_base" "$work/run-base")"
    read -r n50 n99 <<<"$(run "$exe_new" "$work/run-new")"
    echo "$b50 $n50" >>"$results"
    printf 'round %2d  base %s / %s  new %s / %s  ratio %.2f\n' "$r" "$b50" "$b99" "$n50" "$n99" \
        "$(python3 -c "print($n50 / $b50)")"
done
python3 - "$results" <<'EOF'
import statistics, sys
rows = [tuple(map(float, l.split())) for l in open(sys.argv[1]) if l.strip()]
b, n = [r[0] for r in rows], [r[1] for r in rows]
print(f"medians: base p50 {statistics.median(b):.3f} us, new p50 {statistics.median(n):.3f} us, "
      f"ratio {statistics.median(x / y for y, x in rows):.2f} (per pair {min(x / y for y, x in rows):.2f}-{max(x / y for y, x in rows):.2f})")
EOF

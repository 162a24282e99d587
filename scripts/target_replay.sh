#!/usr/bin/env bash
# Replay on an emulated Cortex-M7: builds targets/cortex-m7-replay (release, thumbv7em) and runs
# it under QEMU's mps2-an500 board. The program steps abs_rt's Controller over the inputs of a
# recorded host run (gs on wet-to-frozen, targets/cortex-m7-replay/data/) and compares every
# duty, mu_hat and alpha_hat with the host's bit for bit. That the record is what the host
# computes now is checked on the host by tests/target_replay.rs (cargo test --workspace).
#
# Usage: scripts/target_replay.sh [sp|dp|both]   (default both)
#   sp: plain thumbv7em-none-eabihf, FPv4 single-precision FPU, f64 in software
#   dp: -C target-cpu=cortex-m7, FPv5 double-precision FPU, f64 in hardware
# Installs qemu-system-arm (Debian, through apt as root or with sudo) if it is missing.
# Exits non-zero if a build fails, an output differs, the program faults or QEMU times out,
# and (dp) if any one step takes more than 30k instructions (the real-time budget of issue 14,
# DP_STEP_BUDGET_INSTRUCTIONS in the program).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
variants=${1:-both}
case "$variants" in
    sp | dp) ;;
    both) variants="sp dp" ;;
    *) echo "usage: $0 [sp|dp|both]" >&2; exit 2 ;;
esac

. scripts/lib.sh

step "toolchain: thumbv7em-none-eabihf; emulator: qemu-system-arm"
rustup target add thumbv7em-none-eabihf >/dev/null
if ! command -v qemu-system-arm >/dev/null 2>&1; then
    apt_install --no-install-recommends qemu-system-arm
fi
qemu-system-arm --version | head -n 1

export CARGO_TERM_COLOR=never
base=${CARGO_TARGET_DIR:-$root/target}
status=0
for v in $variants; do
    # each FPU configuration in its own target directory, so that switching does not rebuild
    if [ "$v" = dp ]; then
        flags="-C target-cpu=cortex-m7"
        dir=$base/cortex-m7-dp
    else
        flags=""
        dir=$base
    fi
    step "build ($v${flags:+: $flags})"
    (cd targets/cortex-m7-replay && RUSTFLAGS="$flags" CARGO_TARGET_DIR="$dir" cargo build --release)
    elf=$dir/thumbv7em-none-eabihf/release/cortex-m7-replay

    step "run on qemu-system-arm -M mps2-an500 ($v)"
    # -icount shift=0: one guest instruction per ns of virtual time, so the program's SysTick
    # reads count instructions (and the run is deterministic)
    rc=0
    timeout 300 qemu-system-arm -M mps2-an500 -nographic -monitor none -serial none \
        -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" || rc=$?
    case $rc in
        0) echo "==> $v: PASS" ;;
        124) echo "==> $v: FAIL (QEMU timed out after 300 s)"; status=1 ;;
        *) echo "==> $v: FAIL (exit code $rc)"; status=1 ;;
    esac
done
exit $status

#!/usr/bin/env bash
# The Python gate of scripts/test.sh: a virtual environment (.venv, created once and reused),
# the pinned test dependencies (python/requirements-test.txt), the package itself through
# `pip install ./python` (maturin, the PEP 517 backend, comes from the Python registry into
# pip's isolated build environment and builds the Rust extension in release mode), the
# release binary the parity tests compare with, and pytest on python/tests.
#
# ABSRIG_VENV chooses another environment folder, PYTHON the interpreter that creates it
# (3.11 or later; default python3).
set -euo pipefail
cd "$(dirname "$0")/.."

venv=${ABSRIG_VENV:-.venv}
python=${PYTHON:-python3}
pip_quiet=(--quiet --disable-pip-version-check)

if ! "$venv/bin/python" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    echo "creating the virtual environment $venv"
    rm -rf "$venv"
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install "${pip_quiet[@]}" -r python/requirements-test.txt
"$venv/bin/python" -m pip install "${pip_quiet[@]}" ./python

# the reference of the parity tests: the command line built from the same checkout
cargo build --release --bin absrig
export ABSRIG_BIN="$(cd "${CARGO_TARGET_DIR:-target}" && pwd)/release/absrig"
"$venv/bin/python" -m pytest python/tests -q -p no:cacheprovider

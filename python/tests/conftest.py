"""Shared fixtures: the command-line binary the Python results are compared with.

The reference is the real ``absrig`` binary, built from the same checkout with
``cargo build --release --bin absrig`` (what ``scripts/test.sh`` does before pytest, and
what the fixture does itself when it is not given). ``ABSRIG_BIN=/path/to/absrig`` uses
that binary instead and builds nothing.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]

#: Summary keys that are wall-clock measurements (or paths), not results of the run.
WALL_CLOCK_KEYS = ("step_ns_p50", "step_ns_p99", "step_ns_max", "realtime", "log_path")
#: Columns that are wall-clock measurements.
WALL_CLOCK_COLUMNS = ("step_ns", "late_ns")


def _target_dir() -> Path:
    meta = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        cwd=REPO, check=True, capture_output=True, text=True,
    )
    return Path(json.loads(meta.stdout)["target_directory"])


@pytest.fixture(scope="session")
def absrig_bin() -> Path:
    """The release binary of this checkout (built if needed)."""
    given = os.environ.get("ABSRIG_BIN")
    if given:
        path = Path(given).resolve()
        assert path.is_file(), f"ABSRIG_BIN={given}: no such file"
        return path
    if shutil.which("cargo") is None:
        pytest.skip("the absrig binary is needed for this comparison: set ABSRIG_BIN or install cargo")
    subprocess.run(["cargo", "build", "--release", "--bin", "absrig"], cwd=REPO, check=True)
    return _target_dir() / "release" / "absrig"


class Cli:
    """Runs the binary."""

    def __init__(self, binary: Path) -> None:
        self.binary = binary

    def run(self, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
        done = subprocess.run(
            [str(self.binary), *args], cwd=cwd or REPO, capture_output=True, text=True
        )
        assert done.returncode == 0, f"absrig {' '.join(args)}: status {done.returncode}\n{done.stderr}"
        return done

    def json(self, *args: str, cwd: Path | None = None) -> Any:
        return json.loads(self.run(*args, "--json", cwd=cwd).stdout)


@pytest.fixture(scope="session")
def cli(absrig_bin: Path) -> Cli:
    return Cli(absrig_bin)


def read_csv(path: Path) -> dict[str, list[str]]:
    """The columns of a CSV file of the command line, as text."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [r[i] for r in body] for i, name in enumerate(header)}


def column_from_text(values: list[str], like: np.ndarray) -> np.ndarray:
    """CSV text as an array of the dtype of ``like`` (reals in Rust's shortest round-trip
    form parse back to the same bits; flags are 0 / 1)."""
    if like.dtype == np.bool_:
        return np.array([v == "1" for v in values])
    if like.dtype.kind in "iu":
        return np.array([int(v) for v in values], dtype=like.dtype)
    return np.array([float(v) for v in values], dtype=np.float64)


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal dtype, shape and bits (NaN equal to NaN of the same pattern)."""
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype == np.float64:
        return bool(np.array_equal(a.view(np.uint64), b.view(np.uint64)))
    return bool(np.array_equal(a, b))


def assert_same_summary(python: dict[str, Any], cli: dict[str, Any]) -> None:
    """Same keys and the same values bit for bit (floats compared by their bits, ints and
    floats not mixed up), except the wall-clock keys."""
    p = {k: v for k, v in python.items() if k not in WALL_CLOCK_KEYS}
    c = {k: v for k, v in cli.items() if k not in WALL_CLOCK_KEYS}
    assert list(p) == list(c), "the keys (and their order) differ"
    for key in c:
        assert type(p[key]) is type(c[key]), f"{key}: {type(p[key])} vs {type(c[key])}"
        if isinstance(c[key], float):
            assert np.float64(p[key]).view(np.uint64) == np.float64(c[key]).view(np.uint64), (
                f"{key}: {p[key]!r} vs {c[key]!r}"
            )
        else:
            assert p[key] == c[key], f"{key}: {p[key]!r} vs {c[key]!r}"

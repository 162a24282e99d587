"""The Python timings of the README, reproducible: ``python python/bench/timings.py``.

* ``simulate`` on 8 scenarios in series against a ``ThreadPoolExecutor`` of 2 threads (the
  GIL is released while Rust runs);
* ``simulate("wet")`` against the command line ``absrig run --scenario wet --json`` (a
  process per run, its start-up included);
* ``steady_state_mu`` on 10^6 points against a plain numpy implementation of the same
  formula (``numpy_mu.py``).

Each figure is the median of ``--repeats`` runs (wall time, ``time.perf_counter``), after
one warm-up. The binary is ``--bin`` or ``$ABSRIG_BIN``, else ``target/release/absrig``
(``cargo build --release`` first).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable

import numpy as np

import absrig

sys.path.insert(0, str(Path(__file__).resolve().parent))
from numpy_mu import numpy_steady_state_mu  # noqa: E402
from workload import SPECS, simulate_spec  # noqa: E402

REPO = Path(__file__).resolve().parents[2]

def median_time(work: Callable[[], Any], repeats: int) -> float:
    """The median wall time of ``work()`` (s) over ``repeats`` calls, after one warm-up."""
    work()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--bin", default=os.environ.get("ABSRIG_BIN", str(REPO / "target" / "release" / "absrig")))
    args = parser.parse_args()
    n = args.repeats
    ms = 1e3

    serial = median_time(lambda: [simulate_spec(s) for s in SPECS], n)
    with ThreadPoolExecutor(max_workers=2) as pool:
        threaded = median_time(lambda: list(pool.map(simulate_spec, SPECS)), n)
    ticks = sum(simulate_spec(s).summary["steps"] for s in SPECS)

    wet_py = median_time(lambda: absrig.simulate("wet"), n)
    command = [args.bin, "run", "--scenario", "wet", "--json"]
    wet_cli = median_time(lambda: subprocess.run(command, check=True, capture_output=True), n)

    slip = np.linspace(0.0, 1.0, 1_000_000)
    params = absrig.friction_params()
    mu_rust = median_time(lambda: absrig.steady_state_mu(0.5, 50.0, slip), n)
    mu_numpy = median_time(lambda: numpy_steady_state_mu(0.5, 50.0, slip, params), n)
    diff = np.max(
        np.abs(absrig.steady_state_mu(0.5, 50.0, slip) - numpy_steady_state_mu(0.5, 50.0, slip, params))
    )

    print(f"absrig {absrig.__version__}, {os.cpu_count()} cores, median of {n} after a warm-up\n")
    print("| what | wall time (median) |")
    print("|---|---|")
    print(f"| `simulate` x 8 scenarios ({ticks} ticks), in series | {serial * ms:.1f} ms |")
    print(
        f"| the same 8 in a `ThreadPoolExecutor(max_workers=2)` | {threaded * ms:.1f} ms "
        f"({serial / threaded:.2f}x) |"
    )
    print(f"| `absrig.simulate(\"wet\")` (2205 ticks, in process) | {wet_py * ms:.1f} ms |")
    print(f"| `absrig run --scenario wet --json` (a new process each time) | {wet_cli * ms:.1f} ms |")
    print(f"| `steady_state_mu` on 10^6 points (Rust, GIL released) | {mu_rust * ms:.1f} ms |")
    print(
        f"| the same formula in plain numpy | {mu_numpy * ms:.1f} ms "
        f"(Rust is {mu_numpy / mu_rust:.2f}x {'faster' if mu_rust < mu_numpy else 'slower'}; "
        f"largest difference {diff:.1e}) |"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The GIL is released while Rust runs (must-show 3)."""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import sys
from pathlib import Path

import absrig
from conftest import WALL_CLOCK_COLUMNS, WALL_CLOCK_KEYS, same_bits

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from workload import SPECS, simulate_spec  # noqa: E402

#: A long stop: frozen road and a road wheel of ten times the inertia (about 85 s of rig
#: time, a few hundred milliseconds of wall time).
LONG = {"plant": {"rig": {"lower_inertia_kg_m2": 0.5}}, "stop": {"time_limit_s": 300}}


def test_a_counter_thread_advances_while_simulate_runs() -> None:
    """A pure-Python thread keeps counting during the middle of a long ``simulate``: it can
    only run there if the call released the GIL."""
    stamps: list[float] = []
    stop = threading.Event()

    def count() -> None:
        n = 0
        while not stop.is_set():
            n += 1
            if n % 1000 == 0:
                stamps.append(time.perf_counter())

    counter = threading.Thread(target=count)
    counter.start()
    try:
        time.sleep(0.05)
        start = time.perf_counter()
        run = absrig.simulate("frozen", **LONG)
        end = time.perf_counter()
    finally:
        stop.set()
        counter.join()
    assert run.summary["steps"] > 50_000
    span = end - start
    assert span > 0.1, f"the run took only {span:.3f} s"
    # the middle 60 % of the call: Rust runs the loop there, no Python code of the caller
    lo, hi = start + 0.2 * span, end - 0.2 * span
    inside = [t for t in stamps if lo <= t <= hi]
    assert len(inside) >= 20, f"{len(inside)} counter stamps in the middle of a {span:.3f} s call"
    # and they are spread over it, not one burst
    assert max(inside) - min(inside) > 0.5 * (hi - lo)


def test_eight_scenarios_in_a_thread_pool_equal_the_serial_runs() -> None:
    serial = [simulate_spec(s) for s in SPECS]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(simulate_spec, SPECS))
    assert len(threaded) == 8
    for a, b in zip(serial, threaded):
        sa = {k: v for k, v in a.summary.items() if k not in WALL_CLOCK_KEYS}
        sb = {k: v for k, v in b.summary.items() if k not in WALL_CLOCK_KEYS}
        assert sa == sb
        for name in a:
            if name not in WALL_CLOCK_COLUMNS:
                assert same_bits(a[name], b[name]), (sa["scenario"], name)

"""What a slip law written in Python costs per tick: ``python python/bench/law_overhead.py``.

Runs ``wet-to-frozen`` (3795 ticks, about 3780 of them braking) with

* the built-in ``none`` against ``FullBrake`` (the same law in Python: full duty, an
  unsupervised baseline), which does no work of its own: the cost of the call itself (the
  GIL taken, the observation built, the method called, the float read back);
* the built-in ``pi`` against ``PiLaw``, its restatement in Python (the same trajectory, bit
  for bit; ``python/tests/laws.py``): the call and a dozen lines of Python arithmetic.

Each figure is the median wall time of ``--repeats`` runs (``time.perf_counter``) after one
warm-up; the overhead per tick is the difference of the medians divided by the ticks on
which the law ran (the braking ticks, ``phase == 1``).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import absrig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from laws import FullBrake, PiLaw  # noqa: E402

SCENARIO = "wet-to-frozen"


def median_time(controller: Any, repeats: int) -> float:
    absrig.simulate(SCENARIO, controller=controller)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        absrig.simulate(SCENARIO, controller=controller)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=31)
    args = parser.parse_args()
    print(f"| law | built-in (ms) | Python (ms) | law calls | overhead per call (us) |")
    print("|---|---|---|---|---|")
    for builtin, law in (("none", FullBrake()), ("pi", PiLaw())):
        calls = int((absrig.simulate(SCENARIO, controller=law).phase == 1).sum())
        ours = median_time(law, args.repeats)
        theirs = median_time(builtin, args.repeats)
        per_call_us = (ours - theirs) / calls * 1e6
        print(
            f"| {builtin} / {law.name} | {theirs * 1e3:.2f} | {ours * 1e3:.2f} | {calls} | "
            f"{per_call_us:.2f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

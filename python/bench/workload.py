"""The 8 runs of the thread-pool test (python/tests/test_threads.py) and of the serial
against threads timing (timings.py): every built-in scenario, three other controllers, an
override and a dict scenario."""

from __future__ import annotations

from typing import Any

import absrig

#: (scenario, controller, overrides) of each run.
SPECS: list[tuple[Any, str | None, dict[str, Any]]] = [
    ("dry", None, {}),
    ("wet", None, {}),
    ("frozen", None, {}),
    ("wet-to-frozen", None, {}),
    ("frozen-to-wet", None, {}),
    ("wet", "pi", {}),
    ("frozen", "oracle", {"initial_speed_kmh": 40.0}),
    ({"road": {"initial_alpha": 0.7}}, "lqr-fixed", {}),
]


def simulate_spec(spec: tuple[Any, str | None, dict[str, Any]]) -> absrig.Run:
    """``absrig.simulate`` of one entry of :data:`SPECS`."""
    scenario, controller, overrides = spec
    return absrig.simulate(scenario, controller, **overrides)

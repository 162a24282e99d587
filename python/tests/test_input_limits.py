"""Input that could cost unbounded work is refused with a ValueError naming where it is:
scenario tables nested deeper than absrig's limit, on the Python side and on the native
side alike (no recursion proportional to the input in either)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from typing import Any

import pytest

import absrig
from absrig import _native


def nested(depth: int) -> dict[str, Any]:
    """``{'a': {'a': ... {}}}``, ``depth`` dicts deep, built without recursion."""
    top: dict[str, Any] = {}
    level = top
    for _ in range(depth - 1):
        level["a"] = {}
        level = level["a"]
    return top


@pytest.mark.parametrize("depth", [65, 500, 5000])
def test_a_deeply_nested_override_is_a_value_error_naming_the_path(depth: int) -> None:
    with pytest.raises(ValueError, match=r"plant\['a'\]\['a'\].*: nested deeper than 64 levels"):
        absrig.simulate("wet", plant=nested(depth))


def test_the_native_side_bounds_the_nesting_too() -> None:
    deep = {"road": nested(200)}
    with pytest.raises(ValueError, match=r"scenario\[\"road\"\]\[\"a\"\].*nested deeper than 64"):
        _native.simulate(deep)
    lists: list[Any] = []
    level = lists
    for _ in range(200):
        level.append([])
        level = level[0]
    with pytest.raises(ValueError, match=r"scenario\[\"faults\"\]\[0\]\[0\].*nested deeper"):
        _native.simulate({"faults": lists})


def test_twenty_thousand_levels_with_a_raised_recursion_limit_do_not_crash() -> None:
    # once a SIGSEGV of the interpreter (unbounded recursion in the conversion): in a
    # subprocess, where a crash is an exit status, not the end of the test run
    code = textwrap.dedent(
        """
        import sys
        sys.setrecursionlimit(10**6)
        import absrig
        from absrig import _native
        top = level = {}
        for _ in range(20000):
            level["a"] = {}
            level = level["a"]
        for call in (lambda: absrig.simulate("wet", plant=top),
                     lambda: _native.simulate({"plant": top})):
            try:
                call()
            except ValueError as e:
                assert "nested deeper than 64 levels" in str(e), e
            else:
                raise SystemExit("accepted")
        print("ok")
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
    assert done.stdout.strip() == "ok"


def test_ordinary_nesting_is_accepted() -> None:
    run = absrig.simulate("wet", plant={"rig": {"upper_inertia_kg_m2": 0.0075}})
    assert run.summary["stop_reason"] == "below-stop-speed"

"""Unusual input gets the documented answer: input that could cost unbounded work (scenario
tables nested deeper than absrig's limit, on the Python side and on the native side alike;
more runs than the campaign's cap) is a ValueError naming where it is; numpy scalars and 0-d
arrays are numbers wherever a number is; bools are checked as bools; a wrong argument's type
is a TypeError naming the argument."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from typing import Any

import numpy as np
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


def test_numpy_scalars_and_zero_d_arrays_are_numbers() -> None:
    run = absrig.estimate("wet", np.array(0.48), initial_alpha=np.float32(0.5))
    assert run.summary["duty"] == 0.48
    result = absrig.campaign(runs=np.int64(2), seed=np.uint64(7), jobs=np.array(1))
    assert result.summary["runs"] == 2 and result.summary["seed"] == 7
    with pytest.raises(TypeError, match=r"runs = True \(bool\): expected an integer"):
        absrig.campaign(runs=True)
    with pytest.raises(TypeError, match=r"duty = array\(\[0.4"):
        absrig.estimate("wet", np.array([0.48]))


def test_bools_are_checked_as_bools() -> None:
    for bad in ("yes", None, [], 1):
        with pytest.raises(TypeError, match=r"return_mu = .*: expected a bool"):
            absrig.peak_slip(0.5, 50, return_mu=bad)
    assert isinstance(absrig.peak_slip(0.5, 50, return_mu=np.bool_(True)), tuple)
    with pytest.raises(TypeError, match=r"realtime = 'no' \(str\): expected a bool"):
        absrig.simulate("wet", realtime="no")


def test_a_campaign_checks_its_client_and_caps_its_runs_before_allocating() -> None:
    for bad in ("notaclient", 5, object()):
        with pytest.raises(TypeError, match=r"client = .*: expected a distributed.Client or None"):
            absrig.campaign(runs=3, client=bad)
    # the command line's cap (--runs), refused before any index list is built
    with pytest.raises(ValueError, match=r"runs = 1000000000: must be in \[1, 10000000\]"):
        absrig.campaign(runs=10**9)
    assert _native.MAX_RUNS == 10_000_000


def test_arguments_of_a_wrong_shape_are_named() -> None:
    with pytest.raises(TypeError, match=r"scenarios = 5 \(int\): expected a list of scenarios"):
        absrig.compare(5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"alpha = \[\[0.1\], \[0.2, 0.3\]\] \(list\): not a rectangular"):
        absrig.steady_state_mu([[0.1], [0.2, 0.3]], 50, 0.2)


def test_a_ten_megabyte_string_is_refused_with_a_bounded_message() -> None:
    huge = "x" * 10_000_000
    calls = [
        lambda: absrig.simulate(huge),
        lambda: absrig.load_scenario(huge),
        lambda: absrig.campaign(spec=huge, runs=1),
        lambda: absrig.replay(huge),
        lambda: absrig.simulate("wet", mcap=huge),
    ]
    for call in calls:
        with pytest.raises(ValueError, match="10000000 characters, too long") as info:
            call()
        assert len(str(info.value)) < 300, len(str(info.value))

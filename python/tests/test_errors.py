"""Bad arguments raise ValueError or TypeError naming the argument and the value; no Rust
panic reaches Python as anything but RuntimeError."""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
import pytest

import absrig
from absrig import _native

NAN = math.nan

CASES: list[tuple[str, Callable[[], Any], type[Exception], tuple[str, ...]]] = [
    ("scenario of a wrong type", lambda: absrig.simulate(3), TypeError, ("scenario", "3 (int)")),
    ("scenario as bytes", lambda: absrig.simulate(b"wet"), TypeError, ("scenario", "b'wet'")),
    ("unknown scenario", lambda: absrig.simulate("gravel"), ValueError, ("scenario", "gravel")),
    ("missing file", lambda: absrig.simulate("no/such.toml"), FileNotFoundError, ("scenario", "no/such.toml")),
    ("a directory as scenario", lambda: absrig.simulate("/"), IsADirectoryError, ("scenario", "'/'")),
    ("unknown controller", lambda: absrig.simulate("wet", "fuzzy"), ValueError, ("controller", "fuzzy")),
    ("controller of a wrong type", lambda: absrig.simulate("wet", 7), TypeError, ("controller", "7")),
    ("NaN in the scenario", lambda: absrig.simulate("wet", road={"initial_alpha": NAN}),
     ValueError, ("road.initial_alpha", "NaN")),
    ("out of range", lambda: absrig.simulate("wet", road={"initial_alpha": 5.0}),
     ValueError, ("road.initial_alpha", "5")),
    ("negative speed", lambda: absrig.simulate("wet", initial_speed_kmh=-1.0),
     ValueError, ("initial_speed_kmh", "-1")),
    ("string for a number", lambda: absrig.simulate("wet", road={"initial_alpha": "abc"}),
     TypeError, ("initial_alpha", "abc")),
    ("None in a dict", lambda: absrig.simulate("wet", plant={"rig": {"upper_inertia_kg_m2": None}}),
     TypeError, ("upper_inertia_kg_m2", "None")),
    ("object in a dict", lambda: absrig.simulate({"road": {"initial_alpha": object()}}),
     TypeError, ("initial_alpha", "object")),
    ("huge integer", lambda: absrig.simulate("wet", stop={"time_limit_s": 2**70}),
     ValueError, ("time_limit_s", str(2**70))),
    ("unknown key", lambda: absrig.simulate("wet", colour="red"), ValueError, ("colour",)),
    ("missing key", lambda: absrig.simulate({"road": {}}), ValueError, ("initial_alpha",)),
    ("rig_file in a dict", lambda: absrig.simulate({"road": {"initial_alpha": 0.5}, "rig_file": "x.toml"}),
     ValueError, ("rig_file",)),
    ("bad estimator table", lambda: absrig.simulate("wet", estimator={"initial_alpha": 9.0}),
     ValueError, ("estimator.initial_alpha", "9")),
    ("duty of a wrong type", lambda: absrig.estimate("wet", "0.5"), TypeError, ("duty", "'0.5'")),
    ("duty as a bool", lambda: absrig.estimate("wet", True), TypeError, ("duty", "True")),
    ("duty NaN", lambda: absrig.estimate("wet", NAN), ValueError, ("duty", "NaN")),
    ("duty out of range", lambda: absrig.estimate("wet", 1.5), ValueError, ("duty", "1.5")),
    ("unknown measure", lambda: absrig.estimate("wet", 0.5, measure="lower"), ValueError, ("measure", "lower")),
    ("unknown model", lambda: absrig.estimate("wet", 0.5, model="brush"), ValueError, ("model", "brush")),
    ("initial alpha out of range", lambda: absrig.estimate("wet", 0.5, initial_alpha=3),
     ValueError, ("initial_alpha", "3")),
    ("alpha of a wrong type", lambda: absrig.steady_state_mu("a", 50, 0.2), TypeError, ("alpha", "'a'")),
    ("speed None", lambda: absrig.steady_state_mu(0.5, None, 0.2), TypeError, ("speed_kmh", "None")),
    ("complex slip", lambda: absrig.steady_state_mu(0.5, 50, 0.2j), TypeError, ("slip", "0.2j")),
    ("slip NaN", lambda: absrig.steady_state_mu(0.5, 50, NAN), ValueError, ("slip", "nan")),
    ("slip out of range", lambda: absrig.steady_state_mu(0.5, 50, [0.1, 1.5]), ValueError, ("slip[1]", "1.5")),
    ("alpha out of range", lambda: absrig.steady_state_mu([[0.5], [3.0]], 50, 0.2),
     ValueError, ("alpha[1, 0]", "3.0")),
    ("speed zero", lambda: absrig.steady_state_mu(0.5, 0.0, 0.2), ValueError, ("speed_kmh", "0.0")),
    ("speed infinite", lambda: absrig.peak_slip(0.5, math.inf), ValueError, ("speed_kmh", "inf")),
    ("shapes", lambda: absrig.steady_state_mu([0.5, 0.5], 50, [0.1, 0.2, 0.3]),
     ValueError, ("broadcast", "alpha (2,)", "slip (3,)")),
    ("peak alpha", lambda: absrig.peak_slip(0.01, 50), ValueError, ("alpha", "0.01")),
    ("scenarios not a list", lambda: absrig.compare("wet"), TypeError, ("scenarios", "'wet'")),
    ("scenarios entry", lambda: absrig.compare([3]), TypeError, ("scenarios[0]", "3")),
    ("scenarios unknown", lambda: absrig.compare(["gravel"]), ValueError, ("gravel",)),
    # the native module checks again, whatever the Python layer lets through
    ("native alpha NaN", lambda: _native.steady_state_mu(np.array([NAN]), np.array([50.0]), np.array([0.2])),
     ValueError, ("alpha", "NaN")),
    ("native lengths", lambda: _native.steady_state_mu(np.array([0.5] * 2), np.array([50.0]), np.array([0.2] * 3)),
     ValueError, ("length",)),
    ("native controller", lambda: _native.simulate("wet", "fuzzy"), ValueError, ("controller", "fuzzy")),
    ("native duty", lambda: _native.estimate("wet", -0.5), ValueError, ("duty", "-0.5")),
    ("native scenario type", lambda: _native.simulate(1.5), TypeError, ("scenario", "1.5")),
]


@pytest.mark.parametrize(("call", "error", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_arguments_raise_naming_the_argument_and_value(
    call: Callable[[], Any], error: type[Exception], words: tuple[str, ...]
) -> None:
    with pytest.raises(error) as info:
        call()
    assert type(info.value) is error
    for word in words:
        assert word in str(info.value), f"{word!r} not in {str(info.value)!r}"


def test_a_rust_panic_is_a_runtime_error() -> None:
    """A panic inside the native module (with the GIL released) arrives as RuntimeError,
    which ``except Exception`` catches, not as pyo3's PanicException (a BaseException)."""
    try:
        _native._panic_for_tests()
    except Exception as e:  # noqa: BLE001 - the point of the test
        assert type(e) is RuntimeError
        assert "panic" in str(e) and "deliberate" in str(e)
    else:
        pytest.fail("no exception")

"""The shape of the API: names, columns, dtypes, overrides, events, the scorecard."""

from __future__ import annotations

import typing

import numpy as np
import pytest

import absrig
from absrig import _result
from conftest import WALL_CLOCK_COLUMNS, same_bits


def test_names() -> None:
    assert absrig.scenarios() == ["dry", "wet", "frozen", "wet-to-frozen", "frozen-to-wet"]
    assert absrig.controllers() == ["gs", "oracle", "lqr-fixed", "pi", "bang-bang", "none"]
    assert absrig.CHANNEL_TOPICS == (
        "/rig/truth", "/rig/measurement", "/abs/input", "/abs/control",
        "/abs/schedule", "/abs/estimator", "/abs/timing",
    )
    assert absrig.PERIOD_S == 1e-3
    assert isinstance(absrig.__version__, str) and absrig.__version__.count(".") == 2


def test_a_run_has_every_field_of_the_table_with_its_dtype() -> None:
    run = absrig.simulate("wet-to-frozen")
    fields = absrig.fields()
    assert run.columns == tuple(f["name"] for f in fields)
    assert len(fields) > 90
    for f in fields:
        column = run[f["name"]]
        assert column.dtype == np.dtype(f["dtype"]), f["name"]
        assert column.shape == (run.summary["steps"],), f["name"]
        assert getattr(run, f["name"]) is column
        assert f["unit"] and f["doc"] and f["group"] in {t[1:] for t in absrig.CHANNEL_TOPICS}
    # the time base: one element per 1 ms tick, brake onset at 0
    assert np.array_equal(run.tick, np.arange(1, len(run) + 1, dtype=np.uint64))
    assert np.allclose(np.diff(run.time_s), 1e-3, rtol=1e-9)
    assert run.time_s[-1] == pytest.approx(run.summary["stop_time_s"])


def test_the_annotations_of_run_are_the_fields() -> None:
    """Type checkers and editors see one annotation per column, with its dtype."""
    hints = typing.get_type_hints(_result.Run)
    dtypes = {"float64": _result.Float64Array, "int64": _result.Int64Array,
              "uint64": _result.UInt64Array, "bool": _result.BoolArray}
    columns = {k: v for k, v in hints.items() if k not in ("summary", "events", "warnings")}
    assert list(columns) == [f["name"] for f in absrig.fields()]
    for f in absrig.fields():
        assert columns[f["name"]] == dtypes[f["dtype"]], f["name"]
    # no column hides a method or property
    assert not set(columns) & {n for n in dir(_result.Run) if not n.startswith("_")}


def test_overrides_merge_into_the_scenario_nested_as_in_toml() -> None:
    base = absrig.load_scenario("wet")
    assert base["plant"]["rig"]["upper_inertia_kg_m2"] == 7.53e-3
    run = absrig.simulate("wet", plant={"rig": {"upper_inertia_kg_m2": 0.008}})
    # the override changed the plant only: the estimator keeps the documented rig
    assert run.summary["mismatches"] == [
        {"key": "rig.upper_inertia_kg_m2", "plant": 0.008, "estimator": 7.53e-3}
    ]
    # the scenario given as a dict is not modified
    scenario = absrig.load_scenario("wet")
    absrig.simulate(scenario, road={"initial_alpha": 1.0})
    assert scenario == base


def test_a_builtin_as_a_dict_is_the_same_run() -> None:
    """load_scenario gives the whole table: simulating it is simulating the name."""
    a = absrig.simulate("wet-to-frozen")
    b = absrig.simulate(absrig.load_scenario("wet-to-frozen"))
    for name in a:
        if name not in WALL_CLOCK_COLUMNS:
            assert same_bits(a[name], b[name]), name


def test_a_dict_without_a_name_is_custom() -> None:
    run = absrig.simulate({"road": {"initial_alpha": 1.0}, "stop": {"speed_kmh": 30}})
    assert run.summary["scenario"] == "custom"
    assert run.summary["stop_speed_kmh"] == 30.0


def test_events_mark_the_road_change_and_the_stop() -> None:
    run = absrig.simulate("wet-to-frozen")
    kinds = [e["kind"] for e in run.events]
    assert kinds[0] == "brake request" and kinds[-1] == "stop"
    change = next(e for e in run.events if e["kind"] == "road change")
    assert change["alpha_before"] == 0.5
    assert 0.49 < change["boundary_time_s"] < 0.52
    assert run.events[-1]["reason"] == "below-stop-speed"
    assert run.events[-1]["tick"] == run.tick[-1]


def test_estimate_returns_the_estimator_columns() -> None:
    run = absrig.estimate("wet", 0.48)
    assert run.summary["command"] == "estimate"
    assert run.est_alpha[0] == pytest.approx(0.5, abs=0.05)
    assert abs(run.est_alpha[-1] - 0.5) < 0.01
    assert np.all(run.duty_applied == 0.48)
    # no controller runs: its outputs are zero, nothing was delivered to it
    assert not run.delivered.any() and np.all(run.duty == 0.0)


def test_the_scorecard_is_a_list_of_dicts() -> None:
    card = absrig.compare(["wet", absrig.load_scenario("frozen")])
    assert isinstance(card, list) and len(card) == 12
    row = card[0]
    assert (row["scenario"], row["controller"]) == ("wet", "gs")
    assert row["vs_ideal"] == pytest.approx(row["stop_distance_m"] / row["ideal_stop_distance_m"] - 1)
    assert "version" not in row and "stop_distance_m" in row
    assert all(c["status"] in ("pass", "fail", "not-ranked") for c in card.checks)
    assert card.report["command"] == "compare"
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            card.to_dataframe()
    else:
        frame = card.to_dataframe()
        assert list(frame["controller"][:2]) == ["gs", "oracle"]

"""Your own controller from Python: laws written in Python run in the rig's controller, on
the same scorecard, campaign and replay as the built-ins; bad laws get defined answers."""

from __future__ import annotations

import json
from pathlib import Path

import cloudpickle
import distributed
import numpy as np
import pytest

import absrig
import laws

# the truth and the controller's outputs that make a trajectory
TRAJECTORY = [
    "slip",
    "upper_omega_rad_s",
    "lower_omega_rad_s",
    "road_distance_m",
    "duty_applied",
    "duty",
    "mu_hat",
    "alpha_hat",
    "slip_hat",
]


def same_trajectory(a: absrig.Run, b: absrig.Run) -> bool:
    return len(a.slip) == len(b.slip) and all(
        np.array_equal(a[k], b[k], equal_nan=True) for k in TRAJECTORY
    )


@pytest.mark.parametrize(("law", "builtin"), [(laws.PiLaw(), "pi"), (laws.FullBrake(), "none")])
def test_python_restatements_of_pi_and_none_are_the_built_ins_bit_for_bit(
    law: object, builtin: str
) -> None:
    ours = absrig.simulate("wet-to-frozen", controller=law)
    theirs = absrig.simulate("wet-to-frozen", controller=builtin)
    assert same_trajectory(ours, theirs)
    assert ours.summary["stop_distance_m"] == theirs.summary["stop_distance_m"]
    assert ours.summary["controller"] == law.name  # type: ignore[attr-defined]
    assert ours.summary["supervised"] == (builtin != "none") == theirs.summary["supervised"]
    # the same object again: reset() before the run, nothing leaks
    assert same_trajectory(absrig.simulate("wet-to-frozen", controller=law), theirs)


def test_an_exception_stops_the_run_with_the_tick_named_and_a_readable_log(tmp_path: Path) -> None:
    log = tmp_path / "raises.mcap"
    with pytest.raises(ZeroDivisionError, match="the law's own bug") as info:
        absrig.simulate("wet", controller=laws.RaisesAt(900), mcap=log)
    notes = getattr(info.value, "__notes__", [])
    assert notes == ["in RaisesAt.command() at tick 900 (t = 0.900 s), run by absrig"], notes
    read = absrig.read_log(log)
    truth = read["/rig/truth"]
    assert truth["tick"][-1] == 900
    summary = json.loads(read.metadata["absrig.summary"]["summary_json"])
    assert summary["stop_reason"] == "interrupted" and summary["controller"] == "RaisesAt"


def test_a_non_finite_command_is_answered_flagged_counted_and_the_run_completes() -> None:
    run = absrig.simulate("wet", controller=laws.NanAfter(200))
    s = run.summary
    assert s["stop_reason"] == "below-stop-speed"
    assert s["law_invalid_ticks"] > 1000 and s["faults"] >= s["law_invalid_ticks"]
    assert int(run.law_invalid.sum()) == s["law_invalid_ticks"]
    # the safe action brakes: no coasting, no lock, every duty finite
    assert s["longest_release_s"] < 0.1 and s["wheel_lock_s"] == 0.0
    assert np.isfinite(run.duty).all()


def test_a_rust_panic_under_a_python_law_arrives_as_runtime_error() -> None:
    with pytest.raises(RuntimeError, match="a Rust panic.*test hook"):
        absrig.simulate("wet", controller=laws.Panics())
    # and the module still works afterwards
    assert absrig.simulate("wet", controller=laws.PiLaw()).summary["stop_reason"] == "below-stop-speed"


def test_bad_controller_arguments_are_named() -> None:
    with pytest.raises(TypeError, match=r"controller = 3 \(int\)"):
        absrig.simulate("wet", controller=3)
    with pytest.raises(ValueError, match='controller = "fuzzy": unknown controller'):
        absrig.simulate("wet", controller="fuzzy")

    class BadUnit(laws.PiLaw):
        command_unit = "percent"

    with pytest.raises(ValueError, match=r'command_unit = "percent"'):
        absrig.simulate("wet", controller=BadUnit())

    class ReturnsNone(laws.PiLaw):
        def command(self, obs: object) -> None:  # type: ignore[override]
            return None

    with pytest.raises(TypeError, match=r"command\(\) returned None") as info:
        absrig.simulate("wet", controller=ReturnsNone())
    assert "at tick" in info.value.__notes__[0]


def test_replay_of_a_python_law_is_exact_and_a_changed_gain_is_named(tmp_path: Path) -> None:
    log = tmp_path / "pi.mcap"
    absrig.simulate("wet-to-frozen", controller=laws.PiLaw(), mcap=log)
    same = absrig.replay(log, controller=laws.PiLaw())
    assert same["mismatches"] == 0 and same["steps"] > 3000 and same["controller"] == "py-pi"
    changed = absrig.replay(log, controller=laws.PiLaw(kp_nm=110.0))
    first = changed["first_mismatch"]
    assert changed["mismatches"] > 0
    # the first braking tick's command (duty 0 either way: inside the brake's dead zone)
    assert (first["tick"], first["channel"], first["field"]) == (1, "/abs/control", "torque_cmd_nm")
    assert first["logged"] != first["replayed"]


def test_scorecard_with_a_python_law() -> None:
    card = absrig.compare(["wet", "dry"], controllers=["gs", laws.PiLaw(), "lqr-fixed"])
    rows = {(r["scenario"], r["controller"]): r for r in card}
    assert rows[("wet", "py-pi")]["rank"] == 3 and rows[("wet", "gs")]["rank"] == 1
    assert rows[("dry", "py-pi")]["rank"] is None
    builtin = absrig.compare(["wet"], controllers=["pi"])
    assert rows[("wet", "py-pi")]["slip_rmse"] == builtin[0]["slip_rmse"]


def test_conformance_passes_a_good_law_and_names_a_leaky_ones_violation() -> None:
    assert absrig.check_law(laws.PiLaw()).passed
    leaky = absrig.check_law(laws.Leaky())
    names = {c["violation"] for c in leaky.violations}
    assert names == {"state leaking from one run into the next", "no response to reset"}, names


def test_a_paced_run_counts_a_law_that_overruns_the_period() -> None:
    run = absrig.simulate("wet", controller=laws.Sleepy(), realtime=True, initial_speed_kmh=20)
    assert run.summary["realtime"]["deadline_misses"] >= 3


def test_a_dask_campaign_of_names_and_a_python_law_equals_the_serial_run() -> None:
    controllers = ["gs", laws.PiLaw()]
    serial = absrig.campaign(runs=200, seed=5, controllers=controllers)
    # worker processes: the law travels by pickle (by value: the workers need not import
    # this test's module)
    cloudpickle.register_pickle_by_value(laws)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        on_dask = absrig.campaign(runs=200, seed=5, controllers=controllers, client=client)
        with pytest.raises(TypeError, match=r"controllers\[1\] = .*Unpicklable.*must be picklable"):
            absrig.campaign(runs=3, controllers=["gs", laws.Unpicklable()], client=client)
    assert on_dask.rows_jsonl == serial.rows_jsonl
    assert [r["controller"] for r in serial.rows[0]["results"]] == ["gs", "py-pi", "oracle", "none"]
    assert on_dask.summary == serial.summary
    # the Python law is the built-in pi on every draw
    builtin = absrig.campaign(runs=200, seed=5, controllers=["gs", "pi"])
    for a, b in zip(serial.rows, builtin.rows):
        assert json.dumps(a["results"][1] | {"controller": "pi"}) == json.dumps(b["results"][1])


def test_a_campaign_refuses_two_controllers_of_one_name_and_a_law_that_cannot_be_copied() -> None:
    with pytest.raises(ValueError, match='controllers: "py-pi" twice'):
        absrig.campaign(runs=2, controllers=[laws.PiLaw(), laws.PiLaw(kp_nm=90.0)])

    class NoCopy(laws.PiLaw):
        def __deepcopy__(self, memo: object) -> None:
            raise RuntimeError("not copyable")

    with pytest.raises(RuntimeError, match="not copyable"):
        absrig.campaign(runs=2, controllers=[NoCopy()])


def test_a_law_failing_in_a_scorecard_is_raised_after_the_runs() -> None:
    with pytest.raises(ZeroDivisionError, match="the law's own bug") as info:
        absrig.compare(["wet", "frozen"], controllers=["gs", laws.RaisesAt(700)])
    assert "at tick 700" in info.value.__notes__[0]


def test_the_observation_carries_the_tick_the_onset_and_the_estimate() -> None:
    class Records(laws.PiLaw):
        def __init__(self) -> None:
            super().__init__()
            self.seen: list[tuple[int, int, bool, float, float]] = []

        def command(self, obs: object) -> float:
            o: absrig.Observation = obs  # type: ignore[assignment]
            self.seen.append((o.tick, o.braking_ticks, o.onset, o.slip_hat, o.target_slip))
            return super().command(obs)

    law = Records()
    run = absrig.simulate("wet", controller=law)
    ticks, braking, onset, slip, target = zip(*law.seen)
    assert braking[:3] == (1, 2, 3) and onset[0]
    # the onset ends at the first tick whose estimated slip reaches the target, for good
    first = next(i for i, s in enumerate(slip) if s >= target[i])
    assert all(onset[:first]) and not any(onset[first:])
    # the law ran on the braking ticks, and saw the controller's estimate of them
    braking_ticks = run.tick[run.phase == 1]
    assert list(ticks) == braking_ticks.tolist()
    assert list(slip) == run.slip_hat[run.phase == 1].tolist()

"""The Python results equal the command line's, bit for bit (must-show 1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import absrig
from conftest import (
    REPO,
    WALL_CLOCK_COLUMNS,
    Cli,
    assert_same_summary,
    column_from_text,
    read_csv,
    same_bits,
)

RUNS = [(s, "gs") for s in absrig.scenarios()] + [
    ("wet", c) for c in absrig.controllers() if c != "gs"
]


@pytest.mark.parametrize(("scenario", "controller"), RUNS)
def test_simulate_equals_absrig_run_json_and_csv(
    cli: Cli, tmp_path: Path, scenario: str, controller: str
) -> None:
    """``simulate(s, c).summary`` is ``absrig run --scenario s --controller c --json`` on every
    key but the wall-clock ones, and its arrays are the ``--csv`` columns bit for bit."""
    csv_path = tmp_path / "run.csv"
    expected = cli.json("run", "--scenario", scenario, "--controller", controller, "--csv", str(csv_path))
    run = absrig.simulate(scenario, controller)
    assert_same_summary(run.summary, expected)
    columns = read_csv(csv_path)
    assert len(columns) >= 20
    for name, text in columns.items():
        assert name not in WALL_CLOCK_COLUMNS
        want = column_from_text(text, run[name])
        assert same_bits(run[name], want), f"column {name} differs from the CSV"
    assert len(run) == expected["steps"]


def test_simulate_wet_default_controller_is_the_cli_default(cli: Cli) -> None:
    """No controller given: the scenario's, else gs, as ``absrig run`` without --controller."""
    assert_same_summary(absrig.simulate("wet").summary, cli.json("run", "--scenario", "wet"))


def test_a_scenario_file_and_its_dict_equal_the_cli(cli: Cli) -> None:
    """A TOML path gives the CLI's run of that file; the file's table as a dict gives the
    same run again."""
    path = REPO / "scenarios" / "wet-to-frozen-step.toml"
    expected = cli.json("run", "--scenario", str(path))
    from_path = absrig.simulate(path)
    assert_same_summary(from_path.summary, expected)
    from_dict = absrig.simulate(absrig.load_scenario(path))
    assert_same_summary(from_dict.summary, expected)
    for name in from_path:
        if name not in WALL_CLOCK_COLUMNS:
            assert same_bits(from_path[name], from_dict[name]), name


def test_overrides_equal_a_scenario_file_with_those_keys(cli: Cli, tmp_path: Path) -> None:
    """``plant={"rig": {...}}`` merges into the scenario as the same key in a TOML file does."""
    toml = tmp_path / "heavier.toml"
    toml.write_text(
        'name = "wet"\ninitial_speed_kmh = 45.0\n[road]\ninitial_alpha = 0.5\n'
        "[plant.rig]\nupper_inertia_kg_m2 = 0.008\n"
    )
    expected = cli.json("run", "--scenario", str(toml))
    run = absrig.simulate("wet", initial_speed_kmh=45.0, plant={"rig": {"upper_inertia_kg_m2": 0.008}})
    assert_same_summary(run.summary, expected)
    plain = absrig.simulate("wet").summary
    assert run.summary["stop_distance_m"] != plain["stop_distance_m"]


@pytest.mark.parametrize(("road", "duty"), [("dry", 1.0), ("wet", 0.48), ("frozen", 0.44)])
def test_estimate_equals_absrig_estimate(cli: Cli, tmp_path: Path, road: str, duty: float) -> None:
    """``estimate(road, duty)`` is ``absrig estimate --json`` and its ``--csv`` columns."""
    csv_path = tmp_path / "est.csv"
    expected = cli.json("estimate", "--scenario", road, "--duty", repr(duty), "--csv", str(csv_path))
    run = absrig.estimate(road, duty)
    assert_same_summary(run.summary, expected)
    for name, text in read_csv(csv_path).items():
        assert same_bits(run[name], column_from_text(text, run[name])), name


def test_estimate_options_equal_the_flags(cli: Cli) -> None:
    expected = cli.json(
        "estimate", "--scenario", "frozen", "--duty", "0.44", "--measure", "upper",
        "--model", "point-contact", "--initial-alpha", "0.3",
    )
    run = absrig.estimate("frozen", 0.44, measure="upper", model="point-contact", initial_alpha=0.3)
    assert_same_summary(run.summary, expected)


CURVES = [(0.11, 50.0), (0.5, 50.0), (1.0, 50.0), (0.05, 0.1), (2.0, 200.0), (0.73, 27.3)]


@pytest.mark.parametrize(("alpha", "speed"), CURVES)
def test_steady_state_mu_equals_absrig_curves(cli: Cli, alpha: float, speed: float) -> None:
    """``steady_state_mu`` on the CLI's slip grid gives the CLI's mu bit for bit, and
    ``peak_slip`` its ``peak_lambda`` and ``peak_mu``."""
    expected = cli.json(
        "curves", "--alpha", repr(alpha), "--speed-kmh", repr(speed), "--points", "1001"
    )
    slip = np.array(expected["lambda"])
    assert np.array_equal(slip, np.arange(1001) / 1000)
    mu = absrig.steady_state_mu(alpha, speed, slip)
    assert same_bits(mu, np.array(expected["mu"]))
    peak, peak_mu = absrig.peak_slip(alpha, speed, return_mu=True)
    assert float(peak) == expected["peak_lambda"]
    assert float(peak_mu) == expected["peak_mu"]


def test_compare_equals_absrig_compare(cli: Cli) -> None:
    """The scorecard's rows are the runs of ``absrig compare --json``, and its checks."""
    expected = cli.json("compare")
    card = absrig.compare()
    assert card.checks == expected["checks"]
    runs = [(s, r) for s in expected["scenarios"] for r in s["runs"]]
    assert len(card) == len(runs) == 30
    for row, (score, run) in zip(card, runs):
        assert (row["scenario"], row["controller"]) == (score["scenario"], run["controller"])
        assert row["ideal_stop_distance_m"] == score["ideal_stop_distance_m"]
        assert row["reachable"] == score["reachability"]["reachable"]
        header = {k: run[k] for k in ("version", "schema_version", "schema_minor", "command")}
        assert_same_summary({**header, **{k: row[k] for k in run if k not in header}}, run)


def test_version_is_the_binary_version(cli: Cli) -> None:
    assert cli.run("--version").stdout.split() == ["absrig", absrig.__version__]


def test_estimate_returns_the_warnings_absrig_estimate_prints(cli: Cli, tmp_path: Path) -> None:
    # a stop of a few seconds whose 600 s time limit of 300 sub-steps a tick would take
    # over a minute: the work budget's warning, on stderr for the command line
    scenario = tmp_path / "long.toml"
    scenario.write_text(
        'name = "long"\n[road]\ninitial_alpha = 1.0\n[stop]\ntime_limit_s = 600\n'
        "[plant]\nsubsteps = 300\n"
    )
    done = cli.run("estimate", "--scenario", str(scenario), "--duty", "0.44", "--json")
    printed = [line.removeprefix("warning: ") for line in done.stderr.splitlines()]
    assert printed and all("time_limit_s = 600" in w for w in printed), done.stderr
    run = absrig.estimate(scenario, 0.44)
    assert run.warnings == printed

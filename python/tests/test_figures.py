"""The figures command writes the PNGs, and every figure plots what the simulator and the
command line compute (must-show 2)."""

from __future__ import annotations

import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import absrig
from absrig import figures
from conftest import REPO, Cli, same_bits


def _lines(fig: Figure) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    out = {}
    for ax in fig.axes:
        for line in ax.get_lines():
            gid = line.get_gid()
            if gid and gid not in out:
                out[gid] = (np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float))
    return out


def _labelled(fig: Figure) -> None:
    """Every axes has a y label with its unit (or shares its y axis with one that has), the
    figure an x label, with a unit unless the axis is categorical, and a legend."""
    for ax in fig.axes:
        labels = [a.get_ylabel() for a in ax.get_shared_y_axes().get_siblings(ax)]
        assert any("[" in lab and "]" in lab for lab in labels), labels
    xlabels = [ax.get_xlabel() for ax in fig.axes if ax.get_xlabel()]
    assert xlabels
    assert all("[" in lab for lab in xlabels) or fig.axes[0].patches
    assert any(ax.get_legend() is not None for ax in fig.axes)


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def test_the_command_writes_every_png(tmp_path: Path) -> None:
    out = tmp_path / "figs"
    done = subprocess.run(
        [sys.executable, "-m", "absrig.figures", "--out", str(out)],
        capture_output=True, text=True, timeout=600,
    )
    assert done.returncode == 0, done.stderr
    written = sorted(p.name for p in out.iterdir())
    assert written == sorted(f"{name}.png" for name in figures.FIGURES)
    assert done.stdout.split() == [str(out / f"{name}.png") for name in figures.FIGURES]
    for name in written:
        width, height = _png_size(out / name)
        assert width >= 600 and height >= 350, (name, width, height)
    # the checked-in copies (README) are the same set
    assert sorted(p.name for p in (REPO / "docs" / "figures").glob("*.png")) == written


def test_the_command_rejects_a_bad_dpi(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "absrig.figures", "--out", str(tmp_path), "--dpi", "0"],
        capture_output=True, text=True,
    )
    assert done.returncode == 2 and "--dpi 0" in done.stderr


def test_fig2_plots_the_cli_curves_and_table2(cli: Cli) -> None:
    fig = figures.fig2_mu_lambda()
    _labelled(fig)
    lines = _lines(fig)
    for name, alpha, table2 in absrig.road_presets():
        expected = cli.json("curves", "--alpha", repr(alpha), "--speed-kmh", "50", "--points", "1001")
        x, y = lines[f"mu:{name}"]
        assert same_bits(x, np.array(expected["lambda"]))
        assert same_bits(y, np.array(expected["mu"]))
        assert lines[f"table2:{name}"][0].tolist() == [0.2]
        assert lines[f"table2:{name}"][1].tolist() == [table2]
    assert [lines[f"table2:{n}"][1][0] for n in ("dry", "wet", "frozen")] == [0.63, 0.17, 0.09]


def test_fig3_plots_the_estimates_from_half(cli: Cli) -> None:
    fig = figures.fig3_alpha_estimate()
    _labelled(fig)
    lines = _lines(fig)
    for road, duty in figures.FIG3_DUTIES.items():
        run = absrig.estimate(road, duty)
        x, y = lines[f"alpha_hat:{road}"]
        assert same_bits(x, run.time_s) and same_bits(y, run.est_alpha)
        x, y = lines[f"alpha_true:{road}"]
        assert same_bits(y, run.alpha_true)
        assert run.est_alpha[0] == pytest.approx(0.5, abs=0.05)
        # and the CLI's estimate of the same run settles where the figure ends
        expected = cli.json("estimate", "--scenario", road, "--duty", repr(duty))
        assert y[-1] == expected["alpha_true_final"]
        assert lines[f"alpha_hat:{road}"][1][-1] == expected["alpha_hat_final"]


@pytest.mark.parametrize(
    ("make", "scenario", "columns"),
    [
        (figures.fig4_slip_wet, "wet", ("slip", "slip_hat", "slip_ref")),
        (figures.fig5_mu_wet, "wet", ("mu_hat", "mu_sched_true")),
        (figures.fig6_slip_wet_to_frozen, "wet-to-frozen", ("slip", "slip_hat", "slip_ref")),
        (figures.fig7_mu_wet_to_frozen, "wet-to-frozen", ("mu_hat", "mu_sched_true")),
    ],
)
def test_figs_4_to_7_plot_the_run(make, scenario: str, columns: tuple[str, ...]) -> None:  # type: ignore[no-untyped-def]
    fig = make()
    _labelled(fig)
    lines = _lines(fig)
    run = absrig.simulate(scenario)
    for name in columns:
        x, y = lines[name]
        assert same_bits(x, run.time_s) and same_bits(y, run[name]), name
    changes = [e["boundary_time_s"] for e in run.events if e["kind"] == "road change"]
    if changes:
        assert lines["road_change"][0].tolist() == [changes[0]] * 2
    else:
        assert "road_change" not in lines


def test_every_controller_figure_plots_each_run() -> None:
    fig = figures.fig_controllers_wet_to_frozen()
    _labelled(fig)
    lines = _lines(fig)
    for controller in absrig.controllers():
        run = absrig.simulate("wet-to-frozen", controller)
        assert same_bits(lines[f"slip:{controller}"][1], run.slip)
        road = run.road_speed_m_s * 3.6
        assert same_bits(lines[f"road_speed:{controller}"][1], road)
        assert same_bits(lines[f"wheel_speed:{controller}"][1], (1.0 - run.slip) * road)
        # the rim speed is r1 w1 of the plant, to rounding
        r1 = absrig.load_scenario("wet-to-frozen")["plant"]["rig"]["upper_radius_m"]
        np.testing.assert_allclose(
            lines[f"wheel_speed:{controller}"][1], run.upper_omega_rad_s * r1 * 3.6, rtol=1e-9, atol=1e-9
        )


def test_the_scorecard_bars_are_the_cli_stop_distances(cli: Cli) -> None:
    fig = figures.fig_scorecard_stop_distance()
    _labelled(fig)
    bars = {p.get_gid(): p.get_height() for p in fig.axes[0].patches if p.get_gid()}
    expected = cli.json("compare")
    assert len(bars) == 5 * 7
    for score in expected["scenarios"]:
        assert bars[f"{score['scenario']}:ideal"] == score["ideal_stop_distance_m"]
        for run in score["runs"]:
            assert bars[f"{score['scenario']}:{run['controller']}"] == run["stop_distance_m"]

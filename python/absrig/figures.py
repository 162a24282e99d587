"""The paper's figures from the simulator: ``python -m absrig.figures --out DIR``.

Each figure has a function that computes what it needs (or takes it as an argument) and
returns a ``matplotlib.figure.Figure``; :func:`main` saves them all as PNG files. The
figures are built without pyplot (``Figure`` with matplotlib's Agg canvas), so nothing
needs a display and no global backend is changed. Every plotted line carries a ``gid``
(``line.get_gid()``, e.g. ``"slip"``, ``"mu:wet"``) so that tests can read the data back.

* Fig. 2: mu-lambda at 50 km/h on dry, wet and frozen asphalt, Table 2's values marked.
* Fig. 3: alpha_hat converging from 0.5 on the three roads (open-loop duties 1.0 / 0.48 /
  0.44), the true alpha dashed.
* Figs. 4-5: slip and mu_hat on wet asphalt (``simulate("wet")``), beside the truth.
* Figs. 6-7: the same on the wet-to-frozen change at 0.5 s.
* Every controller's slip and speeds on wet-to-frozen; the scorecard's stop distances.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from . import _api
from ._result import Run

#: Road colours (dry, wet, frozen) and one colour per controller, in scorecard order.
ROAD_COLORS = {"dry": "tab:brown", "wet": "tab:blue", "frozen": "tab:cyan"}
CONTROLLER_COLORS = {
    "gs": "tab:blue",
    "oracle": "tab:green",
    "lqr-fixed": "tab:purple",
    "pi": "tab:orange",
    "bang-bang": "tab:olive",
    "none": "tab:red",
}

#: Open-loop duties of Fig. 3 (the README's estimate table): each road brakes hard without
#: locking the wheel.
FIG3_DUTIES = {"dry": 1.0, "wet": 0.48, "frozen": 0.44}

#: Slip points of Fig. 2 (as ``absrig curves --points``).
FIG2_POINTS = 1001

#: km/h per m/s.
KMH_PER_M_S = 3.6


def _figure(rows: int = 1, height: float = 4.2) -> tuple[Figure, list[Axes]]:
    fig = Figure(figsize=(7.5, height), layout="constrained")
    axes = [fig.add_subplot(rows, 1, i + 1) for i in range(rows)]
    return fig, axes


def slip_grid(points: int = FIG2_POINTS) -> np.ndarray:
    """The slip grid of ``absrig curves --points N``: ``i / (N - 1)`` for i = 0..N-1."""
    return np.arange(points, dtype=np.float64) / (points - 1)


def fig2_mu_lambda(speed_kmh: float = 50.0, points: int = FIG2_POINTS) -> Figure:
    """Fig. 2: the steady-state mu-lambda curves at ``speed_kmh`` (km/h) for dry, wet and
    frozen asphalt, with the paper's Table 2 values mu(0.2) = 0.63 / 0.17 / 0.09 marked."""
    fig, (ax,) = _figure()
    slip = slip_grid(points)
    for name, alpha, table2 in _api.road_presets():
        color = ROAD_COLORS[name]
        mu = _api.steady_state_mu(alpha, speed_kmh, slip)
        ax.plot(slip, mu, color=color, label=f"{name} (alpha = {alpha:g})", gid=f"mu:{name}")
        ax.plot(
            [0.2],
            [table2],
            linestyle="none",
            marker="o",
            markerfacecolor="none",
            markersize=9,
            color=color,
            label=f"Table 2: mu(0.2) = {table2:g}",
            gid=f"table2:{name}",
        )
    ax.axvline(0.2, color="0.6", linestyle=":", linewidth=1, gid="slip_target")
    ax.set_xlabel("slip ratio lambda [1]")
    ax.set_ylabel("friction coefficient mu [1]")
    ax.set_title(f"Fig. 2: steady-state LuGre mu-lambda at {speed_kmh:g} km/h")
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(ncols=2, fontsize="small", loc="center right")
    return fig


def fig3_runs() -> dict[str, Run]:
    """The open-loop estimator runs of Fig. 3: ``estimate(road, duty)`` for each road of
    :data:`FIG3_DUTIES`, alpha_hat starting from 0.5."""
    return {road: _api.estimate(road, duty) for road, duty in FIG3_DUTIES.items()}


def fig3_alpha_estimate(runs: Mapping[str, Run] | None = None, zoom_s: float = 0.4) -> Figure:
    """Fig. 3: the estimate alpha_hat (``est_alpha``) converging from 0.5 on dry, wet and
    frozen asphalt under constant braking, the true alpha dashed: the first ``zoom_s``
    seconds (s) on the left, the whole stop on the right."""
    runs = fig3_runs() if runs is None else runs
    fig = Figure(figsize=(9.0, 4.4), layout="constrained")
    ax_zoom, ax_all = fig.subplots(1, 2, sharey=True, width_ratios=[1, 1.4])
    for ax in (ax_zoom, ax_all):
        for road, run in runs.items():
            color = ROAD_COLORS.get(road)
            duty = run.summary["duty"]
            ax.plot(
                run.time_s, run.est_alpha, color=color, linewidth=1,
                label=f"{road}: alpha_hat (duty {duty:g})", gid=f"alpha_hat:{road}",
            )
            ax.plot(
                run.time_s, run.alpha_true, color="k", linestyle="--", linewidth=1,
                label=f"{road}: true alpha = {run.alpha_true[-1]:g}", gid=f"alpha_true:{road}",
            )
        ax.set_xlabel("time after brake onset [s]")
        ax.grid(alpha=0.3)
    ax_zoom.set_xlim(0, zoom_s)
    ax_zoom.set_ylim(0, 1.2)
    ax_zoom.set_ylabel("road parameter alpha [1]")
    ax_zoom.set_title(f"first {zoom_s:g} s")
    ax_all.set_title("the whole stop (to 10 km/h)")
    handles, labels = ax_all.get_legend_handles_labels()
    chosen = [(h, lab) for h, lab in zip(handles, labels) if h.get_gid().startswith("alpha_hat:")]
    dashed = next(h for h in handles if h.get_gid().startswith("alpha_true:"))
    chosen.append((dashed, "true alpha (0.11 / 0.5 / 1.0)"))
    ax_all.legend([h for h, _ in chosen], [lab for _, lab in chosen], fontsize="small", loc="center right")
    fig.suptitle("Fig. 3: road parameter estimate alpha_hat from 0.5 (UKF on the encoders, open-loop braking)")
    return fig


def _road_changes(ax: Axes, run: Run) -> None:
    for i, e in enumerate(ev for ev in run.events if ev["kind"] == "road change"):
        ax.axvline(
            e["boundary_time_s"], color="0.4", linestyle=":", linewidth=1,
            label="road change" if i == 0 else None, gid="road_change",
        )


def _finish_time_plot(fig: Figure, ax: Axes, run: Run, ylabel: str, title: str, top: float) -> Figure:
    """The road changes, the labels (time in s), the range and the legend of Figs. 4-7."""
    _road_changes(ax, run)
    ax.set_xlabel("time after brake onset [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_ylim(0, top)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="lower right")
    return fig


def _slip_figure(run: Run, title: str) -> Figure:
    fig, (ax,) = _figure()
    ax.plot(run.time_s, run.slip, color="tab:blue", linewidth=2.4, label="slip (true)", gid="slip")
    ax.plot(
        run.time_s, run.slip_hat, color="tab:orange", linewidth=0.9, alpha=0.9,
        label="slip_hat (controller's estimate)", gid="slip_hat",
    )
    ax.plot(run.time_s, run.slip_ref, color="k", linestyle="--", label="slip_ref (target)", gid="slip_ref")
    return _finish_time_plot(fig, ax, run, "slip ratio lambda [1]", title, 0.35)


def _mu_figure(run: Run, title: str) -> Figure:
    fig, (ax,) = _figure()
    ax.plot(
        run.time_s, run.mu_sched_true, color="k", linestyle="--",
        label="true mu(0.2, v, alpha)", gid="mu_sched_true",
    )
    ax.plot(run.time_s, run.mu_hat, color="tab:red", label="mu_hat (estimate, scheduling)", gid="mu_hat")
    return _finish_time_plot(fig, ax, run, "road friction coefficient mu [1]", title, 0.25)


def fig4_slip_wet(run: Run | None = None) -> Figure:
    """Fig. 4: the slip ratio of the closed-loop stop on wet asphalt (``simulate("wet")``,
    controller ``gs``): the true slip, the controller's estimate and the target."""
    run = _api.simulate("wet") if run is None else run
    return _slip_figure(run, "Fig. 4: slip ratio, wet asphalt (alpha = 0.5), gs")


def fig5_mu_wet(run: Run | None = None) -> Figure:
    """Fig. 5: the road friction coefficient on wet asphalt: the controller's mu_hat against
    the true scheduling friction mu(0.2, v, alpha)."""
    run = _api.simulate("wet") if run is None else run
    return _mu_figure(run, "Fig. 5: road friction coefficient, wet asphalt (alpha = 0.5), gs")


def fig6_slip_wet_to_frozen(run: Run | None = None) -> Figure:
    """Fig. 6: the slip ratio through the wet-to-frozen change at 0.5 s
    (``simulate("wet-to-frozen")``)."""
    run = _api.simulate("wet-to-frozen") if run is None else run
    return _slip_figure(run, "Fig. 6: slip ratio, wet to frozen (alpha 0.5 -> 1.0 at 0.5 s), gs")


def fig7_mu_wet_to_frozen(run: Run | None = None) -> Figure:
    """Fig. 7: mu_hat against the true friction through the wet-to-frozen change."""
    run = _api.simulate("wet-to-frozen") if run is None else run
    return _mu_figure(run, "Fig. 7: road friction coefficient, wet to frozen at 0.5 s, gs")


def controller_runs(scenario: str = "wet-to-frozen") -> dict[str, Run]:
    """``simulate(scenario, c)`` for every controller ``c``."""
    return {c: _api.simulate(scenario, c) for c in _api.controllers()}


def fig_controllers_wet_to_frozen(runs: Mapping[str, Run] | None = None) -> Figure:
    """Every controller on wet-to-frozen: the true slip, the road speed r2*omega2 and the
    wheel's rim speed r1*omega1 = (1 - slip) r2*omega2 (km/h)."""
    runs = controller_runs() if runs is None else runs
    fig, (ax_slip, ax_road, ax_wheel) = _figure(rows=3, height=8.5)
    for name, run in runs.items():
        color = CONTROLLER_COLORS.get(name)
        ax_slip.plot(run.time_s, run.slip, color=color, linewidth=1, label=name, gid=f"slip:{name}")
        road_kmh = run.road_speed_m_s * KMH_PER_M_S
        ax_road.plot(run.time_s, road_kmh, color=color, linewidth=1, label=name, gid=f"road_speed:{name}")
        ax_wheel.plot(
            run.time_s, (1.0 - run.slip) * road_kmh, color=color, linewidth=1, label=name,
            gid=f"wheel_speed:{name}",
        )
    first = next(iter(runs.values()))
    for ax in (ax_slip, ax_road, ax_wheel):
        _road_changes(ax, first)
        ax.grid(alpha=0.3)
    ax_slip.axhline(0.2, color="k", linestyle="--", linewidth=1, label="target 0.2", gid="slip_target")
    ax_slip.set_ylabel("slip ratio lambda [1]")
    ax_slip.set_ylim(0, 1.05)
    ax_slip.set_title("Every controller on wet to frozen (alpha 0.5 -> 1.0 at 0.5 s)")
    ax_slip.legend(ncols=4, fontsize="small", loc="upper right")
    ax_road.set_ylabel("road speed r2 w2 [km/h]")
    ax_wheel.set_ylabel("wheel speed r1 w1 [km/h]")
    ax_wheel.set_xlabel("time after brake onset [s]")
    ax_road.set_title("road speed (the vehicle); colours as above", fontsize="small")
    ax_wheel.set_title("wheel rim speed = (1 - slip) x road speed", fontsize="small")
    return fig


def fig_scorecard_stop_distance(scorecard: Sequence[Mapping[str, Any]] | None = None) -> Figure:
    """The scorecard of :func:`absrig.compare`: stop distance (m, brake onset to 10 km/h) of
    every controller on every scenario, beside the ideal stop (slip held at 0.2 exactly,
    no actuator lag). Each bar's ``gid`` is ``"<scenario>:<controller>"`` (or ``:ideal``)."""
    rows = list(_api.compare() if scorecard is None else scorecard)
    scenario_names = list(dict.fromkeys(r["scenario"] for r in rows))
    names = ["ideal", *dict.fromkeys(r["controller"] for r in rows)]
    width = 0.8 / len(names)
    fig, (ax,) = _figure(height=4.8)
    x = np.arange(len(scenario_names))
    for j, name in enumerate(names):
        heights = []
        for s in scenario_names:
            row = next(r for r in rows if r["scenario"] == s and (name == "ideal" or r["controller"] == name))
            heights.append(row["ideal_stop_distance_m"] if name == "ideal" else row["stop_distance_m"])
        bars = ax.bar(
            x + (j - (len(names) - 1) / 2) * width, heights, width,
            color="0.75" if name == "ideal" else CONTROLLER_COLORS.get(name),
            label="ideal (slip 0.2, no lag)" if name == "ideal" else name,
        )
        for s, bar in zip(scenario_names, bars):
            bar.set_gid(f"{s}:{name}")
    ax.set_xticks(x, scenario_names)
    ax.set_xlabel("scenario (50 -> 10 km/h)")
    ax.set_ylabel("stop distance [m]")
    ax.set_title("Scorecard: stop distance by controller")
    ax.set_ylim(0, 1.25 * max(max(r["stop_distance_m"], r["ideal_stop_distance_m"]) for r in rows))
    ax.grid(axis="y", alpha=0.3)
    ax.legend(ncols=4, fontsize="small", loc="upper left")
    return fig


#: The figures the command writes: file stem -> what makes it.
FIGURES: dict[str, Callable[..., Figure]] = {
    "fig2_mu_lambda": fig2_mu_lambda,
    "fig3_alpha_estimate": fig3_alpha_estimate,
    "fig4_slip_wet": fig4_slip_wet,
    "fig5_mu_wet": fig5_mu_wet,
    "fig6_slip_wet_to_frozen": fig6_slip_wet_to_frozen,
    "fig7_mu_wet_to_frozen": fig7_mu_wet_to_frozen,
    "controllers_wet_to_frozen": fig_controllers_wet_to_frozen,
    "scorecard_stop_distance": fig_scorecard_stop_distance,
}


def make_all() -> dict[str, Figure]:
    """Every figure of :data:`FIGURES`, each run computed once."""
    controllers = controller_runs("wet-to-frozen")
    wet = _api.simulate("wet")
    wet_to_frozen = controllers["gs"]
    return {
        "fig2_mu_lambda": fig2_mu_lambda(),
        "fig3_alpha_estimate": fig3_alpha_estimate(fig3_runs()),
        "fig4_slip_wet": fig4_slip_wet(wet),
        "fig5_mu_wet": fig5_mu_wet(wet),
        "fig6_slip_wet_to_frozen": fig6_slip_wet_to_frozen(wet_to_frozen),
        "fig7_mu_wet_to_frozen": fig7_mu_wet_to_frozen(wet_to_frozen),
        "controllers_wet_to_frozen": fig_controllers_wet_to_frozen(controllers),
        "scorecard_stop_distance": fig_scorecard_stop_distance(_api.compare()),
    }


def save_all(out_dir: str | os.PathLike[str], dpi: int = 100) -> list[str]:
    """Write every figure to ``out_dir/<name>.png`` (creating the folder); returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for name, fig in make_all().items():
        path = os.path.join(os.fspath(out_dir), f"{name}.png")
        # no timestamp in the file, so a regeneration changes it only if the figure changed
        fig.savefig(path, dpi=dpi, metadata={"Software": None})
        paths.append(path)
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m absrig.figures --out DIR [--dpi N]``: write the PNG files."""
    parser = argparse.ArgumentParser(
        prog="python -m absrig.figures",
        description="Write the paper's figures (Figs. 2-7), the controllers on wet-to-frozen "
        "and the scorecard's stop distances as PNG files.",
    )
    parser.add_argument("--out", required=True, help="folder for the PNG files (created if missing)")
    parser.add_argument("--dpi", type=int, default=100, help="resolution (default 100)")
    args = parser.parse_args(argv)
    if args.dpi < 20 or args.dpi > 600:
        parser.error(f"--dpi {args.dpi}: must be in [20, 600]")
    for path in save_all(args.out, dpi=args.dpi):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())

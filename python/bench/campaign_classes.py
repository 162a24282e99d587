"""Classes of draws of a campaign, and who has the best p95 slip RMSE in each.

    absrig campaign --runs 1000 --seed 1 --out out/campaign
    python python/bench/campaign_classes.py out/campaign/rows.jsonl

reads the rows (``rows.jsonl`` of ``absrig campaign --out DIR``, or ``absrig.campaign(...)
.rows_jsonl``) and prints Markdown tables for the README: per class of draws where the
target slip is reachable (``rig_loop::reachability``, decided from the plant), the p95 of
each compared controller's slip RMSE and the margin of the best one over ``gs``; then the
runs that lock beyond the bound, coast, panic or have non-finite figures, with their class.
Standard library only.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from typing import Any

Row = dict[str, Any]

NOMINAL = {
    "upper_radius_m": 0.0995,
    "lower_radius_m": 0.099,
    "rate_per_s": 20.37,
}


def p95(values: list[float]) -> float | None:
    """Nearest rank, as the Rust summary computes it."""
    if not values:
        return None
    s = sorted(values)
    return s[round((len(s) - 1) * 0.95)]


def radius_bias(row: Row) -> float:
    """How far the plant's r1 / r2 is from the controller's model (relative): a slip bias."""
    d = row["draw"]
    ratio = d["plant.rig.upper_radius_m"] / d["plant.rig.lower_radius_m"]
    return ratio / (NOMINAL["upper_radius_m"] / NOMINAL["lower_radius_m"]) - 1.0


def alphas(row: Row) -> list[float]:
    d = row["draw"]
    out = [d["road.initial_alpha"]]
    out += [d[f"road.changes[{i}].alpha"] for i in range(row["road_changes"])]
    return out


def grippy_to_slippery(row: Row) -> float:
    """The largest factor by which alpha grows at one change (a road getting slippier)."""
    a = alphas(row)
    return max((b / x for x, b in zip(a, a[1:])), default=1.0)


CLASSES: list[tuple[str, Callable[[Row], bool]]] = [
    ("all reachable", lambda r: True),
    ("|r1/r2 bias| < 2%", lambda r: abs(radius_bias(r)) < 0.02),
    ("|r1/r2 bias| >= 5%", lambda r: abs(radius_bias(r)) >= 0.05),
    ("no road change", lambda r: r["road_changes"] == 0),
    ("a change making alpha x3 or more", lambda r: grippy_to_slippery(r) >= 3.0),
    ("brake slower than x0.7 (rate < 14.3 1/s)", lambda r: r["draw"]["plant.actuator.rate_per_s"] < 0.7 * NOMINAL["rate_per_s"]),
    ("brake faster than x1.4", lambda r: r["draw"]["plant.actuator.rate_per_s"] > 1.4 * NOMINAL["rate_per_s"]),
    ("initial speed > 50 km/h", lambda r: r["draw"]["initial_speed_kmh"] > 50.0),
    ("initial speed <= 50 km/h", lambda r: r["draw"]["initial_speed_kmh"] <= 50.0),
    ("plant point-contact", lambda r: r["draw"]["plant.friction.model"] == "point-contact"),
    ("encoder 1024 counts", lambda r: r["draw"]["plant.sensors.encoder_counts_per_rev"] == 1024),
    ("slippery road only (every alpha >= 0.8)", lambda r: min(alphas(r)) >= 0.8),
    ("prior alpha off by x3 or more", lambda r: max(r["draw"]["estimator.initial_alpha"] / r["draw"]["road.initial_alpha"], r["draw"]["road.initial_alpha"] / r["draw"]["estimator.initial_alpha"]) >= 3.0),
]


def result(row: Row, name: str) -> Row:
    return next(r for r in row["results"] if r["controller"] == name)


def main(path: str) -> None:
    rows = [json.loads(line) for line in open(path) if line.strip()]
    rows = [r for r in rows if r["invalid_draw"] is None]
    names = [r["controller"] for r in rows[0]["results"] if r["controller"] not in ("oracle", "none")]
    reachable = [r for r in rows if r["reachable"]]
    print(f"{len(rows)} valid draws, {len(reachable)} with the target slip reachable\n")
    print("| class (reachable draws) | draws | " + " | ".join(f"{n} p95 slip RMSE" for n in names) + " | best | margin over gs |")
    print("|---|---|" + "---|" * len(names) + "---|---|")
    for label, test in CLASSES:
        members = [r for r in reachable if test(r)]
        if not members:
            continue
        q = {n: p95([result(r, n)["slip_rmse"] for r in members if result(r, n)["slip_rmse"] is not None]) for n in names}
        best = min((n for n in names if q[n] is not None), key=lambda n: q[n])
        gs = q.get("gs")
        margin = "" if best == "gs" or gs is None else f"{q[best] - gs:+.4f} ({100 * (q[best] / gs - 1):+.0f}%)"
        cells = " | ".join("-" if q[n] is None else f"{q[n]:.4f}" for n in names)
        print(f"| {label} | {len(members)} | {cells} | {best} | {margin} |")
    print()
    print("| run | controller | what happened | draw |")
    print("|---|---|---|---|")
    for r in rows:
        bound = (r.get("bound") or {}).get("wheel_lock_s")
        for x in r["results"]:
            if x["controller"] in ("oracle", "none"):
                continue
            what = []
            if x["status"] != "ok":
                what.append(f"{x['status']}: {x['error']}")
            if x["non_finite"]:
                what.append("non-finite " + ", ".join(x["non_finite"]))
            if x["lock_beyond_bound"]:
                what.append(f"locked {x['wheel_lock_s']:.3f} s (bound {bound:.3f} s)")
            if (x["longest_release_s"] or 0) >= 1.0:
                what.append(f"coasted {x['longest_release_s']:.2f} s, {x['stop_reason']} after {x['stop_time_s']:.2f} s")
            if what:
                d = r["draw"]
                desc = (
                    f"{d['initial_speed_kmh']:.0f} km/h, alphas {', '.join(f'{a:.2f}' for a in alphas(r))}, "
                    f"brake rate x{d['plant.actuator.rate_per_s'] / NOMINAL['rate_per_s']:.2f}, "
                    f"r1/r2 bias {100 * radius_bias(r):+.1f}%, {d['plant.sensors.encoder_counts_per_rev']} counts, "
                    f"prior alpha {d['estimator.initial_alpha']:.2f}"
                )
                print(f"| {r['run']} | {x['controller']} | {'; '.join(what)} | {desc} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/campaign/rows.jsonl")

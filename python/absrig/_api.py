"""The Python API over the native module: argument checks, scenario overrides, broadcasting.

Everything that computes is in Rust (``absrig._native``, over the workspace's crates); this
layer only checks argument types (a ``TypeError`` naming the argument and the value),
merges overrides into scenario tables, broadcasts arrays and wraps the results. Values are
checked in Rust (a ``ValueError`` naming the argument, or the scenario key, and the value).
"""

from __future__ import annotations

import copy
import json
import numbers
import os
from collections.abc import Mapping, Sequence
from typing import Any, Union

import numpy as np
import numpy.typing as npt

from . import _native
from ._result import Run

#: A scenario: a built-in name (:func:`scenarios`), a path to a TOML file, or a dict with
#: the TOML schema of a scenario file (``crates/rig_sim/src/scenario.rs``).
ScenarioLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]

#: A real number or an array of real numbers (anything ``numpy.asarray`` takes).
ArrayLike = npt.ArrayLike


def _describe(value: object) -> str:
    text = repr(value)
    if len(text) > 80:
        text = text[:77] + "..."
    return f"{text} ({type(value).__name__})"


def _merge(base: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``overrides`` merged in, nested as in TOML: a dict merges key by key
    into a table, anything else (a number, a string, a list) replaces the value."""
    for key, value in overrides.items():
        if isinstance(value, Mapping) and isinstance(base.get(key), Mapping):
            base[key] = _merge(dict(base[key]), value)
        elif isinstance(value, Mapping):
            base[key] = _merge({}, value)
        else:
            base[key] = copy.deepcopy(value)
    return base


#: How deep a scenario table may nest (a scenario file nests 4 levels at most: the limit
#: only stops unbounded input before it costs a deep recursion; the native side has the same).
MAX_DEPTH = 64


def _plain(value: Any, path: str = "scenario", depth: int = 0) -> Any:
    """Mappings as dicts and tuples as lists, all the way down (what the native side reads);
    a ``ValueError`` naming the path for a value nested deeper than :data:`MAX_DEPTH`."""
    nests = isinstance(value, (Mapping, list, tuple))
    if nests and depth >= MAX_DEPTH:
        raise ValueError(
            f"{path}: nested deeper than {MAX_DEPTH} levels (a scenario table nests 4 at most)"
        )
    if isinstance(value, Mapping):
        return {k: _plain(v, f"{path}[{k!r}]", depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{path}[{i}]", depth + 1) for i, v in enumerate(value)]
    return value


#: The longest name or path an argument may be (Linux's PATH_MAX): a longer string cannot
#: name a scenario or a file, and is refused before it reaches a message whole.
MAX_PATH_CHARS = 4096


def _not_too_long(name: str, value: str) -> str:
    if len(value) > MAX_PATH_CHARS:
        raise ValueError(
            f"{name} = {_describe(value)}: {len(value)} characters, too long for a name or a "
            f"path (at most {MAX_PATH_CHARS})"
        )
    return value


def _readable_file(name: str, path: str) -> str:
    """``path`` (given as the argument ``name``) names a file that can be opened, else the
    operating system's exception for it, naming the argument and the path."""
    import errno

    if os.path.isdir(path):
        raise IsADirectoryError(errno.EISDIR, f"{name}: is a directory", path)
    if not os.path.exists(path):
        raise FileNotFoundError(errno.ENOENT, f"{name}: no such file", path)
    if not os.access(path, os.R_OK):
        raise PermissionError(errno.EACCES, f"{name}: not readable", path)
    return path


def _scenario_file(name: str, scenario: str) -> str:
    """A scenario argument that looks like a path (a ``.toml`` name or a directory part) is a
    file: it must be readable. Any other string is a name (the native side says when it is
    not a built-in one)."""
    if scenario in _native.scenarios():
        return scenario
    if scenario.endswith(".toml") or os.sep in scenario or os.path.exists(scenario):
        return _readable_file(name, scenario)
    return scenario


def _scenario_spec(scenario: object, overrides: Mapping[str, Any], name: str = "scenario") -> Any:
    """What the native side takes: a name or path (str), or a dict with the TOML schema."""
    if isinstance(scenario, os.PathLike):
        scenario = os.fspath(scenario)
    if isinstance(scenario, bytes) or not isinstance(scenario, (str, Mapping)):
        raise TypeError(
            f"{name} = {_describe(scenario)}: expected a built-in scenario name "
            f"({', '.join(scenarios())}), a path to a TOML file or a dict"
        )
    plain_overrides = {k: _plain(v, k, 1) for k, v in overrides.items()}
    if isinstance(scenario, str):
        _scenario_file(name, _not_too_long(name, scenario))
        if not overrides:
            return scenario
        base = load_scenario(scenario)
    else:
        base = _plain(scenario, name)
    return _merge(base, plain_overrides)


def _optional_str(name: str, value: object) -> str | None:
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"{name} = {_describe(value)}: expected a str or None")


def _real(name: str, value: object) -> float:
    """A real number: a Python or numpy scalar, or a 0-d numpy array of one (not a bool)."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        return float(value)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} = {_describe(value)}: expected a real number")
    return float(value)


def _bool(name: str, value: object) -> bool:
    """A bool (Python's or numpy's): not an int, a string or None that happens to be truthy."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise TypeError(f"{name} = {_describe(value)}: expected a bool")


def scenarios() -> list[str]:
    """The built-in scenario names: ``dry``, ``wet``, ``frozen`` (alpha 0.11 / 0.5 / 1.0 from
    50 km/h to 10 km/h), ``wet-to-frozen`` (alpha 0.5 -> 1.0 at 0.5 s after brake onset, the
    paper's Figs. 6-7) and ``frozen-to-wet``."""
    return list(_native.scenarios())


def controllers() -> list[str]:
    """The controller names, in scorecard order: ``gs`` (the paper's gain-scheduled LQ
    controller on the estimated friction), ``oracle`` (``gs`` on the true friction),
    ``lqr-fixed``, ``pi``, ``bang-bang``, ``none`` (full brake, no ABS)."""
    return list(_native.controllers())


def fields() -> list[dict[str, str]]:
    """The telemetry fields (the columns of a :class:`Run`), in table order: dicts with
    ``name``, ``unit`` (SI; ``"1"`` for dimensionless values and flags, ``"count"`` for
    encoder counts), ``group`` (the channel: ``rig/truth``, ``rig/measurement``,
    ``abs/input``, ``abs/control``, ``abs/schedule``, ``abs/estimator``, ``abs/timing``),
    ``doc`` and ``dtype`` (``float64``, ``int64``, ``uint64`` or ``bool``)."""
    return list(_native.fields())


def load_scenario(scenario: str | os.PathLike[str]) -> dict[str, Any]:
    """The full TOML table of a scenario (a built-in name or a TOML file) as a dict, every
    default filled in: the starting point for a modified scenario. A file's ``rig_file`` is
    read into ``plant``. Units as in the file: ``initial_speed_kmh`` (km/h),
    ``road.changes[].at_time_s`` (s after brake onset), ``plant.rig.*`` (SI), ..."""
    if isinstance(scenario, os.PathLike):
        scenario = os.fspath(scenario)
    if not isinstance(scenario, str):
        raise TypeError(
            f"scenario = {_describe(scenario)}: expected a built-in scenario name or a path"
        )
    path = _scenario_file("scenario", _not_too_long("scenario", scenario))
    return dict(_native.scenario_table(path))


def _controller_arg(name: str, value: object) -> Any:
    """A controller argument as the native side takes it: ``None``, a name, or a law (any
    object with a callable ``command``); a ``TypeError`` naming the argument otherwise."""
    if value is None or isinstance(value, str):
        return value
    if callable(getattr(value, "command", None)):
        return value
    raise TypeError(
        f"{name} = {_describe(value)}: expected a controller name ({', '.join(controllers())}) "
        "or an object with a command(obs) method (absrig.SlipLaw)"
    )


def simulate(
    scenario: ScenarioLike,
    controller: Any = None,
    *,
    mcap: str | os.PathLike[str] | None = None,
    realtime: bool = False,
    **overrides: Any,
) -> Run:
    """One closed-loop ABS stop of the simulated rig, as ``absrig run`` runs it.

    Args:
        scenario: a built-in name (:func:`scenarios`), a path to a scenario TOML file, or a
            dict with the TOML schema (``crates/rig_sim/src/scenario.rs``).
        controller: a name of :func:`controllers`; ``None`` takes the scenario's
            ``controller`` key, else ``"gs"`` (as ``absrig run`` without ``--controller``);
            or your own slip law: any object with ``command(obs) -> float`` (see
            :class:`absrig.SlipLaw`), run by the same controller (estimator, supervision,
            fallback, cut-off) on its braking ticks.
        mcap: a path for the run's MCAP log (``None``: no log); ``summary["log_path"]``.
        realtime: pace the run to the wall clock, one tick per 1 ms (as ``absrig run
            --realtime``); ``summary["realtime"]["deadline_misses"]`` counts the ticks that
            overran the period, a slow law's among them.
        **overrides: top-level keys of the scenario's TOML table, merged into it nested as
            in TOML: ``initial_speed_kmh=40`` (km/h), ``road={"initial_alpha": 1.0}``,
            ``stop={"speed_kmh": 20}``, ``plant={"rig": {"upper_inertia_kg_m2": 0.008}}``
            (kg m^2), ``estimator={"initial_alpha": 0.3}``, ``name="my-run"``. A dict
            merges key by key, anything else replaces.

    Returns:
        A :class:`Run`: every telemetry column as a numpy array over the 1 ms ticks
        (``time_s`` in s), and ``summary``, the dict of ``absrig run --json`` (same keys and
        values; only ``step_ns_*`` are wall-clock timings).

    Raises:
        TypeError: an argument or a scenario value of the wrong type.
        ValueError: an unknown scenario or controller, a value out of range (NaN included),
            an unknown scenario key; the message names it and the value.
        Exception: whatever a law's ``command`` or ``reset`` raised, with a note naming the
            tick and the time: the run stops after that tick (the log, if any, is complete
            up to it and readable).

    The GIL is released while the rig runs (a Python law takes it for each call), so
    threads run simulations in parallel.
    """
    spec = _scenario_spec(scenario, overrides)
    controller = _controller_arg("controller", controller)
    if mcap is not None:
        if not isinstance(mcap, (str, os.PathLike)):
            raise TypeError(f"mcap = {_describe(mcap)}: expected a path or None")
        mcap = _not_too_long("mcap", os.fspath(mcap))
    realtime = _bool("realtime", realtime)
    columns, report, events, warnings = _native.simulate(spec, controller, mcap, realtime)
    return Run(columns, json.loads(report), list(events), list(warnings))


def estimate(
    scenario: ScenarioLike,
    duty: float,
    *,
    measure: str | None = None,
    model: str | None = None,
    initial_alpha: float | None = None,
    **overrides: Any,
) -> Run:
    """Open-loop braking at a constant duty with the road estimator on the simulated encoder
    counts (the paper's Fig. 3), as ``absrig estimate`` runs it.

    Args:
        scenario: as for :func:`simulate`.
        duty: brake PWM duty in [0, 1] (the brake's dead zone is below 0.415).
        measure: ``"both"`` encoders or ``"upper"`` only (the paper's Eq. 22); ``None``
            takes the scenario's ``[estimator]`` table, else ``"both"``.
        model: the estimator's friction model, ``"lumped"`` or ``"point-contact"`` (Eq.
            23); ``None``: the scenario's, else ``"lumped"``.
        initial_alpha: alpha_hat at the start, in [0.05, 2]; ``None``: the scenario's, else
            0.5.
        **overrides: merged into the scenario's table, as for :func:`simulate`.

    Returns:
        A :class:`Run` whose ``summary`` is the dict of ``absrig estimate --json``
        (``alpha_settle_s`` in s, ``mu_hat_abs_err_rms``, ...). The controller's columns
        are zero (no controller runs); the estimator's report is in the ``est_*`` columns.
    """
    spec = _scenario_spec(scenario, overrides)
    duty = _real("duty", duty)
    measure = _optional_str("measure", measure)
    model = _optional_str("model", model)
    alpha0 = None if initial_alpha is None else _real("initial_alpha", initial_alpha)
    columns, report, events, warnings = _native.estimate(spec, duty, measure, model, alpha0)
    return Run(columns, json.loads(report), list(events), list(warnings))


class Scorecard(list):  # type: ignore[type-arg]
    """The scorecard of ``absrig compare``: a list of dicts, one per scenario and controller.

    Each row has ``scenario``, ``controller``, ``ideal_stop_distance_m`` (m, holding slip
    0.2 exactly with no actuator lag), ``vs_ideal`` (the stop's relative excess over the
    ideal, 0.006 = +0.6%), ``reachable`` (whether the brake can hold the target slip) and
    every key of that run's ``absrig run --json`` summary (``stop_distance_m`` in m,
    ``slip_rmse``, ``recovery_s`` in s, ...).

    Attributes:
        checks: the acceptance criteria (dicts with ``name``, ``status``, ``pass``,
            ``detail``).
        report: the whole ``absrig compare --json`` object.
    """

    checks: list[dict[str, Any]]
    report: dict[str, Any]

    def to_dataframe(self) -> Any:
        """The rows as a ``pandas.DataFrame`` (pandas is optional: ``ImportError`` without
        it)."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError("Scorecard.to_dataframe needs pandas (pip install pandas)") from e
        return pandas.DataFrame(list(self))


_HEADER_KEYS = ("version", "schema_version", "schema_minor", "command")


def _controller_list(controllers: Sequence[Any] | None) -> list[Any] | None:
    if controllers is None:
        return None
    if isinstance(controllers, (str, bytes)) or not isinstance(controllers, Sequence):
        raise TypeError(
            f"controllers = {_describe(controllers)}: expected a list of controller names "
            "and laws, or None"
        )
    return [_controller_arg(f"controllers[{i}]", c) for i, c in enumerate(controllers)]


def compare(
    scenarios: Sequence[ScenarioLike] | None = None,
    controllers: Sequence[Any] | None = None,
) -> Scorecard:
    """Every controller on every built-in scenario (or on the scenarios given: names, paths
    or dicts), as ``absrig compare`` scores them. ``controllers``: names and your own laws
    mixed (``None``: the six built-ins); a law is copied (``copy.deepcopy``) for each run.
    Each row has ``rank`` (1 = the smallest slip RMSE among the supervised laws on the
    estimated friction; ``None`` where the scorecard does not rank, e.g. on ``dry`` where
    the target slip is out of the brake's reach). Takes a few seconds; the GIL is released
    meanwhile. Returns a :class:`Scorecard` (a list of dicts; ``to_dataframe()`` if pandas
    is installed)."""
    laws = _controller_list(controllers)
    specs = None
    if scenarios is not None:
        if isinstance(scenarios, (str, bytes, Mapping, os.PathLike)) or not isinstance(
            scenarios, Sequence
        ):
            raise TypeError(
                f"scenarios = {_describe(scenarios)}: expected a list of scenarios or None"
            )
        specs = [_scenario_spec(s, {}, name=f"scenarios[{i}]") for i, s in enumerate(scenarios)]
    report = json.loads(_native.compare(specs, laws))
    rows = Scorecard()
    for score in report["scenarios"]:
        ideal = score["ideal_stop_distance_m"]
        for run, ranked in zip(score["runs"], score["ranking"]):
            row: dict[str, Any] = {
                "scenario": score["scenario"],
                "controller": run["controller"],
                "ideal_stop_distance_m": ideal,
                "vs_ideal": run["stop_distance_m"] / ideal - 1.0,
                "reachable": score["reachability"]["reachable"],
                "rank": ranked["rank"],
            }
            row.update((k, v) for k, v in run.items() if k not in _HEADER_KEYS and k not in row)
            rows.append(row)
    rows.checks = report["checks"]
    rows.report = report
    return rows


def replay(path: str | os.PathLike[str], controller: Any = None) -> dict[str, Any]:
    """Re-run a controller on the inputs an MCAP log holds (the samples as they reached the
    controller) and compare every output the log holds, bit for bit, as ``absrig replay``
    does. ``controller``: ``None`` for the built-in the log was run with, or your law (its
    run in the controller the log's parameters configure; a deterministic law reproduces
    its own run's outputs).

    Returns the dict of ``absrig replay --json``: ``steps`` (controller steps replayed),
    ``compared`` (values), ``mismatches`` and ``first_mismatch`` (``{tick, channel, field,
    logged, replayed}`` or ``None``)."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path = {_describe(path)}: expected a path")
    law = _controller_arg("controller", controller)
    path = _readable_file("path", _not_too_long("path", os.fspath(path)))
    return dict(json.loads(_native.replay(path, law)))


def _real_array(name: str, value: object) -> npt.NDArray[np.float64]:
    try:
        arr = np.asarray(value)
    except ValueError:
        # numpy's "inhomogeneous shape": a ragged nesting of lists
        raise ValueError(
            f"{name} = {_describe(value)}: not a rectangular array (its rows differ in length)"
        ) from None
    if arr.dtype.kind not in "iuf":
        raise TypeError(
            f"{name} = {_describe(value)}: expected a real number or an array of real numbers"
        )
    return arr.astype(np.float64, copy=False)


def _check_range(name: str, arr: npt.NDArray[np.float64], lo: float, hi: float) -> None:
    bad = ~(np.isfinite(arr) & (arr >= lo) & (arr <= hi))
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        where = name if arr.ndim == 0 else f"{name}[{', '.join(map(str, index))}]"
        raise ValueError(
            f"{where} = {float(arr[index])!r}: must be a finite number in [{lo:g}, {hi:g}]"
        )


def _broadcast(named: dict[str, npt.NDArray[np.float64]]) -> tuple[tuple[int, ...], list[Any]]:
    try:
        shape = np.broadcast_shapes(*(a.shape for a in named.values()))
    except ValueError:
        shapes = ", ".join(f"{k} {a.shape}" for k, a in named.items())
        raise ValueError(f"the shapes do not broadcast: {shapes}") from None
    flat = []
    for a in named.values():
        if a.size == 1:
            flat.append(a.reshape(1))
        else:
            flat.append(np.ascontiguousarray(np.broadcast_to(a, shape)).reshape(-1))
    return shape, flat


def _curve_args(
    alpha: ArrayLike, speed_kmh: ArrayLike, slip: ArrayLike | None
) -> dict[str, npt.NDArray[np.float64]]:
    named = {"alpha": _real_array("alpha", alpha), "speed_kmh": _real_array("speed_kmh", speed_kmh)}
    _check_range("alpha", named["alpha"], _native.ALPHA_MIN, _native.ALPHA_MAX)
    _check_range("speed_kmh", named["speed_kmh"], _native.SPEED_KMH_MIN, _native.SPEED_KMH_MAX)
    if slip is not None:
        named["slip"] = _real_array("slip", slip)
        _check_range("slip", named["slip"], 0.0, 1.0)
    return named


def steady_state_mu(alpha: ArrayLike, speed_kmh: ArrayLike, slip: ArrayLike) -> Any:
    """Steady-state friction coefficient mu (dimensionless) of the distributed LuGre model on
    the rig's parameter set (the corrected Eq. 4, ERRATA 1), exactly as ``absrig curves``
    computes it.

    Args:
        alpha: road parameter (0.11 dry, 0.5 wet, 1.0 frozen), in [0.05, 2].
        speed_kmh: road speed r2*omega2 in km/h, in [0.1, 200].
        slip: slip ratio lambda, in [0, 1] (1 = locked wheel).

    The three broadcast against each other as numpy arrays do. Returns a float64 array of
    the broadcast shape (a numpy scalar for scalar inputs). The GIL is released during the
    computation.
    """
    named = _curve_args(alpha, speed_kmh, slip)
    shape, flat = _broadcast(named)
    if int(np.prod(shape)) == 0:
        return np.empty(shape)
    return np.asarray(_native.steady_state_mu(*flat)).reshape(shape)[()]


def peak_slip(alpha: ArrayLike, speed_kmh: ArrayLike, *, return_mu: bool = False) -> Any:
    """The slip ratio (dimensionless) at which the steady-state friction curve peaks (the
    ``peak_lambda`` of ``absrig curves``; golden-section search, not limited to a grid).

    ``alpha`` in [0.05, 2] and ``speed_kmh`` (km/h) in [0.1, 200] broadcast as numpy arrays
    do. With ``return_mu=True``, returns ``(slip, mu)``, mu the peak friction coefficient
    (``peak_mu``).
    """
    return_mu = _bool("return_mu", return_mu)
    named = _curve_args(alpha, speed_kmh, None)
    shape, flat = _broadcast(named)
    if int(np.prod(shape)) == 0:
        empty = np.empty(shape)
        return (empty, empty.copy()) if return_mu else empty
    slip, mu = _native.peak(*flat)
    slip = np.asarray(slip).reshape(shape)[()]
    mu = np.asarray(mu).reshape(shape)[()]
    return (slip, mu) if return_mu else slip


def friction_params() -> dict[str, float]:
    """The rig's LuGre parameter set (``lugre::LugreParams::RIG``): ``sigma0_per_m`` (1/m),
    ``sigma1_s_per_m`` and ``sigma2_s_per_m`` (s/m), ``mu_coulomb`` and ``mu_static`` (1),
    ``stribeck_speed_m_s`` (m/s), ``stribeck_exponent`` (1), ``patch_length_m`` (m)."""
    return dict(json.loads(_native.friction_params()))


def road_presets() -> list[tuple[str, float, float]]:
    """The paper's Table 2: ``(name, alpha, mu at slip 0.2 and 50 km/h)`` for dry, wet and
    frozen asphalt, as printed (0.63 / 0.17 / 0.09)."""
    return [tuple(r) for r in _native.road_presets()]  # type: ignore[misc]

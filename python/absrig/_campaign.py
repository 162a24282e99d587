"""Robustness campaigns from Python, on one machine or on a Dask cluster.

The engine is the Rust ``campaign`` crate (as ``absrig campaign`` runs it): run ``k``'s draw
is a function of ``(seed, k)`` and the spec alone, and a row holds no wall-clock figure, so
the rows do not depend on where a run happened. :func:`campaign` therefore splits the run
indices into chunks, maps them over a ``distributed.Client`` (each chunk runs in Rust with
the GIL released) and gathers the rows; the summary is computed from the rows in Rust, as
the command line computes it. Without a client the chunks run here, one after the other.
"""

from __future__ import annotations

import json
import numbers
import os
from dataclasses import dataclass, field
from typing import Any, Union

import numpy as np

from . import _native

#: A spec: ``None`` (the built-in ``campaigns/default.toml``) or the path of a spec file.
SpecLike = Union[None, str, "os.PathLike[str]"]


@dataclass
class CampaignResult:
    """What :func:`campaign` returns.

    ``rows``: one dict per run, in run order, each ``json.loads`` of the run's line of
    ``absrig campaign --out DIR``'s ``rows.jsonl`` (the draw, its scenario file
    ``scenario_toml``, each controller's figures under ``results``, the bound).
    ``summary``: the dict of ``absrig campaign --json`` for the same spec, seed and runs
    (``controllers.<name>`` with the counts and the ``{median, p95, max, count}``
    distributions).
    """

    rows: list[dict[str, Any]]
    summary: dict[str, Any]
    #: The rows' JSON lines as Rust wrote them (for a bit-for-bit comparison).
    rows_jsonl: str = field(repr=False, default="")


def _spec(spec: SpecLike) -> tuple[str, str]:
    if spec is None:
        return _native.campaign_spec(None)
    if isinstance(spec, os.PathLike):
        spec = os.fspath(spec)
    if not isinstance(spec, str):
        raise TypeError(
            f"spec = {spec!r} ({type(spec).__name__}): expected None (the default spec) or "
            "the path of a spec file"
        )
    from ._api import _not_too_long, _readable_file

    return _native.campaign_spec(_readable_file("spec", _not_too_long("spec", spec)))


def _whole(name: str, value: object, lo: int, hi: int) -> int:
    """An integer in ``[lo, hi]``: a Python or numpy integer, or a 0-d numpy array of one
    (not a bool)."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iu":
        value = value.item()
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} = {_shown(value)}: expected an integer")
    value = int(value)
    if not lo <= value <= hi:
        raise ValueError(f"{name} = {value}: must be in [{lo}, {hi}]")
    return value


def _shown(value: object) -> str:
    text = repr(value)
    if len(text) > 80:
        text = text[:77] + "..."
    return f"{text} ({type(value).__name__})"


def _client(client: Any) -> Any:
    """``None`` or a ``distributed.Client`` (a ``TypeError`` naming the argument otherwise)."""
    if client is None:
        return None
    try:
        import distributed
    except ImportError:
        raise TypeError(
            f"client = {_shown(client)}: a Dask campaign needs the distributed package "
            "(pip install distributed)"
        ) from None
    if not isinstance(client, distributed.Client):
        raise TypeError(f"client = {_shown(client)}: expected a distributed.Client or None")
    return client


def _run_chunk(
    spec_text: str,
    origin: str,
    seed: int,
    indices: range | list[int],
    jobs: int,
    controllers: list[Any] | None = None,
) -> str:
    """One chunk of run indices, in Rust (the GIL released but for a Python law's calls):
    its rows as JSON lines. A module-level function, so that Dask ships it to the workers by
    reference (and the laws in ``controllers`` by pickle)."""
    return _native.campaign_rows(spec_text, origin, seed, list(indices), jobs, controllers)


def _picklable(controllers: list[Any]) -> None:
    """Every law of a Dask campaign travels to the workers by pickle (cloudpickle, as Dask
    sends it): a ``TypeError`` names the one that does not."""
    try:
        import cloudpickle as pickler
    except ImportError:  # pragma: no cover - distributed depends on cloudpickle
        import pickle as pickler
    for i, law in enumerate(controllers):
        if isinstance(law, str):
            continue
        try:
            pickler.dumps(law)
        except Exception as e:
            raise TypeError(
                f"controllers[{i}] = {law!r} ({type(law).__name__}): a law in a Dask campaign "
                f"must be picklable, to reach the workers: {type(e).__name__}: {e}"
            ) from e


def campaign(
    spec: SpecLike = None,
    runs: int = 100,
    seed: int = 1,
    client: Any = None,
    *,
    chunk_size: int | None = None,
    jobs: int = 1,
    controllers: Any = None,
) -> CampaignResult:
    """Run ``runs`` randomized closed-loop stops (run indices ``0 .. runs - 1``) of the
    campaign ``spec`` with seed ``seed``; the same rows and summary as
    ``absrig campaign --spec FILE --runs N --seed S``.

    ``spec``: ``None`` for the built-in default spec (``campaigns/default.toml``), or the
    path of a spec file (read here: the workers get its text). ``client``: a
    ``distributed.Client``; the indices go to it in chunks of ``chunk_size`` runs (default:
    about four chunks per worker thread, at most 1000 runs each), each chunk one task.
    ``None`` runs the chunks in this process. ``jobs``: threads per chunk (Rust's own pool,
    1 by default: Dask gives the parallelism). ``controllers``: the controllers compared,
    names and your own laws mixed, in place of the spec's (``oracle`` and ``none`` run on
    every draw all the same, for the ratios); each law is copied (``copy.deepcopy``) for each
    run, and must be picklable to go to a cluster.
    """
    from ._api import _controller_list

    laws = _controller_list(controllers)
    if client is not None and laws is not None:
        _picklable(laws)
    client = _client(client)
    runs = _whole("runs", runs, 1, _native.MAX_RUNS)
    seed = _whole("seed", seed, 0, 2**64 - 1)
    jobs = _whole("jobs", jobs, 1, 1024)
    text, origin = _spec(spec)
    if chunk_size is None:
        threads = 1
        if client is not None:
            threads = max(1, sum(client.nthreads().values()))
        chunk_size = min(1000, max(1, -(-runs // (4 * threads))))
    chunk_size = _whole("chunk_size", chunk_size, 1, _native.MAX_RUNS)
    # a chunk is its range: its indices are made where it runs
    chunks = [range(i, min(i + chunk_size, runs)) for i in range(0, runs, chunk_size)]
    if client is None:
        parts = [_run_chunk(text, origin, seed, c, jobs, laws) for c in chunks]
    else:
        futures = client.map(
            _run_chunk,
            [text] * len(chunks),
            [origin] * len(chunks),
            [seed] * len(chunks),
            chunks,
            [jobs] * len(chunks),
            [laws] * len(chunks),
            pure=False,
        )
        parts = client.gather(futures)
    rows_jsonl = "".join(parts)
    summary = json.loads(_native.campaign_summary(text, origin, seed, rows_jsonl))
    rows = [json.loads(line) for line in rows_jsonl.splitlines() if line.strip()]
    return CampaignResult(rows=rows, summary=summary, rows_jsonl=rows_jsonl)

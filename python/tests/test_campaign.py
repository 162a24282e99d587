"""The campaign from Python: on a Dask ``LocalCluster`` and in process, the same rows (bit
for bit, as JSON lines) and the same summary as ``absrig campaign`` for the same spec, seed
and runs; and the errors."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import distributed
import pytest

import absrig

RUNS, SEED = 40, 7


@pytest.fixture(scope="module")
def cli_campaign(cli: Any, tmp_path_factory: pytest.TempPathFactory) -> tuple[str, dict[str, Any]]:
    out = tmp_path_factory.mktemp("campaign")
    cli.run("campaign", "--runs", str(RUNS), "--seed", str(SEED), "--jobs", "2", "--out", str(out))
    return (out / "rows.jsonl").read_text(), json.loads((out / "summary.json").read_text())


def test_dask_campaign_on_a_local_cluster_returns_the_clis_rows_and_summary(
    cli_campaign: tuple[str, dict[str, Any]],
) -> None:
    rows_text, summary = cli_campaign
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        # chunks of 7 runs: 6 tasks over 2 workers, finishing in any order
        result = absrig.campaign(None, RUNS, SEED, client=client, chunk_size=7)
    assert result.rows_jsonl == rows_text
    assert result.rows == [json.loads(line) for line in rows_text.splitlines()]
    assert [r["run"] for r in result.rows] == list(range(RUNS))
    assert result.summary == summary
    gs = result.summary["controllers"]["gs"]
    assert gs["runs"] == RUNS and set(gs["slip_rmse"]) == {"median", "p95", "max", "count"}


def test_in_process_campaign_equals_the_cli_too(cli_campaign: tuple[str, dict[str, Any]]) -> None:
    rows_text, summary = cli_campaign
    first = absrig.campaign(runs=10, seed=SEED, chunk_size=3, jobs=2)
    assert first.rows_jsonl == "".join(rows_text.splitlines(keepends=True)[:10])
    assert first.summary["runs"] == 10 and first.summary["seed"] == SEED


def test_a_spec_file_and_the_errors(tmp_path: Path) -> None:
    spec = tmp_path / "tiny.toml"
    spec.write_text(
        'controllers = ["gs"]\n[base.road]\ninitial_alpha = 0.5\n'
        '[vary]\n"initial_speed_kmh" = { uniform = [30, 40] }\n'
    )
    result = absrig.campaign(spec, runs=2, seed=3)
    assert result.summary["spec"] == "tiny"
    assert [r["controller"] for r in result.rows[0]["results"]] == ["gs", "oracle", "none"]
    spec.write_text('[base.road]\ninitial_alpha = 0.5\n[vary]\n"plant.rig.wheels" = { scale = [1, 2] }\n')
    with pytest.raises(ValueError, match=r'vary\."plant\.rig\.wheels": not a key'):
        absrig.campaign(spec, runs=2)
    with pytest.raises(ValueError, match="runs = 0"):
        absrig.campaign(runs=0)
    with pytest.raises(TypeError, match="spec = 3"):
        absrig.campaign(3)  # type: ignore[arg-type]
    with pytest.raises(FileNotFoundError, match="spec: no such file.*no-such-file"):
        absrig.campaign(tmp_path / "no-such-file.toml")

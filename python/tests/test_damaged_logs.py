"""``read_log`` (pure Python, on the ``mcap`` package) reads what the command line reads of a
log cut short or damaged part-way: the same messages per channel as ``absrig log-info``, and
the same verdict (cut short or damaged); a file that is not a log at all is the documented
error naming its path."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import absrig
from conftest import Cli


@pytest.fixture(scope="module")
def log_bytes(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    path = tmp_path_factory.mktemp("log") / "wet.mcap"
    absrig.simulate("wet", mcap=path)
    return path.read_bytes()


def variants(data: bytes) -> dict[str, bytes]:
    n = len(data)
    out = {f"cut{p}": data[: n * p // 100] for p in (25, 50, 75, 99)}
    chunk = bytearray(data)
    for i in range(n // 2, n // 2 + 4096):
        chunk[i] ^= 0x5A
    out["chunk"] = bytes(chunk)
    footer = bytearray(data)
    for i in range(n - 28, n - 8):
        footer[i] ^= 0xFF
    out["footer"] = bytes(footer)
    return out


def counts_of_cli(info: dict[str, Any]) -> dict[str, int]:
    return {c["topic"]: c["messages"] for c in info["channels"]}


@pytest.mark.parametrize("name", ["cut25", "cut50", "cut75", "cut99", "chunk", "footer"])
def test_read_log_reads_what_log_info_reads(
    cli: Cli, log_bytes: bytes, tmp_path: Path, name: str
) -> None:
    path = tmp_path / f"{name}.mcap"
    path.write_bytes(variants(log_bytes)[name])
    info = cli.json("log-info", str(path))
    log = absrig.read_log(path)
    ours = {t: len(c["tick"]) for t, c in log.channels.items()}
    ours["/events"] = len(log.events)
    theirs = counts_of_cli(info)
    assert ours == {t: n for t, n in theirs.items() if n or t == "/events"}, (ours, theirs)
    assert log.finalized is False == info["finalized"]
    assert (log.damaged is not None) == (info["damaged"] is not None), (log.damaged, info["damaged"])
    assert (log.truncated is not None) == (info["truncated"] is not None), (log.truncated, info["truncated"])
    if name.startswith("cut"):
        assert log.damaged is None
    else:
        assert log.damaged


def test_a_complete_log_is_finalized(log_bytes: bytes, tmp_path: Path) -> None:
    path = tmp_path / "whole.mcap"
    path.write_bytes(log_bytes)
    log = absrig.read_log(path)
    assert log.finalized and log.truncated is None and log.damaged is None


def test_files_that_are_not_logs_raise_the_documented_errors_naming_the_path(tmp_path: Path) -> None:
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    text = tmp_path / "text.mcap"
    text.write_text("hello, this is not a log at all\n")
    for path, says in ((empty, "holds no MCAP record"), (text, "not an MCAP log")):
        with pytest.raises(absrig.LogError, match=says) as info:
            absrig.read_log(path)
        assert str(path) in str(info.value)
        assert isinstance(info.value, ValueError)
    with pytest.raises(IsADirectoryError, match=str(tmp_path)):
        absrig.read_log(tmp_path)
    with pytest.raises(FileNotFoundError, match="no-such"):
        absrig.read_log(tmp_path / "no-such.mcap")

"""read_log on MCAP files written here, in the format specified for the CLI's log:
one JSON channel per field group ("/" + Group::name()), each message one tick with
``tick``, ``time_s`` and the group's fields, a non-finite real left out (as crates/rig_log
writes it) or null, with its bits in ``nonfinite``, events on /events as foxglove.Log,
metadata records and attachments."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.writer import Writer

import absrig
from conftest import Cli, same_bits

FOXGLOVE_LOG_SCHEMA = {
    "title": "foxglove.Log",
    "type": "object",
    "properties": {
        "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
        "level": {"type": "integer"},
        "message": {"type": "string"},
        "name": {"type": "string"},
        "file": {"type": "string"},
        "line": {"type": "integer"},
    },
}

#: Special reals put into the columns before writing: their bits must come back.
SPECIALS = {
    "mu_hat": 0x7FF8000000000001,  # a NaN with a payload
    "slip": 0x7FF0000000000000,  # +inf
    "theta1": 0xFFF0000000000000,  # -inf
    "est_alpha": 0xFFF8000000000000,  # a negative NaN
}


def _json_value(value: Any, dtype: str) -> Any:
    if dtype == "float64":
        return float(value)
    if dtype == "bool":
        return bool(value)
    return int(value)


def write_log(
    path: Path, run: absrig.Run, ticks: int, broken: str | None = None, nonfinite_as: str = "absent"
) -> dict[str, Any]:
    """Write the first ``ticks`` ticks of ``run`` in the log format; returns the columns
    written (with the specials). A non-finite real is left out (``nonfinite_as="absent"``,
    rig_log's form) or written null (``"null"``). ``broken`` leaves out one field
    (``"field"``), drops the bits of the non-finite values (``"bits"``) or gives a value both
    ways (``"both"``), to test the errors."""
    columns = {name: run[name][:ticks].copy() for name in run}
    for name, bits in SPECIALS.items():
        columns[name][1] = np.array([bits], dtype=np.uint64).view(np.float64)[0]
    fields = absrig.fields()
    with open(path, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="absrig tests")
        channel_ids = {}
        for topic in absrig.CHANNEL_TOPICS:
            schema = {"type": "object", "properties": {"tick": {"type": "integer"}, "time_s": {"type": "number"}}}
            sid = w.register_schema(name=topic[1:].replace("/", "."), encoding="jsonschema",
                                    data=json.dumps(schema).encode())
            channel_ids[topic] = w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
        log_sid = w.register_schema(name="foxglove.Log", encoding="jsonschema",
                                    data=json.dumps(FOXGLOVE_LOG_SCHEMA).encode())
        events_id = w.register_channel(topic="/events", message_encoding="json", schema_id=log_sid)
        for i in range(ticks):
            time_ns = int(columns["tick"][i]) * 1_000_000
            for topic in absrig.CHANNEL_TOPICS:
                msg: dict[str, Any] = {"tick": int(columns["tick"][i]), "time_s": float(columns["time_s"][i])}
                nonfinite: dict[str, str] = {}
                for fd in fields:
                    if "/" + fd["group"] != topic:
                        continue
                    value = columns[fd["name"]][i]
                    if fd["dtype"] == "float64" and not math.isfinite(value):
                        if nonfinite_as == "null" or broken == "bits":
                            msg[fd["name"]] = None
                        if broken == "both":
                            msg[fd["name"]] = 0.5
                        bits = int(np.array([value]).view(np.uint64)[0])
                        if broken != "bits":
                            nonfinite[fd["name"]] = f"0x{bits:016x}"
                    else:
                        msg[fd["name"]] = _json_value(value, fd["dtype"])
                if broken == "field" and topic == "/abs/control" and i == 2:
                    del msg["mu_hat"]
                if nonfinite:
                    msg["nonfinite"] = nonfinite
                w.add_message(channel_ids[topic], log_time=time_ns, data=json.dumps(msg).encode(),
                              publish_time=time_ns, sequence=i)
        for e in run.events[:3]:
            t_ns = int(round(e["time_s"] * 1e9))
            body = {"timestamp": {"sec": t_ns // 10**9, "nsec": t_ns % 10**9}, "level": 2,
                    "message": e["kind"], "name": "absrig", "file": "", "line": 0}
            w.add_message(events_id, log_time=t_ns, data=json.dumps(body).encode(), publish_time=t_ns)
        w.add_metadata("run", {"scenario": "wet", "controller": "gs", "period_s": "0.001"})
        w.add_attachment(create_time=0, log_time=0, name="gain_table.json", media_type="application/json",
                         data=b'{"vertices": []}')
        w.add_metadata("absrig", {"version": absrig.__version__})
        w.finish()
    return columns


@pytest.fixture(scope="module")
def wet() -> absrig.Run:
    return absrig.simulate("wet")


@pytest.mark.parametrize("nonfinite_as", ["absent", "null"])
def test_read_log_returns_every_channel_as_arrays(tmp_path: Path, wet: absrig.Run, nonfinite_as: str) -> None:
    path = tmp_path / "run.mcap"
    written = write_log(path, wet, ticks=25, nonfinite_as=nonfinite_as)
    log = absrig.read_log(path)
    assert log.topics == absrig.CHANNEL_TOPICS
    dtypes = {f["name"]: f["dtype"] for f in absrig.fields()}
    for f in absrig.fields():
        channel = log["/" + f["group"]]
        assert same_bits(channel[f["name"]], written[f["name"]]), f["name"]
        assert channel[f["name"]].dtype == np.dtype(dtypes[f["name"]])
    for topic in absrig.CHANNEL_TOPICS:
        assert same_bits(log[topic]["tick"], np.arange(1, 26, dtype=np.uint64)), topic
        assert same_bits(log[topic]["time_s"], written["time_s"]), topic
        group = [f["name"] for f in absrig.fields() if "/" + f["group"] == topic]
        assert list(log[topic]) == ["tick", "time_s", *[n for n in group if n not in ("tick", "time_s")]]
    # the leading slash may be left out
    assert log["rig/truth"] is log["/rig/truth"] and "abs/control" in log


@pytest.mark.parametrize("nonfinite_as", ["absent", "null"])
def test_non_finite_values_come_back_bit_for_bit(tmp_path: Path, wet: absrig.Run, nonfinite_as: str) -> None:
    path = tmp_path / "run.mcap"
    write_log(path, wet, ticks=3, nonfinite_as=nonfinite_as)
    log = absrig.read_log(path)
    topic = {f["name"]: "/" + f["group"] for f in absrig.fields()}
    for name, bits in SPECIALS.items():
        assert int(log[topic[name]][name][1:2].view(np.uint64)[0]) == bits, name
    # NaN columns of the run itself (no estimator NIS without an update) too
    assert np.isnan(log["/abs/estimator"]["est_nis"]).any() or np.isfinite(wet.est_nis[:3]).all()


def test_metadata_and_events(tmp_path: Path, wet: absrig.Run) -> None:
    path = tmp_path / "run.mcap"
    write_log(path, wet, ticks=10)
    log = absrig.read_log(path)
    assert log.metadata == {
        "run": {"scenario": "wet", "controller": "gs", "period_s": "0.001"},
        "absrig": {"version": absrig.__version__},
    }
    assert [e["message"] for e in log.events] == [e["kind"] for e in wet.events[:3]]
    assert log.events[0]["time_s"] == pytest.approx(wet.events[0]["time_s"])
    assert log.events[0]["log_time_ns"] == 1_000_000
    assert log.events[0]["level"] == 2
    assert log.attachments == {"gain_table.json": b'{"vertices": []}'}
    assert "absrig.Log" in repr(log)


def test_a_null_without_its_bits_is_an_error(tmp_path: Path, wet: absrig.Run) -> None:
    path = tmp_path / "broken.mcap"
    write_log(path, wet, ticks=3, broken="bits")
    with pytest.raises(ValueError, match="null without its bits"):
        absrig.read_log(path)


def test_a_value_given_both_ways_is_an_error(tmp_path: Path, wet: absrig.Run) -> None:
    path = tmp_path / "broken.mcap"
    write_log(path, wet, ticks=3, broken="both")
    with pytest.raises(ValueError, match="both a value"):
        absrig.read_log(path)


def test_a_missing_field_is_an_error(tmp_path: Path, wet: absrig.Run) -> None:
    path = tmp_path / "broken.mcap"
    write_log(path, wet, ticks=3, broken="field")
    with pytest.raises(ValueError, match=r"/abs/control message 2 .*'mu_hat': missing"):
        absrig.read_log(path)


def test_a_missing_file_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        absrig.read_log(tmp_path / "none.mcap")


def test_read_log_of_a_cli_written_log(cli: Cli, tmp_path: Path) -> None:
    """``read_log`` of the log ``absrig run`` writes (read with the Python ``mcap`` package, a
    reader independent of the Rust one): one sample per tick on every channel, the values of
    ``simulate`` bit for bit."""
    summary = cli.json("run", "--scenario", "wet", cwd=tmp_path)
    assert summary["log_path"] == "out/run-wet-gs.mcap"
    log = absrig.read_log(tmp_path / summary["log_path"])
    run = absrig.simulate("wet")
    for topic in absrig.CHANNEL_TOPICS:
        assert same_bits(log[topic]["tick"], run.tick), f"{topic}: not one sample per tick"
    for f in absrig.fields():
        if f["group"] != "abs/timing":
            assert same_bits(log["/" + f["group"]][f["name"]], run[f["name"]]), f["name"]

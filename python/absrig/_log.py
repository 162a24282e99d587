"""Reading the MCAP telemetry log of a run: :func:`read_log` (pure Python, ``mcap`` package).

The format (one definition of the telemetry, ``rig_loop::fields``):

* one channel per ``rig_loop::fields::Group``, topic ``"/" + Group::name()``
  (:data:`CHANNEL_TOPICS`: ``/rig/truth``, ``/rig/measurement``, ``/abs/input``,
  ``/abs/control``, ``/abs/schedule``, ``/abs/estimator``, ``/abs/timing``), message
  encoding ``json``; each message is one tick: an object with ``tick``, ``time_s`` and the
  group's fields under their names in ``FIELDS`` (:func:`absrig.fields`);
* a real that is not finite is left out of the message (the form ``crates/rig_log`` writes:
  Foxglove's schemas cannot say "number or null") or written ``null``, and its IEEE-754
  bits are in the message's object ``"nonfinite": {"<field>": "0x7ff8000000000000"}``
  (present only when needed); both forms are read;
* the run's events on ``/events`` as ``foxglove.Log`` messages;
* the run's description as MCAP metadata records (name -> string map), and attachments
  (``crates/rig_log`` attaches the gain table, ``gain_table.json``).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _native

#: The topics of the telemetry channels, in channel order.
CHANNEL_TOPICS: tuple[str, ...] = tuple("/" + g for g in _native.groups())

#: The topic of the events (``foxglove.Log`` messages).
EVENTS_TOPIC = "/events"

_DTYPES = {"float64": np.float64, "int64": np.int64, "uint64": np.uint64, "bool": np.bool_}


def _field_dtypes() -> dict[str, dict[str, Any]]:
    """Per topic, the dtype of each field of its group (``tick`` and ``time_s`` in all)."""
    out: dict[str, dict[str, Any]] = {
        t: {"tick": np.uint64, "time_s": np.float64} for t in CHANNEL_TOPICS
    }
    for f in _native.fields():
        out["/" + f["group"]][f["name"]] = _DTYPES[f["dtype"]]
    return out


def _real_from_bits(text: object, where: str) -> float:
    if not isinstance(text, str):
        raise ValueError(f"{where}: the bits of a non-finite value must be a hex string, got {text!r}")
    try:
        bits = int(text, 16)
    except ValueError:
        raise ValueError(f"{where}: {text!r} is not a hex bit pattern") from None
    if not 0 <= bits < 1 << 64:
        raise ValueError(f"{where}: {text!r} is not a 64-bit pattern")
    return float(np.array([bits], dtype=np.uint64).view(np.float64)[0])


class Log:
    """An MCAP telemetry log as numpy arrays.

    Attributes:
        channels: per topic (``"/rig/truth"``, ...), a dict of 1-D arrays, one element per
            message (one per tick): ``tick``, ``time_s`` (s) and the group's fields, in the
            dtype of :func:`absrig.fields` (NaN and infinities restored bit for bit from
            ``nonfinite``). Unknown fields and topics are kept with numpy's inferred dtype.
        events: the ``/events`` messages (``foxglove.Log``) as dicts, each with
            ``log_time_ns`` (the MCAP log time, ns) and ``time_s`` (s, from ``timestamp``)
            beside the message's own keys (``level``, ``message``, ``name``, ...).
        metadata: the MCAP metadata records, name -> dict of strings.
        attachments: the MCAP attachments, name -> bytes.
        path: the file read.
    """

    def __init__(
        self,
        path: str,
        channels: dict[str, dict[str, npt.NDArray[Any]]],
        events: list[dict[str, Any]],
        metadata: dict[str, dict[str, str]],
        attachments: dict[str, bytes] | None = None,
    ) -> None:
        self.path = path
        self.channels = channels
        self.events = events
        self.metadata = metadata
        self.attachments = attachments or {}

    @property
    def topics(self) -> tuple[str, ...]:
        """The topics of the channels read, telemetry channels first in channel order."""
        return tuple(self.channels)

    def __getitem__(self, topic: str) -> dict[str, npt.NDArray[Any]]:
        """The arrays of one channel; the leading ``/`` may be left out (``log["rig/truth"]``)."""
        key = topic if topic.startswith("/") else "/" + topic
        try:
            return self.channels[key]
        except KeyError:
            raise KeyError(f"{topic!r}: no such channel in {self.path} (has {', '.join(self.channels)})") from None

    def __contains__(self, topic: object) -> bool:
        return isinstance(topic, str) and (topic if topic.startswith("/") else "/" + topic) in self.channels

    def __iter__(self) -> Iterator[str]:
        return iter(self.channels)

    def __repr__(self) -> str:
        counts = ", ".join(f"{t}: {len(next(iter(c.values()), ()))}" for t, c in self.channels.items())
        return f"<absrig.Log {self.path!r}: {counts}; {len(self.events)} events>"


def _columns(
    topic: str, messages: list[Mapping[str, Any]], dtypes: Mapping[str, Any], path: str
) -> dict[str, npt.NDArray[Any]]:
    names = list(dtypes)
    for m in messages:
        keys = [*m, *(m.get("nonfinite") or {})]
        names.extend(k for k in dict.fromkeys(keys) if k not in dtypes and k != "nonfinite" and k not in names)
    values: dict[str, list[Any]] = {n: [] for n in names}
    for i, m in enumerate(messages):
        nonfinite = m.get("nonfinite") or {}
        if not isinstance(nonfinite, Mapping):
            raise ValueError(f"{path}: {topic} message {i}: 'nonfinite' is not an object")
        for n in names:
            where = f"{path}: {topic} message {i} (tick {m.get('tick')}), field {n!r}"
            v = m.get(n)
            if n in nonfinite:
                if v is not None:
                    raise ValueError(f"{where}: both a value ({v!r}) and bits in 'nonfinite'")
                v = _real_from_bits(nonfinite[n], where)
            elif v is None:
                if n in m:
                    raise ValueError(f"{where}: null without its bits in 'nonfinite'")
                raise ValueError(f"{where}: missing (neither a value nor an entry of 'nonfinite')")
            values[n].append(v)
    out: dict[str, npt.NDArray[Any]] = {}
    for n in names:
        dtype = dtypes.get(n)
        out[n] = np.array(values[n], dtype=dtype) if dtype is not None else np.array(values[n])
    return out


def read_log(path: str | os.PathLike[str]) -> Log:
    """Read an MCAP telemetry log (the format of the module docs) into numpy arrays.

    Returns a :class:`Log`: ``log["/rig/truth"]["slip"]`` is the true slip of every tick,
    ``log["/abs/control"]["mu_hat"]`` the controller's friction estimate, with ``tick`` and
    ``time_s`` (s) in every channel; ``log.metadata`` the metadata records and
    ``log.events`` the events, ``log.attachments`` the attachments. Needs the ``mcap`` package (``pip install mcap``).

    Raises:
        FileNotFoundError: no such file.
        ValueError: a message that is not a JSON object, lacks one of its channel's fields
            (neither a value nor bits in ``nonfinite``), has a ``null`` without its bits, or
            gives a field both ways.
    """
    try:
        from mcap.reader import make_reader
    except ImportError as e:  # pragma: no cover - mcap is a test dependency
        raise ImportError("absrig.read_log needs the mcap package (pip install mcap)") from e
    path = os.fspath(path)
    dtypes = _field_dtypes()
    messages: dict[str, list[Mapping[str, Any]]] = {}
    events: list[dict[str, Any]] = []
    metadata: dict[str, dict[str, str]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for _schema, channel, message in reader.iter_messages():
            if channel.message_encoding != "json":
                raise ValueError(
                    f"{path}: {channel.topic}: message encoding {channel.message_encoding!r}, expected 'json'"
                )
            try:
                body = json.loads(message.data)
            except ValueError as e:
                raise ValueError(f"{path}: {channel.topic}: a message is not JSON ({e})") from None
            if not isinstance(body, dict):
                raise ValueError(f"{path}: {channel.topic}: a message is not a JSON object")
            if channel.topic == EVENTS_TOPIC:
                stamp = body.get("timestamp") or {}
                event = {
                    "log_time_ns": message.log_time,
                    "time_s": float(stamp.get("sec", 0)) + float(stamp.get("nsec", 0)) * 1e-9,
                }
                event.update(body)
                events.append(event)
            else:
                messages.setdefault(channel.topic, []).append(body)
        for record in reader.iter_metadata():
            metadata[record.name] = dict(record.metadata)
        attachments = {a.name: bytes(a.data) for a in reader.iter_attachments()}
    ordered = [t for t in CHANNEL_TOPICS if t in messages] + sorted(
        t for t in messages if t not in CHANNEL_TOPICS
    )
    channels = {t: _columns(t, messages[t], dtypes.get(t, {}), path) for t in ordered}
    return Log(path, channels, events, metadata, attachments)

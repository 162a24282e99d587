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

class LogError(ValueError):
    """A file that is not a readable absrig log: not MCAP at all (empty, another format), or
    a message that is not what its channel declares. The message names the file (and the
    byte offset where reading failed, when there is one). A log that is only cut short or
    damaged part-way is not an error: :func:`read_log` returns what it holds, with
    :attr:`Log.truncated` and :attr:`Log.damaged` saying what is wrong."""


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
        raise LogError(f"{where}: the bits of a non-finite value must be a hex string, got {text!r}")
    try:
        bits = int(text, 16)
    except ValueError:
        raise LogError(f"{where}: {text!r} is not a hex bit pattern") from None
    if not 0 <= bits < 1 << 64:
        raise LogError(f"{where}: {text!r} is not a 64-bit pattern")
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
        #: Why reading stopped before the end of the data section, and at which byte
        #: (``None`` when the data section was read to its end).
        self.truncated: str | None = None
        #: What is wrong with a damaged file, and where (``None`` for one complete or only
        #: cut short).
        self.damaged: str | None = None
        #: Read to its end, with a summary section and a footer that can be read.
        self.finalized = True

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
            raise LogError(f"{path}: {topic} message {i}: 'nonfinite' is not an object")
        for n in names:
            where = f"{path}: {topic} message {i} (tick {m.get('tick')}), field {n!r}"
            v = m.get(n)
            if n in nonfinite:
                if v is not None:
                    raise LogError(f"{where}: both a value ({v!r}) and bits in 'nonfinite'")
                v = _real_from_bits(nonfinite[n], where)
            elif v is None:
                if n in m:
                    raise LogError(f"{where}: null without its bits in 'nonfinite'")
                raise LogError(f"{where}: missing (neither a value nor an entry of 'nonfinite')")
            values[n].append(v)
    out: dict[str, npt.NDArray[Any]] = {}
    for n in names:
        dtype = dtypes.get(n)
        out[n] = np.array(values[n], dtype=dtype) if dtype is not None else np.array(values[n])
    return out


def _records(path: str, f: Any, size: int, on_stop: Any) -> Iterator[Any]:
    """The records of the data section in file order (chunks decompressed, their CRCs
    checked), stopping at the first failure: ``on_stop(error, offset, cut)`` is told why,
    where (the offset after the bytes read) and whether the file simply ended there (a
    failure that reached the end of the file is a cut, whatever the decoder calls it)."""
    from mcap.exceptions import EndOfFile, InvalidMagic
    from mcap.stream_reader import StreamReader

    reader = StreamReader(f, validate_crcs=True)
    records = reader.records
    first = True
    while True:
        start = f.tell()
        try:
            record = next(records)
        except StopIteration:
            return
        except (EndOfFile, InvalidMagic) as e:
            if first:
                empty = isinstance(e, EndOfFile) and f.tell() <= 8
                why = "the file holds no MCAP record" if empty else f"{type(e).__name__}: {e}"
                raise LogError(f"{path}: not an MCAP log: {why}") from None
            offset = f.tell()
            if isinstance(e, EndOfFile):
                # a chunk cut short: the records complete in the part that was written
                yield from _partial_chunk(f, start)
            on_stop(e, offset, isinstance(e, EndOfFile))
            return
        except Exception as e:  # any decoder's failure: on bytes cut short, or damaged
            if first:
                raise LogError(f"{path}: not an MCAP log: {type(e).__name__}: {e}") from None
            offset = f.tell()
            yield from _partial_chunk(f, start)
            on_stop(e, offset, offset >= size)
            return
        first = False
        yield record


def _partial_chunk(f: Any, start: int) -> Iterator[Any]:
    """The records of a chunk record that begins at ``start`` and cannot be read whole (cut
    short, or damaged part-way), as far as its compressed bytes decode into whole records:
    what the Rust reader yields of such a chunk (it decompresses as it goes)."""
    import io
    import struct

    from mcap.stream_reader import StreamReader

    f.seek(start)
    head = f.read(41)
    if len(head) < 41 or head[0] != 0x06:  # not a chunk record
        return
    (name_len,) = struct.unpack_from("<I", head, 37)
    compression = f.read(name_len).decode("ascii", "replace")
    length = f.read(8)
    if len(length) < 8:
        return
    data = f.read(struct.unpack("<Q", length)[0])
    if compression == "zstd":
        import zstandard

        decoder: Any = zstandard.ZstdDecompressor().decompressobj()
        failure: tuple[type[Exception], ...] = (zstandard.ZstdError,)
    elif compression == "lz4":
        import lz4.frame

        decoder = lz4.frame.LZ4FrameDecompressor()
        failure = (RuntimeError,)
    elif compression == "":
        decoder, failure = None, ()
    else:
        return
    if decoder is not None:
        # fed in small pieces: what decodes before the first bad or missing byte is kept
        out = bytearray()
        for i in range(0, len(data), 1024):
            try:
                out += decoder.decompress(data[i : i + 1024])
            except failure:
                break
        data = bytes(out)
    inner = StreamReader(io.BytesIO(data), skip_magic=True).records
    while True:
        try:
            yield next(inner)
        except Exception:
            return


def _summary_readable(f: Any) -> bool:
    """The file has a summary section and a footer that can be read."""
    from mcap.reader import SeekingReader

    try:
        f.seek(0)
        return SeekingReader(f, validate_crcs=True).get_summary() is not None
    except Exception:
        return False


def read_log(path: str | os.PathLike[str]) -> Log:
    """Read an MCAP telemetry log (the format of the module docs) into numpy arrays.

    Returns a :class:`Log`: ``log["/rig/truth"]["slip"]`` is the true slip of every tick,
    ``log["/abs/control"]["mu_hat"]`` the controller's friction estimate, with ``tick`` and
    ``time_s`` (s) in every channel; ``log.metadata`` the metadata records and
    ``log.events`` the events, ``log.attachments`` the attachments. Needs the ``mcap`` package (``pip install mcap``).

    A log that was cut short (a crashed run, a full disk) or is damaged part-way is read as
    far as it goes, as ``absrig log-info`` reads it (the same messages per channel):
    ``log.finalized`` is False, ``log.truncated`` says why reading stopped and at which byte,
    and ``log.damaged`` says what is wrong when the bytes are there but wrong (a chunk's CRC
    or compression, a finished file whose summary cannot be read) rather than missing.

    Raises:
        FileNotFoundError, IsADirectoryError, PermissionError: the path cannot be read.
        LogError: the file is not an MCAP log at all (empty, another format), or a message
            that is not a JSON object, lacks one of its channel's fields (neither a value
            nor bits in ``nonfinite``), has a ``null`` without its bits, or gives a field
            both ways (a ``ValueError``; the message names the file).
    """
    try:
        from mcap.exceptions import EndOfFile
        from mcap.records import Attachment, Channel, DataEnd, Message, Metadata
    except ImportError as e:  # pragma: no cover - mcap is a test dependency
        raise ImportError("absrig.read_log needs the mcap package (pip install mcap)") from e
    path = os.fspath(path)
    dtypes = _field_dtypes()
    messages: dict[str, list[Mapping[str, Any]]] = {}
    events: list[dict[str, Any]] = []
    metadata: dict[str, dict[str, str]] = {}
    attachments: dict[str, bytes] = {}
    channels_by_id: dict[int, Any] = {}
    stopped: dict[str, Any] = {}
    data_end = False

    def on_stop(error: Exception, offset: int, cut: bool = False) -> None:
        stopped.update(error=error, offset=offset, cut=cut)

    with open(path, "rb") as f:
        size = os.fstat(f.fileno()).st_size
        for record in _records(path, f, size, on_stop):
            if isinstance(record, Channel):
                channels_by_id.setdefault(record.id, record)
            elif isinstance(record, Message):
                channel = channels_by_id.get(record.channel_id)
                if channel is None:
                    on_stop(ValueError(f"a message on unknown channel {record.channel_id}"), f.tell())
                    break
                _take(path, channel, record, messages, events)
            elif isinstance(record, Metadata):
                metadata[record.name] = dict(record.metadata)
            elif isinstance(record, Attachment):
                attachments[record.name] = bytes(record.data)
            elif isinstance(record, DataEnd):
                data_end = True
                break
        with_magic = size >= 16 and (f.seek(size - 8) or True) and f.read(8) == b"\x89MCAP0\r\n"
        summary = data_end and not stopped and _summary_readable(f)
    count = sum(len(m) for m in messages.values()) + len(events)
    truncated = None
    damaged = None
    if stopped:
        error, offset = stopped["error"], stopped["offset"]
        what = str(error) or type(error).__name__
        truncated = f"{type(error).__name__}: {what} (at byte {offset} of {size})"
        if not stopped["cut"] or with_magic:
            damaged = f"{type(error).__name__}: {what}, after {count} messages (at byte {offset} of {size})"
    elif not data_end:
        truncated = f"the file ends before its data end record (at byte {size})"
    elif with_magic and not summary:
        damaged = "the summary section or the footer cannot be read"
    ordered = [t for t in CHANNEL_TOPICS if t in messages] + sorted(
        t for t in messages if t not in CHANNEL_TOPICS
    )
    channels = {t: _columns(t, messages[t], dtypes.get(t, {}), path) for t in ordered}
    log = Log(path, channels, events, metadata, attachments)
    log.truncated, log.damaged = truncated, damaged
    log.finalized = bool(summary) and truncated is None
    return log


def _take(
    path: str,
    channel: Any,
    message: Any,
    messages: dict[str, list[Mapping[str, Any]]],
    events: list[dict[str, Any]],
) -> None:
    """One message into its channel's list (or the events)."""
    if channel.message_encoding != "json":
        raise LogError(
            f"{path}: {channel.topic}: message encoding {channel.message_encoding!r}, expected 'json'"
        )
    try:
        body = json.loads(message.data)
    except ValueError as e:
        raise LogError(f"{path}: {channel.topic}: a message is not JSON ({e})") from None
    if not isinstance(body, dict):
        raise LogError(f"{path}: {channel.topic}: a message is not a JSON object")
    if channel.topic == EVENTS_TOPIC:
        stamp = body.get("timestamp") or {}
        try:
            time_s = float(stamp.get("sec", 0)) + float(stamp.get("nsec", 0)) * 1e-9
        except (TypeError, ValueError, AttributeError):
            raise LogError(
                f"{path}: {channel.topic}: message {message.sequence}: timestamp = "
                f"{str(stamp)[:80]!r}: expected {{sec, nsec}} numbers"
            ) from None
        event = {"log_time_ns": message.log_time, "time_s": time_s}
        event.update(body)
        events.append(event)
    else:
        messages.setdefault(channel.topic, []).append(body)

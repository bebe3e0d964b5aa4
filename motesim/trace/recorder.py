"""The MCAP recorder: everything published on a simulation's event bus, plus Foxglove's visual topics.

    recorder = Recorder(sim, "run.mcap", argv=["flood", "--seed", "1"], inputs=[Path("topo.txt")])
    sim.run(30.0)
    recorder.close(metrics={"coverage": 1.0})

* **Every topic.** The recorder subscribes to the whole bus (``EventBus.subscribe_each``) and gives each topic a
  channel whose JSON schema is generated from the record type declared in :data:`motesim.events.TOPICS` (or, for a
  topic nobody registered, from the type of its first record). A new source of events that calls
  ``register_topic`` is recorded with no change here.
* **Batches.** The records of one topic published during one *window* of simulated time (``window``, a quarter of a
  second by default) are written as one MCAP message, column-wise, with their positions in the run's single
  sequence of bus records (see :mod:`motesim.trace.schema`); the columns a publisher hands over with
  ``Topic.publish_many`` (one frame's receptions) are stored as they are, without a record object per reception.
  The reader merges the topics back into publication order and gives the records back one by one.
* **Time.** A batch's log time is its first record's simulated time in nanoseconds (``ticks // 10``), its publish
  time its last record's; every record keeps its own time. The messages of a window are written in log-time order
  (a topic's batch before the Foxglove messages of the same instant). Nothing from the wall clock is written, so one
  seed and one command line give the same file, byte for byte.
* **Crash safety.** Chunks are small (256 KiB before compression) and the file is flushed every simulated second
  (``flush_every``), so a run killed with SIGKILL leaves a file readable up to about the last simulated second
  (read back with :func:`motesim.trace.open_trace`).
* **Self-contained.** The seed, the command line, the motesim version, extra metadata (the scenario, ...) and the
  bytes of every input file are stored as MCAP metadata and attachments; ``close(metrics)`` adds the run's metrics.
"""

from __future__ import annotations

import atexit
import dataclasses
import hashlib
import json
import os
import platform
from pathlib import Path
from typing import IO, Any, Callable, Iterable, Mapping, Sequence

from mcap.writer import CompressionType, IndexType, Writer

from motesim import __version__
from motesim.events import TOPICS
from motesim.kernel.bus import Columns
from motesim.trace import foxglove as fx
from motesim.trace.schema import (
    LAYOUT_COLUMNS,
    MESSAGE_ENCODING,
    SCHEMA_ENCODING,
    BatchCodec,
    batch_schema,
    dumps,
    schema_name,
)

PROFILE = "motesim"
FORMAT = "motesim-trace/1"
FIELD_TOPIC = "motesim.field"
HOPCOUNT_NAMES = ("hopcount", "hop_count")
MAX_BATCH = 32768
MAX_PATH_POSES = 1000
DEFAULT_CHUNK_SIZE = 256 * 1024
TICKS_PER_NS = 10

FIELD_SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "motesim.Field",
    "description": "The motes of the run (ids, start positions in feet, tags) and the world around them, written once "
                   "when the simulation starts (and again if the world is set later).",
    "type": "object",
    "properties": {
        "time": {"type": "integer"},
        "ids": {"type": "array", "items": {"type": "integer"}},
        "x": {"type": "array", "items": {"type": "number"}},
        "y": {"type": "array", "items": {"type": "number"}},
        "tags": {"type": "array", "items": {"type": "object"}},
        "world": {"anyOf": [{"type": "object"}, {"type": "null"}]},
    },
    "required": ["time", "ids", "x", "y", "tags", "world"],
    "additionalProperties": False,
}


def compression_available() -> str:
    """``zstd`` when the ``zstandard`` package is installed, else ``none``."""
    try:
        import zstandard  # noqa: F401
    except ImportError:
        return "none"
    return "zstd"


def describe_world(world: Any) -> dict[str, Any] | None:
    """A JSON-friendly world description: ``world.describe()`` for a :class:`motesim.world.World`, a mapping as is."""
    if world is None:
        return None
    if isinstance(world, Mapping):
        return json.loads(dumps(dict(world)))
    describe = getattr(world, "describe", None)
    if callable(describe):
        return json.loads(dumps(describe()))
    raise TypeError(f"cannot describe a world of type {type(world).__name__}")


@dataclasses.dataclass
class _Channel:
    id: int
    codec: BatchCodec | None
    sequence: int = 0


class _Pending:
    """One channel's records in the current window: parts (lists of records, or encoded columns), their positions
    in the run's sequence of bus records, the first and last record's time."""

    __slots__ = ("tap", "type", "channel", "parts", "n", "at", "first", "last", "timed")

    def __init__(self, tap: "_Tap", record_type: type, channel: _Channel, t: int, timed: bool) -> None:
        self.tap = tap
        self.type = record_type
        self.channel = channel
        self.parts: list[Any] = []
        self.n = 0
        self.at: list[list[int]] = []
        self.first = t
        self.last = t
        self.timed = timed


class _Tap:
    """The recorder's listener on one topic (``record`` for single records, ``columns`` for ``publish_many``)."""

    __slots__ = ("recorder", "kernel", "name", "visual", "pending", "omit_noise")

    def __init__(self, recorder: "Recorder", name: str) -> None:
        self.recorder = recorder
        self.kernel = recorder._kernel
        self.name = name
        self.visual: Callable[[Any], None] | None = recorder._visual.get(name)
        self.pending: _Pending | None = None
        self.omit_noise = recorder.omit_noise and name == "radio.rx"

    def record(self, record: Any) -> None:
        recorder = self.recorder
        now = self.kernel.now
        if now >= recorder._window_end:
            recorder._next_window(now)
        if recorder._closed:
            return
        if self.omit_noise and getattr(record, "outcome", None) == "noise":
            recorder.omitted["radio.rx noise"] = recorder.omitted.get("radio.rx noise", 0) + 1
            return
        try:
            t = record.time
            timed = type(t) is int
        except AttributeError:
            timed = False
        if not timed:
            t = now
        pending = self.pending
        if pending is None or pending.type is not type(record) or (not timed and t != pending.first):
            pending = recorder._open(self, type(record), t, timed)
        index = recorder._index
        recorder._index = index + 1
        at = pending.at
        if at and at[-1][0] + at[-1][1] == index:
            at[-1][1] += 1
        else:
            at.append([index, 1])
        parts = pending.parts
        if parts and type(parts[-1]) is list:
            parts[-1].append(record)
        else:
            parts.append([record])
        pending.n += 1
        pending.last = t
        if pending.n >= MAX_BATCH:
            recorder._finish(pending)
        if self.visual is not None:
            self.visual(record)

    def columns(self, columns: Columns) -> None:
        """The records of one ``Topic.publish_many``: kept encoded column-wise, positions taken as one run."""
        if not isinstance(columns, Columns) or self.visual is not None:
            for record in columns:
                self.record(record)
            return
        recorder = self.recorder
        if self.omit_noise:
            columns = recorder._drop_noise(columns)
        n = columns.n
        if not n:
            return
        now = self.kernel.now
        if now >= recorder._window_end:
            recorder._next_window(now)
        if recorder._closed:
            return
        same, each = columns.same, columns.each
        t = same.get("time", now)
        timed = type(t) is int and "time" in same
        if not timed:
            times = each.get("time")
            timed = times is not None and all(type(v) is int for v in times)
            t = times[0] if timed else now  # type: ignore[index]
        pending = self.pending
        if pending is None or pending.type is not columns.record_type or (not timed and t != pending.first) \
                or pending.n + n > MAX_BATCH:
            pending = recorder._open(self, columns.record_type, t, timed)
        pending.at.append([recorder._index, n])
        recorder._index += n
        pending.parts.append(pending.channel.codec.prepare(columns))  # type: ignore[union-attr]
        pending.n += n
        pending.last = t if "time" not in each else each["time"][-1]


class Recorder:
    """Records one simulation into one MCAP file. See the module docstring; use :meth:`close` (or ``with``)."""

    def __init__(self, sim: Any, path: str | os.PathLike[str], *, argv: Sequence[str] | None = None,
                 inputs: Iterable[str | os.PathLike[str]] = (), metadata: Mapping[str, Any] | None = None,
                 world: Any = None, omit_noise: bool = False, flush_every: float = 1.0, window: float = 0.25,
                 chunk_size: int = DEFAULT_CHUNK_SIZE, compression: str | None = None) -> None:
        if flush_every <= 0:
            raise ValueError(f"flush_every must be positive, got {flush_every!r}")
        if window <= 0:
            raise ValueError(f"window must be positive, got {window!r}")
        self.sim = sim
        self.path = Path(path)
        self._kernel = sim.kernel
        self.argv = [str(a) for a in (argv or ())]
        self.omit_noise = bool(omit_noise)
        self.compression = compression or compression_available()
        kinds = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
        if self.compression not in kinds:
            raise ValueError(f"compression must be zstd, lz4 or none, got {self.compression!r}")
        self._flush_period = max(1, round(flush_every * 10**10))
        self._next_flush = self._flush_period
        self._window = min(max(1, round(window * 10**10)), self._flush_period)
        self._window_end = self._window
        self._file: IO[bytes] = open(self.path, "wb")
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=kinds[self.compression],
                              index_types=IndexType.ALL, use_chunking=True)
        self._closed = False
        self._channels: dict[tuple[str, type], _Channel] = {}
        self._schemas: dict[str, int] = {}
        self._fx_channels: dict[str, int] = {}
        self._fx_sequence: dict[int, int] = {}
        self.records = 0
        self.messages = 0
        self.omitted: dict[str, int] = {}
        # the window being gathered: open batches by (topic, record type), and finished messages waiting to be
        # written in time order as (log ns, 0 for a batch / 1 for a visual message, order, channel, data, publish ns)
        self._index = 0
        self._pending: dict[int, _Pending] = {}  # the open batches, by id
        self._ready: list[tuple[int, int, int, int, Any, int]] = []
        self._visual_order = 0
        self._scene_time = -1
        self._scene_entities: dict[int, str] = {}
        # what the visual topics need to know
        self._world = describe_world(world if world is not None else getattr(sim, "world", None))
        self._field_written = False
        self._xy: dict[int, tuple[float, float]] = {}
        self._hop: dict[int, Any] = {}
        self._parent: dict[int, int | None] = {}
        self._children: dict[int, set[int]] = {}
        self._on: dict[int, bool] = {}
        self._look: dict[int, tuple[Any, ...]] = {}
        self._moving: set[int] = set()
        self._paths: dict[int, list[tuple[float, float, float]]] = {}
        self._visual: dict[str, Callable[[Any], None]] = {
            "mote.state": self._on_state, "mote.power": self._on_power, "mote.moved": self._on_moved,
            "mote.dbg": self._on_dbg,
        }

        self._writer.start(profile=PROFILE, library=f"motesim {__version__}")
        self._write_header(metadata or {}, [Path(p) for p in inputs])
        for name, info in TOPICS.items():
            self._channel(name, info.record_type)
        self._fx_channel(FIELD_TOPIC, "motesim.Field", dumps(FIELD_SCHEMA))
        self._fx_channel(fx.SCENE_TOPIC, "foxglove.SceneUpdate")
        self._fx_channel(fx.LOG_TOPIC, "foxglove.Log")
        self._unsubscribe = sim.bus.subscribe_each(self._tap)
        atexit.register(self._flush_at_exit)

    # -- header --------------------------------------------------------------------------------------------
    def _write_header(self, extra: Mapping[str, Any], inputs: list[Path]) -> None:
        sim = self.sim
        profile = getattr(getattr(sim, "profile", None), "name", "")
        run = {
            "format": FORMAT,
            "motesim_version": __version__,
            "python": platform.python_version(),
            "seed": str(getattr(self._kernel, "seed", "")),
            "argv": json.dumps(self.argv),
            "command": self.argv[0] if self.argv else "",
            "radio_profile": str(profile),
            "channel_model": type(getattr(sim, "channel", None)).__name__,
            "omit_noise": json.dumps(self.omit_noise),
            "flush_every_ticks": str(self._flush_period),
        }
        run["window_ticks"] = str(self._window)
        self._writer.add_metadata("motesim.run", run)
        if extra:
            self._writer.add_metadata("motesim.extra", {str(k): dumps(v).decode() for k, v in extra.items()})
        files = []
        names = _attachment_names(inputs)
        for given, rel in zip(inputs, names):
            data = given.read_bytes()
            name = f"input/{rel}"
            try:
                data.decode("utf-8")
                media = "text/plain"
            except UnicodeDecodeError:
                media = "application/octet-stream"
            self._writer.add_attachment(create_time=0, log_time=0, name=name, media_type=media, data=data)
            files.append({"name": name, "given": str(given), "argv_index": _argv_positions(self.argv, given),
                          "sha256": hashlib.sha256(data).hexdigest(), "size": len(data)})
        self._writer.add_metadata("motesim.inputs", {"files": json.dumps(files)})

    # -- channels ------------------------------------------------------------------------------------------
    def _schema_id(self, name: str, data: bytes) -> int:
        sid = self._schemas.get(name)
        if sid is None:
            sid = self._writer.register_schema(name=name, encoding=SCHEMA_ENCODING, data=data)
            self._schemas[name] = sid
        return sid

    def _channel(self, topic: str, record_type: type | None) -> _Channel:
        key = (topic, record_type)
        channel = self._channels.get(key)  # type: ignore[arg-type]
        if channel is not None:
            return channel
        if record_type is None:
            record_type = dict
        info = TOPICS.get(topic)
        description = info.description if info is not None and info.record_type is record_type else ""
        schema = batch_schema(record_type, topic, description)
        sid = self._schema_id(schema_name(record_type), dumps(schema))
        cid = self._writer.register_channel(topic=topic, message_encoding=MESSAGE_ENCODING, schema_id=sid,
                                            metadata={"layout": LAYOUT_COLUMNS, "record_type": schema_name(record_type),
                                                      "description": description})
        channel = _Channel(cid, BatchCodec(record_type))
        self._channels[key] = channel  # type: ignore[index]
        return channel

    def _fx_channel(self, topic: str, schema: str, data: bytes | None = None) -> int:
        cid = self._fx_channels.get(topic)
        if cid is None:
            sid = self._schema_id(schema, data if data is not None else fx.schema_text(schema))
            cid = self._writer.register_channel(topic=topic, message_encoding=MESSAGE_ENCODING, schema_id=sid,
                                                metadata={})
            self._fx_channels[topic] = cid
            self._fx_sequence[cid] = 0
        return cid

    # -- recording -----------------------------------------------------------------------------------------
    def _tap(self, topic: Any) -> tuple[Callable[[Any], None], Callable[[Columns], None]]:
        tap = _Tap(self, topic.name)
        return tap.record, tap.columns

    def _drop_noise(self, columns: Columns) -> Columns:
        """``columns`` without its receptions of outcome noise (counted in :attr:`omitted`)."""
        outcome = columns.each.get("outcome")
        if outcome is None:
            keep: list[int] = [] if columns.same.get("outcome") == "noise" else list(range(columns.n))
        else:
            keep = [i for i, value in enumerate(outcome) if value != "noise"]
        if len(keep) == columns.n:
            return columns
        self.omitted["radio.rx noise"] = self.omitted.get("radio.rx noise", 0) + columns.n - len(keep)
        return columns.select(keep)

    def _open(self, tap: _Tap, record_type: type, t: int, timed: bool) -> _Pending:
        """A new batch for the tap's topic and ``record_type`` (the tap's open one, if any, is finished first)."""
        if tap.pending is not None:
            self._finish(tap.pending)
        if not self._field_written:
            self._write_field(t)
        channel = self._channels.get((tap.name, record_type))
        if channel is None:
            channel = self._channel(tap.name, record_type)
        pending = tap.pending = _Pending(tap, record_type, channel, t, timed)
        self._pending[id(pending)] = pending
        return pending

    def _finish(self, pending: _Pending) -> None:
        """Encode an open batch into the window's finished messages."""
        del self._pending[id(pending)]
        if pending.tap.pending is pending:
            pending.tap.pending = None
        channel = pending.channel
        data = channel.codec.encode_parts(pending.parts, pending.n, pending.at)  # type: ignore[union-attr]
        first = max(0, pending.first) // TICKS_PER_NS
        last = max(first, max(0, pending.last) // TICKS_PER_NS)
        self._ready.append((first, 0, pending.at[0][0], channel.id, data, last))
        self.records += pending.n

    def _next_window(self, now: int) -> None:
        """The window ended: write it; flush the file when a flush period ended too."""
        self._write_window()
        if now >= self._next_flush:
            self._writer.flush()
            self._next_flush = (now // self._flush_period + 1) * self._flush_period
        self._window_end = (now // self._window + 1) * self._window

    def _write_window(self) -> None:
        """Finish every open batch and write the window's messages in (log time, batch before visual) order."""
        self._flush_scene()
        for pending in list(self._pending.values()):
            self._finish(pending)
        ready, self._ready = self._ready, []
        ready.sort(key=lambda item: item[:3])
        writer = self._writer
        sequence = self._fx_sequence
        channels = {channel.id: channel for channel in self._channels.values()}
        for log_ns, _, _, cid, data, publish_ns in ready:
            channel = channels.get(cid)
            if channel is not None:
                seq = channel.sequence
                channel.sequence = seq + 1
            else:
                seq = sequence[cid]
                sequence[cid] = seq + 1
            writer.add_message(cid, log_ns, data, publish_ns, seq)
        self.messages += len(ready)

    def _emit(self, topic: str, schema: str, ticks: int, message: dict[str, Any] | bytes) -> None:
        """Queue one Foxglove (or field) message for the window, after the bus records of its instant."""
        ns = max(0, ticks) // TICKS_PER_NS
        data = message if isinstance(message, bytes) else dumps(message)
        self._ready.append((ns, 1, self._visual_order, self._fx_channel(topic, schema), data, ns))
        self._visual_order += 1

    # -- visual topics -------------------------------------------------------------------------------------
    def set_world(self, world: Any) -> None:
        """Obstacles, fires and walls to draw (a :class:`motesim.world.World` or its ``describe()`` dictionary)."""
        self._world = describe_world(world)
        if self._field_written:
            self._write_field(self._kernel.now)

    def _positions(self) -> dict[int, tuple[float, float]]:
        sim = self.sim
        motes = list(sim)
        positions = getattr(sim, "positions", None)
        out = {}
        for mote in motes:
            if positions is not None and len(positions) == len(motes):
                out[mote.id] = (float(positions[mote.index, 0]), float(positions[mote.index, 1]))
            else:
                xy = getattr(mote, "_start_xy", (0.0, 0.0))
                out[mote.id] = (float(xy[0]), float(xy[1]))
        return out

    def _write_field(self, t: int) -> None:
        self._flush_scene()
        first = not self._field_written
        self._field_written = True
        if first:
            self._xy = self._positions()
        ids = sorted(self._xy)
        tags = []
        for node in ids:
            mote = self.sim.motes.get(node) if hasattr(self.sim, "motes") else None
            tags.append(json.loads(dumps(dict(getattr(mote, "tags", {}) or {}))))
        field = {"time": t, "ids": ids, "x": [self._xy[i][0] for i in ids], "y": [self._xy[i][1] for i in ids],
                 "tags": tags, "world": self._world}
        self._emit(FIELD_TOPIC, "motesim.Field", t, field)
        entities = [dumps(e).decode("ascii") for e in fx.world_entities(t, self._world)]
        if first:
            entities = [self._mote_json(t, i) for i in ids] + entities  # type: ignore[misc]
        self._emit(fx.SCENE_TOPIC, "foxglove.SceneUpdate", t, fx.scene_update_json(entities))

    def _mote_json(self, t: int, mote: int, force: bool = True) -> str | None:
        """The mote's scene entity, or None when it would look as it did last time (and ``force`` is False)."""
        x, y = self._xy.get(mote, (0.0, 0.0))
        parent = self._parent.get(mote)
        parent_xy = self._xy.get(parent) if parent is not None else None
        hop = self._hop.get(mote)
        on = self._on.get(mote, True)
        moving = mote in self._moving
        label = hop if isinstance(hop, int) and not isinstance(hop, bool) and 0 <= hop < fx.INFINITY else None
        look = (x, y, label, parent_xy, on, moving)
        if not force and self._look.get(mote) == look:
            return None
        self._look[mote] = look
        return fx.mote_entity_json(t, mote, x, y, hop, parent_xy, on, moving)

    def _scene(self, t: int, motes: Iterable[int]) -> None:
        """Redraw ``motes`` at ``t``: the changes of one instant go out as one SceneUpdate (latest look wins)."""
        if not self._field_written:
            return
        if t != self._scene_time:
            self._flush_scene()
            self._scene_time = t
        changed = self._scene_entities
        for mote in motes:
            entity = self._mote_json(t, mote, force=False)
            if entity is not None:
                changed[mote] = entity

    def _flush_scene(self) -> None:
        """Emit the SceneUpdate of the instant gathered by :meth:`_scene`, if any."""
        if self._scene_entities:
            entities, self._scene_entities = self._scene_entities, {}
            self._emit(fx.SCENE_TOPIC, "foxglove.SceneUpdate", self._scene_time,
                       fx.scene_update_json(entities.values()))

    def _on_state(self, record: Any) -> None:
        if getattr(record, "name", None) not in HOPCOUNT_NAMES:
            return
        mote = record.mote
        old = self._parent.get(mote)
        if old is not None:
            self._children.get(old, set()).discard(mote)
        parent = record.parent if record.parent != mote else None
        self._hop[mote] = record.value
        self._parent[mote] = parent
        if parent is not None:
            self._children.setdefault(parent, set()).add(mote)
        self._scene(record.time, [mote])

    def _on_power(self, record: Any) -> None:
        self._on[record.mote] = bool(record.on)
        self._scene(record.time, [record.mote])

    def _on_moved(self, record: Any) -> None:
        mote = record.mote
        self._moving.add(mote)
        self._xy[mote] = (float(record.x), float(record.y))
        heading = float(getattr(record, "heading", 0.0) or 0.0)
        self._scene(record.time, [mote] + sorted(self._children.get(mote, ())))
        self._emit(fx.pose_topic(mote), "foxglove.PoseInFrame", record.time,
                   fx.pose_in_frame(record.time, record.x, record.y, heading))
        path = self._paths.setdefault(mote, [])
        path.append((float(record.x), float(record.y), heading))
        if len(path) > MAX_PATH_POSES:
            del path[0]
        self._emit(fx.path_topic(mote), "foxglove.PosesInFrame", record.time, fx.poses_in_frame(record.time, path))

    def _on_dbg(self, record: Any) -> None:
        self._emit(fx.LOG_TOPIC, "foxglove.Log", record.time, fx.log(record.time, record.mote, record.channel,
                                                                      record.text))

    # -- ending --------------------------------------------------------------------------------------------
    def flush(self) -> None:
        """Write out everything gathered so far and flush the file (a chunk boundary)."""
        if self._closed:
            return
        self._write_window()
        self._writer.flush()

    def _flush_at_exit(self) -> None:
        try:
            self.flush()
        except Exception:  # the interpreter is going down: leave what is on disk
            pass

    def close(self, metrics: Mapping[str, Any] | None = None) -> None:
        """Stop recording, store ``metrics`` (the run's final figures) and finish the file with its summary."""
        if self._closed:
            return
        self._unsubscribe()
        if not self._field_written:
            self._write_field(self._kernel.now)
        self._write_window()
        self._closed = True
        atexit.unregister(self._flush_at_exit)
        self._writer.flush()  # the last chunk before the closing metadata, so the file reads in time order
        if metrics is not None:
            self._writer.add_metadata("motesim.metrics", {str(k): dumps(v).decode() for k, v in metrics.items()})
        end = {"time": str(self._kernel.now), "records": str(self.records), "messages": str(self.messages),
               "omitted": json.dumps(self.omitted)}
        sim_meta = getattr(self.sim, "metadata", None)
        if sim_meta:
            end["sim_metadata"] = dumps(sim_meta).decode()
        self._writer.add_metadata("motesim.end", end)
        self._writer.finish()
        self._file.close()

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else "recording"
        return f"Recorder({str(self.path)!r}, {self.records} records, {state})"


def _attachment_names(inputs: Sequence[Path]) -> list[str]:
    """Relative names for the input files: relative to the working directory for files under it, else to the
    deepest folder the other files share (so files that refer to each other keep their relative layout)."""
    for given in inputs:
        if not given.is_file():
            raise FileNotFoundError(f"trace input {given} is not a file")
    cwd = Path.cwd().resolve()
    resolved = [p.resolve() for p in inputs]
    outside = [p.parent for p in resolved if not p.is_relative_to(cwd)]
    common = Path(os.path.commonpath([str(p) for p in outside])) if outside else cwd
    names: list[str] = []
    for path in resolved:
        rel = path.relative_to(cwd) if path.is_relative_to(cwd) else path.relative_to(common)
        name = rel.as_posix()
        while name in names:  # two inputs at one relative name (different roots): keep both
            name = f"_{name}"
        names.append(name)
    return names


def _argv_positions(argv: Sequence[str], path: Path) -> list[list[Any]]:
    """Where ``path`` appears in ``argv``: ``[index, prefix]`` pairs (prefix ``"--opt="`` for the ``=`` form)."""
    out: list[list[Any]] = []
    try:
        target = path.resolve()
    except OSError:
        return out
    for index, arg in enumerate(argv):
        candidates = [("", arg)]
        if arg.startswith("-") and "=" in arg:
            opt, value = arg.split("=", 1)
            candidates.append((opt + "=", value))
        for prefix, value in candidates:
            if not value or value.startswith("-") and not prefix:
                continue
            try:
                if Path(value).resolve() == target:
                    out.append([index, prefix])
                    break
            except OSError:
                continue
    return out

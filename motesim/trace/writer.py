"""The trace writer: turns the recorder's windows of bus records into an MCAP file, in a process of its own.

The :class:`~motesim.trace.recorder.Recorder` sits on the event bus and only gathers: per topic and window of
simulated time, the records (as tuples of field values) or the columns a publisher handed over, and their positions.
Everything costly happens here: JSON encoding (:class:`~motesim.trace.schema.BatchCodec`), the Foxglove topics
derived from the records (the field's :class:`foxglove.SceneUpdate`, poses, paths, logs), ordering, compression
and writing. By default the writer runs in a process of its own (:class:`BackgroundLink`), so on a machine with a
second core tracing costs the simulation little more than the gathering; :class:`InlineLink` runs it in the
caller's process instead. Either way the writer sees the same jobs, so the file is the same, byte for byte.

Jobs are tuples of plain values (``("window", now, batches)``, ...) passed through :mod:`marshal`: the recorder's
own data, between two processes of the same program, and never anything read from a file.
"""

from __future__ import annotations

import collections
import json
import marshal
import os
import select
import subprocess
import sys
import threading
import types

try:
    import fcntl
except ImportError:  # not on Windows
    pass
from dataclasses import dataclass
from typing import IO, Any, Callable, Iterable, Literal, overload

from mcap.writer import CompressionType, IndexType, Writer

from motesim.safeio import open_stream

from motesim.errors import MotesimError
from motesim.trace import foxglove as fx
from motesim.trace.schema import (
    LAYOUT_COLUMNS,
    MESSAGE_ENCODING,
    SCHEMA_ENCODING,
    BatchCodec,
    dumps,
    expand_positions,
)

FIELD_TOPIC = "motesim.field"
HOPCOUNT_NAMES = ("hopcount", "hop_count")
MAX_PATH_POSES = 1000
TICKS_PER_NS = 10
PIPE_SIZE = 1 << 20  # the pipe's buffer asked for (Linux's default ceiling for unprivileged processes)
COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}


class TraceWriteError(MotesimError, RuntimeError):
    """The trace writer failed (its message says why, with the writer's traceback when it ran in a child)."""


@dataclass
class _McapChannel:
    """An MCAP channel as the writer knows it (the recorder's ``_Channel`` is its view of the same bus channel)."""

    id: int
    topic: str
    codec: BatchCodec
    names: tuple[str, ...]


class TraceWriter:
    """Carries out the recorder's jobs (see the module docstring) on one MCAP file."""

    def __init__(self, path: str, compression: str, chunk_size: int, flush_period: int) -> None:
        self._file: IO[bytes] = open_stream(path, what="trace")
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=COMPRESSION[compression],
                              index_types=IndexType.ALL, use_chunking=True)
        self._flush_period = flush_period
        self._next_flush = flush_period
        self._channels: dict[int, _McapChannel] = {}
        self._schemas: dict[str, int] = {}
        self._fx_channels: dict[str, int] = {}
        self._sequence: dict[int, int] = {}  # the next message sequence number of every MCAP channel, by id
        self.messages = 0
        self.records = 0
        self.omitted: dict[str, int] = {}
        self._omit_noise: set[str] = set()
        # the messages of the window being written: (log ns, 0 for a batch / 1 for a visual message, order,
        # channel id, data, publish ns)
        self._ready: list[tuple[int, int, int, int, bytes, int]] = []
        self._visual_order = 0
        self._scene_time = -1
        self._scene_entities: dict[int, str] = {}
        # what the visual topics need to know
        self._world: Any = None
        self._field: tuple[list[int], list[float], list[float], list[dict[str, Any]]] = ([], [], [], [])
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
            "mote.dbg": self._on_dbg, "robot.pose": self._on_robot_pose, "robot.guides": self._on_guides,
            "mote.energy": self._on_energy,
        }
        self._posed: set[int] = set()  # motes that publish robot.pose: their pose follows every motor increment
        self._steps: dict[int, int] = {}

    def handle(self, job: tuple[Any, ...]) -> Any:
        """Carry out one job; returns what the job answers (only ``close`` answers)."""
        return getattr(self, "job_" + job[0])(*job[1:])

    # -- jobs ----------------------------------------------------------------------------------------------
    def job_start(self, profile: str, library: str, metadata: list[tuple[str, dict[str, str]]],
                  attachments: list[tuple[str, str, bytes]], fx_channels: list[tuple[str, str, bytes | None]],
                  omit_noise: list[str]) -> None:
        """Open the file; ``omit_noise`` names the topics whose records of outcome ``noise`` are left out."""
        self._omit_noise = set(omit_noise)
        self._writer.start(profile=profile, library=library)
        for name, values in metadata:
            self._writer.add_metadata(name, values)
        for name, media, blob in attachments:
            self._writer.add_attachment(create_time=0, log_time=0, name=name, media_type=media, data=blob)
        for topic, schema, schema_data in fx_channels:
            self._fx_channel(topic, schema, schema_data)

    def job_channel(self, key: int, topic: str, schema_name: str, schema: bytes, description: str,
                    names: tuple[str, ...]) -> None:
        sid = self._schema_id(schema_name, schema)
        cid = self._writer.register_channel(topic=topic, message_encoding=MESSAGE_ENCODING, schema_id=sid,
                                            metadata={"layout": LAYOUT_COLUMNS, "record_type": schema_name,
                                                      "description": description})
        self._channels[key] = _McapChannel(cid, topic, BatchCodec.for_rows(names), tuple(names))

    def job_field(self, t: int, ids: list[int], x: list[float], y: list[float], tags: list[dict[str, Any]],
                  world: Any) -> None:
        """The motes' start positions and tags, and the world: the field message and the first scene."""
        self._world = world
        self._field = (ids, x, y, tags)
        self._xy = {node: (px, py) for node, px, py in zip(ids, x, y)}
        self._write_field(t)

    def job_world(self, t: int, world: Any) -> None:
        """A new world (obstacles, fires, walls): the field message again, and the world's entities redrawn."""
        self._world = world
        if self._field_written:
            self._write_field(t)

    def job_window(self, now: int, batches: list[tuple[Any, ...]]) -> None:
        """One window of batches ``(channel key, first ticks, last ticks, at, parts)``; ``now`` is the time the
        window was handed over at (the file is flushed when a flush period ended)."""
        visual_rows: list[tuple[int, Callable[[Any], None], Any]] = []
        for key, first, last, at, parts in batches:
            channel = self._channels[key]
            if channel.topic in self._omit_noise:
                at, parts = self._drop_noise(channel, at, parts)
                if not parts:
                    continue
            visual = self._visual.get(channel.topic)
            if visual is not None:
                positions = expand_positions(at)
                for position, row in zip(positions, _rows(parts, channel.names)):
                    visual_rows.append((position, visual, row))
            n = sum(_count(part) for part in parts)
            data = channel.codec.encode_parts(parts, n, at)
            self.records += n
            first_ns = max(0, first) // TICKS_PER_NS
            self._ready.append((first_ns, 0, at[0][0], channel.id, data, max(first_ns, max(0, last) // TICKS_PER_NS)))
        visual_rows.sort(key=lambda item: item[0])
        for _, visual, row in visual_rows:
            visual(types.SimpleNamespace(**row))
        self._write_window()
        if now >= self._next_flush:
            self._writer.flush()
            self._next_flush = (now // self._flush_period + 1) * self._flush_period

    def _drop_noise(self, channel: _McapChannel, at: list[list[int]],
                    parts: list[Any]) -> tuple[list[list[int]], list[Any]]:
        """A batch without its records of outcome ``noise`` (``--trace-omit-noise``), counted in :attr:`omitted`."""
        if "outcome" not in channel.names:
            return at, parts
        index = channel.names.index("outcome")
        positions = iter(expand_positions(at))
        kept_positions: list[int] = []
        kept_parts: list[Any] = []
        for part in parts:
            if part[0] == "r":
                rows = []
                for row in part[1]:
                    position = next(positions)
                    if row[index] != "noise":
                        rows.append(row)
                        kept_positions.append(position)
                if rows:
                    kept_parts.append(["r", rows])
                continue
            _, n, same, each = part
            mine = [next(positions) for _ in range(n)]
            outcome = each.get("outcome")
            if outcome is None:
                chosen = [] if same.get("outcome") == "noise" else list(range(n))
            else:
                chosen = [i for i, value in enumerate(outcome) if value != "noise"]
            if len(chosen) == n:
                kept_parts.append(part)
            elif chosen:
                kept_parts.append(("c", len(chosen), same, {name: [column[i] for i in chosen]
                                                            for name, column in each.items()}))
            kept_positions.extend(mine[i] for i in chosen)
        dropped = sum(_count(part) for part in parts) - len(kept_positions)
        if dropped:
            key = f"{channel.topic} noise"
            self.omitted[key] = self.omitted.get(key, 0) + dropped
        runs: list[list[int]] = []
        for position in kept_positions:
            if runs and runs[-1][0] + runs[-1][1] == position:
                runs[-1][1] += 1
            else:
                runs.append([position, 1])
        return runs, kept_parts

    def job_flush(self) -> None:
        self._write_window()
        self._writer.flush()

    def job_close(self, metadata: list[tuple[str, dict[str, str]]]) -> tuple[int, int, dict[str, int]]:
        """Finish the file with ``metadata`` (metrics, end figures, completed here); answers the numbers of
        messages and records written and what was left out."""
        self._write_window()
        self._writer.flush()  # the last chunk before the closing metadata, so the file reads in time order
        for name, data in metadata:
            if name == "motesim.end":
                data = dict(data, records=str(self.records), messages=str(self.messages),
                            omitted=json.dumps(self.omitted))
            self._writer.add_metadata(name, data)
        self._writer.finish()
        self._file.close()
        return self.messages, self.records, self.omitted

    def abandon(self) -> None:
        """The recorder went away without closing (it was killed): keep what was written, leave no footer."""
        try:
            self._write_window()
            self._writer.flush()
        finally:
            self._file.close()

    # -- channels ------------------------------------------------------------------------------------------
    def _schema_id(self, name: str, data: bytes) -> int:
        sid = self._schemas.get(name)
        if sid is None:
            sid = self._writer.register_schema(name=name, encoding=SCHEMA_ENCODING, data=data)
            self._schemas[name] = sid
        return sid

    def _fx_channel(self, topic: str, schema: str, data: bytes | None = None) -> int:
        cid = self._fx_channels.get(topic)
        if cid is None:
            if data is None:
                own = {"motesim.RobotStep": fx.STEP_SCHEMA, "motesim.Energy": fx.ENERGY_SCHEMA}.get(schema)
                data = json.dumps(own).encode() if own is not None else fx.schema_text(schema)
            sid = self._schema_id(schema, data)
            cid = self._writer.register_channel(topic=topic, message_encoding=MESSAGE_ENCODING, schema_id=sid,
                                                metadata={})
            self._fx_channels[topic] = cid
        return cid

    # -- writing -------------------------------------------------------------------------------------------
    def _write_window(self) -> None:
        """Write the window's messages in (log time, batch before visual) order."""
        self._flush_scene()
        ready, self._ready = self._ready, []
        ready.sort(key=lambda item: item[:3])
        writer = self._writer
        sequence = self._sequence
        for log_ns, _, _, cid, data, publish_ns in ready:
            seq = sequence.get(cid, 0)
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
    def _write_field(self, t: int) -> None:
        self._flush_scene()
        first = not self._field_written
        self._field_written = True
        ids, x, y, tags = self._field
        self._emit(FIELD_TOPIC, "motesim.Field", t, {"time": t, "ids": ids, "x": x, "y": y, "tags": tags,
                                                     "world": self._world})
        entities = [dumps(e).decode("ascii") for e in fx.world_entities(t, self._world)]
        if first:
            entities = [self._mote_json(t, i) for i in sorted(self._xy)] + entities
        self._emit(fx.SCENE_TOPIC, "foxglove.SceneUpdate", t, fx.scene_update_json(entities))

    @overload
    def _mote_json(self, t: int, mote: int, force: Literal[True] = True) -> str: ...

    @overload
    def _mote_json(self, t: int, mote: int, force: bool) -> str | None: ...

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
        path = self._paths.setdefault(mote, [])
        if mote not in self._posed:  # a robot's pose and path points come from its robot.pose records
            self._emit(fx.pose_topic(mote), "foxglove.PoseInFrame", record.time,
                       fx.pose_in_frame(record.time, record.x, record.y, heading))
            path.append((float(record.x), float(record.y), heading))
            if len(path) > MAX_PATH_POSES:
                del path[0]
        poses = fx.poses_in_frame(record.time, path)
        self._emit(fx.path_topic(mote), "foxglove.PosesInFrame", record.time, poses)
        if mote in self._posed:
            self._emit(fx.ROBOT_PATH_TOPIC, "foxglove.PosesInFrame", record.time, poses)

    def _on_robot_pose(self, record: Any) -> None:
        """The robot's pose after every motor increment, on its own pose topic and on ``/robot/pose``."""
        mote = record.mote
        self._posed.add(mote)
        x, y, heading = float(record.x), float(record.y), float(record.heading)
        message = fx.pose_in_frame(record.time, x, y, heading)
        self._emit(fx.pose_topic(mote), "foxglove.PoseInFrame", record.time, message)
        self._emit(fx.ROBOT_POSE_TOPIC, "foxglove.PoseInFrame", record.time, message)
        path = self._paths.setdefault(mote, [])
        path.append((x, y, heading))
        if len(path) > MAX_PATH_POSES:
            del path[0]

    def _on_guides(self, record: Any) -> None:
        """One ``/robot/step`` message per step: the robot's hop count and the number of guides it heard."""
        step = self._steps[record.mote] = self._steps.get(record.mote, 0) + 1
        self._emit(fx.ROBOT_STEP_TOPIC, "motesim.RobotStep", record.time,
                   fx.robot_step(record.time, record.mote, step, int(record.hopcount), len(record.guides or ())))

    def _on_energy(self, record: Any) -> None:
        """One ``/mote/<id>/energy`` message per ``mote.energy`` record."""
        self._emit(fx.energy_topic(record.mote), "motesim.Energy", record.time, fx.energy(record.time, record))

    def _on_dbg(self, record: Any) -> None:
        self._emit(fx.LOG_TOPIC, "foxglove.Log", record.time, fx.log(record.time, record.mote, record.channel,
                                                                      record.text))


def _count(part: tuple[Any, ...]) -> int:
    return len(part[1]) if part[0] == "r" else part[1]


def _rows(parts: list[tuple[Any, ...]], names: tuple[str, ...]) -> Iterable[dict[str, Any]]:
    """The records of a batch's parts as dictionaries."""
    for part in parts:
        if part[0] == "r":
            for row in part[1]:
                yield dict(zip(names, row))
        else:
            _, n, same, each = part
            columns = list(each.values())
            for i in range(n):
                row = dict(same)
                for name, column in zip(each, columns):
                    row[name] = column[i]
                yield row


# -- links ---------------------------------------------------------------------------------------------------
class InlineLink:
    """Runs the writer in this process (each job passed through marshal, as to a child, so the file is the same)."""

    def __init__(self, path: str, compression: str, chunk_size: int, flush_period: int) -> None:
        self._path = path
        self._writer = TraceWriter(path, compression, chunk_size, flush_period)

    def send(self, job: tuple[Any, ...], data: bytes | None = None) -> None:
        try:
            self._writer.handle(marshal.loads(data if data is not None else marshal.dumps(job)))
        except OSError as exc:
            raise TraceWriteError(_write_failure(self._path, exc)) from None

    def close(self, job: tuple[Any, ...]) -> Any:
        try:
            return self._writer.handle(marshal.loads(marshal.dumps(job)))
        except OSError as exc:
            raise TraceWriteError(_write_failure(self._path, exc)) from None

    def abandon(self) -> None:
        self._writer.abandon()


class BackgroundLink:
    """Runs the writer in a process of its own: a fresh interpreter (``motesim/trace/_writer_main.py``, which loads
    only the writer's modules, so it starts in a tenth of a second) rather than a fork of the simulation, whose
    memory would then be copied page by page as the simulation goes on writing it.

    Jobs go to the child's standard input, length-prefixed, written at once while the pipe has room (so a run that
    is killed has handed over everything up to its last window) and otherwise queued for a thread that waits for
    room, so the simulation never waits for the child to start or to catch up. The child answers ``close`` on its
    standard output."""

    def __init__(self, path: str, compression: str, chunk_size: int, flush_period: int) -> None:
        command = [sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "_writer_main.py"),
                   path, compression, str(chunk_size), str(flush_period)]
        self._process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         stderr=subprocess.PIPE, env=_child_environment())
        stdin = self._process.stdin
        assert stdin is not None
        self._fd = stdin.fileno()
        try:
            fcntl.fcntl(self._fd, getattr(fcntl, "F_SETPIPE_SZ", 1031), PIPE_SIZE)  # room for a busy window
        except (OSError, NameError):
            pass
        try:
            os.set_blocking(self._fd, False)
            self._queued = True
        except (OSError, AttributeError):  # no non-blocking pipes here: each job is written at once, waiting for room
            self._queued = False
        self._lock = threading.Lock()
        self._backlog: collections.deque[memoryview] = collections.deque()
        self._wake = threading.Event()
        self._closing = False
        self._broken: BaseException | None = None
        self._thread = threading.Thread(target=self._feed, name="motesim-trace-feed", daemon=True)
        if self._queued:
            self._thread.start()

    def send(self, job: tuple[Any, ...], data: bytes | None = None) -> None:
        if self._broken is not None:
            raise self._failure()
        data = data if data is not None else marshal.dumps(job)
        frame = memoryview(len(data).to_bytes(8, "little") + data)
        if not self._queued:
            try:
                stdin = self._process.stdin
                assert stdin is not None
                stdin.write(frame)
                stdin.flush()
            except (BrokenPipeError, OSError) as exc:
                self._broken = exc
                raise self._failure() from None
            return
        with self._lock:  # _failure() takes the lock (through _drain), so it is raised after the lock is released
            if not self._backlog:
                try:
                    written = os.write(self._fd, frame)
                except BlockingIOError:
                    written = 0
                except OSError as exc:
                    self._broken = exc
                    written = -1
                if written == len(frame):
                    return
                if written >= 0:
                    frame = frame[written:]
            if self._broken is None:
                self._backlog.append(frame)
                self._wake.set()
        if self._broken is not None:
            raise self._failure() from None

    def _feed(self) -> None:
        """The thread: write the backlog as the pipe makes room, until closing with nothing left."""
        backlog = self._backlog
        try:
            while True:
                self._wake.wait()
                with self._lock:
                    if not backlog:
                        self._wake.clear()
                        if self._closing:
                            return
                        continue
                select.select([], [self._fd], [])
                with self._lock:
                    try:
                        written = os.write(self._fd, backlog[0])
                    except BlockingIOError:
                        continue
                    if written == len(backlog[0]):
                        backlog.popleft()
                    else:
                        backlog[0] = backlog[0][written:]
        except OSError as exc:
            self._broken = exc

    def close(self, job: tuple[Any, ...]) -> Any:
        self.send(job)
        self._drain()
        out, err = self._process.communicate()
        size = int.from_bytes(out[:8], "little") if len(out) >= 8 else -1
        if self._process.returncode != 0 or size < 0 or len(out) < 8 + size:
            raise self._failure(err)
        status, value = marshal.loads(out[8:8 + size])
        if status != "ok":
            raise TraceWriteError(f"the trace writer failed:\n{value}")
        return value

    def abandon(self) -> None:
        self._drain()
        self._process.communicate()

    def _drain(self) -> None:
        """Hand everything queued to the child and close its input."""
        if self._thread.is_alive():
            with self._lock:
                self._closing = True
                self._wake.set()
            self._thread.join()
        stdin, self._process.stdin = self._process.stdin, None  # communicate() must not write to it
        if stdin is not None:
            try:
                stdin.close()
            except OSError:
                pass

    def _failure(self, err: bytes | None = None) -> TraceWriteError:
        if err is None:
            self._drain()
            _, err = self._process.communicate()
        text = (err or b"").decode("utf-8", "replace").strip()
        if text.startswith("cannot write the trace") and "\n" not in text:
            return TraceWriteError(text)
        return TraceWriteError(f"the trace writer failed (exit status {self._process.returncode})"
                               + (f":\n{text}" if text else ""))


def _child_environment() -> dict[str, str]:
    """The environment of the writer process: this one, with the folder holding the motesim package on the path."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    paths = [root] + [p for p in sys.path if p and os.path.isdir(p)]
    return dict(os.environ, PYTHONPATH=os.pathsep.join(dict.fromkeys(paths)))


def serve(path: str, compression: str, chunk_size: int, flush_period: int) -> int:
    """The writer process's loop: carry out the jobs read from standard input until ``close`` (answered on standard
    output), or until the input ends (the recorder went away: keep what was written, leave no footer)."""
    try:
        return _serve(path, compression, chunk_size, flush_period)
    except OSError as exc:  # disk full, file gone: one line for the recorder to pass on, not a traceback
        print(_write_failure(path, exc), file=sys.stderr)
        return 1


def _write_failure(path: str, exc: OSError) -> str:
    return (f"cannot write the trace {path}: {exc.strerror or exc}; the run was stopped (what reached the file is "
            "readable with motesim replay)")


def _serve(path: str, compression: str, chunk_size: int, flush_period: int) -> int:
    source, sink = sys.stdin.buffer, sys.stdout.buffer
    writer = TraceWriter(path, compression, chunk_size, flush_period)
    while True:
        head = source.read(8)
        if len(head) < 8:
            writer.abandon()
            return 0
        job = marshal.loads(source.read(int.from_bytes(head, "little")))
        answer = writer.handle(job)
        if job[0] == "close":
            reply = marshal.dumps(("ok", answer))
            sink.write(len(reply).to_bytes(8, "little") + reply)
            sink.flush()
            return 0

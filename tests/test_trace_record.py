"""Recording: round trip, determinism, automatic topics, schemas, odd values, options and metadata."""

from __future__ import annotations

import dataclasses
import enum
import json
import math
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from motesim.firmware.wavefront import FloodAppC
from motesim.events import TOPICS, register_topic
from motesim.radio.channel import EmpiricalChannel
from motesim.simulation import Simulation
from motesim.topology import grid
from motesim.trace import Recorder, open_trace
from motesim.trace.recorder import FIELD_TOPIC
from motesim.trace.schema import BatchCodec, batch_schema
from motesim.trace.replay import is_visual


def flood_sim(side: int = 5, seed: int = 1) -> Simulation:
    """A small flood: ``side`` x ``side`` grid, owner 0 at 0.5 s."""
    sim = Simulation(seed=seed, channel=EmpiricalChannel(k=1.0), profile="mica")
    for node, x, y in grid(side, side):
        sim.add_mote(node, x, y, FloodAppC())
    sim.inject(0, "owner", at=0.5)
    return sim


def record_flood(path: Path, seed: int = 1, **options: Any) -> tuple[Recorder, list[tuple[str, Any]]]:
    """Record a small flood to ``path``; also return every bus record seen by a plain listener."""
    sim = flood_sim(seed=seed)
    seen: list[tuple[str, Any]] = []
    sim.bus.subscribe_all(lambda name, record: seen.append((name, record)))
    recorder = Recorder(sim, path, argv=["test"], **options)
    sim.run(6.0)
    recorder.close(metrics={"coverage": 1.0})
    return recorder, seen


def test_round_trip_gives_back_every_record(tmp_path: Path) -> None:
    """Every record published on the bus comes back from the trace, in order, with the same field values."""
    _, seen = record_flood(tmp_path / "t.mcap")
    trace = open_trace(tmp_path / "t.mcap")
    events = [e for e in trace.events() if not is_visual(e.topic)]
    assert len(events) == len(seen) > 1000
    for event, (name, record) in zip(events, seen):
        assert event.topic == name
        assert event.data == dataclasses.asdict(record)
        assert event.record() == record
        assert event.log_time == record.time // 10


def test_same_seed_gives_the_same_bytes(tmp_path: Path) -> None:
    """Two recordings of one seed are identical byte for byte; another seed gives other messages."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    record_flood(tmp_path / "a" / "t.mcap")
    record_flood(tmp_path / "b" / "t.mcap")
    assert (tmp_path / "a" / "t.mcap").read_bytes() == (tmp_path / "b" / "t.mcap").read_bytes()
    record_flood(tmp_path / "c.mcap", seed=2)
    one = [m.data for _, m in open_trace(tmp_path / "a" / "t.mcap").messages()]
    two = [m.data for _, m in open_trace(tmp_path / "c.mcap").messages()]
    assert one != two


@dataclasses.dataclass(frozen=True, slots=True)
class Gadget:
    """A record type a future source of events might publish."""

    time: int
    mote: int
    reading: float
    tags: tuple[str, ...] = ()


def test_registered_topic_is_recorded_with_no_change(tmp_path: Path) -> None:
    """A topic registered with register_topic, and one only ever published on the bus, are both recorded."""
    register_topic("test.gadget", Gadget, "a gadget reading")
    try:
        sim = flood_sim()
        recorder = Recorder(sim, tmp_path / "t.mcap", argv=["test"])
        gadget = sim.bus.topic("test.gadget", Gadget)
        loose = sim.bus.topic("test.loose")
        sim.call_at(1.0, lambda: gadget.publish(Gadget(sim.kernel.now, 3, 21.5, ("a", "b"))))
        sim.call_at(1.5, lambda: loose.publish(Gadget(sim.kernel.now, 4, -1.0)))
        sim.run(2.0)
        recorder.close()
    finally:
        TOPICS.pop("test.gadget", None)
    trace = open_trace(tmp_path / "t.mcap")
    got = list(trace.events(["test.gadget"]))
    assert [e.data for e in got] == [{"time": 10_000_000_000, "mote": 3, "reading": 21.5, "tags": ["a", "b"]}]
    channel = next(c for c in trace.channels.values() if c.topic == "test.gadget")
    assert channel.schema_name.endswith("Gadget") and "a gadget reading" in channel.schema["description"]
    assert [e["mote"] for e in trace.events(["test.loose"])] == [4]


def test_every_batch_validates_against_its_stored_schema(tmp_path: Path) -> None:
    """Each bus message is valid JSON for the jsonschema the trace stores for its channel."""
    record_flood(tmp_path / "t.mcap")
    trace = open_trace(tmp_path / "t.mcap")
    validators = {cid: jsonschema.Draft202012Validator(ch.schema) for cid, ch in trace.channels.items()
                  if ch.batched}
    checked, runs = 0, 0
    for channel, message in trace.messages():
        if channel.batched:
            batch = json.loads(message.data)
            validators[channel.id].validate(batch)
            checked += 1
            runs += bool(batch["runs"])
    assert checked >= 10 and runs >= 3  # the receptions' shared fields (time, sender) are stored as runs


class Colour(enum.Enum):
    RED = 1


@dataclasses.dataclass(frozen=True, slots=True)
class Odd:
    """A record with values JSON cannot hold directly."""

    time: int
    mote: int
    ratio: float
    blob: bytes
    value: Any = None


def test_odd_values_are_encoded_and_decoded(tmp_path: Path) -> None:
    """NaN and infinities, bytes, numpy scalars, sets, enums and nested dataclasses survive as documented."""
    sim = flood_sim(side=2)
    recorder = Recorder(sim, tmp_path / "t.mcap", argv=["test"])
    topic = sim.bus.topic("test.odd", Odd)
    values = [Odd(1, 0, math.nan, b"\x00\xff", {3, 1, 2}), Odd(1, 1, math.inf, b"", np.int64(7)),
              Odd(1, 2, -math.inf, b"a", Colour.RED), Odd(1, 3, 0.25, b"b", Gadget(1, 2, 3.0))]
    sim.call_at(0.1, lambda: [topic.publish(v) for v in values])
    sim.run(0.2)
    recorder.close()
    rows = [e.data for e in open_trace(tmp_path / "t.mcap").events(["test.odd"])]
    assert math.isnan(rows[0]["ratio"]) and rows[1]["ratio"] == math.inf and rows[2]["ratio"] == -math.inf
    assert [r["blob"] for r in rows] == [b"\x00\xff", b"", b"a", b"b"]
    assert rows[0]["value"] == [1, 2, 3] and rows[1]["value"] == 7 and rows[2]["value"] == "RED"
    assert rows[3]["value"] == {"time": 1, "mote": 2, "reading": 3.0, "tags": []}


def test_omit_noise_leaves_out_noise_and_counts_it(tmp_path: Path) -> None:
    """--trace-omit-noise drops radio.rx records of outcome noise and says how many were dropped."""
    _, seen = record_flood(tmp_path / "t.mcap", omit_noise=True)
    noise = sum(1 for name, r in seen if name == "radio.rx" and r.outcome == "noise")
    trace = open_trace(tmp_path / "t.mcap")
    outcomes = [e["outcome"] for e in trace.events(["radio.rx"])]
    assert noise > 0 and outcomes and "noise" not in outcomes
    assert json.loads(trace.meta("motesim.end")["omitted"]) == {"radio.rx noise": noise}
    assert trace.run["omit_noise"] == "true"


def test_trace_is_self_contained(tmp_path: Path) -> None:
    """Seed, command line, version, extra metadata, input files and final metrics are stored in the file."""
    rules = tmp_path / "rules" / "table1.rules"
    rules.parent.mkdir()
    rules.write_text("rule Initiate: on owner -> send(-1)\n")
    sim = flood_sim(seed=7)
    argv = ["flood", "--rules", str(rules), "--trace", "x.mcap"]
    recorder = Recorder(sim, tmp_path / "t.mcap", argv=argv, inputs=[rules],
                        metadata={"scenario": "[world]\nwidth = 100\n"})
    sim.run(1.0)
    recorder.close(metrics={"coverage": 0.5, "hops": [1, 2]})
    trace = open_trace(tmp_path / "t.mcap")
    assert trace.seed == "7" and trace.argv == argv and trace.version
    assert trace.extra == {"scenario": "[world]\nwidth = 100\n"}
    assert trace.metrics == {"coverage": 0.5, "hops": [1, 2]}
    (entry,) = trace.inputs
    assert entry["name"] == "input/table1.rules" and entry["argv_index"] == [[2, ""]]
    assert trace.attachment("input/table1.rules").data == rules.read_bytes()


def test_field_message_and_simulated_log_times(tmp_path: Path) -> None:
    """The field message lists every mote's start position; every log time is the record's ticks // 10."""
    record_flood(tmp_path / "t.mcap")
    trace = open_trace(tmp_path / "t.mcap")
    (field,) = list(trace.events([FIELD_TOPIC]))
    assert field["ids"] == list(range(25)) and field["x"][:2] == [5.0, 15.0]
    for event in trace.events(["radio.*", "mote.*"]):
        assert event.log_time == event["time"] // 10
    span = trace.span
    assert span is not None and 0 <= span[0] < span[1] <= 6.0


@dataclasses.dataclass(frozen=True, slots=True)
class Sample:
    """A record with typed and untyped fields for the property test."""

    time: int
    level: float
    label: str
    flag: bool
    blob: bytes
    extra: Any = None
    maybe: int | None = None


# untyped (Any) fields keep non-finite floats as the strings "NaN"/"Infinity" (only float-typed fields are
# converted back), so they are left out of the untyped values here
scalars = st.one_of(st.integers(-2**40, 2**40), st.booleans(), st.floats(allow_nan=False, allow_infinity=False),
                    st.text(max_size=5), st.none())
samples = st.builds(Sample, time=st.integers(0, 2**62), level=st.floats(allow_nan=False),
                    label=st.sampled_from(["ok", "noise", "é"]), flag=st.booleans(), blob=st.binary(max_size=4),
                    extra=st.one_of(scalars, st.lists(scalars, max_size=3)), maybe=st.one_of(st.none(), st.integers()))


@settings(max_examples=150, deadline=None)
@given(st.lists(samples, min_size=1, max_size=8))
def test_batches_round_trip_exactly(records: list[Sample]) -> None:
    """Any batch of records decodes to the same values with the same types (bool vs int, -0.0, bytes)."""
    codec = BatchCodec(Sample)
    data = codec.encode(records)
    jsonschema.validate(json.loads(data), batch_schema(Sample))
    rows = codec.rows(data)
    assert len(rows) == len(records)
    for row, record in zip(rows, records):
        expected = dataclasses.asdict(record)
        assert row == expected
        assert [repr(v) for v in row.values()] == [repr(v) for v in expected.values()]


def test_background_and_inline_writers_give_the_same_file(tmp_path: Path) -> None:
    """The writer process and the in-process writer carry out the same jobs: the files are identical."""
    record_flood(tmp_path / "background.mcap", background=True)
    record_flood(tmp_path / "inline.mcap", background=False)
    assert (tmp_path / "background.mcap").read_bytes() == (tmp_path / "inline.mcap").read_bytes()


def test_time_range_reads_records_inside_a_batch_that_starts_earlier(tmp_path: Path) -> None:
    """A batch spans a window; events(start, end) gives exactly the records whose own time is in the range."""
    _, seen = record_flood(tmp_path / "t.mcap")
    trace = open_trace(tmp_path / "t.mcap")
    lo, hi = 0.9, 1.1  # inside one 0.25 s window's batch of radio.rx, which starts at or before 0.75 s
    got = [(e.topic, e.data) for e in trace.events(["radio.*"], start=lo, end=hi)]
    want = [(name, dataclasses.asdict(r)) for name, r in seen
            if name.startswith("radio.") and lo * 1e9 <= r.time // 10 <= hi * 1e9]
    assert got == want and len(got) > 50
    assert any(m.log_time < lo * 1e9 <= m.publish_time for _, m in trace.messages(["radio.rx"], lo, hi))


def test_columns_of_a_new_topic_are_recorded_as_records(tmp_path: Path) -> None:
    """Columns published on a topic nobody registered come back as one record each, with shared fields as runs."""
    from motesim.kernel import Columns

    sim = flood_sim(side=2)
    recorder = Recorder(sim, tmp_path / "t.mcap", argv=["test"])
    topic = sim.bus.topic("test.columns", Gadget)
    sim.call_at(0.1, lambda: topic.publish_many(Columns(Gadget, 2, {"time": sim.kernel.now, "tags": ()},
                                                        {"mote": [1, 2], "reading": [0.5, -0.0]})))
    sim.call_at(0.2, lambda: topic.publish_many(Columns(Gadget, 1, {"time": sim.kernel.now, "mote": 3,
                                                                    "reading": 7.0, "tags": ("x",)}, {})))
    sim.run(0.5)
    recorder.close()
    trace = open_trace(tmp_path / "t.mcap")
    rows = [e.data for e in trace.events(["test.columns"])]
    assert rows == [{"time": 1_000_000_000, "mote": 1, "reading": 0.5, "tags": []},
                    {"time": 1_000_000_000, "mote": 2, "reading": -0.0, "tags": []},
                    {"time": 2_000_000_000, "mote": 3, "reading": 7.0, "tags": ["x"]}]
    assert math.copysign(1.0, rows[1]["reading"]) == -1.0
    (message,) = [m for _, m in trace.messages(["test.columns"])]
    assert set(json.loads(message.data)["runs"]) == {"time", "tags"}


def test_a_failing_writer_is_reported(tmp_path: Path) -> None:
    """When the writer process fails (a window for a channel it never heard of), close raises with its traceback."""
    from motesim.trace.writer import TraceWriteError

    sim = flood_sim(side=2)
    recorder = Recorder(sim, tmp_path / "t.mcap", argv=["test"], background=True)
    recorder._link.send(("window", 0, [(12345, 0, 0, [[0, 1]], [["r", [(1,)]]])]))
    with pytest.raises(TraceWriteError, match="(?s)the trace writer failed.*KeyError: 12345"):
        recorder.close()


def test_omit_noise_also_drops_single_records_and_keeps_the_order_of_the_rest(tmp_path: Path) -> None:
    """Noise receptions published one by one are left out too; the others come back in publication order."""
    from motesim.events import PacketReception

    sim = flood_sim(side=2)
    recorder = Recorder(sim, tmp_path / "t.mcap", argv=["test"], omit_noise=True)
    rx = sim.bus.topic("radio.rx", PacketReception)
    leds = sim.bus.topic("test.marker")
    outcomes = ["ok", "noise", "crc", "noise", "ok"]

    def publish() -> None:
        for i, outcome in enumerate(outcomes):
            rx.publish(PacketReception(sim.kernel.now, i, 9, 33, outcome, 0.5 if outcome == "noise" else 0.01, 7))
            leds.publish(Gadget(sim.kernel.now, i, float(i)))

    sim.call_at(0.05, publish)
    sim.run(0.1)
    recorder.close()
    trace = open_trace(tmp_path / "t.mcap")
    got = [(e.topic, e["mote"]) for e in trace.events(["radio.rx", "test.marker"]) if e.ticks == 5 * 10**8]
    assert got == [("radio.rx", 0), ("test.marker", 0), ("test.marker", 1), ("radio.rx", 2), ("test.marker", 2),
                   ("test.marker", 3), ("radio.rx", 4), ("test.marker", 4)]
    assert recorder.omitted == {"radio.rx noise": 2}


def test_a_world_set_later_is_written_again_with_the_field(tmp_path: Path) -> None:
    """set_world during the run writes the field message again with the new world, and draws its obstacles."""
    sim = flood_sim(side=2)
    recorder = Recorder(sim, tmp_path / "t.mcap", argv=["test"])
    world = {"width": 40.0, "height": 40.0, "obstacles": [{"shape": "rect", "x0": 1.0, "y0": 1.0, "x1": 3.0, "y1": 4.0}]}
    sim.call_at(1.0, lambda: recorder.set_world(world))
    sim.run(2.0)
    recorder.close()
    trace = open_trace(tmp_path / "t.mcap")
    fields = list(trace.events([FIELD_TOPIC]))
    assert [f["world"] for f in fields] == [None, world] and fields[1]["ids"] == fields[0]["ids"]
    scenes = [e for e in trace.events(["/field"]) if e.log_time == 10**9]
    assert any(entity["id"].startswith("obstacle/") for scene in scenes for entity in scene["entities"])


def test_a_world_the_scene_cannot_draw_is_refused_at_once(tmp_path: Path) -> None:
    """A malformed world description is a ValueError when given (constructor or set_world), not a writer failure."""
    bad = {"obstacles": [{"shape": "rect", "x": 1.0, "y": 1.0}]}
    with pytest.raises(ValueError, match="world description cannot be drawn: KeyError: 'x0'"):
        Recorder(flood_sim(side=2), tmp_path / "a.mcap", argv=["test"], world=bad)
    recorder = Recorder(flood_sim(side=2), tmp_path / "b.mcap", argv=["test"])
    with pytest.raises(ValueError, match="cannot be drawn"):
        recorder.set_world(bad)
    recorder.close()
    assert open_trace(tmp_path / "b.mcap").complete

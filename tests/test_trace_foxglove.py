"""Foxglove visual topics: official schemas vendored, every visual message valid, field drawn as the run went."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest

from motesim.firmware.tinyos2 import BlinkAppC
from motesim.firmware.wavefront import FloodAppC
from motesim.radio.channel import EmpiricalChannel
from motesim.simulation import Simulation
from motesim.topology import grid
from motesim.trace import Recorder, open_trace
from motesim.trace import foxglove as fx
from motesim.trace.schema import dumps
from motesim.world import World

SCHEMAS = Path(fx.__file__).parent / "schemas"


def test_vendored_schemas_are_the_official_ones_with_a_source_note() -> None:
    """Each vendored file is Foxglove's generated schema of that name, and SOURCES.md names repository and licence."""
    for name in fx.FOXGLOVE_SCHEMAS:
        schema = fx.schema(name)
        assert schema["title"] == name
        assert "foxglove-sdk" in schema["$comment"]
        jsonschema.Draft202012Validator.check_schema(schema)
    sources = (SCHEMAS / "SOURCES.md").read_text()
    assert "foxglove-sdk" in sources and "MIT" in sources and "@foxglove/schemas" in sources


def world() -> World:
    """A world with every kind of shape the scene draws."""
    w = World(width=100.0, height=100.0)
    w.add_fire(80.0, 80.0)
    w.add_obstacle(shape="circle", x=30.0, y=30.0, r=6.0)
    w.add_obstacle(shape="rect", x0=50.0, y0=10.0, x1=60.0, y1=20.0)
    w.add_obstacle(shape="polygon", points=[(10.0, 60.0), (20.0, 60.0), (15.0, 70.0)])
    w.add_wall(0.0, 50.0, 20.0, 50.0)
    return w


@pytest.fixture(scope="module")
def visual_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A trace with a flood, dbg lines, a moving mote and a world."""
    path = tmp_path_factory.mktemp("fx") / "t.mcap"
    sim = Simulation(seed=3, channel=EmpiricalChannel(k=1.0))
    for node, x, y in grid(4, 4):
        sim.add_mote(node, x, y, FloodAppC())
    sim.add_mote(100, 2.0, 2.0, BlinkAppC())
    sim.inject(0, "owner", at=0.5)
    for step in range(1, 6):
        sim.call_at(0.5 * step, sim.move, 100, 2.0 + 4 * step, 2.0 + 3 * step, 0.3 * step)
    recorder = Recorder(sim, path, argv=["test"], world=world())
    sim.run(3.0)
    recorder.close()
    return path


def test_every_visual_message_validates_against_foxglove_schemas(visual_trace: Path) -> None:
    """SceneUpdate, Log, PoseInFrame and PosesInFrame messages all validate, and their channels name the schemas."""
    trace = open_trace(visual_trace)
    validators = {name: jsonschema.Draft202012Validator(fx.schema(name)) for name in fx.FOXGLOVE_SCHEMAS}
    counts: dict[str, int] = {}
    for channel, message in trace.messages():
        if channel.schema_name.startswith("foxglove."):
            validators[channel.schema_name].validate(json.loads(message.data))
            assert channel.schema == fx.schema(channel.schema_name)
            counts[channel.schema_name] = counts.get(channel.schema_name, 0) + 1
    assert set(counts) == set(fx.FOXGLOVE_SCHEMAS)
    topics = {c.topic: c.schema_name for c in trace.channels.values()}
    assert topics["/field"] == "foxglove.SceneUpdate" and topics["/log"] == "foxglove.Log"
    assert topics["/mote/100/pose"] == "foxglove.PoseInFrame" and topics["/mote/100/path"] == "foxglove.PosesInFrame"


def test_scene_shows_final_hop_counts_world_and_trajectory(visual_trace: Path) -> None:
    """The last scene entity of each mote carries its final hop count; obstacles, fires and walls are drawn."""
    trace = open_trace(visual_trace)
    final: dict[int, int] = {}
    for event in trace.events(["mote.state"]):
        if event["name"] == "hopcount":
            final[event["mote"]] = event["value"]
    entities: dict[str, dict] = {}
    for event in trace.events(["/field"]):
        for entity in event["entities"]:
            entities[entity["id"]] = entity
    for mote, hop in final.items():
        entity = entities[f"mote/{mote}"]
        colour = entity["spheres"][0]["color"]
        assert (colour["r"], colour["g"], colour["b"]) == pytest.approx(fx.hop_color(hop))
        if 0 <= hop < fx.INFINITY:
            assert entity["texts"][0]["text"] == f"{mote}:{hop}"
        if hop > 0:
            assert len(entity["lines"]) == 1  # the parent link
    assert {"obstacle/0", "obstacle/1", "obstacle/2", "fire/0", "wall/0"} <= set(entities)
    robot = entities["mote/100"]["spheres"][0]["pose"]["position"]
    assert (robot["x"], robot["y"]) == (22.0, 17.0)
    (*_, last_path) = trace.events(["/mote/100/path"])
    assert len(last_path["poses"]) == 5
    logs = list(trace.events(["/log"]))
    assert logs and logs[0]["name"] == "mote100" and logs[0]["message"].startswith("Timer 0 fired @ ")


@pytest.mark.parametrize("args", [
    (12_345_678_901, 3, 5.0, 15.5, None, None, True, False),
    (10, 99, 95.0, 95.0, 0, None, False, False),
    (10**10 + 7, 7, 1 / 3, 2e-7, 5, (3.25, -1.0), True, False),
    (5, 1, 0.0, 1.0, 0x7FFF, (1.0, 2.0), True, True),
])
def test_mote_entity_template_matches_the_dictionary(args: tuple) -> None:
    """The fast templated entity text is byte for byte the JSON of the entity dictionary, and schema-valid."""
    text = fx.mote_entity_json(*args)
    assert text.encode() == dumps(fx.mote_entity(*args))
    fx.validate("foxglove.SceneUpdate", json.loads(fx.scene_update_json([text])))


@pytest.fixture(scope="module")
def mission_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small `motesim run` trace (3 x 3 sensors, the robot crossing to the phenomenon)."""
    from motesim.cli.main import main

    out = tmp_path_factory.mktemp("fox")
    argv = ["run", "rect-grid", "--set", "topology.columns=3", "--set", "topology.rows=3", "--set", "field.width=30",
            "--set", "field.height=30", "--set", "phenomenon.x=25", "--set", "phenomenon.y=25", "--set",
            "run.max_time=40", "--no-plot", "--out", str(out)]
    assert main(argv) == 0
    return next(out.glob("*.mcap"))


def _fx_messages(trace_path: Path) -> dict[str, list[dict[str, object]]]:
    trace = open_trace(trace_path)
    out: dict[str, list[dict[str, object]]] = {}
    for channel, message in trace.messages():
        if channel.topic.startswith("/"):
            out.setdefault(channel.topic, []).append(json.loads(message.data))
    return out


def test_the_shipped_layout_opens_a_run_trace(mission_trace: Path) -> None:
    """Opening a `motesim run` trace with the shipped Foxglove layout: every topic its 3D panel shows and every
    message path its Plot panels read exists in the trace, as plain numbers on per-step messages."""
    layout = json.loads(fx.LAYOUT.read_text())
    messages = _fx_messages(mission_trace)
    panels = layout["configById"]
    scene = next(v for k, v in panels.items() if k.startswith("3D!"))
    assert set(scene["topics"]) <= set(messages) and scene["followTf"] == fx.FRAME
    paths = [p["value"] for k, v in panels.items() if k.startswith("Plot!") for p in v["paths"]]
    assert paths == ["/robot/step.hopcount", "/robot/step.guides"]
    for path in paths:
        topic, field = path.rsplit(".", 1)
        assert messages[topic] and all(isinstance(m[field], int) for m in messages[topic])


def test_the_robots_pose_follows_every_motor_increment(mission_trace: Path) -> None:
    """The robot's Foxglove pose is published at every robot.pose record (not only at every 5-ft move), valid
    against foxglove.PoseInFrame, and /robot/step has one message per step the robot decided."""
    trace = open_trace(mission_trace)
    poses = [e for e in trace.events(["robot.pose"])]
    steps = [e for e in trace.events(["robot.guides"])]
    messages = _fx_messages(mission_trace)
    assert len(poses) > 2 * len(list(trace.events(["mote.moved"])))
    assert len(messages["/robot/pose"]) == len(poses) == len(messages[f"/mote/{poses[0]['mote']}/pose"])
    assert [m["pose"]["position"]["x"] for m in messages["/robot/pose"]] == pytest.approx([e["x"] for e in poses])
    fx.validate("foxglove.PoseInFrame", messages["/robot/pose"][0])
    fx.validate("foxglove.PosesInFrame", messages["/robot/path"][-1])
    assert [m["step"] for m in messages["/robot/step"]] == list(range(1, len(steps) + 1))
    assert [m["hopcount"] for m in messages["/robot/step"]] == [e["hopcount"] for e in steps]


def test_replay_export_writes_one_message_per_record(mission_trace: Path, tmp_path: Path) -> None:
    """`motesim replay --export out.mcap run.mcap` writes every bus record as its own JSON message on
    /records/<topic> at its own time (so /records/mote/state.value plots), and copies the Foxglove topics; a
    symbolic link as the output is refused."""
    from mcap.reader import make_reader

    from motesim.cli.main import main

    out = tmp_path / "plot.mcap"
    assert main(["replay", "--export", str(out), str(mission_trace)]) == 0
    with open(out, "rb") as handle:
        got: dict[str, list[tuple[int, dict[str, object]]]] = {}
        for _, channel, message in make_reader(handle).iter_messages():
            got.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    trace = open_trace(mission_trace)
    states = list(trace.events(["mote.state"]))
    assert [d["value"] for _, d in got["/records/mote/state"]] == [e["value"] for e in states]
    assert [t for t, _ in got["/records/mote/state"]] == [e.ticks // 10 for e in states]
    assert len(got["/robot/step"]) == len(list(trace.events(["robot.guides"]))) and "/field" in got
    link = tmp_path / "link.mcap"
    link.symlink_to(tmp_path / "elsewhere.mcap")
    assert main(["replay", "--export", str(link), str(mission_trace)]) == 2

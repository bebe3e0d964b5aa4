"""Foxglove visual topics: the field as ``foxglove.SceneUpdate``, ``dbg`` as ``foxglove.Log``, moving motes as
``foxglove.PoseInFrame`` / ``foxglove.PosesInFrame``.

Every builder returns a plain dictionary shaped exactly as Foxglove's official JSON schemas (vendored in
``motesim/trace/schemas/``, see ``SOURCES.md`` there) require; :func:`validate` checks one against them. Distances
stay in feet (Foxglove's 3D panel does not care about units); the frame is ``field``, x to the east, y to the north,
z up. Timestamps are simulated time.
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Sequence

from motesim.trace.schema import FLOAT_TEXT
from motesim.world.geometry import polygon_points

SCHEMAS = Path(__file__).resolve().parent / "schemas"  # vendored from @foxglove/schemas (see SOURCES.md there)
FRAME = "field"
SCENE_TOPIC = "/field"
LOG_TOPIC = "/log"
FOXGLOVE_SCHEMAS = ("foxglove.SceneUpdate", "foxglove.Log", "foxglove.PosesInFrame", "foxglove.PoseInFrame")
INFINITY = 0x7FFF
# hop count h is drawn with PALETTE[h % len(PALETTE)] (matplotlib's tab10); no hop count yet: grey
PALETTE = ((0.122, 0.467, 0.706), (1.0, 0.498, 0.055), (0.173, 0.627, 0.173), (0.839, 0.153, 0.157),
           (0.580, 0.404, 0.741), (0.549, 0.337, 0.294), (0.890, 0.467, 0.761), (0.498, 0.498, 0.498),
           (0.737, 0.741, 0.133), (0.090, 0.745, 0.812))
GREY = (0.75, 0.75, 0.75)


ROBOT_POSE_TOPIC = "/robot/pose"
"""The robot's ``foxglove.PoseInFrame`` after every motor increment (``robot.pose``), for the shipped layout."""
ROBOT_PATH_TOPIC = "/robot/path"
"""The robot's trajectory so far (``foxglove.PosesInFrame`` of its ``robot.pose`` poses), redrawn at every move."""
ROBOT_STEP_TOPIC = "/robot/step"
"""One message per step the robot decided (``robot.guides``): ``step``, ``hopcount``, ``guides`` -- plain numbers
that Foxglove's Plot panel reads directly (``/robot/step.hopcount``)."""
STEP_SCHEMA: dict[str, Any] = {
    "title": "motesim.RobotStep", "description": "One step of the robot: its hop count and how many guides it heard",
    "type": "object",
    "properties": {"timestamp": {"type": "object", "properties": {"sec": {"type": "integer"},
                                                                  "nsec": {"type": "integer"}}},
                   "mote": {"type": "integer"}, "step": {"type": "integer"}, "hopcount": {"type": "integer"},
                   "guides": {"type": "integer"}},
}
LAYOUT = Path(__file__).resolve().parents[1] / "data" / "foxglove-layout.json"
"""The shipped Foxglove layout: the field in 3D with the robot's path, and plots of hop count and guides per step."""


def robot_step(ticks: int, mote: int, step: int, hopcount: int, guides: int) -> dict[str, Any]:
    """A ``/robot/step`` message."""
    return {"timestamp": timestamp(ticks), "mote": mote, "step": step, "hopcount": hopcount, "guides": guides}


ENERGY_SCHEMA: dict[str, Any] = {
    "title": "motesim.Energy", "description": "One mote's energy account so far: seconds per state and joules",
    "type": "object",
    "properties": {"timestamp": {"type": "object", "properties": {"sec": {"type": "integer"},
                                                                  "nsec": {"type": "integer"}}},
                   "mote": {"type": "integer"}, "joules": {"type": "number"}, "radio_tx": {"type": "number"},
                   "radio_rx": {"type": "number"}, "radio_listen": {"type": "number"},
                   "radio_off": {"type": "number"}, "cpu_active": {"type": "number"}},
}
"""The ``/mote/<id>/energy`` topics (from ``mote.energy``): plain numbers for Foxglove's Plot panel."""


def energy_topic(mote: int) -> str:
    """The ``motesim.Energy`` topic of one mote (its energy account, for Foxglove's Plot panel)."""
    return f"/mote/{mote}/energy"


def energy(ticks: int, record: Any) -> dict[str, Any]:
    """A ``/mote/<id>/energy`` message from a ``mote.energy`` record."""
    return {"timestamp": timestamp(ticks), "mote": int(record.mote), "joules": float(record.joules),
            "radio_tx": float(record.radio_tx), "radio_rx": float(record.radio_rx),
            "radio_listen": float(record.radio_listen), "radio_off": float(record.radio_off),
            "cpu_active": float(record.cpu_active)}


def pose_topic(mote: int) -> str:
    """The ``foxglove.PoseInFrame`` topic of a moving mote."""
    return f"/mote/{mote}/pose"


def path_topic(mote: int) -> str:
    """The ``foxglove.PosesInFrame`` topic (trajectory so far) of a moving mote."""
    return f"/mote/{mote}/path"


@lru_cache(maxsize=None)
def schema_text(name: str) -> bytes:
    """The vendored official JSON schema of ``foxglove.X`` (bytes, as stored in traces)."""
    short = name.split(".", 1)[1]
    return (SCHEMAS / f"{short}.json").read_bytes()


@lru_cache(maxsize=None)
def schema(name: str) -> dict[str, Any]:
    return json.loads(schema_text(name))


def validate(name: str, message: dict[str, Any]) -> None:
    """Raise ``jsonschema.ValidationError`` unless ``message`` is a valid ``name`` (needs ``jsonschema``)."""
    import jsonschema

    jsonschema.validate(message, schema(name))


# -- primitives ----------------------------------------------------------------------------------------------
def timestamp(ticks: int) -> dict[str, int]:
    ns = max(0, int(ticks)) // 10
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def color(rgb: Sequence[float], a: float = 1.0) -> dict[str, float]:
    return {"r": float(rgb[0]), "g": float(rgb[1]), "b": float(rgb[2]), "a": float(a)}


def hop_color(hopcount: Any) -> tuple[float, float, float]:
    if not isinstance(hopcount, int) or isinstance(hopcount, bool) or hopcount < 0 or hopcount >= INFINITY:
        return GREY
    return PALETTE[hopcount % len(PALETTE)]


def quaternion(yaw: float) -> dict[str, float]:
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2.0), "w": math.cos(yaw / 2.0)}


def pose(x: float, y: float, z: float = 0.0, yaw: float = 0.0) -> dict[str, Any]:
    return {"position": {"x": float(x), "y": float(y), "z": float(z)}, "orientation": quaternion(yaw)}


def _point(x: float, y: float, z: float = 0.0) -> dict[str, float]:
    return {"x": float(x), "y": float(y), "z": float(z)}


def entity(ticks: int, entity_id: str, **primitives: list[dict[str, Any]]) -> dict[str, Any]:
    """A ``foxglove.SceneEntity`` with the given primitive lists (``spheres=[...]``, ``lines=[...]``, ...)."""
    out: dict[str, Any] = {"timestamp": timestamp(ticks), "frame_id": FRAME, "id": entity_id,
                           "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": False, "metadata": []}
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        out[kind] = primitives.pop(kind, [])
    if primitives:
        raise TypeError(f"unknown primitive kinds {sorted(primitives)}")
    return out


def scene_update(entities: Iterable[dict[str, Any]], deletions: Iterable[dict[str, Any]] = ()) -> dict[str, Any]:
    return {"deletions": list(deletions), "entities": list(entities)}


def line(points: Sequence[Sequence[float]], rgb: Sequence[float], thickness: float = 0.3, loop: bool = False,
         a: float = 1.0, z: float = 0.0) -> dict[str, Any]:
    """A ``foxglove.LinePrimitive``: a strip (or a closed loop) through ``points`` (x, y)."""
    return {"type": 1 if loop else 0, "pose": pose(0.0, 0.0), "thickness": float(thickness), "scale_invariant": False,
            "points": [_point(p[0], p[1], z) for p in points], "color": color(rgb, a), "colors": [], "indices": []}


def text(x: float, y: float, label: str, z: float = 1.5, size: float = 2.0,
         rgb: Sequence[float] = (0.1, 0.1, 0.1)) -> dict[str, Any]:
    return {"pose": pose(x, y, z), "billboard": True, "font_size": float(size), "scale_invariant": False,
            "color": color(rgb), "text": label}


# -- motes ---------------------------------------------------------------------------------------------------
def mote_entity(ticks: int, mote: int, x: float, y: float, hopcount: Any = None, parent_xy: Sequence[float] | None = None,
                on: bool = True, moving: bool = False, diameter: float = 2.0) -> dict[str, Any]:
    """One mote: a sphere coloured by hop count (darker when off), a label ``id`` / ``id:h``, a line to its parent."""
    rgb = hop_color(hopcount)
    alpha = 1.0 if on else 0.35
    if moving:
        rgb = (0.85, 0.1, 0.1)
    sphere = {"pose": pose(x, y, 0.0), "size": {"x": diameter, "y": diameter, "z": diameter}, "color": color(rgb, alpha)}
    shown = "" if not isinstance(hopcount, int) or hopcount >= INFINITY else f":{hopcount}"
    lines = []
    if parent_xy is not None:
        lines.append(line([(x, y), (parent_xy[0], parent_xy[1])], (0.45, 0.45, 0.45), thickness=0.25, a=0.9, z=-0.1))
    return entity(ticks, f"mote/{mote}", spheres=[sphere], texts=[text(x, y, f"{mote}{shown}")], lines=lines)


_Q0 = '{"x":0.0,"y":0.0,"z":0.0,"w":1.0}'
_TEXT_COLOR = '{"r":0.1,"g":0.1,"b":0.1,"a":1.0}'
_LINE_COLOR = '{"r":0.45,"g":0.45,"b":0.45,"a":0.9}'


def mote_entity_json(ticks: int, mote: int, x: float, y: float, hopcount: Any = None,
                     parent_xy: Sequence[float] | None = None, on: bool = True, moving: bool = False,
                     diameter: float = 2.0) -> str:
    """``json`` text of :func:`mote_entity` (the same bytes as encoding its dictionary), built from a template:
    the recorder draws a mote at every hop-count change, so this is on the hot path."""
    rgb = (0.85, 0.1, 0.1) if moving else hop_color(hopcount)
    alpha = 1.0 if on else 0.35
    ns = max(0, int(ticks)) // 10
    f = FLOAT_TEXT  # the texts of repr(float(v)), memoised: positions and colours repeat at every redraw
    x_, y_, d = f[float(x)], f[float(y)], f[float(diameter)]
    shown = "" if not isinstance(hopcount, int) or hopcount >= INFINITY else f":{hopcount}"
    if parent_xy is not None:
        lines = (f'{{"type":0,"pose":{{"position":{{"x":0.0,"y":0.0,"z":0.0}},"orientation":{_Q0}}},'
                 f'"thickness":0.25,"scale_invariant":false,"points":[{{"x":{x_},"y":{y_},"z":-0.1}},'
                 f'{{"x":{f[float(parent_xy[0])]},"y":{f[float(parent_xy[1])]},"z":-0.1}}],"color":{_LINE_COLOR},'
                 f'"colors":[],"indices":[]}}')
    else:
        lines = ""
    return (f'{{"timestamp":{{"sec":{ns // 1_000_000_000},"nsec":{ns % 1_000_000_000}}},"frame_id":"{FRAME}",'
            f'"id":"mote/{mote}","lifetime":{{"sec":0,"nsec":0}},"frame_locked":false,"metadata":[],"arrows":[],'
            f'"cubes":[],"spheres":[{{"pose":{{"position":{{"x":{x_},"y":{y_},"z":0.0}},"orientation":{_Q0}}},'
            f'"size":{{"x":{d},"y":{d},"z":{d}}},"color":{{"r":{f[float(rgb[0])]},"g":{f[float(rgb[1])]},'
            f'"b":{f[float(rgb[2])]},"a":{f[alpha]}}}}}],"cylinders":[],"lines":[{lines}],"triangles":[],'
            f'"texts":[{{"pose":{{"position":{{"x":{x_},"y":{y_},"z":1.5}},"orientation":{_Q0}}},"billboard":true,'
            f'"font_size":2.0,"scale_invariant":false,"color":{_TEXT_COLOR},"text":"{mote}{shown}"}}],"models":[]}}')


def scene_update_json(entities: Iterable[str]) -> bytes:
    """``json`` bytes of a ``foxglove.SceneUpdate`` from entity texts (see :func:`mote_entity_json`)."""
    return ('{"deletions":[],"entities":[' + ",".join(entities) + "]}").encode("ascii")


def obstacle_entity(ticks: int, index: int, shape: dict[str, Any]) -> dict[str, Any]:
    """An obstacle from a world description (``rect``, ``circle`` or ``polygon``): outline plus a flat fill."""
    rgb = (0.35, 0.35, 0.35)
    kind = shape.get("shape", "rect")
    if kind == "circle":
        x, y, r = float(shape["x"]), float(shape["y"]), float(shape["r"])
        fill = {"pose": pose(x, y, -0.3), "size": {"x": 2 * r, "y": 2 * r, "z": 0.2}, "bottom_scale": 1.0,
                "top_scale": 1.0, "color": color(rgb, 0.5)}
        outline = [(x + r * math.cos(2 * math.pi * k / 48), y + r * math.sin(2 * math.pi * k / 48)) for k in range(48)]
        return entity(ticks, f"obstacle/{index}", cylinders=[fill], lines=[line(outline, rgb, 0.4, loop=True)])
    points = polygon_points(shape)
    tri = []
    for i in range(1, len(points) - 1):  # a fan: exact for convex shapes, a sketch otherwise
        tri.extend([points[0], points[i], points[i + 1]])
    triangles = [{"pose": pose(0.0, 0.0), "points": [_point(p[0], p[1], -0.3) for p in tri],
                  "color": color(rgb, 0.5), "colors": [], "indices": []}] if tri else []
    return entity(ticks, f"obstacle/{index}", lines=[line(points, rgb, 0.4, loop=True)], triangles=triangles)


def fire_entity(ticks: int, index: int, fire: dict[str, Any]) -> dict[str, Any]:
    """A fire: a red disc of its impassable radius (2 ft if unknown) and a label."""
    x, y = float(fire["x"]), float(fire["y"])
    radius = fire.get("radius")
    r = float(radius) if isinstance(radius, (int, float)) and math.isfinite(radius) and radius > 0 else 2.0
    disc = {"pose": pose(x, y, -0.2), "size": {"x": 2 * r, "y": 2 * r, "z": 0.2}, "bottom_scale": 1.0,
            "top_scale": 1.0, "color": color((0.95, 0.25, 0.05), 0.45)}
    return entity(ticks, f"fire/{index}", cylinders=[disc],
                  texts=[text(x, y, str(fire.get("name", "fire")), z=2.0, rgb=(0.8, 0.1, 0.0))])


def wall_entity(ticks: int, index: int, wall: Sequence[float]) -> dict[str, Any]:
    return entity(ticks, f"wall/{index}", lines=[line([(wall[0], wall[1]), (wall[2], wall[3])], (0.1, 0.1, 0.1), 0.6)])


def world_entities(ticks: int, world: dict[str, Any] | None) -> list[dict[str, Any]]:
    """Entities for the obstacles, fires and walls of a world description (``World.describe()``)."""
    if not world:
        return []
    out = [obstacle_entity(ticks, i, o) for i, o in enumerate(world.get("obstacles") or ())]
    out += [fire_entity(ticks, i, f) for i, f in enumerate(world.get("fires") or ())]
    out += [wall_entity(ticks, i, w) for i, w in enumerate(world.get("walls") or ())]
    return out


# -- log and poses -------------------------------------------------------------------------------------------
def log(ticks: int, mote: int, channel: str, message: str) -> dict[str, Any]:
    """A ``foxglove.Log`` at level DEBUG for a ``dbg`` line (name ``mote<id>``, file = the dbg channel)."""
    return {"timestamp": timestamp(ticks), "level": 1, "message": message, "name": f"mote{mote}", "file": channel,
            "line": 0}


def pose_in_frame(ticks: int, x: float, y: float, heading: float = 0.0) -> dict[str, Any]:
    return {"timestamp": timestamp(ticks), "frame_id": FRAME, "pose": pose(x, y, 0.0, heading)}


def poses_in_frame(ticks: int, points: Iterable[tuple[float, float, float]]) -> dict[str, Any]:
    return {"timestamp": timestamp(ticks), "frame_id": FRAME, "poses": [pose(x, y, 0.0, h) for x, y, h in points]}

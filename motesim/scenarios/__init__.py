"""Scenarios: TOML files describing a field, its sensors, the world, the robot and the mission.

``load("fire-building")`` reads a packaged scenario (``motesim/scenarios/<name>.toml``) or a path to a ``.toml``
file, fills every missing parameter from :data:`DEFAULTS`, applies ``--set a.b=value`` overrides and checks every
key and type. Errors are :class:`ScenarioError` with ``file:line:col`` for TOML syntax (from ``tomllib``'s
message) and the offending key's name (and line, when it can be found) for unknown keys and bad values.

See ``docs/scenarios.md`` for every parameter.
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Iterable

from motesim.errors import MotesimError
from motesim.radio.models import POSITION_MODELS
from motesim.radio.profiles import PROFILES
from motesim.safeio import InputFileError, exists, read_text

DEFAULTS: dict[str, Any] = {
    "scenario": {"name": "", "description": "", "figure": ""},
    "run": {"seed": 1, "max_time": 900.0, "flood_start": 1.0},
    "field": {"width": 100.0, "height": 100.0},
    "topology": {"kind": "grid", "columns": 10, "rows": 10, "spacing": 10.0, "disturbance": 0.3, "file": "",
                 "positions": "", "exclude": []},
    "radio": {"model": "auto", "k": 1.0, "profile": "mica", "doi": 0.0, "radius": 15.0},
    "sensors": {"firmware": "rules", "window_ms": 128, "pull": True},
    "phenomenon": {"x": 95.0, "y": 95.0, "owner": -1},
    "robot": {"id": -1, "x": 1.0, "y": 1.0, "heading": 45.0, "firmware": "auto", "step": 10.0,
              "escape_step": 10.0, "alert": 80.0, "speed": 2.0, "increment": 0.5, "link_step": 5.0, "aoa_error": 5.0,
              "detector_error": 15.0, "thermometer_error": 0.0, "gradient": 2, "converge": 3.0, "collection": "quiet", "collect": 1.0,
              "sample": 0.1, "max_steps": 200, "guide_range": 0.0, "stray_step": 0, "stray_x": 0.0,
              "stray_y": 0.0, "step_rule": "fixed", "step_min": 5.0, "step_max": 20.0, "turn_threshold": 30.0,
              "step_shrink": 0.5, "step_grow": 1.5},
    "navigation": {"guide": "field", "band_width": 15.0},
    "world": {"ambient": 20.0, "impassable": 100.0, "fires": [], "obstacles": [], "walls": []},
    "anycast": {"owners": [], "robots": []},
}

ITEM_DEFAULTS: dict[str, dict[str, Any]] = {
    "world.fires": {"x": 0.0, "y": 0.0, "peak": 500.0, "scale": 8.0, "name": "fire"},
    "world.obstacles": {"shape": "rect", "x0": 0.0, "y0": 0.0, "x1": 0.0, "y1": 0.0, "x": 0.0, "y": 0.0, "r": 0.0,
                        "points": [], "motes": "off", "temperature": 0.0, "scale": 4.0, "solid": True,
                        "name": "obstacle", "blocks_radio": False},
    "world.walls": {"x0": 0.0, "y0": 0.0, "x1": 0.0, "y1": 0.0},
    "anycast.owners": {"name": "owner", "x": 0.0, "y": 0.0, "start": 1.0, "end": -1.0, "to_x": 0.0, "to_y": 0.0,
                       "speed": 0.0, "id": -1},
    "anycast.robots": {"name": "robot", "id": -1, "x": 1.0, "y": 1.0, "heading": 45.0, "start": 0.0, "end": -1.0,
                       "step": 10.0, "escape_step": 10.0, "alert": 80.0, "gradient": 2, "firmware": "auto",
                       "step_rule": "fixed"},
}

CHOICES: dict[str, tuple[Any, ...]] = {
    "topology.kind": ("grid", "disturbed", "random", "file", "nss"),
    "radio.model": ("auto", *POSITION_MODELS),
    "radio.profile": tuple(PROFILES),
    "sensors.firmware": ("reference", "rules"),
    "robot.firmware": ("auto", "rules", "reference"),
    "robot.gradient": (1, 2),
    "robot.collection": ("quiet", "fixed"),
    "robot.step_rule": ("fixed", "dynamic"),
    "anycast.robots.gradient": (1, 2),
    "anycast.robots.firmware": ("auto", "rules", "reference"),
    "anycast.robots.step_rule": ("fixed", "dynamic"),
    "navigation.guide": ("field", "band"),
}

POSITIVE = {"field.width", "field.height", "topology.spacing", "radio.k", "radio.radius", "robot.step",
            "robot.escape_step", "robot.speed", "robot.increment", "robot.converge", "robot.collect",
            "robot.sample", "robot.link_step", "run.max_time", "navigation.band_width", "topology.columns", "topology.rows",
            "robot.max_steps", "sensors.window_ms"}


FEET = 1e5  # 19 miles: beyond any sensor field
SECONDS = 1e7  # 116 days of simulated time
ABSOLUTE_ZERO = -273.15  # degrees Celsius
MAX_MOTES = 65534  # 16-bit AM addresses, 0xFFFF being broadcast
RANGES: dict[str, tuple[float, float]] = {  # inclusive bounds of numeric keys (list items by their generic key)
    "run.max_time": (0.0, SECONDS), "run.flood_start": (0.0, SECONDS), "run.seed": (0, 2**63 - 1),
    "field.width": (0.0, FEET), "field.height": (0.0, FEET),
    "topology.columns": (1, MAX_MOTES), "topology.rows": (1, MAX_MOTES), "topology.spacing": (0.0, FEET),
    "radio.k": (1e-3, 1e3), "radio.radius": (0.0, FEET), "radio.doi": (0.0, 0.999),
    "sensors.window_ms": (1, 2**16 - 1),
    "phenomenon.x": (-FEET, FEET), "phenomenon.y": (-FEET, FEET), "phenomenon.owner": (-1, MAX_MOTES),
    "robot.id": (-1, MAX_MOTES), "robot.x": (-FEET, FEET), "robot.y": (-FEET, FEET),
    "robot.heading": (-36000.0, 36000.0), "robot.step": (1e-3, FEET), "robot.escape_step": (1e-3, FEET),
    "robot.alert": (ABSOLUTE_ZERO, 1e6), "robot.speed": (1e-3, FEET), "robot.increment": (1e-3, FEET),
    "robot.link_step": (1e-3, FEET), "robot.aoa_error": (0.0, 360.0), "robot.detector_error": (0.0, 360.0),
    "robot.thermometer_error": (0.0, 1e6), "robot.converge": (1e-3, SECONDS), "robot.collect": (1e-3, SECONDS),
    "robot.sample": (1e-3, SECONDS), "robot.max_steps": (1, 10**6), "robot.stray_step": (0, 10**6),
    "robot.stray_x": (-FEET, FEET), "robot.stray_y": (-FEET, FEET), "robot.guide_range": (0.0, FEET),
    "navigation.band_width": (0.0, FEET),
    "robot.step_min": (1e-3, FEET), "robot.step_max": (1e-3, FEET), "robot.turn_threshold": (0.0, 180.0),
    "robot.step_shrink": (1e-3, 1.0), "robot.step_grow": (1.0, 1e3),
    "anycast.owners.x": (-FEET, FEET), "anycast.owners.y": (-FEET, FEET), "anycast.owners.start": (0.0, SECONDS),
    "anycast.owners.end": (-1.0, SECONDS), "anycast.owners.to_x": (-FEET, FEET), "anycast.owners.to_y": (-FEET, FEET),
    "anycast.owners.speed": (0.0, FEET), "anycast.owners.id": (-1, MAX_MOTES),
    "anycast.robots.id": (-1, MAX_MOTES), "anycast.robots.x": (-FEET, FEET), "anycast.robots.y": (-FEET, FEET),
    "anycast.robots.heading": (-36000.0, 36000.0), "anycast.robots.start": (0.0, SECONDS),
    "anycast.robots.end": (-1.0, SECONDS), "anycast.robots.step": (1e-3, FEET),
    "anycast.robots.escape_step": (1e-3, FEET), "anycast.robots.alert": (ABSOLUTE_ZERO, 1e6),
    "world.ambient": (ABSOLUTE_ZERO, 1e6), "world.impassable": (ABSOLUTE_ZERO, 1e6),
    "world.fires.x": (-FEET, FEET), "world.fires.y": (-FEET, FEET), "world.fires.peak": (ABSOLUTE_ZERO, 1e6),
    "world.fires.scale": (1e-3, FEET),
    "world.obstacles.x0": (-FEET, FEET), "world.obstacles.y0": (-FEET, FEET), "world.obstacles.x1": (-FEET, FEET),
    "world.obstacles.y1": (-FEET, FEET), "world.obstacles.x": (-FEET, FEET), "world.obstacles.y": (-FEET, FEET),
    "world.obstacles.r": (0.0, FEET), "world.obstacles.temperature": (ABSOLUTE_ZERO, 1e6),
    "world.obstacles.scale": (1e-3, FEET),
    "world.walls.x0": (-FEET, FEET), "world.walls.y0": (-FEET, FEET), "world.walls.x1": (-FEET, FEET),
    "world.walls.y1": (-FEET, FEET),
}
NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+\-]{0,99}")  # a scenario name is a file stem in --out


class ScenarioError(MotesimError, ValueError):
    """A scenario file or override is unusable; the message names the file, line and key."""


@dataclass
class Scenario:
    """A checked scenario: ``data`` has every section and key of :data:`DEFAULTS`."""

    name: str
    data: dict[str, Any]
    source: str = ""
    overrides: list[str] = field(default_factory=list)

    def __getitem__(self, path: str) -> Any:
        node: Any = self.data
        for part in path.split("."):
            node = node[int(part)] if isinstance(node, list) else node[part]
        return node

    def section(self, name: str) -> dict[str, Any]:
        return self.data[name]

    def __repr__(self) -> str:
        extra = f", overrides={self.overrides}" if self.overrides else ""
        return f"Scenario({self.name!r}, source={self.source!r}{extra})"


def packaged() -> list[str]:
    """Names of the scenarios shipped with motesim."""
    base = resources.files("motesim.scenarios")
    return sorted(p.name[:-5] for p in base.iterdir() if p.name.endswith(".toml"))


def _read(name_or_path: str | Path) -> tuple[str, str, str]:
    """(name, source label, text) of a packaged scenario or a file."""
    text_name = str(name_or_path)
    path = Path(text_name)
    if text_name.endswith(".toml") or exists(path) or "/" in text_name:
        try:
            return path.stem, str(path), read_text(path, "scenario file")
        except InputFileError as exc:
            raise ScenarioError(str(exc)) from None
    base = resources.files("motesim.scenarios")
    resource = base / f"{text_name}.toml"
    if not NAME.fullmatch(text_name) or not resource.is_file():
        known = ", ".join(packaged())
        raise ScenarioError(f"unknown scenario {text_name!r}: the packaged scenarios are {known} "
                            f"(or give a path to a .toml file)")
    return text_name, f"motesim/scenarios/{text_name}.toml", resource.read_text()


_TOML_POS = re.compile(r"\(at line (\d+), column (\d+)\)")


def parse_text(text: str, source: str = "<string>") -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except RecursionError:
        raise ScenarioError(f"{source}: the TOML is nested too deeply to read") from None
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        match = _TOML_POS.search(message)
        if match:
            where = f"{source}:{match.group(1)}:{match.group(2)}"
            message = _TOML_POS.sub("", message).strip()
        else:
            where = source
        raise ScenarioError(f"{where}: TOML syntax error: {message}") from None
    except ValueError as exc:  # tomllib: an integer of more than 4300 digits
        raise ScenarioError(f"{source}: unreadable value: {str(exc)[:120]}") from None


def _line_of(text: str, key: str) -> int | None:
    pattern = re.compile(rf"^\s*(\[\[?\s*)?([\w.\-\"]*\.)?\"?{re.escape(key)}\"?\s*(=|\]|\.)", re.M)
    match = pattern.search(text)
    return text.count("\n", 0, match.start()) + 1 if match else None


def _type_name(value: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "a list",
            dict: "a table"}.get(type(value), type(value).__name__)


def _check_value(path: str, default: Any, value: Any) -> Any:
    if isinstance(default, bool):
        ok = isinstance(value, bool)
    elif isinstance(default, int):
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif isinstance(default, float):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok:
            try:
                value = float(value)
            except OverflowError:  # an integer beyond any double
                raise ScenarioError(f"{path} must be a finite number, got an integer of {len(str(value))} digits") \
                    from None
            if not math.isfinite(value):
                raise ScenarioError(f"{path} must be a finite number, got {value!r}")
    elif isinstance(default, str):
        ok = isinstance(value, str)
    elif isinstance(default, list):
        ok = isinstance(value, list)
    else:
        ok = True
    if not ok:
        raise ScenarioError(f"{path} must be {_type_name(default)}, got {value!r}")
    choices = CHOICES.get(path) or CHOICES.get(re.sub(r"\.\d+(?=\.|$)", "", path))
    if choices is not None and value not in choices:
        raise ScenarioError(f"{path} must be one of {', '.join(map(str, choices))}, got {value!r}")
    if path in POSITIVE and isinstance(value, (int, float)) and value <= 0:
        raise ScenarioError(f"{path} must be positive, got {value!r}")
    bounds = RANGES.get(re.sub(r"\.\d+(?=\.|$)", "", path))
    if bounds is not None and not isinstance(value, bool) and isinstance(value, (int, float)):
        low, high = bounds
        if not low <= value <= high:
            unit = " (°C: not below absolute zero)" if low == ABSOLUTE_ZERO else ""
            raise ScenarioError(f"{path} must be from {low:g} to {high:g}{unit}, got {value!r}")
    if path == "topology.exclude":
        _check_exclude(value)
    elif re.fullmatch(r"world\.obstacles\.\d+\.points", path):
        value = _check_points(path, value)
    return value


def _check_exclude(value: list[Any]) -> None:
    for item in value:
        if isinstance(item, bool) or not isinstance(item, int) or not 0 <= item <= MAX_MOTES:
            raise ScenarioError(f"topology.exclude lists mote ids (integers from 0 to {MAX_MOTES}), got {item!r}")


def _check_points(path: str, value: list[Any]) -> list[list[float]]:
    points = []
    for i, point in enumerate(value):
        if not isinstance(point, list) or len(point) != 2 or any(
                isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c) or abs(c) > FEET
                for c in point):
            raise ScenarioError(f"{path}.{i} must be a point [x, y] of two finite numbers (feet), got {point!r}")
        points.append([float(point[0]), float(point[1])])
    if value and len(points) < 3:
        raise ScenarioError(f"{path} needs at least 3 points, got {len(points)}")
    return points


def _merge(path: str, defaults: dict[str, Any], given: Any, text: str, source: str) -> dict[str, Any]:
    if not isinstance(given, dict):
        raise ScenarioError(f"{source}: [{path}] must be a table, got {given!r}")
    out = copy.deepcopy(defaults)
    for key, value in given.items():
        full = f"{path}.{key}" if path else key
        if key not in defaults:
            line = _line_of(text, key)
            where = f"{source}:{line}" if line else source
            known = ", ".join(defaults)
            raise ScenarioError(f"{where}: unknown key {full!r} (known keys{' in [' + path + ']' if path else ''}: "
                                f"{known})")
        default = defaults[key]
        try:
            if isinstance(default, dict):
                out[key] = _merge(full, default, value, text, source)
            elif full in ITEM_DEFAULTS:
                if not isinstance(value, list):
                    raise ScenarioError(f"{full} must be a list of tables, got {value!r}")
                out[key] = [_merge(f"{full}.{i}", ITEM_DEFAULTS[full], item, text, source)
                            for i, item in enumerate(value)]
            else:
                out[key] = _check_value(full, default, value)
        except ScenarioError as exc:
            if str(exc).startswith(source):
                raise
            line = _line_of(text, key)
            raise ScenarioError(f"{source}{':' + str(line) if line else ''}: {exc}") from None
    return out


def _parse_override(item: str) -> tuple[str, Any]:
    if "=" not in item:
        raise ScenarioError(f"--set {item!r}: expected KEY=VALUE, e.g. --set robot.step=15")
    key, raw = item.split("=", 1)
    key = key.strip()
    if not re.fullmatch(r"[A-Za-z_][\w\-]*(\.[\w\-]+)+", key):
        raise ScenarioError(f"--set {item!r}: the key must be a dotted path such as robot.step or radio.k")
    raw = raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except RecursionError:
        raise ScenarioError(f"--set {key}: the value is nested too deeply to read") from None
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word is a string: --set robot.firmware=rules
    except ValueError:  # tomllib: an integer of more than 4300 digits
        raise ScenarioError(f"--set {key}: the value has too many digits ({len(raw)} characters)") from None
    return key, value


def _apply_override(data: dict[str, Any], key: str, value: Any) -> None:
    parts = key.split(".")
    node: Any = data
    defaults: Any = DEFAULTS
    walked: list[str] = []
    for part in parts[:-1]:
        walked.append(part)
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ScenarioError(f"--set {key}: {'.'.join(walked[:-1])} has {len(node)} item(s); "
                                    f"{part!r} is not one of their indices")
            node = node[int(part)]
            defaults = ITEM_DEFAULTS[".".join(walked[:-1])]
            continue
        if not isinstance(node, dict) or part not in node:
            known = ", ".join(node) if isinstance(node, dict) else ""
            raise ScenarioError(f"--set {key}: unknown key {'.'.join(walked)!r}" + (f" (known: {known})" if known else ""))
        node = node[part]
        defaults = defaults.get(part, {}) if isinstance(defaults, dict) else {}
    last = parts[-1]
    full = ".".join(parts)
    if isinstance(node, list):
        raise ScenarioError(f"--set {key}: give an index, e.g. --set {'.'.join(parts[:-1])}.0.{last}=...")
    if not isinstance(node, dict) or last not in node:
        known = ", ".join(node) if isinstance(node, dict) else ""
        raise ScenarioError(f"--set {key}: unknown key {full!r}" + (f" (known: {known})" if known else ""))
    current = node[last]
    list_key = re.sub(r"\.\d+\.", ".", full)
    try:
        if isinstance(current, dict):
            raise ScenarioError(f"{full} is a table; set one of its keys ({', '.join(current)})")
        generic = re.sub(r"\.\d+$", "", re.sub(r"\.\d+\.", ".", full))
        if generic in ITEM_DEFAULTS and isinstance(value, list):
            node[last] = [_merge(f"{generic}.{i}", ITEM_DEFAULTS[generic], item, "", "--set")
                          for i, item in enumerate(value)]
            return
        node[last] = _check_value(list_key if list_key in CHOICES else full, current, value)
    except ScenarioError as exc:
        message = str(exc)
        raise ScenarioError(message if message.startswith("--set") else f"--set {key}: {message}") from None


def from_dict(raw: dict[str, Any], name: str = "custom", source: str = "<dict>", text: str = "",
              overrides: Iterable[str] = ()) -> Scenario:
    data = _merge("", DEFAULTS, raw, text, source)
    applied = []
    for item in overrides:
        key, value = _parse_override(item)
        _apply_override(data, key, value)
        applied.append(item)
    try:
        _cross_check(data)
    except ScenarioError as exc:  # name what the value came from: the --set if one set it, else the file
        culprit = next((item for item in reversed(applied) if item.split("=", 1)[0].strip() in str(exc)), None)
        where = f"--set {culprit}" if culprit else source
        raise ScenarioError(f"{where}: {exc}") from None
    if not data["scenario"]["name"]:
        data["scenario"]["name"] = name
    scenario_name = data["scenario"]["name"]
    if not NAME.fullmatch(scenario_name) or set(scenario_name) == {"."}:
        culprit = next((item for item in reversed(applied) if item.split("=", 1)[0].strip() == "scenario.name"),
                       None)
        where = f"--set {culprit}" if culprit else source
        raise ScenarioError(f"{where}: scenario.name {scenario_name[:100]!r} cannot name the output files: use "
                            "letters, digits, '_', '-', '.' and '+' (at most 100, no '/')")
    return Scenario(scenario_name, data, source, applied)


def _cross_check(data: dict[str, Any]) -> None:
    topo = data["topology"]
    if topo["kind"] == "file" and not topo["file"]:
        raise ScenarioError("topology.kind = 'file' needs topology.file (a path to 'id x y' lines)")
    if topo["kind"] == "nss" and not topo["file"]:
        raise ScenarioError("topology.kind = 'nss' needs topology.file (a TOSSIM 1.x .nss file of 'src:dst:BER' "
                            "lines)")
    if topo["positions"] and topo["kind"] != "nss":
        raise ScenarioError(f"topology.positions places the motes of a .nss topology; topology.kind is "
                            f"{topo['kind']!r}, not 'nss'")
    if not 0 <= topo["disturbance"] < 0.5:
        raise ScenarioError(f"topology.disturbance must be in [0, 0.5), got {topo['disturbance']!r}")
    robot = data["robot"]
    if robot["aoa_error"] < 0 or robot["detector_error"] < 0 or robot["thermometer_error"] < 0:
        raise ScenarioError("robot.aoa_error, robot.detector_error and robot.thermometer_error must be >= 0")
    if data["run"]["seed"] < 0:
        raise ScenarioError(f"run.seed must be a non-negative integer, got {data['run']['seed']!r}")
    if (topo["kind"] != "file" and not topo["positions"]) and topo["columns"] * topo["rows"] > MAX_MOTES:
        raise ScenarioError(f"topology.columns x topology.rows = {topo['columns'] * topo['rows']} motes: at most "
                            f"{MAX_MOTES} (16-bit addresses)")
    field_ = data["field"]
    for what in ("robot", "phenomenon"):
        if data["anycast"]["robots" if what == "robot" else "owners"]:
            continue  # [[anycast.robots]] / [[anycast.owners]] replace it
        x, y = data[what]["x"], data[what]["y"]
        if not (0.0 <= x <= field_["width"] and 0.0 <= y <= field_["height"]):
            raise ScenarioError(f"{what}.x, {what}.y = ({x:g}, {y:g}) is outside the field (0..{field_['width']:g} x "
                                f"0..{field_['height']:g} ft)")
    _check_anycast(data)
    world = data["world"]
    if world["impassable"] <= world["ambient"]:
        raise ScenarioError("world.impassable must exceed world.ambient")
    for i, obstacle in enumerate(world["obstacles"]):
        if obstacle["shape"] not in ("rect", "circle", "polygon"):
            raise ScenarioError(f"world.obstacles.{i}.shape must be rect, circle or polygon, got {obstacle['shape']!r}")
        if obstacle["motes"] not in ("off", "on"):
            raise ScenarioError(f"world.obstacles.{i}.motes must be 'off' or 'on', got {obstacle['motes']!r}")


def _check_anycast(data: dict[str, Any]) -> None:
    """``[[anycast.owners]]`` and ``[[anycast.robots]]``: inside the field, ends after starts, distinct ids, and
    ``robot.step_min <= robot.step_max``."""
    field_ = data["field"]
    robot = data["robot"]
    if robot["step_min"] > robot["step_max"]:
        raise ScenarioError(f"robot.step_min ({robot['step_min']:g}) must not exceed robot.step_max "
                            f"({robot['step_max']:g})")
    ids: dict[int, str] = {}
    for kind in ("owners", "robots"):
        for i, item in enumerate(data["anycast"][kind]):
            where = f"anycast.{kind}.{i}"
            points = [("x", "y")] + ([("to_x", "to_y")] if kind == "owners" and item["speed"] > 0 else [])
            for kx, ky in points:
                x, y = item[kx], item[ky]
                if not (0.0 <= x <= field_["width"] and 0.0 <= y <= field_["height"]):
                    raise ScenarioError(f"{where}.{kx}, {where}.{ky} = ({x:g}, {y:g}) is outside the field "
                                        f"(0..{field_['width']:g} x 0..{field_['height']:g} ft)")
            if 0 <= item["end"] <= item["start"]:
                raise ScenarioError(f"{where}.end ({item['end']:g} s) must come after {where}.start "
                                    f"({item['start']:g} s), or be -1 (never)")
            if item["id"] >= 0:
                if item["id"] in ids and (kind == "robots" or ids[item["id"]].startswith("anycast.robots")):
                    raise ScenarioError(f"{where}.id {item['id']} is also {ids[item['id']]}'s")
                ids.setdefault(item["id"], where)


def load(name_or_path: str | Path = "fire-building", overrides: Iterable[str] = ()) -> Scenario:
    """Load and check a scenario (packaged name or path), applying ``--set`` style overrides."""
    name, source, text = _read(name_or_path)
    raw = parse_text(text, source)
    return from_dict(raw, name, source, text, overrides)


__all__ = ["DEFAULTS", "Scenario", "ScenarioError", "from_dict", "load", "packaged", "parse_text"]

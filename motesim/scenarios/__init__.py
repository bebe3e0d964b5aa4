"""Scenarios: TOML files describing a field, its sensors, the world, the robot and the mission.

``load("fire-building")`` reads a packaged scenario (``motesim/scenarios/<name>.toml``) or a path to a ``.toml``
file, fills every missing parameter from its default, applies ``--set a.b=value`` overrides and checks every key
and value against the schema (:data:`motesim.scenarios.schema.PARAMS`: one typed row per parameter). Errors are
:class:`ScenarioError` with ``file:line:col`` for TOML syntax (from ``tomllib``'s message), unknown keys (with the
closest known key) and bad values (the key, what it must be, the value given).

``docs/scenarios.md``'s parameter reference is generated from the schema (``python -m motesim.scenarios --doc``).
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Iterable

from motesim.errors import MotesimError
from motesim.safeio import InputFileError, exists, read_text
from motesim.scenarios.schema import (ABSOLUTE_ZERO, BY_KEY, DEFAULTS, FEET, ITEM_DEFAULTS, MAX_MOTES, PARAMS, SECONDS,
                                      Param)

EMPTY = "defaults"
"""The scenario name that loads no file: every parameter at its default (what ``motesim flood`` starts from)."""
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
    if text_name == EMPTY and not isinstance(name_or_path, Path):
        return EMPTY, EMPTY, ""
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
                            f"(or {EMPTY!r}, every parameter at its default, or a path to a .toml file)")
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


def _position_of(text: str, key: str) -> tuple[int, int] | None:
    """(line, column) of where ``key`` is given in the TOML ``text``, both from 1, or None when not found."""
    pattern = re.compile(rf"^\s*(\[\[?\s*)?([\w.\-\"]*\.)?\"?{re.escape(key)}\"?\s*(=|\]|\.)", re.M)
    match = pattern.search(text)
    if not match:
        return None
    line_start = text.rfind("\n", 0, match.start()) + 1
    column = text.find(key, match.start()) - line_start + 1
    return text.count("\n", 0, match.start()) + 1, max(1, column)


def _where(source: str, text: str, key: str) -> str:
    """``file:line:column`` of ``key`` in the scenario ``text`` (just ``file`` when it cannot be found)."""
    position = _position_of(text, key)
    return f"{source}:{position[0]}:{position[1]}" if position else source


def generic_key(path: str) -> str:
    """A value's key without list indices: ``world.fires.0.x`` -> ``world.fires.x``."""
    return re.sub(r"\.\d+(?=\.|$)", "", path)


def suggest(key: str, known: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the known key closest to a mistyped ``key``, or nothing."""
    close = difflib.get_close_matches(key, list(known), n=1, cutoff=0.7)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _type_name(kind: type) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "a list",
            dict: "a table"}.get(kind, kind.__name__)


def _check_value(path: str, value: Any) -> Any:
    """``value`` checked against the parameter ``path`` names (list items by index) and converted to its type."""
    param = BY_KEY[generic_key(path)]
    kind = param.type
    if kind is bool:
        ok = isinstance(value, bool)
    elif kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif kind is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok:
            try:
                value = float(value)
            except OverflowError:  # an integer beyond any double
                raise ScenarioError(f"{path} must be a finite number, got an integer of {len(str(value))} digits") \
                    from None
            if not math.isfinite(value):
                raise ScenarioError(f"{path} must be a finite number, got {value!r}")
    else:
        ok = isinstance(value, kind)
    if not ok:
        raise ScenarioError(f"{path} must be {_type_name(kind)}, got {value!r}")
    if param.choices and value not in param.choices:
        raise ScenarioError(f"{path} must be one of {', '.join(map(str, param.choices))}, got {value!r}")
    if param.positive and isinstance(value, (int, float)) and value <= 0:
        raise ScenarioError(f"{path} must be positive, got {value!r}")
    if param.range is not None and isinstance(value, (int, float)):
        low, high = param.range
        if not low <= value <= high:
            unit = " (°C: not below absolute zero)" if low == ABSOLUTE_ZERO else ""
            raise ScenarioError(f"{path} must be from {low:g} to {high:g}{unit}, got {value!r}")
    if param.key in ("topology.exclude", "topology.ids"):
        _check_ids(param.key, value)
    elif param.key == "world.obstacles.points":
        value = _check_points(path, value)
    return value


def _check_ids(key: str, value: list[Any]) -> None:
    for item in value:
        if isinstance(item, bool) or not isinstance(item, int) or not 0 <= item <= MAX_MOTES:
            raise ScenarioError(f"{key} lists mote ids (integers from 0 to {MAX_MOTES}), got {item!r}")
    seen: set[int] = set()
    for item in value if key == "topology.ids" else ():
        if item in seen:
            raise ScenarioError(f"topology.ids names mote {item} twice")
        seen.add(item)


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
            known = ", ".join(defaults)
            hint = suggest(full, (f"{path}.{k}" if path else k for k in defaults))
            raise ScenarioError(f"{_where(source, text, key)}: unknown key {full!r}{hint} (known keys"
                                f"{' in [' + generic_key(path) + ']' if path else ''}: {known})")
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
                out[key] = _check_value(full, value)
        except ScenarioError as exc:
            if str(exc).startswith(source):
                raise
            raise ScenarioError(f"{_where(source, text, key)}: {exc}") from None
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
    walked: list[str] = []
    for part in parts[:-1]:
        walked.append(part)
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ScenarioError(f"--set {key}: {'.'.join(walked[:-1])} has {len(node)} item(s); "
                                    f"{part!r} is not one of their indices")
            node = node[int(part)]
            continue
        if not isinstance(node, dict) or part not in node:
            raise _unknown(key, ".".join(walked), node)
        node = node[part]
    last = parts[-1]
    full = ".".join(parts)
    if isinstance(node, list):
        raise ScenarioError(f"--set {key}: give an index, e.g. --set {'.'.join(parts[:-1])}.0.{last}=...")
    if not isinstance(node, dict) or last not in node:
        raise _unknown(key, full, node)
    current = node[last]
    try:
        if isinstance(current, dict):
            raise ScenarioError(f"{full} is a table; set one of its keys ({', '.join(current)})")
        generic = generic_key(full)
        if generic in ITEM_DEFAULTS and isinstance(value, list):
            node[last] = [_merge(f"{generic}.{i}", ITEM_DEFAULTS[generic], item, "", "--set")
                          for i, item in enumerate(value)]
            return
        node[last] = _check_value(full, value)
    except ScenarioError as exc:
        message = str(exc)
        raise ScenarioError(message if message.startswith("--set") else f"--set {key}: {message}") from None


def _unknown(key: str, walked: str, node: Any) -> ScenarioError:
    """The error of ``--set key=...`` whose prefix ``walked`` names no parameter (``node``: the table above it)."""
    parent = walked.rpartition(".")[0]
    known = ", ".join(f"{parent}.{k}" if parent else k for k in node) if isinstance(node, dict) else ""
    hint = suggest(generic_key(walked), (p.key for p in PARAMS))
    return ScenarioError(f"--set {key}: unknown key {walked!r}{hint}" + (f" (known: {known})" if known else ""))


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
    if topo["ids"] and topo["kind"] != "ids":
        raise ScenarioError(f"topology.ids names the motes of topology.kind = 'ids'; topology.kind is "
                            f"{topo['kind']!r}")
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
    if (topo["kind"] != "file" and not topo["positions"] and not topo["motes"]
            and topo["columns"] * topo["rows"] > MAX_MOTES):
        raise ScenarioError(f"topology.columns x topology.rows = {topo['columns'] * topo['rows']} motes: at most "
                            f"{MAX_MOTES} (16-bit addresses); give topology.motes for fewer")
    if topo["kind"] in ("grid", "disturbed", "nss") and not topo["positions"] \
            and topo["motes"] > topo["columns"] * topo["rows"]:
        raise ScenarioError(f"topology.motes = {topo['motes']} is more than the {topo['columns']} x {topo['rows']} "
                            f"grid holds")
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


__all__ = ["ABSOLUTE_ZERO", "DEFAULTS", "EMPTY", "FEET", "ITEM_DEFAULTS", "MAX_MOTES", "PARAMS", "SECONDS", "Param", "Scenario",
           "ScenarioError", "from_dict", "generic_key", "load", "packaged", "parse_text", "suggest"]

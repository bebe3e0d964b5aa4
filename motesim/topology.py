"""Topologies in feet: regular grid, disturbed grid, uniform random, and ``id x y`` position files.

Every generator returns a :class:`Topology`: mote ids and an (N, 2) array of positions. The paper's field is
``grid(10, 10, spacing=10)``: 100 sensors over 100 x 100 ft (0.01 sensor/ft^2).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from motesim.errors import MotesimError
from motesim.safeio import InputFileError, read_text, write_text


class TopologyError(MotesimError, ValueError):
    """A topology file or parameter is unusable; the message names the file and line."""


@dataclass(frozen=True)
class Topology:
    ids: tuple[int, ...]
    positions: np.ndarray

    def __post_init__(self) -> None:
        if len(self.ids) != len(self.positions):
            raise TopologyError(f"{len(self.ids)} ids for {len(self.positions)} positions")

    def __len__(self) -> int:
        return len(self.ids)

    def __iter__(self) -> Iterator[tuple[int, float, float]]:
        for node_id, (x, y) in zip(self.ids, self.positions.tolist()):
            yield node_id, x, y

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the positions."""
        lo = self.positions.min(axis=0)
        hi = self.positions.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def _check_count(name: str, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise TopologyError(f"{name} must be a positive integer, got {value!r}")


def _check_length(name: str, value: float, allow_zero: bool = False) -> None:
    if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        raise TopologyError(f"{name} must be a {'non-negative' if allow_zero else 'positive'} finite number of feet, got {value!r}")


def grid(columns: int, rows: int, spacing: float = 10.0, origin: tuple[float, float] | None = None) -> Topology:
    """A regular grid; ids run row by row from the bottom-left corner. Default origin: half a spacing in, so
    that a 10 x 10 grid at 10 ft fills the paper's 100 x 100 ft square."""
    _check_count("columns", columns)
    _check_count("rows", rows)
    _check_length("spacing", spacing)
    ox, oy = origin if origin is not None else (spacing / 2, spacing / 2)
    ys, xs = np.mgrid[0:rows, 0:columns]
    positions = np.column_stack([ox + xs.ravel() * spacing, oy + ys.ravel() * spacing]).astype(float)
    return Topology(tuple(range(columns * rows)), positions)


def disturbed_grid(columns: int, rows: int, spacing: float = 10.0, disturbance: float = 0.3,
                   rng: np.random.Generator | None = None, origin: tuple[float, float] | None = None) -> Topology:
    """A grid (:func:`grid`) whose points move by independent uniform offsets of at most ``disturbance *
    spacing`` in x and y."""
    _check_length("disturbance", disturbance, allow_zero=True)
    if disturbance >= 0.5:
        raise TopologyError(f"disturbance must be below 0.5 of the spacing, got {disturbance!r}")
    base = grid(columns, rows, spacing, origin)
    rng = rng if rng is not None else np.random.default_rng(0)
    offsets = rng.uniform(-disturbance * spacing, disturbance * spacing, size=base.positions.shape)
    return Topology(base.ids, base.positions + offsets)


def uniform_random(count: int, width: float, height: float, rng: np.random.Generator | None = None,
                   pairs: bool = False) -> Topology:
    """``count`` motes uniformly at random over a width x height rectangle: every x, then every y; ``pairs``:
    each mote's x then its y (as Tython's ``sim.exec`` draws them)."""
    _check_count("count", count)
    _check_length("width", width)
    _check_length("height", height)
    rng = rng if rng is not None else np.random.default_rng(0)
    if pairs:
        positions = rng.uniform(0.0, (width, height), (count, 2))
    else:
        positions = np.column_stack([rng.uniform(0, width, count), rng.uniform(0, height, count)])
    return Topology(tuple(range(count)), positions)


def square_side(count: int) -> int:
    """The side of the smallest square grid holding ``count`` motes."""
    return max(1, math.ceil(math.sqrt(count)))


MAX_COORDINATE = 1e5  # feet
_INTEGER = re.compile(r"[0-9]{1,6}")
_NUMBER = re.compile(r"[-+]?([0-9]{1,30}(\.[0-9]{0,30})?|\.[0-9]{1,30})([eE][-+]?[0-9]{1,3})?")
"""The file format's numbers: decimal digits only (no ``1_0``, ``0x10``, ``inf`` or ``nan`` as Python reads them)."""


def load(path: str | Path) -> Topology:
    """Read an ``id x y`` file (feet; ``#`` and ``%`` comments (TinyOS LinkLayerModel style) and blank lines
    allowed; commas or whitespace between fields)."""
    path = Path(path)
    try:
        text = read_text(path, "topology file")
    except InputFileError as exc:
        raise TopologyError(str(exc)) from None
    ids: list[int] = []
    xy: list[tuple[float, float]] = []
    seen: dict[int, int] = {}
    placed: dict[tuple[float, float], int] = {}
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].split("%", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        fields = line.split()
        if len(fields) != 3:
            raise TopologyError(f"{path}:{number}: expected 'id x y', found {len(fields)} field(s): {raw.strip()!r}")
        if not _INTEGER.fullmatch(fields[0]):
            raise TopologyError(f"{path}:{number}: mote id {fields[0][:40]!r} is not an integer (decimal digits)")
        node_id = int(fields[0])
        if not 0 <= node_id < 0xFFFF:
            raise TopologyError(f"{path}:{number}: mote id {node_id} is outside 0..65534")
        bad = [text for text in fields[1:] if not _NUMBER.fullmatch(text)]
        if bad:
            raise TopologyError(f"{path}:{number}: coordinate {bad[0][:40]!r} of mote {node_id} is not a finite "
                                "decimal number")
        x, y = float(fields[1]), float(fields[2])
        if abs(x) > MAX_COORDINATE or abs(y) > MAX_COORDINATE:
            raise TopologyError(f"{path}:{number}: coordinates must be within {MAX_COORDINATE:g} ft, got "
                                f"{fields[1][:30]} {fields[2][:30]}")
        if node_id in seen:
            raise TopologyError(f"{path}:{number}: duplicate mote id {node_id} (first on line {seen[node_id]})")
        if (x, y) in placed:
            raise TopologyError(f"{path}:{number}: mote {node_id} is at the same position ({x:g}, {y:g}) as the mote "
                                f"on line {placed[(x, y)]}: two motes cannot share a place")
        seen[node_id] = number
        placed[(x, y)] = number
        ids.append(node_id)
        xy.append((x, y))
    if not ids:
        raise TopologyError(f"{path}: no motes found (expected lines of 'id x y')")
    return Topology(tuple(ids), np.array(xy, dtype=float))


def save(topology: Topology, path: str | Path) -> None:
    """Write an ``id x y`` file that :func:`load` reads back exactly."""
    lines = [f"{node_id} {x!r} {y!r}" for node_id, x, y in topology]
    write_text(path, "# id x y (feet)\n" + "\n".join(lines) + "\n", what="topology file")

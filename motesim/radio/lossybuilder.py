"""TOSSIM 1.x's LossyBuilder in Python: place motes, draw every link's bit-error rate, write a ``.nss`` file.

The Java tool (``tinyos-1.x/tools/java/net/tinyos/sim/LossyBuilder.java`` with ``lossy/TopologyGenerator``,
``EmpiricalModel`` and ``SimRandom``), step for step, so that the same seed gives the same file byte for byte:

* placement: ``grid`` puts mote ``id = i * gridY + j`` at ``x = 10 + i * s``, ``y = 10 + j * s`` (feet) for
  ``i < gridX``, ``j < gridY``; ``uniform`` draws ``gridX * gridY`` motes with ``x = random() * s`` and
  ``y = random() * s`` (so ``-s`` is the side of the square); ``-i FILE`` reads ``x y`` pairs, mote ids in file order;
* for every ordered pair (i, j) of the mote list, self pairs included, at ``distance = sqrt(dx*dx + dy*dy) <= 50``
  ft: EmpiricalModel's Woo table row for ``distance * scaling`` (the first row at or beyond it, the last beyond the
  table); when the row's deviation is below 1e-7 the loss is ``1 - mean`` with no draw, else Box-Muller
  ``z = sqrt(-2 ln r1) cos(2 pi r2)`` from two ``random()`` draws and loss ``min(1, max(0, 1 - (mean + sd z)))``;
  the loss is truncated to a whole percent and mapped through the loss-to-BER table (0 % gives 0, 100 % gives 0.5);
* ``random()`` is one static ``java.util.Random`` seeded by ``new SimRandom(seed)``: the 48-bit LCG and
  ``nextDouble`` (:class:`JavaRandom`), shared by placement and link draws in that order.

Additions of motesim's (not in the Java tool, which hard-codes the scaling factor to 1 and knows only ``grid`` and
``uniform``): ``-k`` sets the range scaling factor, and ``-t random`` draws ``gridX * gridY`` motes uniformly over
the rectangle the grid's cells cover, ``x = 10 + random() * gridX * s``, ``y = 10 + random() * gridY * s``.

    python -m motesim.radio.lossybuilder [-t grid|uniform|random] [-d X Y] [-s S] [-k K] [-seed N] [-i FILE] [-p]
                                         [-o FILE]
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import NoReturn, Sequence

import numpy as np

from motesim.errors import MotesimError
from motesim.radio.channel import empirical_tables
from motesim.radio.nss import LossyTopology, NssError, java_double, nss_lines, read_ascii

INTERFERENCE_RANGE_FT = 50.0
"""EmpiricalModel.getInterferenceRange: only pairs this close get a line."""
MAX_BUILDER_MOTES = 65535
_MULTIPLIER = 0x5DEECE66D
_MASK = (1 << 48) - 1


class LossyBuilderError(MotesimError, ValueError):
    """Unusable LossyBuilder parameters or positions file; the message names the option or file, line and column."""


class JavaRandom:
    """``java.util.Random``'s generator: the 48-bit linear congruential sequence and ``nextDouble``."""

    def __init__(self, seed: int) -> None:
        self._seed = (seed ^ _MULTIPLIER) & _MASK

    def _next(self, bits: int) -> int:
        self._seed = (self._seed * _MULTIPLIER + 0xB) & _MASK
        return self._seed >> (48 - bits)

    def next_double(self) -> float:
        return ((self._next(26) << 27) + self._next(27)) * 2.0**-53


@dataclass(frozen=True)
class Placement:
    """Mote positions in feet, row = mote id."""

    positions: np.ndarray


def grid_positions(grid_x: int, grid_y: int, spacing: float) -> np.ndarray:
    """LossyBuilder's grid: mote ``i * grid_y + j`` at ``(10 + i * spacing, 10 + j * spacing)`` feet."""
    i, j = np.divmod(np.arange(grid_x * grid_y), grid_y)
    return np.column_stack([10.0 + i * float(spacing), 10.0 + j * float(spacing)])


def square_grid_shape(count: int) -> tuple[int, int]:
    """``(X, Y)`` of the square grid holding ``count`` motes: ``Y = ceil(sqrt(count))``, ``X = ceil(count / Y)``."""
    side = max(1, math.isqrt(count - 1) + 1) if count > 0 else 1
    return -(-count // side), side


def square_grid_positions(count: int, spacing: float) -> np.ndarray:
    """The first ``count`` motes of LossyBuilder's grid of :func:`square_grid_shape`: where a ``.nss`` file made by
    ``-t grid -d X Y -s spacing`` puts them (the square grid's rule)."""
    return grid_positions(*square_grid_shape(count), spacing)[:count]


def place(kind: str, grid_x: int, grid_y: int, spacing: float, rng: JavaRandom) -> np.ndarray:
    """Positions for ``-t kind`` (see the module docstring); ``uniform`` and ``random`` draw from ``rng``."""
    _check_grid(grid_x, grid_y)
    if not (math.isfinite(spacing) and spacing > 0):
        raise LossyBuilderError(f"lossybuilder: -s must be a positive finite number of feet, got {spacing!r}")
    total = grid_x * grid_y
    match kind:
        case "grid":
            return grid_positions(grid_x, grid_y, spacing)
        case "uniform" | "random":
            width, height, origin = ((spacing, spacing, 0.0) if kind == "uniform"
                                     else (grid_x * spacing, grid_y * spacing, 10.0))
            out = np.empty((total, 2))
            for k in range(total):
                out[k, 0] = origin + rng.next_double() * width
                out[k, 1] = origin + rng.next_double() * height
            return out
    raise LossyBuilderError(f"lossybuilder: unknown topology {kind!r} (grid, uniform or random)")


def _check_grid(grid_x: int, grid_y: int) -> None:
    if grid_x <= 0 or grid_y <= 0 or grid_x * grid_y > MAX_BUILDER_MOTES:
        raise LossyBuilderError(f"lossybuilder: -d needs two positive sizes with at most {MAX_BUILDER_MOTES} motes "
                                f"in all, got {grid_x} x {grid_y}")


_PAIR = re.compile(r"[ \t]*([^ \t]+)[ \t]+([^ \t]+)[ \t]*")
_PLAIN = re.compile(r"-?(?:[0-9]+\.?[0-9]*|\.[0-9]+)")


def read_positions(path: str | Path, max_bytes: int = 16 * 1024 * 1024) -> np.ndarray:
    """``-i FILE``: one ``x y`` pair (plain decimals, feet) per line, mote ids in line order."""
    try:
        text = read_ascii(Path(path), max_bytes, "a positions file", "'x y' lines")
    except NssError as exc:
        raise LossyBuilderError(str(exc)) from None
    rows: list[tuple[float, float]] = []
    for number, line in enumerate(text.split("\n"), start=1):
        line = line.removesuffix("\r")
        if not line.strip(" \t"):
            continue
        match = _PAIR.fullmatch(line)
        if match is None:
            raise LossyBuilderError(f"{path}:{number}:1: expected 'x y' (two numbers of feet), found {line[:40]!r}")
        for group in (1, 2):
            if not _PLAIN.fullmatch(match[group]) or abs(float(match[group])) > 1e5:
                raise LossyBuilderError(f"{path}:{number}:{match.start(group) + 1}: {match[group][:40]!r} is not a "
                                        f"plain decimal number of feet within 1e5")
        rows.append((float(match[1]), float(match[2])))
        if len(rows) > MAX_BUILDER_MOTES:
            raise LossyBuilderError(f"{path}:{number}: more than {MAX_BUILDER_MOTES} motes")
    if not rows:
        raise LossyBuilderError(f"{path}: no positions found (expected lines of 'x y')")
    return np.array(rows, dtype=float)


def _loss(distance: float, scaling: float, rng: JavaRandom, rows: list[tuple[float, float, float]]) -> float:
    """EmpiricalModel.getPacketLossRate: the packet loss drawn for one ordered pair."""
    scaled = distance * scaling
    row = next((r for r in rows if scaled <= r[0]), rows[-1])
    mean, std = row[1], row[2]
    if std < 0.0000001:
        return 1.0 - mean
    r1 = rng.next_double()
    r2 = rng.next_double()
    root = math.sqrt(-2.0 * math.log(r1)) if r1 > 0.0 else math.inf  # Java: log(0) = -inf
    z = root * math.cos(2.0 * math.pi * r2)
    p = 1.0 - (mean + std * z)
    if math.isnan(p):
        return p  # Java's Math.max and Math.min pass NaN on
    return min(1.0, max(0.0, p))


def _bit_error(packet: float, loss_to_ber: list[float]) -> float:
    """EmpiricalModel.packetErrorToBitError: whole percent (truncated), 0 -> 0, >= 100 -> 0.5."""
    if packet == 0.0 or math.isnan(packet):  # (int)(NaN * 100) is 0 in Java
        return 0.0
    percent = int(packet * 100.0)
    if percent <= 0:
        return 0.0
    if percent >= 100:
        return 0.5
    return loss_to_ber[percent]


def draw_links(positions: np.ndarray, rng: JavaRandom, scaling: float = 1.0) -> LossyTopology:
    """TopologyGenerator.generate with EmpiricalModel: every ordered pair within 50 ft, in mote-list order."""
    if not (math.isfinite(scaling) and scaling > 0):
        raise LossyBuilderError(f"lossybuilder: the scaling factor must be a positive finite number, got {scaling!r}")
    tables = empirical_tables()
    rows = list(zip(tables.distance_ft.tolist(), tables.prr_mean.tolist(), tables.prr_std.tolist()))
    loss_to_ber = tables.loss_to_ber.tolist()
    pos = positions.tolist()
    from scipy.spatial import cKDTree

    tree = cKDTree(positions)
    near = tree.query_ball_point(positions, INTERFERENCE_RANGE_FT * (1 + 1e-9) + 1e-9)
    ber: dict[tuple[int, int], float] = {}
    for i, (x1, y1) in enumerate(pos):
        for j in sorted(near[i]):  # the exact test below decides; the tree only skips far pairs
            x2, y2 = pos[j]
            dx, dy = x1 - x2, y1 - y2
            distance = math.sqrt(dx * dx + dy * dy)
            if distance <= INTERFERENCE_RANGE_FT:
                value = _bit_error(_loss(distance, scaling, rng, rows), loss_to_ber)
                if i != j:
                    ber[(i, j)] = value
    return LossyTopology(len(pos), ber, positions.copy())


def build(kind: str = "grid", grid_x: int = 10, grid_y: int = 10, spacing: float = 5.0, seed: int = 0,
          scaling: float = 1.0, positions: np.ndarray | None = None) -> LossyTopology:
    """Place the motes (or take ``positions``) and draw the links, as ``java SeededLossyBuilder seed ...`` does."""
    rng = JavaRandom(seed)
    pos = positions if positions is not None else place(kind, grid_x, grid_y, spacing, rng)
    return draw_links(pos, rng, scaling)


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; errors go to stderr as one paragraph with exit status 2."""
    try:
        return _main(list(sys.argv[1:] if argv is None else argv))
    except MotesimError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise LossyBuilderError(f"lossybuilder: {message}")


def _main(argv: list[str]) -> int:
    ap = _Parser(prog="python -m motesim.radio.lossybuilder",
                 description="TOSSIM 1.x's LossyBuilder: write a .nss topology (src:dst:BER lines).")
    ap.add_argument("-t", dest="kind", default="grid", choices=("grid", "uniform", "random"), help="placement")
    ap.add_argument("-d", nargs=2, type=int, default=(10, 10), metavar=("X", "Y"), help="grid size (default 10 10)")
    ap.add_argument("-s", type=float, default=5.0, help="spacing in feet (uniform: side of the square; default 5)")
    ap.add_argument("-k", type=float, default=1.0, help="range scaling factor (default 1, as the Java tool)")
    ap.add_argument("-seed", "--seed", type=int, default=0, help="SimRandom seed (default 0)")
    ap.add_argument("-i", type=Path, default=None, metavar="FILE", help="positions file of 'x y' lines")
    ap.add_argument("-p", action="store_true", help="write positions ('x y' lines), not links")
    ap.add_argument("-o", type=Path, default=None, metavar="FILE", help="output file (default: standard output)")
    args = ap.parse_args(argv)
    if not -(1 << 63) <= args.seed < (1 << 63):
        raise LossyBuilderError(f"lossybuilder: -seed must fit a Java long, got {args.seed}")
    rng = JavaRandom(args.seed)
    if args.i is not None:
        positions = read_positions(args.i)
    else:
        _check_grid(*args.d)
        positions = place(args.kind, args.d[0], args.d[1], args.s, rng)
    if args.p:
        lines = [f"{java_double(x)} {java_double(y)}\n" for x, y in positions.tolist()]
    else:
        lines = nss_lines(draw_links(positions, rng, args.k))
    text = "".join(lines)
    if args.o is None:
        sys.stdout.write(text)
        return 0
    try:
        args.o.write_text(text, encoding="ascii")
    except OSError as exc:
        raise LossyBuilderError(f"lossybuilder: cannot write {args.o}: {exc.strerror or exc}") from None
    return 0


if __name__ == "__main__":
    sys.exit(main())

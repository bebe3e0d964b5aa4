"""TOSSIM 2's LinkLayerModel (``net.tinyos.sim.LinkLayerModel``) in numpy: topologies of link gains and noise floors.

The model, as the Java tool computes it (tinyos-main ``tools/tinyos/java/net/tinyos/sim/LinkLayerModel.java``):

* positions: GRID (``TOPOLOGY = 1``: node i at ``(i % sqrt N, i // sqrt N) * GRID_UNIT``), UNIFORM (2: one node
  uniformly in each cell of a sqrt N x sqrt N grid over the terrain), RANDOM (3: uniform over the terrain) or FILE
  (4: ``TOPOLOGY_FILE`` lines ``node x y``); UNIFORM and RANDOM redraw a node closer than ``D0`` to an earlier one;
* per node, correlated Gaussians ``(rn1, rn2)`` through the Cholesky factor of ``[[S11, S12], [S21, S22]]``:
  noise floor ``NOISE_FLOOR + t11 rn1`` and output-power offset ``t12 rn1 + t22 rn2`` (hardware asymmetry);
* per unordered pair at distance d, one path loss ``-PL_D0 - 10 n log10(d / D0) + N(0, sigma)`` (shadowing shared
  by both directions) and gain ``i -> j`` = path loss + node i's output-power offset.

Output is TOSSIM's topology format (``gain\\tSRC\\tDST\\tDB`` lines then ``noise\\tNODE\\tFLOOR\\tWGN``, two
decimals). The random draws come from numpy, not java.util.Random, so files differ number for number from the Java
tool's while following the same distributions. ``min_gain`` (not in the Java tool) drops links weaker than a
bound, for networks of thousands of motes where the full N^2 table does not fit.

    python -m motesim.radio.tossim2.linkgain CONFIG [--seed S] [--out DIR] [--min-gain DB]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import dataclass, replace
from typing import Iterator

import re

import numpy as np

from motesim.errors import MotesimError
from motesim.safeio import InputFileError, read_text, write_text


class LinkGainConfigError(MotesimError, ValueError):
    """A LinkLayerModel configuration that cannot make a topology (named file, line and column)."""


@dataclass(frozen=True)
class LinkLayerConfig:
    """LinkLayerModel's parameters; the defaults are ``tos/lib/tossim/gain/mica2grid.txt``'s."""

    path_loss_exponent: float = 3.0
    shadowing_standard_deviation: float = 4.0
    pl_d0: float = 55.0
    d0: float = 1.0
    noise_floor: float = -105.0
    white_gaussian_noise: float = 4.0
    s11: float = 3.7
    s12: float = -3.3
    s21: float = -3.3
    s22: float = 6.0
    topology: int = 1
    grid_unit: float = 5.0
    number_of_nodes: int = 225
    topology_file: str | None = None
    terrain_x: float = 0.0
    terrain_y: float = 0.0


_KEYS = {
    "PATH_LOSS_EXPONENT": ("path_loss_exponent", float, 0.0), "SHADOWING_STANDARD_DEVIATION":
    ("shadowing_standard_deviation", float, 0.0), "PL_D0": ("pl_d0", float, 0.0), "D0": ("d0", float, None),
    "NOISE_FLOOR": ("noise_floor", float, None), "WHITE_GAUSSIAN_NOISE": ("white_gaussian_noise", float, 0.0),
    "S11": ("s11", float, 0.0), "S12": ("s12", float, None), "S21": ("s21", float, None), "S22": ("s22", float, 0.0),
    "TOPOLOGY": ("topology", int, None), "GRID_UNIT": ("grid_unit", float, None),
    "NUMBER_OF_NODES": ("number_of_nodes", int, None), "TOPOLOGY_FILE": ("topology_file", str, None),
    "TERRAIN_DIMENSIONS_X": ("terrain_x", float, 0.0), "TERRAIN_DIMENSIONS_Y": ("terrain_y", float, 0.0),
}


MAX_NODES = 65535
"""The most nodes a configuration may ask for (16-bit mote ids)."""
MAX_LINKS = 50_000_000
"""The most directed links generated without ``min_gain`` (about 1.2 GB of arrays): beyond, ask for ``min_gain``."""
MAX_MAGNITUDE = 1e6
"""The largest magnitude of a real parameter (dB, metres): beyond any radio, and far from float overflow."""
_INT = re.compile(r"[-+]?[0-9]{1,12}")
_REAL = re.compile(r"[-+]?([0-9]{1,30}(\.[0-9]{0,30})?|\.[0-9]{1,30})([eE][-+]?[0-9]{1,3})?")
"""The numbers of the file formats: decimal only (no ``nan``, ``inf``, ``1_0`` or ``0x10``)."""


def _number(text: str, kind: type, where: str, what: str) -> int | float:
    """``text`` as an int or a finite float of at most :data:`MAX_MAGNITUDE`; an error naming ``where`` if not."""
    if not (_INT if kind is int else _REAL).fullmatch(text):
        raise LinkGainConfigError(f"{where}: {text[:40]!r} is not {'an integer' if kind is int else 'a number'}"
                                  f"{' (' + what + ')' if what else ''}")
    value = int(text) if kind is int else float(text)
    if not math.isfinite(value) or abs(value) > MAX_MAGNITUDE:
        raise LinkGainConfigError(f"{where}: {what or 'the value'} must be within +-{MAX_MAGNITUDE:g}, got "
                                  f"{text[:40]}")
    return value


def _read(path: str, what: str) -> str:
    try:
        return read_text(path, what)
    except InputFileError as exc:
        raise LinkGainConfigError(str(exc)) from None


def read_config(path: str) -> LinkLayerConfig:
    """Parse a LinkLayerModel configuration (``KEY = VALUE;`` lines, ``%`` comments)."""
    values: dict[str, object] = {}
    for lineno, line in enumerate(_read(path, "LinkLayerModel configuration").splitlines(), 1):
        text = line.strip()
        if not text or text.startswith("%"):
            continue
        parts = [p for p in text.replace("=", " ").replace(";", " ").split() if p]
        if not parts:
            raise LinkGainConfigError(f"{path}, line {lineno}, column 1: expected 'KEY = VALUE;', got {text[:40]!r}")
        col = line.find(parts[0]) + 1
        if parts[0] not in _KEYS:
            raise LinkGainConfigError(f"{path}, line {lineno}, column {col}: unknown parameter {parts[0][:40]!r} "
                                      f"(known: {', '.join(_KEYS)})")
        if len(parts) != 2:
            raise LinkGainConfigError(f"{path}, line {lineno}, column {col}: expected '{parts[0]} = VALUE;'")
        field, kind, low = _KEYS[parts[0]]
        where = f"{path}, line {lineno}, column {line.find(parts[1]) + 1}"
        value: object = parts[1] if kind is str else _number(parts[1], kind, where, parts[0])
        if low is not None and isinstance(value, float) and value < low:
            raise LinkGainConfigError(f"{where}: {parts[0]} must not be negative, got {value}")
        if field == "topology_file":
            value = os.path.join(os.path.dirname(os.path.abspath(path)), str(value))
        values[field] = value
    config = replace(LinkLayerConfig(), **values)  # type: ignore[arg-type]
    try:
        check(config)
    except LinkGainConfigError as err:
        raise LinkGainConfigError(f"{path}: {err}") from None
    return config


def check(c: LinkLayerConfig) -> None:
    """The Java tool's consistency checks, as errors naming the parameter."""
    if c.d0 <= 0:
        raise LinkGainConfigError(f"D0 must be positive, got {c.d0}")
    for name, value in vars(c).items():
        if isinstance(value, float) and (not math.isfinite(value) or abs(value) > MAX_MAGNITUDE):
            raise LinkGainConfigError(f"{name.upper()} must be a finite number within +-{MAX_MAGNITUDE:g}, got "
                                      f"{value!r}")
    if isinstance(c.number_of_nodes, bool) or not isinstance(c.number_of_nodes, int) \
            or not 0 < c.number_of_nodes <= MAX_NODES:
        raise LinkGainConfigError(f"NUMBER_OF_NODES must be an integer from 1 to {MAX_NODES}, got "
                                  f"{c.number_of_nodes!r}")
    if c.topology not in (1, 2, 3, 4):
        raise LinkGainConfigError(f"TOPOLOGY must be 1 (grid), 2 (uniform), 3 (random) or 4 (file), got {c.topology}")
    side = math.isqrt(c.number_of_nodes)
    if c.topology in (1, 2) and side * side != c.number_of_nodes:
        raise LinkGainConfigError(f"a {'GRID' if c.topology == 1 else 'UNIFORM'} topology needs NUMBER_OF_NODES "
                                  f"to be a square, got {c.number_of_nodes}")
    if c.topology == 1 and c.grid_unit < c.d0:
        raise LinkGainConfigError(f"GRID_UNIT ({c.grid_unit}) must be at least D0 ({c.d0})")
    if c.topology in (2, 3):
        if c.terrain_x <= 0 or c.terrain_y <= 0:
            raise LinkGainConfigError("UNIFORM and RANDOM topologies need TERRAIN_DIMENSIONS_X and _Y")
        if c.topology == 2 and c.terrain_x != c.terrain_y:
            raise LinkGainConfigError("a UNIFORM topology needs a square terrain")
        if math.sqrt(c.terrain_x * c.terrain_y / c.number_of_nodes) < 1.4 * c.d0:
            raise LinkGainConfigError("density is too high for D0: increase the terrain")
    if c.topology == 4 and not c.topology_file:
        raise LinkGainConfigError("TOPOLOGY = 4 needs TOPOLOGY_FILE")
    if not (c.s11 == 0 and c.s22 == 0):
        if c.s11 == 0:
            raise LinkGainConfigError("S11 and S22 must both be 0 (symmetric links) or S11 positive")
        if c.s12 != c.s21:
            raise LinkGainConfigError(f"the covariance matrix must be symmetric: S12 = {c.s12}, S21 = {c.s21}")
        if abs(c.s12) > math.sqrt(c.s11 * c.s22):
            raise LinkGainConfigError("|S12| must not exceed sqrt(S11 S22) (a correlation within [-1, 1])")


def _read_positions(path: str, n: int) -> np.ndarray:
    pos = np.full((n, 2), np.nan)
    for lineno, line in enumerate(_read(path, "TOPOLOGY_FILE").splitlines(), 1):
        if not line.strip() or line.startswith("%") or line.startswith(" "):
            continue
        parts = line.split()
        if len(parts) < 3:
            raise LinkGainConfigError(f"{path}, line {lineno}: expected 'node x y', got {line.strip()[:60]!r}")
        where = f"{path}, line {lineno}"
        node = int(_number(parts[0], int, where, "node"))
        x, y = (float(_number(text, float, where, f"node {node}'s {axis}")) for text, axis in zip(parts[1:3], "xy"))
        if not 0 <= node < n:
            raise LinkGainConfigError(f"{where}: node {node} is outside 0..{n - 1}")
        pos[node] = (x, y)
    missing = np.nonzero(np.isnan(pos[:, 0]))[0]
    if len(missing):
        raise LinkGainConfigError(f"{path}: no position for node {int(missing[0])} (NUMBER_OF_NODES = {n})")
    return pos


def positions(c: LinkLayerConfig, rng: np.random.Generator) -> np.ndarray:
    """Node positions (N x 2, metres) for the configuration's topology."""
    n = c.number_of_nodes
    i = np.arange(n)
    if c.topology == 1:
        side = math.isqrt(n)
        return np.stack([(i % side) * c.grid_unit, (i // side) * c.grid_unit], axis=1).astype(float)
    if c.topology == 4:
        assert c.topology_file is not None
        pos = _read_positions(c.topology_file, n)
        from scipy.spatial import cKDTree
        if n > 1 and cKDTree(pos).query_pairs(c.d0 * (1 - 1e-12)):
            raise LinkGainConfigError(f"{c.topology_file}: two nodes are closer than D0 = {c.d0}")
        return pos
    cell = math.sqrt(c.terrain_x * c.terrain_y / n)
    side = math.isqrt(n)
    out = np.zeros((n, 2))
    from scipy.spatial import cKDTree
    for k in range(n):  # redraw a node too close to an earlier one, as the Java tool does
        for _ in range(10_000):
            if c.topology == 2:
                p = np.array([(k % side) * cell, (k // side) * cell]) + rng.random(2) * cell
            else:
                p = rng.random(2) * (c.terrain_x, c.terrain_y)
            if k == 0 or np.min(np.hypot(*(out[:k] - p).T)) >= c.d0:
                break
        else:
            raise LinkGainConfigError(f"could not place node {k} at least D0 = {c.d0} from the others")
        out[k] = p
    del cKDTree
    return out


def radio_offsets(c: LinkLayerConfig, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Per node: noise floor (dBm) and output-power offset (dB), correlated through S."""
    n = c.number_of_nodes
    t11 = t12 = t22 = 0.0
    if not (c.s11 == 0 and c.s22 == 0):
        t11 = math.sqrt(c.s11)
        t12 = c.s12 / math.sqrt(c.s11)
        t22 = math.sqrt((c.s11 * c.s22 - c.s12 ** 2) / c.s11)
    rn = rng.standard_normal((n, 2))
    return c.noise_floor + t11 * rn[:, 0], t12 * rn[:, 0] + t22 * rn[:, 1]


@dataclass
class LinkGains:
    """A generated topology: positions, noise floors, and directed links (src, dst, gain dB)."""

    positions: np.ndarray
    noise_floor: np.ndarray
    white_gaussian_noise: float
    src: np.ndarray
    dst: np.ndarray
    gain: np.ndarray

    def lines(self) -> Iterator[str]:
        """TOSSIM's topology file, line by line (gain lines in the Java tool's order, then noise lines)."""
        for s, d, g in zip(self.src.tolist(), self.dst.tolist(), np.round(self.gain, 2).tolist()):
            yield f"gain\t{s}\t{d}\t{g:.2f}\n"
        for k, floor in enumerate(np.round(self.noise_floor, 2).tolist()):
            yield f"noise\t{k}\t{floor:.2f}\t{self.white_gaussian_noise:.2f}\n"


def generate(c: LinkLayerConfig, seed: int = 0, min_gain: float | None = None) -> LinkGains:
    """Draw a topology (see the module docstring); ``min_gain`` keeps only links at least that strong."""
    check(c)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise LinkGainConfigError(f"the seed must be an integer from 0 to 2**63 - 1, got {seed!r}")
    if min_gain is not None and (isinstance(min_gain, bool) or not isinstance(min_gain, (int, float))
                                 or not math.isfinite(min_gain)):
        raise LinkGainConfigError(f"min_gain must be a finite number of dB, got {min_gain!r}")
    if min_gain is None and c.number_of_nodes * (c.number_of_nodes - 1) > MAX_LINKS:
        raise LinkGainConfigError(f"NUMBER_OF_NODES = {c.number_of_nodes} makes {c.number_of_nodes ** 2 - c.number_of_nodes} "
                                  f"links, more than {MAX_LINKS}: give min_gain (--min-gain DB) to keep the strong ones")
    rng = np.random.default_rng(seed)
    pos = positions(c, rng)
    floor, power = radio_offsets(c, rng)
    n = len(pos)
    srcs, dsts, gains = [], [], []
    block = max(1, 2_000_000 // max(1, n))
    for lo in range(0, n, block):  # rows i with their pairs j > i, a block of rows at a time
        rows = np.arange(lo, min(n, lo + block))
        i, j = np.nonzero(np.arange(n)[None, :] > rows[:, None])
        i = rows[i]
        d = np.hypot(*(pos[i] - pos[j]).T)
        loss = (-c.pl_d0 - 10 * c.path_loss_exponent * np.log10(d / c.d0)
                + rng.standard_normal(len(i)) * c.shadowing_standard_deviation)
        g_ij, g_ji = power[i] + loss, power[j] + loss
        s = np.stack([i, j], axis=1).ravel()
        t = np.stack([j, i], axis=1).ravel()
        g = np.stack([g_ij, g_ji], axis=1).ravel()
        if min_gain is not None:
            keep = g >= min_gain
            s, t, g = s[keep], t[keep], g[keep]
        srcs.append(s)
        dsts.append(t)
        gains.append(g)
    cat = (lambda parts, dt: np.concatenate(parts).astype(dt) if parts else np.zeros(0, dt))
    return LinkGains(pos, floor, c.white_gaussian_noise, cat(srcs, np.int64), cat(dsts, np.int64),
                     cat(gains, np.float64))


def _seed(text: str) -> int:
    if not re.fullmatch(r"[0-9]{1,19}", text) or int(text) >= 2**63:
        raise argparse.ArgumentTypeError(f"expected an integer seed from 0 to 2**63 - 1, got {text[:40]!r}")
    return int(text)


def _gain(text: str) -> float:
    if not _REAL.fullmatch(text) or not math.isfinite(float(text)):
        raise argparse.ArgumentTypeError(f"expected a finite number of dB, got {text[:40]!r}")
    return float(text)


def main(argv: list[str] | None = None) -> int:
    """The command line; exit status 0, or 2 with one line on stderr for bad input or an unusable --out."""
    ap = argparse.ArgumentParser(prog="python -m motesim.radio.tossim2.linkgain", description=__doc__.split("\n")[0])
    ap.add_argument("config")
    ap.add_argument("--seed", type=_seed, default=0)
    ap.add_argument("--out", default=".", help="directory for linkgain.out and topology.out")
    ap.add_argument("--min-gain", type=_gain, default=None)
    args = ap.parse_args(argv)
    try:
        config = read_config(args.config)
        result = generate(config, args.seed, args.min_gain)
        try:
            os.makedirs(args.out, exist_ok=True)
        except (OSError, ValueError) as exc:
            raise LinkGainConfigError(f"--out {args.out}: cannot make the folder: "
                                      f"{getattr(exc, 'strerror', None) or exc}") from None
        write_text(os.path.join(args.out, "linkgain.out"), "".join(result.lines()), args.out)
        write_text(os.path.join(args.out, "topology.out"),
                   "".join(f"{k}\t{x:.2f}\t{y:.2f}\n" for k, (x, y) in enumerate(result.positions.tolist())),
                   args.out)
    except MotesimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

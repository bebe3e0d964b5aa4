"""Link models: which motes hear which, and with what bit-error rate.

A :class:`ChannelModel` owns the positions of all radios and answers, for each sender, the receivers that can hear
it and the bit-error rate of each directed link (0.5 means heard as noise only). The :class:`~motesim.radio.medium.Medium`
asks it at every transmission; when a mote moves, the model redraws that mote's links.

:class:`EmpiricalChannel` is TOSSIM 1.x's empirical probabilistic bit-error model as its LossyBuilder and TinyViz's
radio plugin applied it: per ordered pair, distance times the range scaling factor ``k`` selects the first row of
Woo et al.'s packet-reception table at or beyond it (the last row beyond 42 ft); a PRR is drawn from a normal with
that row's mean and deviation, clamped to [0, 1]; the loss is truncated to a whole percent and mapped to a bit-error
rate with TOSSIM's table (100 % loss gives 0.5). Each direction is drawn independently, so links are asymmetric.
Neighbour search uses scipy's cKDTree.

Links among radios that never moved live in one sorted array per sender. A radio that moves becomes *mobile*: its
own links are redrawn into its arrays at every move, and the links towards it from static senders are kept in small
per-sender dictionaries, so a move costs a few dictionary updates rather than rebuilding neighbours' arrays.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from importlib import resources
from typing import Protocol

import numpy as np
from scipy.spatial import cKDTree

from motesim.errors import MotesimError

NOISE_BER = 0.5


class LinkModelError(MotesimError, ValueError):
    """A link model's parameter (``k``, irregularity, range, radius, a link's bit-error rate, a position) out of
    its range, or a shipped table malformed; the message names the parameter and the value."""


class ChannelModel(Protocol):
    """What the medium needs from a link model."""

    positions: np.ndarray
    """Radio positions (N x 2 feet, row = radio index), kept up to date by :meth:`move` (angles of arrival)."""

    def attach(self, positions: np.ndarray, rng: np.random.Generator) -> None:
        """Take the initial positions (N x 2 feet, row i = radio index i) and draw every link."""

    def audible(self, sender: int) -> tuple[np.ndarray, np.ndarray]:
        """Receivers (radio indices, int64 array) that hear ``sender``, and each link's bit-error rate.

        The medium caches what it derives from these arrays for as long as the same two objects come back, so a
        model that changes a sender's links must return new arrays rather than edit them in place.
        """

    def move(self, index: int, x: float, y: float) -> None:
        """Radio ``index`` is now at (x, y): redraw its links in both directions."""

    def redraw(self) -> None:
        """Draw every link again from the current positions."""

    def link_ber(self, src: int, dst: int) -> float:
        """Bit-error rate of the directed link src -> dst (0.5 when not audible)."""

    def link_prr(self, src: int, dst: int) -> float:
        """The drawn packet-reception rate of src -> dst (0 when not audible)."""

    def set_link(self, src: int, dst: int, ber: float) -> None:
        """Override one directed link's bit-error rate (Tython's ``radio.setLossRate``)."""



class LinkEffect(Protocol):
    """An effect on the links a position-based channel draws, applied after the channel's own model (as ns-3 chains
    a PropagationLossModel after another with ``SetNext``): :class:`~motesim.radio.obstruction.Obstruction` cuts
    the links that cross a wall. It draws no random numbers, so the channel's draws are the same with it or without.
    """

    def keep(self, positions: np.ndarray, src: np.ndarray, dst: np.ndarray, keep: np.ndarray) -> np.ndarray:
        """Of the links ``src[i] -> dst[i]`` between radios at ``positions`` (N x 2 feet), which to keep, given
        ``keep``, the ones the channel (and the effects before this one) kept."""


@dataclass(frozen=True)
class EmpiricalTables:
    """TOSSIM 1.x's two tables (see ``motesim/data/tossim1/SOURCES.md``)."""

    distance_ft: np.ndarray
    prr_mean: np.ndarray
    prr_std: np.ndarray
    loss_to_ber: np.ndarray

    @classmethod
    def load(cls) -> "EmpiricalTables":
        base = resources.files("motesim") / "data" / "tossim1"
        with (base / "empirical_prr_by_distance.csv").open() as handle:
            rows = list(csv.DictReader(handle))
        with (base / "packet_loss_percent_to_ber.csv").open() as handle:
            ber_rows = list(csv.DictReader(handle))
        loss_to_ber = np.array([float(r["bit_error_rate"]) for r in ber_rows])
        if [int(r["packet_loss_percent"]) for r in ber_rows] != list(range(101)):
            raise LinkModelError("packet_loss_percent_to_ber.csv must list losses 0..100 in order")
        return cls(
            distance_ft=np.array([float(r["distance_ft"]) for r in rows]),
            prr_mean=np.array([float(r["prr_mean"]) for r in rows]),
            prr_std=np.array([float(r["prr_stddev"]) for r in rows]),
            loss_to_ber=loss_to_ber,
        )

    def row_for(self, scaled_distance: np.ndarray) -> np.ndarray:
        """Index of the first row at or beyond each distance (the last row beyond the table)."""
        index = np.searchsorted(self.distance_ft, scaled_distance, side="left")
        return np.minimum(index, len(self.distance_ft) - 1)

    def ber_for_prr(self, prr: np.ndarray) -> np.ndarray:
        """Truncate the loss to a whole percent and look the bit-error rate up; 100 % loss gives 0.5."""
        loss_percent = np.floor((1.0 - prr) * 100.0).astype(np.int64)
        loss_percent = np.clip(loss_percent, 0, 100)
        ber = self.loss_to_ber[np.minimum(loss_percent, 99)]
        return np.where(loss_percent >= 100, NOISE_BER, ber)


_TABLES: EmpiricalTables | None = None


def empirical_tables() -> EmpiricalTables:
    """The tables, loaded once per process."""
    global _TABLES
    if _TABLES is None:
        _TABLES = EmpiricalTables.load()
    return _TABLES


class IrregularityModel:
    """Direction-dependent range in the style of the Radio Irregularity Model (Zhou et al., 2004).

    Each radio gets 360 per-degree coefficients K(theta): K(0) = 1 and K(i) = K(i-1) +/- U(0, DOI), drawn until
    |K(0) - K(359)| <= DOI holds (rejection sampling, so the walk is exactly conditioned on closing). A link's scaled distance is divided by the sender's K in the
    link's direction: a sender with K = 1.1 towards a receiver reaches 10 % further that way.
    """

    def __init__(self, doi: float) -> None:
        if not 0.0 <= doi < 1.0 or math.isnan(doi):
            raise LinkModelError(f"Degree of irregularity (doi) must be in [0, 1), got {doi!r}")
        self.doi = doi
        self.coefficients = np.ones((0, 360))

    def draw(self, count: int, rng: np.random.Generator) -> None:
        if self.doi == 0.0:  # every coefficient 1: one shared cell seen as (count, 360), not 2.9 KB per radio
            self.coefficients = np.broadcast_to(np.ones(1), (count, 360))
            return
        walks = np.zeros((count, 360))
        todo = np.arange(count)
        while len(todo):  # rejection: keep the walks that close within DOI, redraw the others
            steps = rng.uniform(0.0, self.doi, size=(len(todo), 359)) * rng.choice((-1.0, 1.0), size=(len(todo), 359))
            walk = np.concatenate([np.zeros((len(todo), 1)), np.cumsum(steps, axis=1)], axis=1)
            closes = np.abs(walk[:, -1]) <= self.doi
            walks[todo[closes]] = walk[closes]
            todo = todo[~closes]
        self.coefficients = np.clip(1.0 + walks, 0.05, None)

    def factor(self, senders: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
        degrees = (np.degrees(np.arctan2(dy, dx)).astype(np.int64)) % 360
        return self.coefficients[senders, degrees]


class EmpiricalChannel:
    """TOSSIM 1.x's empirical bit-error model over positions in feet.

    ``k`` is the paper's range scaling factor (1, 1.15, 1.3: larger k, shorter range). As in TOSSIM 1.x's
    TopologyGenerator, only pairs whose real distance is within ``interference_range`` (EmpiricalModel's 50 ft)
    get a link at all; pairs within it whose scaled distance lies beyond the measured rows get the last row
    (PRR 0: heard as noise, bit-error rate 0.5).
    ``doi`` > 0 adds direction-dependent irregularity (:class:`IrregularityModel`).
    """

    name = "empirical"

    def __init__(self, k: float = 1.0, interference_range: float = 50.0, doi: float = 0.0) -> None:
        if not isinstance(k, (int, float)) or math.isnan(k) or math.isinf(k) or k <= 0:
            raise LinkModelError(f"Range scaling factor k must be a positive finite number, got {k!r}")
        if math.isnan(interference_range) or interference_range <= 0:
            raise LinkModelError(f"Interference range must be positive, got {interference_range!r}")
        self.k = float(k)
        self.interference_range = float(interference_range)
        self.tables = empirical_tables()
        self.irregularity = IrregularityModel(doi)
        self.positions = np.zeros((0, 2))
        self._rng: np.random.Generator | None = None
        self._receivers: list[np.ndarray] = []
        self._ber: list[np.ndarray] = []
        self._prr: list[np.ndarray] = []
        self._flat: tuple[np.ndarray, np.ndarray] | None = None  # (receivers, PRRs) whose slices the above are
        self._tree: cKDTree | None = None
        self._mobile: set[int] = set()
        self._to_mobile: dict[int, dict[int, tuple[float, float]]] = {}
        self._merged: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._heard_by: dict[int, set[int]] = {}
        self.effects: tuple[LinkEffect, ...] = ()

    # -- drawing -------------------------------------------------------------------------------------------
    @property
    def search_radius(self) -> float:
        """Largest real distance (feet) at which two radios can hear each other."""
        return self.interference_range

    def add_effect(self, effect: LinkEffect) -> None:
        """Apply ``effect`` to every link drawn from now on (at :meth:`attach`, :meth:`redraw` and each
        :meth:`move`), after the effects already added."""
        self.effects = (*self.effects, effect)

    def _draw_with_effects(self, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_draw` (the model's PRR, bit-error rate and kept links), then each effect on the kept links."""
        prr, ber, keep = self._draw(src, dst)
        for effect in self.effects:
            keep = effect.keep(self.positions, src, dst, keep)
        return prr, ber, keep

    def _reset(self, positions: np.ndarray, rng: np.random.Generator) -> tuple[int, cKDTree]:
        """Take ``positions`` (checked finite) and ``rng`` for a new draw: irregularity drawn, the search tree
        built, every per-link cache emptied; returns the number of radios and the tree."""
        positions = np.asarray(positions, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(positions)):
            bad = int(np.flatnonzero(~np.isfinite(positions).all(axis=1))[0])
            raise LinkModelError(f"positions must be finite numbers, got {positions[bad].tolist()!r} at index {bad}")
        self.positions = positions.copy()
        self._rng = rng
        count = len(positions)
        self.irregularity.draw(count, rng)
        self._tree = tree = cKDTree(self.positions)
        self._mobile.clear()
        self._to_mobile.clear()
        self._merged.clear()
        self._heard_by.clear()
        return count, tree

    def attach(self, positions: np.ndarray, rng: np.random.Generator) -> None:
        count, tree = self._reset(positions, rng)
        pairs = tree.query_pairs(self.search_radius, output_type="ndarray")
        src = np.concatenate([pairs[:, 0], pairs[:, 1]]).astype(np.int64)
        dst = np.concatenate([pairs[:, 1], pairs[:, 0]]).astype(np.int64)
        order = np.lexsort((dst, src))
        src, dst = src[order], dst[order]
        prr, ber, keep = self._draw_with_effects(src, dst)
        src, dst, prr, ber = src[keep], dst[keep], prr[keep], ber[keep]
        bounds = np.searchsorted(src, np.arange(count + 1))
        dst = dst.astype(np.int32)  # mote indices (at most 65 534): 4 bytes a link less, kept all run
        self._receivers = [dst[bounds[i] : bounds[i + 1]] for i in range(count)]
        self._ber = [ber[bounds[i] : bounds[i + 1]] for i in range(count)]
        self._prr = [prr[bounds[i] : bounds[i + 1]] for i in range(count)]
        self._flat = (dst, prr)

    def _draw(self, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        assert self._rng is not None
        dx = self.positions[dst, 0] - self.positions[src, 0]
        dy = self.positions[dst, 1] - self.positions[src, 1]
        distance = np.hypot(dx, dy)
        scaled = distance * self.k / self.irregularity.factor(src, dx, dy)
        row = self.tables.row_for(scaled)
        prr = np.clip(self._rng.normal(self.tables.prr_mean[row], self.tables.prr_std[row]), 0.0, 1.0)
        ber = self.tables.ber_for_prr(prr)
        keep = distance <= self.interference_range
        return prr, ber, keep

    # -- queries -------------------------------------------------------------------------------------------
    def audible(self, sender: int) -> tuple[np.ndarray, np.ndarray]:
        extra = self._to_mobile.get(sender)
        if not extra:
            return self._receivers[sender], self._ber[sender]
        merged = self._merged.get(sender)
        if merged is None:
            mobile = np.fromiter(extra, dtype=np.int64, count=len(extra))
            ber = np.fromiter((b for _, b in extra.values()), dtype=float, count=len(extra))
            merged = (np.concatenate((self._receivers[sender], mobile)), np.concatenate((self._ber[sender], ber)))
            self._merged[sender] = merged
        return merged

    def _find(self, src: int, dst: int) -> int:
        receivers = self._receivers[src]
        at = int(np.searchsorted(receivers, dst))
        return at if at < len(receivers) and receivers[at] == dst else -1

    def link_ber(self, src: int, dst: int) -> float:
        extra = self._to_mobile.get(src)
        if extra and dst in extra:
            return float(extra[dst][1])
        at = self._find(src, dst)
        return float(self._ber[src][at]) if at >= 0 else NOISE_BER

    def link_prr(self, src: int, dst: int) -> float:
        extra = self._to_mobile.get(src)
        if extra and dst in extra:
            return float(extra[dst][0])
        at = self._find(src, dst)
        return float(self._prr[src][at]) if at >= 0 else 0.0

    def _links_of(self, sender: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        extra = self._to_mobile.get(sender)
        if not extra:
            return self._receivers[sender], self._prr[sender], self._ber[sender]
        return (np.concatenate((self._receivers[sender], np.fromiter(extra, dtype=np.int64, count=len(extra)))),
                np.concatenate((self._prr[sender], [p for p, _ in extra.values()])),
                np.concatenate((self._ber[sender], [b for _, b in extra.values()])))

    def degree(self, min_prr: float = 0.5) -> np.ndarray:
        """Out-degree of every radio counting links with a drawn PRR of at least ``min_prr``."""
        return np.array([int(np.count_nonzero(self._links_of(i)[1] >= min_prr)) for i in range(len(self._receivers))])

    def prr_links(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All directed links as arrays (src, dst as int32, prr), grouped by sender in index order: the link graph
        without the bit-error rates, a third less memory than :meth:`links` for the measures of a large run."""
        count = len(self._receivers)
        flat = self._flat
        if flat is not None and not self._to_mobile and all(
                r.base is flat[0] and p.base is flat[1] for r, p in zip(self._receivers, self._prr)):
            # no link changed since the draw: the senders' arrays are still the slices of these, in order, so
            # they are the answer, without a copy (at 65 000 motes the copies were 13 bytes a link at the peak)
            sizes = np.fromiter(map(len, self._receivers), dtype=np.int64, count=count)
            dst, prr = flat[0].view(), flat[1].view()
            dst.flags.writeable = prr.flags.writeable = False
            return np.repeat(np.arange(count, dtype=np.int32), sizes), dst, prr
        parts = [self._links_of(i) for i in range(count)]
        sizes = np.fromiter((len(r) for r, _, _ in parts), dtype=np.int64, count=count)
        src = np.repeat(np.arange(count, dtype=np.int32), sizes)
        if not parts:
            return src, np.zeros(0, dtype=np.int32), np.zeros(0)
        return (src, np.concatenate([r for r, _, _ in parts], dtype=np.int32),
                np.concatenate([p for _, p, _ in parts]))

    def links(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """All directed links as arrays (src, dst, prr, ber)."""
        parts = [self._links_of(i) for i in range(len(self._receivers))]
        if not parts:
            empty = np.zeros(0)
            return empty.astype(np.int64), empty.astype(np.int64), empty, empty
        src = np.concatenate([np.full(len(r), i, dtype=np.int64) for i, (r, _, _) in enumerate(parts)])
        return (src, np.concatenate([r for r, _, _ in parts]).astype(np.int64),
                np.concatenate([p for _, p, _ in parts]), np.concatenate([b for _, _, b in parts]))

    # -- changes -------------------------------------------------------------------------------------------
    def set_link(self, src: int, dst: int, ber: float) -> None:
        if not 0.0 <= ber <= 0.5:
            raise LinkModelError(f"Bit-error rate must be in [0, 0.5], got {ber!r}")
        extra = self._to_mobile.get(src)
        if dst in self._mobile and src not in self._mobile:
            extra = self._to_mobile.setdefault(src, {})
            prr = extra.get(dst, (0.0, 0.0))[0]
            extra[dst] = (prr, float(ber))
            self._merged.pop(src, None)
            return
        at = self._find(src, dst)
        if at < 0:
            receivers = self._receivers[src]
            at = int(np.searchsorted(receivers, dst))
            self._receivers[src] = np.insert(receivers, at, dst)
            self._ber[src] = np.insert(self._ber[src], at, ber)
            self._prr[src] = np.insert(self._prr[src], at, 0.0)
        else:
            self._ber[src] = self._ber[src].copy()
            self._ber[src][at] = ber
        self._merged.pop(src, None)

    def redraw(self) -> None:
        """Draw every link again from the current positions (after a change of k, say), keeping the positions
        array itself, so that views of it stay valid."""
        if self._rng is None:
            return
        positions = self.positions
        self.attach(positions, self._rng)
        positions[:] = self.positions
        self.positions = positions

    def move(self, index: int, x: float, y: float) -> None:
        if not (math.isfinite(x) and math.isfinite(y)):
            raise LinkModelError(f"Position must be finite, got ({x!r}, {y!r})")
        assert self._tree is not None
        if index not in self._mobile:
            self._make_mobile(index)
        self.positions[index] = (x, y)
        radius = self.search_radius
        candidates = {i for i in self._tree.query_ball_point((x, y), radius) if i not in self._mobile}
        candidates |= self._mobile
        candidates.discard(index)
        near = np.array(sorted(candidates), dtype=np.int64)
        if len(near):
            near = near[np.hypot(self.positions[near, 0] - x, self.positions[near, 1] - y) <= radius]
        # outgoing links of the moved radio: its own arrays, complete (to the other mobile radios too), so what it
        # held for them while it was static, and the merged view made of that, no longer describe it
        prr, ber, keep = self._draw_with_effects(np.full(len(near), index), near)
        self._receivers[index], self._ber[index], self._prr[index] = near[keep], ber[keep], prr[keep]
        self._to_mobile.pop(index, None)
        self._merged.pop(index, None)
        # incoming links: forget the old ones, draw the new ones
        for other in self._heard_by.pop(index, set()):
            if other in self._mobile:
                self._drop_from_arrays(other, index)
            else:
                self._to_mobile.get(other, {}).pop(index, None)
                self._merged.pop(other, None)
        prr_in, ber_in, keep_in = self._draw_with_effects(near, np.full(len(near), index))
        heard_by: set[int] = set()
        for other, p, b in zip(near[keep_in].tolist(), prr_in[keep_in].tolist(), ber_in[keep_in].tolist()):
            heard_by.add(other)
            if other in self._mobile:
                self._insert_into_arrays(other, index, p, b)
            else:
                self._to_mobile.setdefault(other, {})[index] = (p, b)
                self._merged.pop(other, None)
        self._heard_by[index] = heard_by

    def _make_mobile(self, index: int) -> None:
        """First move of a radio: take its incoming links out of the static senders' arrays (once)."""
        self._mobile.add(index)
        heard_by: set[int] = set()
        for other in range(len(self._receivers)):
            if other != index and self._find(other, index) >= 0:
                self._drop_from_arrays(other, index)
                heard_by.add(other)
        self._heard_by[index] = heard_by

    def _drop_from_arrays(self, sender: int, receiver: int) -> None:
        keep = self._receivers[sender] != receiver
        self._receivers[sender] = self._receivers[sender][keep]
        self._ber[sender] = self._ber[sender][keep]
        self._prr[sender] = self._prr[sender][keep]
        self._merged.pop(sender, None)

    def _insert_into_arrays(self, sender: int, receiver: int, prr: float, ber: float) -> None:
        self._drop_from_arrays(sender, receiver)
        at = int(np.searchsorted(self._receivers[sender], receiver))
        self._receivers[sender] = np.insert(self._receivers[sender], at, receiver)
        self._ber[sender] = np.insert(self._ber[sender], at, ber)
        self._prr[sender] = np.insert(self._prr[sender], at, prr)


class UnitDiskChannel(EmpiricalChannel):
    """Every pair within ``radius`` feet hears the other with no bit errors: a unit-disk baseline for tests."""

    name = "unit-disk"

    def __init__(self, radius: float = 15.0) -> None:
        if not radius > 0:
            raise LinkModelError(f"Radius must be positive, got {radius!r}")
        super().__init__(k=1.0, interference_range=radius)

    def _draw(self, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        distance = np.hypot(*(self.positions[dst] - self.positions[src]).T)
        return np.ones(len(src)), np.zeros(len(src)), distance <= self.interference_range

"""Radio links cut by obstacles that block radio (``blocks_radio = true``: walls of a building).

:class:`Obstruction` is a :class:`~motesim.radio.channel.LinkEffect`: added to any position-based channel
(``channel.add_effect(Obstruction(blockers))``, ``blockers`` a tuple of :data:`Blocker`), it drops every link drawn
(at attach time and whenever a mote moves) whose straight line crosses a blocking rectangle or circle, so the two
radios do not hear each other at all. The channel draws its links as it would without it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np


def segments_cross_rect(p: np.ndarray, q: np.ndarray, rect: Sequence[float]) -> np.ndarray:
    """For segments p[i] -> q[i] (N x 2 arrays), whether each meets the rectangle (x0, y0, x1, y1) (Liang-Barsky)."""
    x0, y0, x1, y1 = rect
    d = q - p
    t0 = np.zeros(len(p))
    t1 = np.ones(len(p))
    ok = np.ones(len(p), dtype=bool)
    for pk, qk in ((-d[:, 0], p[:, 0] - x0), (d[:, 0], x1 - p[:, 0]), (-d[:, 1], p[:, 1] - y0),
                   (d[:, 1], y1 - p[:, 1])):
        parallel = np.abs(pk) < 1e-12
        ok &= ~(parallel & (qk < 0))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(parallel, 0.0, qk / np.where(parallel, 1.0, pk))
        entering = ~parallel & (pk < 0)
        leaving = ~parallel & (pk > 0)
        t0 = np.where(entering, np.maximum(t0, r), t0)
        t1 = np.where(leaving, np.minimum(t1, r), t1)
    return ok & (t0 <= t1)


def segments_cross_circle(p: np.ndarray, q: np.ndarray, cx: float, cy: float, r: float) -> np.ndarray:
    d = q - p
    length2 = np.einsum("ij,ij->i", d, d)
    rel = np.array([cx, cy]) - p
    t = np.clip(np.einsum("ij,ij->i", rel, d) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    nearest = p + d * t[:, None]
    return np.hypot(nearest[:, 0] - cx, nearest[:, 1] - cy) <= r


Blocker = tuple[str, tuple[float, ...]]
"""A radio-blocking shape: ``("rect", (x0, y0, x1, y1))`` or ``("circle", (x, y, r))``, in feet."""


@dataclass(frozen=True)
class Obstruction:
    """Links cut by radio-blocking shapes (a :class:`~motesim.radio.channel.LinkEffect`)."""

    blockers: tuple[Blocker, ...]

    def keep(self, positions: np.ndarray, src: np.ndarray, dst: np.ndarray, keep: np.ndarray) -> np.ndarray:
        if not len(src) or not self.blockers:
            return keep
        p, q = positions[src], positions[dst]
        cut = np.zeros(len(src), dtype=bool)
        for kind, shape in self.blockers:
            if kind == "rect":
                cut |= segments_cross_rect(p, q, shape)
            else:
                cut |= segments_cross_circle(p, q, *shape)
        return keep & ~cut


def blockers_of(world: Any) -> list[Blocker]:
    """The radio-blocking shapes of a world's obstacles (rectangles and circles); ``world`` is a
    :class:`motesim.world.World` (not imported: the radio sits below the world)."""
    out: list[Blocker] = []
    for o in world.obstacles:
        if not getattr(o, "blocks_radio", False):
            continue
        if o.shape == "rect":
            out.append(("rect", (o.x0, o.y0, o.x1, o.y1)))
        elif o.shape == "circle":
            out.append(("circle", (o.x, o.y, o.r)))
    return out

"""Link models whose radio links are cut by obstacles that block radio (``blocks_radio = true``: walls of a building).

:func:`obstructed` wraps a channel class so that every link drawn (at attach time and whenever a mote moves) whose
straight line crosses a blocking rectangle or circle is dropped: the two radios do not hear each other at all.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from motesim.radio.channel import EmpiricalChannel, UnitDiskChannel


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


class _Blocking:
    blockers: list[tuple[str, tuple[float, ...]]]

    def _draw(self, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        prr, ber, keep = super()._draw(src, dst)  # type: ignore[misc]
        if len(src) and self.blockers:
            p = self.positions[src]  # type: ignore[attr-defined]
            q = self.positions[dst]  # type: ignore[attr-defined]
            cut = np.zeros(len(src), dtype=bool)
            for kind, shape in self.blockers:
                if kind == "rect":
                    cut |= segments_cross_rect(p, q, shape)
                else:
                    cut |= segments_cross_circle(p, q, *shape)
            keep = keep & ~cut
        return prr, ber, keep


class ObstructedEmpiricalChannel(_Blocking, EmpiricalChannel):
    """:class:`EmpiricalChannel` with links cut by blocking obstacles."""

    name = "empirical+walls"

    def __init__(self, blockers: list[tuple[str, tuple[float, ...]]], **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.blockers = list(blockers)


class ObstructedUnitDiskChannel(_Blocking, UnitDiskChannel):
    """:class:`UnitDiskChannel` with links cut by blocking obstacles."""

    name = "unit-disk+walls"

    def __init__(self, blockers: list[tuple[str, tuple[float, ...]]], radius: float = 15.0) -> None:
        super().__init__(radius)
        self.blockers = list(blockers)


def blockers_of(world: Any) -> list[tuple[str, tuple[float, ...]]]:
    """The radio-blocking shapes of a world's obstacles (rectangles and circles)."""
    out: list[tuple[str, tuple[float, ...]]] = []
    for o in world.obstacles:
        if not getattr(o, "blocks_radio", False):
            continue
        if o.shape == "rect":
            out.append(("rect", (o.x0, o.y0, o.x1, o.y1)))
        elif o.shape == "circle":
            out.append(("circle", (o.x, o.y, o.r)))
    return out

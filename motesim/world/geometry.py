"""Plane geometry in feet: segments, polygons and the outlines of obstacle descriptions (the world, the field figure
and the Foxglove scene share these)."""

from __future__ import annotations

import math
from typing import Any, Sequence


def polygon_points(shape: dict[str, Any]) -> list[tuple[float, float]]:
    """The outline of a ``rect`` or ``polygon`` obstacle description (``World.describe()``'s form)."""
    if shape.get("shape", "rect") == "rect":
        x0, y0, x1, y1 = (float(shape[k]) for k in ("x0", "y0", "x1", "y1"))
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return [(float(p[0]), float(p[1])) for p in shape.get("points", ())]


def segment_nearest(x: float, y: float, a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """The point of segment ``a``-``b`` nearest to (x, y)."""
    ax, ay = a
    bx, by = b
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / length2))
    return ax + t * dx, ay + t * dy


def segment_distance(x: float, y: float, a: Sequence[float], b: Sequence[float]) -> float:
    """The distance from (x, y) to segment ``a``-``b``."""
    px, py = segment_nearest(x, y, a, b)
    return math.hypot(x - px, y - py)


def point_in_polygon(x: float, y: float, pts: Sequence[Sequence[float]]) -> bool:
    """Whether (x, y) lies inside the polygon ``pts`` (even-odd rule)."""
    inside = False
    n = len(pts)
    for i in range(n):
        x0, y0 = pts[i]
        x1, y1 = pts[(i + 1) % n]
        if (y0 > y) != (y1 > y):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            if x < xc:
                inside = not inside
    return inside


def segment_intersection(p: Sequence[float], q: Sequence[float], a: Sequence[float],
                         b: Sequence[float]) -> float | None:
    """Where segment ``p``-``q`` crosses segment ``a``-``b``, as the fraction of the way from ``p`` (None if not)."""
    rx, ry = q[0] - p[0], q[1] - p[1]
    sx, sy = b[0] - a[0], b[1] - a[1]
    denom = rx * sy - ry * sx
    if abs(denom) < 1e-12:
        return None
    qpx, qpy = a[0] - p[0], a[1] - p[1]
    t = (qpx * sy - qpy * sx) / denom
    u = (qpx * ry - qpy * rx) / denom
    if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
        return t
    return None

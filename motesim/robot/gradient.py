"""The reversed gradient of the DH-APF from the guides a robot collected (Section V-A).

A guide is ``(nbr, hopcount, aoa)``: a neighbour's hop count and the angle of arrival of its message (radians,
robot frame). With the robot's own hop count ``mine``:

* Eq. (1): ``sum over h < mine of u(aoa)  +  sum over h > mine of -u(aoa)`` (attraction by upstream nodes,
  repulsion by downstream ones);
* Eq. (2), the paper's default: upstream attraction only.

``u(a) = (cos a, sin a)`` is the unit vector towards the neighbour. Only the last guide of each neighbour counts
(every static sensor sends its count twice per Propagate).
"""

from __future__ import annotations

import math
from typing import Iterable, Sequence

import numpy as np


def gradient_of(aoas: Sequence[float] | np.ndarray, hopcounts: Sequence[int] | np.ndarray, my_hopcount: int,
                equation: int = 2, nbrs: Sequence[int] | None = None) -> tuple[float, float]:
    """``-grad f`` at the robot from the guides' angles of arrival and hop counts (the rule language's
    ``reversed_gradient`` built-in): Eq. (2) by default, Eq. (1) with ``equation=1``; (0, 0) without guides.

    With ``nbrs`` (the sender of each guide) only the last guide of each neighbour counts: every static sensor
    answers twice per Propagate, and the sums of Eq. (1)/(2) run over neighbours.
    """
    if equation not in (1, 2):
        raise ValueError(f"equation must be 1 or 2, got {equation!r}")
    if nbrs is not None:
        last: dict[int, int] = {}
        for i, n in enumerate(nbrs):
            last.pop(int(n), None)
            last[int(n)] = i
        keep = sorted(last.values())
        aoas = [aoas[i] for i in keep]
        hopcounts = [hopcounts[i] for i in keep]
    angles = np.asarray(aoas, dtype=float)
    counts = np.asarray(hopcounts, dtype=float)
    if angles.size == 0:
        return (0.0, 0.0)
    weights = np.where(counts < my_hopcount, 1.0, 0.0)
    if equation == 1:
        weights = weights - np.where(counts > my_hopcount, 1.0, 0.0)
    gx = float(np.sum(weights * np.cos(angles)))
    gy = float(np.sum(weights * np.sin(angles)))
    return (gx, gy)


def dedupe(guides: Iterable[Sequence[float]]) -> list[tuple[int, int, float]]:
    """Keep the last guide of each neighbour, in order of first appearance."""
    latest: dict[int, tuple[int, int, float]] = {}
    for nbr, hop, aoa in guides:
        latest[int(nbr)] = (int(nbr), int(hop), float(aoa))
    return list(latest.values())


def reversed_gradient(guides: Iterable[Sequence[float]], mine: int, equation: int = 2) -> tuple[float, float]:
    """The reversed gradient (robot frame, not normalised) by Eq. (1) or Eq. (2); (0, 0) when no guide counts.

    The same computation as the rule language's built-in (:func:`gradient_of`)."""
    kept = dedupe(guides)
    return gradient_of([a for _, _, a in kept], [h for _, h, _ in kept], mine, equation)


def force(guides: Iterable[Sequence[float]], mine: int, step: float, equation: int = 2) -> tuple[float, float] | None:
    """``g / |g| * step`` (Table III), or None when the gradient vanishes."""
    gx, gy = reversed_gradient(guides, mine, equation)
    norm = math.hypot(gx, gy)
    if norm < 1e-9:
        return None
    return gx / norm * step, gy / norm * step

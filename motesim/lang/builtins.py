"""The robot built-ins of the rule language as pure functions.

:func:`reversed_gradient` (the robot's own :func:`motesim.robot.gradient.gradient_of`) is the DH-APF
reversed-gradient estimate of Section V.A: Eq. (1) sums unit vectors towards
upstream neighbours (hop count below mine) and away from downstream ones (above mine); Eq. (2), the one the paper's
experiments use, keeps only the upstream attraction. Angles are angles of arrival in the robot frame (radians): the
unit vector towards neighbour i is (cos aoa_i, sin aoa_i).
"""

from __future__ import annotations

import math

from motesim.robot.gradient import gradient_of as reversed_gradient


def normalise(vector: tuple[float, float], length: float = 1.0) -> tuple[float, float]:
    """``v / |v| * length``; the zero vector stays zero (the language's rule for dividing by a zero norm)."""
    norm = math.hypot(vector[0], vector[1])
    if norm == 0.0:
        return (0.0, 0.0)
    return (vector[0] / norm * length, vector[1] / norm * length)


__all__ = ["normalise", "reversed_gradient"]

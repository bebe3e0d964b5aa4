"""Fake runners for the sweep tests: module-level, so worker processes and Dask can import them by name. Each row
is a function of the spec alone."""

from __future__ import annotations

import os
import random
import time
from typing import Any

from motesim.experiments import RunSpec

CALLS: list[RunSpec] = []
"""Specs run in this process by :func:`counted`."""


def fake(spec: RunSpec) -> dict[str, Any]:
    """A deterministic row drawn from a generator seeded by the spec's fields only."""
    rng = random.Random(f"{spec.scenario}|{'|'.join(spec.overrides)}|{spec.seed}|{spec.kind}")
    params = spec.params()
    k = float(params.get("radio.k", 1.0))
    return {"l_t": 100 * k + rng.gauss(0, 5), "l_r": 120.0 + rng.gauss(0, 5), "arrived": rng.random() < 0.8,
            "messages": rng.randrange(500, 900), "guide": "field", "min_clearance": None,
            "oscillation": float("inf") if spec.seed == 99 else rng.random()}


def counted(spec: RunSpec) -> dict[str, Any]:
    """:func:`fake`, noting the call in :data:`CALLS`."""
    CALLS.append(spec)
    return fake(spec)


def failing(spec: RunSpec) -> dict[str, Any]:
    """Raises for seed 3, else :func:`fake`."""
    if spec.seed == 3:
        raise ValueError(f"bad luck with seed {spec.seed}")
    return fake(spec)


def slow(spec: RunSpec) -> dict[str, Any]:
    """:func:`fake` after a short sleep, so that several workers overlap and finish out of order."""
    time.sleep(0.02 * (spec.seed % 3))
    return fake(spec)


def killer(spec: RunSpec) -> dict[str, Any]:
    """Kills its worker process outright (as a segfault or the OOM killer would) for seed 2, else :func:`slow`."""
    if spec.seed == 2:
        os._exit(13)
    return slow(spec)


def not_a_mapping(spec: RunSpec) -> Any:
    """Returns a list instead of a row."""
    return [spec.seed]


def dawdle(spec: RunSpec) -> dict[str, Any]:
    """:func:`fake` after 50 ms, so that a sweep is still running when a test kills it."""
    time.sleep(0.05)
    return fake(spec)


def sleepy(spec: RunSpec) -> dict[str, Any]:
    """Sleeps 30 s for seed 2 (a run that hangs), else :func:`fake`."""
    if spec.seed == 2:
        time.sleep(30)
    return fake(spec)

"""One seed fixes a run: the same seed gives the same event sequence, another seed a different one."""

from __future__ import annotations

from typing import Any

from motesim.firmware.wavefront import FloodAppC
from motesim.experiments.flood import build_flood, make_topology, run_flood


def record(seed: int) -> list[tuple[str, Any]]:
    sim = build_flood(make_topology("disturbed-grid", 49, seed=seed), FloodAppC, k=1.0, seed=seed)
    log: list[tuple[str, Any]] = []
    sim.bus.subscribe_all(lambda topic, rec: log.append((topic, rec)))
    run_flood(sim, owner=48, limit=30.0)
    return log


def test_same_seed_same_events_different_seed_different_events() -> None:
    """Two runs with seed 5 publish identical records in identical order; seed 6 does not."""
    first, second, other = record(5), record(5), record(6)
    assert len(first) > 1000
    assert first == second
    assert first != other

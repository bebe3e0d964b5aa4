"""Leader election by minimum id (rules/protocols/leader.rules) on the paper's lossy 10 x 10 grid (empirical
channel, k = 1), with mote ids shuffled over the grid so that the leader is not at a corner."""

from __future__ import annotations

import numpy as np

from motesim.lang import protocol_rules
from motesim.radio.channel import EmpiricalChannel
from motesim.topology import grid

TICKS = 10**10


def _shuffled_grid(seed: int) -> list[tuple[int, float, float]]:
    ids = np.random.default_rng(seed).permutation(np.arange(100, 200))
    return [(int(i), x, y) for i, (_, x, y) in zip(ids, grid(10, 10))]


def test_all_motes_agree_on_the_minimum_id_then_fall_silent(rule_network) -> None:
    """For two seeds every mote ends with leader 100 (the smallest id, placed at random), the last change comes
    within 15 s, and after it at most a handful of messages are still sent (silence once all agree)."""
    for seed in (1, 2):
        net = rule_network(*protocol_rules("leader"), topology=_shuffled_grid(seed), channel=EmpiricalChannel(k=1.0),
                           seed=seed)
        changes: list = []
        net.sim.bus.subscribe("mote.state", changes.append)
        net.run(30.0)
        assert {m.state["leader"] for m in net.sim} == {100}
        settled = max(c.time for c in changes if c.name == "leader") / TICKS
        assert settled < 15.0
        assert len([s for s in net.sends() if s.time > settled + 1.0]) <= 5

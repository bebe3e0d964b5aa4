"""The obstruction effect: one wall effect on any position-based channel, cutting links without changing the draws."""

from __future__ import annotations

import numpy as np
import pytest

from motesim.radio.cc2420 import CC2420Channel
from motesim.radio.channel import EmpiricalChannel, UnitDiskChannel
from motesim.radio.obstruction import Obstruction, segments_cross_circle, segments_cross_rect

WALL = ("rect", (18.0, -100.0, 22.0, 100.0))  # a wall across the field at x = 18..22 ft
POSITIONS = np.array([[x, y] for x in range(0, 50, 7) for y in range(0, 30, 6)], dtype=float)


def _links(channel):
    src, dst, prr, _ = channel.links()
    return {(int(s), int(d)): float(p) for s, d, p in zip(src, dst, prr)}


@pytest.mark.parametrize("make", [lambda: EmpiricalChannel(k=1.0, doi=0.2), lambda: UnitDiskChannel(15.0),
                                  lambda: CC2420Channel(k=1.0)], ids=["empirical", "unit-disk", "cc2420"])
def test_obstruction_keeps_the_draws_and_drops_exactly_the_crossing_links(make):
    """With the effect, a channel's links are its links without it minus those crossing the wall, each with the same
    drawn PRR (the effect draws nothing), for every channel model it is added to."""
    plain, walled = make(), make()
    walled.add_effect(Obstruction((WALL,)))
    plain.attach(POSITIONS, np.random.default_rng(7))
    walled.attach(POSITIONS, np.random.default_rng(7))
    before, after = _links(plain), _links(walled)
    pairs = np.array(list(before), dtype=np.int64)
    crossing = segments_cross_rect(POSITIONS[pairs[:, 0]], POSITIONS[pairs[:, 1]], WALL[1])
    assert crossing.any() and not crossing.all()
    assert after == {pair: prr for (pair, prr), cut in zip(before.items(), crossing) if not cut}


def test_effects_chain_in_order_and_apply_after_a_move():
    """Two effects (a wall and a pillar) both cut; a moved radio's redrawn links are cut too."""
    channel = UnitDiskChannel(30.0)
    channel.add_effect(Obstruction((WALL,)))
    channel.add_effect(Obstruction((("circle", (5.0, 10.0, 2.0)),)))
    assert len(channel.effects) == 2
    channel.attach(np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 20.0], [30.0, 0.0]]), np.random.default_rng(1))
    assert channel.link_prr(0, 1) == 1.0 and channel.link_prr(0, 3) == 0.0   # 0 -> 3 crosses the wall
    assert segments_cross_circle(np.array([[10.0, 0.0]]), np.array([[0.0, 20.0]]), 5.0, 10.0, 2.0).all()
    assert channel.link_prr(1, 2) == 0.0                                        # through the pillar
    channel.move(3, 15.0, 0.0)                                                 # now on this side of the wall
    assert channel.link_prr(0, 3) == 1.0 and channel.link_prr(3, 0) == 1.0

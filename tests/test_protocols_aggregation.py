"""Tree aggregation (rules/protocols/aggregation.rules) on the paper's lossy 10 x 10 grid (empirical channel,
k = 1): the sink learns the exact count, sum, maximum and minimum of the motes' readings."""

from __future__ import annotations

import pytest

from motesim.lang import protocol_rules
from motesim.radio.channel import EmpiricalChannel
from motesim.topology import grid

SINK = 45


def _reading(mote_id: int) -> float:
    return float((mote_id * 7) % 23 + 1)


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_the_sink_learns_count_sum_max_and_min(rule_network, seed: int) -> None:
    """With the sink at mote 45 and readings 1..23 spread over the grid, at 150 s the sink's partial covers all
    100 motes once — count 100, sum 1193, max 23, min 1 — on each of seeds 1-5 (measured: exact from 73-145 s;
    before the acknowledged 'leave', seed 2 ended with a subtree counted twice), through lossy, asymmetric links,
    since a parent is only taken once it has answered."""
    net = rule_network(*protocol_rules("aggregation"), topology=grid(10, 10), channel=EmpiricalChannel(k=1.0),
                       seed=seed)
    for mote in net.sim:
        mote.sensors["sample"] = lambda m, v=_reading(mote.id): v
    net.owner(SINK, at=0.5).run(150.0)
    sink = net.sim.mote(SINK).state
    assert (sink["count"], sink["total"], sink["high"], sink["low"]) == (100, sum(map(_reading, range(100))), 23.0, 1.0)
    assert all(m.state["hops"] < 255 for m in net.sim)  # every mote joined the tree


def test_a_parent_that_stops_answering_gets_bounded_retries(rule_network) -> None:
    """When the only parent goes off, its child (with no other candidate) keeps it but sends at most patience + 1
    reports per refresh period (a report and its retries), never an endless stream of retries."""
    net = rule_network(*protocol_rules("aggregation"), topology=[(0, 0.0, 0.0), (1, 10.0, 0.0)],
                       channel=EmpiricalChannel(k=1.0), seed=1)
    net.owner(0, at=0.5)
    net.run(3.0)
    assert net.sim.mote(1).state["parent"] == 0
    net.sim.mote(0).turn_off()
    net.run(300.0)
    state = net.sim.mote(1).state
    assert state["parent"] == 0 and state["trying"] == -1
    late = [s for s in net.sends(1) if s.time > 100.0]
    periods = 200.0 / (0.9 * 30.0)  # refresh periods in the last 200 s, at the shortest
    assert 0 < len(late) <= (6 + 1) * (periods + 1)

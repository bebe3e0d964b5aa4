"""Tree aggregation (rules/protocols/aggregation.rules) on the paper's lossy 10 x 10 grid (empirical channel,
k = 1): the sink learns the exact count, sum, maximum and minimum of the motes' readings, and once exact it stays
exact, over a tree whose links work both ways."""

from __future__ import annotations

from typing import Any

import pytest

from motesim.lang import protocol_rules
from motesim.radio.channel import EmpiricalChannel
from motesim.topology import grid

SINK = 45
LONG_SEEDS = (1, 2)                         # run on to 300 s
CHECKPOINTS = [150.0 + 25.0 * i for i in range(7)]  # 150, 175, ..., 300 s


def _reading(mote_id: int) -> float:
    return float((mote_id * 7) % 23 + 1)


def _truth(motes: Any) -> tuple[int, float, float, float]:
    values = [_reading(m) for m in motes]
    return len(values), sum(values), max(values), min(values)


TRUTH = _truth(range(100))


def _sink_of(net: Any, sink: int) -> tuple[Any, ...]:
    state = net.sim.mote(sink).state
    return state["count"], state["total"], state["high"], state["low"]


def _sink(net: Any) -> tuple[Any, ...]:
    return _sink_of(net, SINK)


@pytest.fixture(scope="module")
def runs() -> dict[int, Any]:
    return {}


def _network(rule_network: Any, seed: int) -> Any:
    return rule_network(*protocol_rules("aggregation"), topology=grid(10, 10), channel=EmpiricalChannel(k=1.0),
                        seed=seed, sensors={"sample": lambda mote: _reading(mote.id)})


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_the_sink_learns_count_sum_max_and_min_and_keeps_them(rule_network, runs, seed: int) -> None:
    """With the sink at mote 45 and readings 1..23 spread over the grid, at 150 s the sink's partial covers all
    100 motes once - count 100, sum 1193, max 23, min 1 - on each of seeds 1-5 (measured: first exact at 87-103 s);
    on seeds 1 and 2 it is still exact at every 25 s from 150 s to 300 s (measured over seeds 1-5 to 400 s: exact
    99-100 % of the time after the first exact moment, benchmarks/bench_aggregation.py)."""
    net = _network(rule_network, seed).owner(SINK, at=0.5)
    changes: list[float] = []
    net.sim.bus.subscribe("mote.state", lambda r: changes.append(r.time / 10**10) if r.name == "parent" else None)
    seen = []
    for until in CHECKPOINTS if seed in LONG_SEEDS else CHECKPOINTS[:1]:
        net.run(until - net.sim.now)
        seen.append((until, _sink(net)))
    assert seen == [(t, TRUTH) for t, _ in seen]
    assert all(m.state["hops"] < 255 for m in net.sim)  # every mote joined the tree
    runs[seed] = net, changes


@pytest.mark.parametrize("seed", LONG_SEEDS)
def test_parents_are_taken_over_links_that_work_both_ways(runs, seed: int) -> None:
    """The link estimator (inbound from beacon gaps, outbound from the neighbours' footers) keeps one-way links
    out of the tree (on the empirical channel each direction is drawn on its own, and many diagonal links work
    one way only): after 150 s at least 98 % of the partials were acknowledged (measured 99.4-99.8 %, about 1.3
    attempts each; the rest are sent again), no parent link's drawn PRR is below 0.1 either way
    (measured over seeds 1-5: weakest 0.14, the others 0.39 or more), the tree has no loop, levels grow by one
    per hop, and no mote changed its parent."""
    if seed not in runs:
        pytest.skip("the seed's run failed")
    net, changes = runs[seed]
    channel, index = net.sim.channel, {m.id: i for i, m in enumerate(net.sim)}
    parent, hops = net.states("parent"), net.states("hops")
    for mote in range(100):
        if mote == SINK:
            assert parent[mote] == SINK and hops[mote] == 0
            continue
        p = parent[mote]
        assert hops[mote] == hops[p] + 1
        assert min(channel.link_prr(index[mote], index[p]), channel.link_prr(index[p], index[mote])) >= 0.1
        path = [mote]
        while path[-1] != SINK:
            path.append(parent[path[-1]])
            assert len(path) <= 31, f"loop {path}"
    assert changes and max(changes) < 150.0
    late = [o for o in net.outcomes() if o.message == "partial" and o.time > 150.0]
    acked = sum(o.status == "SUCCESS" for o in late)
    assert acked >= 0.98 * len(late) > 0


def test_a_mote_whose_parent_goes_off_leaves_the_tree_with_bounded_sends(rule_network) -> None:
    """When the only parent goes off, its child gives up after patience unacknowledged partials (each sent
    retries + 1 times), leaves the tree and from then on sends only beacons, at most one per imin / 2."""
    net = rule_network(*protocol_rules("aggregation"), topology=[(0, 0.0, 0.0), (1, 10.0, 0.0)],
                       channel=EmpiricalChannel(k=1.0), seed=1)
    net.owner(0, at=0.5)
    net.run(60.0)
    assert net.sim.mote(1).state["parent"] == 0 and net.sim.mote(1).state["hops"] == 1
    net.sim.mote(0).turn_off()
    net.run(240.0)
    state = net.sim.mote(1).state
    assert state["parent"] == -1 and state["hops"] == 255
    failed = [o for o in net.outcomes(1) if o.message == "partial" and o.status == "ENOACK"]
    assert len(failed) == 5 and all(o.attempts == 8 for o in failed)
    late = [s for s in net.sends(1) if s.time > failed[-1].time]
    assert {s.message for s in late} == {"beacon"}
    assert len(late) <= (300.0 - failed[-1].time) / 4.0 + 1


def test_the_sink_is_exact_again_after_a_parent_goes_off(rule_network) -> None:
    """On a 2 x 6 grid with the sink in a corner, turning off a mote that has children makes its children find
    other parents and its own entry expire at its parent (within max_age refresh periods): 60 s after, at 170 s
    and at 200 s, the sink's count, sum, max and min are those of the motes still on."""
    net = rule_network(*protocol_rules("aggregation"), topology=grid(2, 6), channel=EmpiricalChannel(k=1.0),
                       seed=3, sensors={"sample": lambda mote: _reading(mote.id)})
    net.owner(0, at=0.5).run(110.0)
    parents = net.states("parent")
    assert _sink_of(net, 0) == _truth(range(12))
    has_children = [m for m in range(1, 12) if list(parents.values()).count(m) > 0]
    victim = max(has_children, key=lambda m: list(parents.values()).count(m))
    net.sim.mote(victim).turn_off()
    alive = [m for m in range(12) if m != victim]
    for until in (170.0, 200.0):
        net.run(until - net.sim.now)
        assert _sink_of(net, 0) == _truth(alive)
    assert all(net.state(m, "parent") != victim for m in alive)

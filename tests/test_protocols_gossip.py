"""Gossip (rules/protocols/gossip.rules) on the paper's lossy 10 x 10 grid (empirical channel, k = 1): coverage
against the forwarding probability, and one transmission per forwarding mote."""

from __future__ import annotations

from statistics import mean

from motesim.lang import protocol_rules
from motesim.radio.channel import EmpiricalChannel
from motesim.topology import grid

SEEDS = range(1, 7)


def _run(rule_network, p: int, seed: int):
    net = rule_network(*protocol_rules("gossip"), topology=grid(10, 10), channel=EmpiricalChannel(k=1.0),
                       overrides={"p": p}, seed=seed)
    net.owner(0, at=0.5).run(8.0)
    covered = sum(1 for m in net.sim if m.state.get("seq") == 1)
    forwarders = sum(1 for m in net.sim if m.state.get("seq") == 1 and m.state.get("forwarded"))
    return covered, forwarders, len(net.sends())


def test_with_p_100_gossip_is_a_flood(rule_network) -> None:
    """At p = 100 % every mote hears the rumor from the corner mote and forwards it exactly once (100 sends)."""
    for seed in (1, 2):
        covered, forwarders, sends = _run(rule_network, 100, seed)
        assert covered == 100 and forwarders == 100 and sends == 100


def test_coverage_rises_steeply_with_the_forwarding_probability(rule_network) -> None:
    """Over six seeds: at p = 60 % gossip still reaches at least 95 % of the motes on average with at most 80 % of
    the flood's transmissions; at p = 20 % it dies out early in most runs (mean coverage below 70 %). Every
    transmission is one forwarding mote's single broadcast."""
    results = {p: [_run(rule_network, p, seed) for seed in SEEDS] for p in (20, 60)}
    for p, runs in results.items():
        assert all(sends == forwarders for _, forwarders, sends in runs), p
    assert mean(c for c, _, _ in results[60]) >= 95
    assert mean(s for _, _, s in results[60]) <= 80
    assert mean(c for c, _, _ in results[20]) < 70
    assert mean(c for c, _, _ in results[20]) < mean(c for c, _, _ in results[60])

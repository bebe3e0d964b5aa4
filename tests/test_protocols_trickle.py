"""Trickle (rules/protocols/trickle.rules, RFC 6206) on the paper's lossy 10 x 10 grid (empirical channel, k = 1):
a new version reaches every mote within seconds, intervals double to Imax and reset on inconsistency, and
suppression keeps the traffic far below one transmission per mote per interval."""

from __future__ import annotations

from motesim.lang import protocol_rules
from motesim.radio.channel import EmpiricalChannel
from motesim.topology import grid

TICKS = 10**10  # kernel ticks per second
PUBLISH = 40.0


def _run(rule_network, k: int):
    net = rule_network(*protocol_rules("trickle"), topology=grid(10, 10), channel=EmpiricalChannel(k=1.0),
                       overrides={"k": k}, seed=1)
    changes: list = []
    net.sim.bus.subscribe("mote.state", changes.append)
    net.owner(0, at=PUBLISH).run(2 * PUBLISH)
    return net, changes


def test_a_new_version_reaches_every_mote_and_intervals_behave_as_rfc_6206(rule_network) -> None:
    """Published at 40 s by mote 0, version 1 (with its datum) reaches all 100 motes within 5 s; before that every
    interval grew to Imax (16384 ms), the new version reset them to Imin (128 ms), and by the end they are back at
    Imax."""
    net, changes = _run(rule_network, 1)
    got = {c.mote: c.time / TICKS for c in changes if c.name == "version" and c.value == 1}
    assert len(got) == 100 and max(got.values()) < PUBLISH + 5.0
    assert all(m.state["datum"] == 100 for m in net.sim)
    before = {c.mote: c.value for c in changes if c.name == "interval" and c.time < PUBLISH * TICKS}
    assert set(before.values()) == {16384}
    reset = {c.mote for c in changes if c.name == "interval" and c.value == 128 and c.time >= PUBLISH * TICKS}
    assert len(reset) == 100
    assert all(m.state["interval"] == 16384 for m in net.sim)


def test_suppression_sends_far_less_than_one_message_per_mote_per_interval(rule_network) -> None:
    """With k = 1 Trickle sends under 35 % of what the same timers send without suppression (k large: every mote
    once per interval, a flood per interval), and in the last 20 s (intervals at Imax) under a third of a message
    per mote per interval."""
    trickle, _ = _run(rule_network, 1)
    flood, _ = _run(rule_network, 1000)
    sent, baseline = len(trickle.sends()), len(flood.sends())
    assert sent < 0.35 * baseline
    steady = [s for s in trickle.sends() if s.time >= 2 * PUBLISH - 16.384]
    assert len(steady) < 100 / 3

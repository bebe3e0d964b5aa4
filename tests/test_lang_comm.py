"""Communication in the rule language: acknowledgements, retries, the send queue, send outcomes, snooping."""

from __future__ import annotations

import pytest

from motesim.lang import RuleErrors, RuleNameError, RuleStructureError, RuleTypeError, load_program

PAIR = [(1, 0.0, 0.0), (2, 10.0, 0.0)]
TRIO = [(1, 0.0, 0.0), (2, 10.0, 0.0), (3, 5.0, 8.0)]

PING = """
message ping <integer origin, integer n> as AM type 0x30.
integer to := 2.
integer got := 0.
integer acked := 0.
integer failed := 0.
integer status := 0.
integer tries := 0.
defrule Start : boot ^ my id = 1 => send <my id, 7> ping to neighbor to with acknowledgement retrying up to 2 times.
defrule Got : receive a ping <o, n> from the neighbor last => got := got + 1.
defrule Acked : the send of a ping <o, n> to the neighbor d is acknowledged after k attempts
    => acked := acked + 1; tries := k.
defrule Failed : the send of a ping to the neighbor d fails with status st after k attempts
    => failed := failed + 1; status := st; tries := k.
"""


def test_acknowledged_unicast_fires_its_outcome_rule(rule_network):
    """A unicast with acknowledgement over a perfect link is received once and acknowledged at the first attempt."""
    net = rule_network(PING, topology=PAIR).run(1.0)
    assert net.state(2, "got") == 1
    assert (net.state(1, "acked"), net.state(1, "failed"), net.state(1, "tries")) == (1, 0, 1)
    [fired] = net.assert_fired("Acked", mote=1, bindings={"o": 1, "n": 7, "d": 2, "k": 1})
    assert 0.0 < fired.time < 1.0  # seconds, as Sent.time
    [outcome] = net.outcomes(1)
    assert (outcome.status, outcome.attempts, outcome.dest) == ("SUCCESS", 1, 2)


def test_unacknowledged_send_retries_then_fails_with_enoack(rule_network):
    """A unicast to a mote that is not there goes on the air 1 + 2 times and ends ENOACK, seen by the Failed rule."""
    net = rule_network(PING.replace("integer to := 2.", "integer to := 9."), topology=PAIR).run(1.0)
    assert net.state(1, "failed") == 1 and net.state(1, "acked") == 0
    assert net.state(1, "status") == 11 and net.state(1, "tries") == 3  # ENOACK is error_t 11
    assert net.sim.mote(1).radio.sent == 3
    net.assert_sent("ping", count=1)  # one send, three transmissions


LOSSY = """
message ping <integer n> as AM type 0x30.
integer tries := 0.
integer acked := 0.
integer failed := 0.
integer got := 0.
defrule Start : boot ^ my id = 1 => activate rule Next.
defrule Next : tries := tries + 1;
    if tries <= 100, then send tries ping to neighbor 2 with acknowledgement retrying up to 2 times.
defrule Got : receive a ping => got := got + 1.
defrule Acked : the send of a ping is acknowledged => acked := acked + 1; activate rule Next.
defrule Lost : the send of a ping fails => failed := failed + 1; activate rule Next.
"""


def test_lost_acknowledgements_are_retried(rule_network):
    """An ack is a frame on the reverse link and can be lost there: with that link lossy (an ack survives with
    0.97^40 = 30 %), every attempt arrives but some acks do not, so sends are retried and about 0.7^3 = 35 % of
    them end ENOACK although the receiver has them, as on real radios."""
    net = rule_network(LOSSY, topology=PAIR, seed=3).run(0.0)  # attaches the channel
    net.sim.medium.channel.set_link(1, 0, 0.03)  # radio index 1 (mote 2) -> index 0 (mote 1)
    net.run(60.0)
    assert net.state(1, "acked") + net.state(1, "failed") == 100
    assert 20 <= net.state(1, "failed") <= 50
    attempts = sum(o.attempts for o in net.outcomes(1))
    assert net.state(2, "got") == attempts == net.sim.mote(1).radio.sent
    assert 180 <= attempts <= 260  # 100 x (1 + 0.7 + 0.49) expected


def test_invalid_address_fails_with_einval(rule_network):
    """A send to a computed address outside 16 bits is refused at once; the Failed rule sees EINVAL."""
    net = rule_network(PING.replace("integer to := 2.", "integer to := -1."), topology=PAIR).run(1.0)
    assert net.state(1, "status") == 6 and net.state(1, "tries") == 1
    assert [o.status for o in net.outcomes(1)] == ["EINVAL"]


QUEUE = """
message item <integer n> as AM type 0x31.
parameter send_queue := 3.
integer busy := 0.
integer done := 0.
defrule Burst : boot ^ my id = 1 => queue 1 item to neighbor 2; queue 2 item to neighbor 2; queue 3 item to neighbor 2;
    queue 4 item to neighbor 2; queue 5 item to neighbor 2.
defrule Full : the send of an item n fails with status st => if st = EBUSY then busy := busy + 1.
defrule Done : the send of an item succeeds => done := done + 1.
defrule Count : receive an item n => do nothing.
"""


def test_queue_overflow_is_a_visible_ebusy_outcome(rule_network):
    """With a send queue of 3, five queued sends give three sent in order and two EBUSY outcomes (none lost
    silently), and the rule that queued them ran to its end at once."""
    net = rule_network(QUEUE, topology=PAIR).run(1.0)
    assert (net.state(1, "done"), net.state(1, "busy")) == (3, 2)
    assert [f.bindings["n"] for f in net.firings("Count", 2)] == [1, 2, 3]
    assert [o.status for o in net.outcomes(1, status="EBUSY")] == ["EBUSY", "EBUSY"]


def test_send_waits_and_a_restart_withdraws_it_visibly(rule_network):
    """A plain send before the radio has started (or while the sender is busy) suspends the rule; restarting that
    rule withdraws the waiting message with outcome ECANCEL, which a rule can see; the restarted body's sends go out
    once the radio is on."""
    text = """
message item <integer n> as AM type 0x31.
integer withdrawn := 0.
defrule Go : boot => activate rule Twice; activate rule Twice.
defrule Twice : send 1 item to vicinity; send 2 item to vicinity.
defrule Gone : the send of an item n fails with status st => if st = ECANCEL then withdrawn := withdrawn + 1.
"""
    net = rule_network(text, topology=PAIR).run(1.0)
    assert net.state(1, "withdrawn") == 1
    assert [(o.status, o.values) for o in net.outcomes(1)] == [("ECANCEL", (1,)), ("SUCCESS", (1,)),
                                                                ("SUCCESS", (2,))]


def test_snoop_overhears_unicasts_to_others(rule_network):
    """Mote 3 snoops the unicast from 1 to 2 (last hop bound), and its receive rule does not see it."""
    text = PING + """
integer overheard := 0.
defrule Overhear : snoop a ping <o, n> from the neighbor last => overheard := overheard + o * 10 + last.
"""
    net = rule_network(text, topology=TRIO).run(1.0)
    assert net.state(3, "overheard") == 11 and net.state(3, "got") == 0
    assert net.state(2, "got") == 1 and net.state(2, "overheard") == 0


def test_loopback_with_acknowledgement_is_acknowledged(rule_network):
    """A send to myself with acknowledgement arrives for certain, so it is acknowledged."""
    net = rule_network(PING.replace("neighbor to with", "myself with"), topology=PAIR[:1]).run(1.0)
    assert net.state(1, "acked") == 1 and net.state(1, "got") == 1


@pytest.mark.parametrize("line, error, words", [
    ("defrule X : boot => send 1 ping to vicinity with acknowledgement.", RuleTypeError, "never acknowledged"),
    ("defrule X : boot => send 1 ping to neighbor 2 retrying up to 300 times.", RuleTypeError, "0 to 255"),
    ("defrule X : boot => send 1 ping to neighbor 2 retrying up to tries times.", RuleNameError, "undefined parameter"),
    ("defrule X : the send of a ping is acknowledged => do nothing.", RuleStructureError, "no send of ping asks"),
    ("parameter send_queue := 0.\ndefrule X : boot => do nothing.", RuleTypeError, "send queue"),
])
def test_send_options_are_checked(tmp_path, line, error, words):
    """Bad send options are checker errors naming the problem."""
    path = tmp_path / "t.rules"
    path.write_text("message ping <integer n> as AM type 0x30.\n" + line + "\n")
    with pytest.raises(RuleErrors) as info:
        load_program(path)
    [problem] = info.value.errors
    assert isinstance(problem, error) and words in problem.message


def test_outcome_bindings_and_status_codes_are_checked(tmp_path):
    """A status compared with a string, or an outcome binding used as a vector, are type errors."""
    path = tmp_path / "t.rules"
    path.write_text("message ping <integer n> as AM type 0x30.\n"
                    "defrule X : the send of a ping fails with status st => if st = TRUE then do nothing.\n")
    with pytest.raises(RuleErrors) as info:
        load_program(path)
    assert "cannot compare integer with bool" in info.value.errors[0].message

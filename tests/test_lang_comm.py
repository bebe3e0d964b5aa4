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
    ("defrule X : the send of a ping is acknowledged => do nothing.\ndefrule Y : boot => send 1 ping to neighbor 2.",
     RuleStructureError, "no send of ping asks"),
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
    """A status is an integer: comparing it with a truth value is a type error."""
    path = tmp_path / "t.rules"
    path.write_text("message ping <integer n> as AM type 0x30.\ndefrule Y : boot => send 1 ping to neighbor 2.\n"
                    "defrule X : the send of a ping fails with status st => if st = TRUE then do nothing.\n")
    with pytest.raises(RuleErrors) as info:
        load_program(path)
    assert "cannot compare integer with bool" in info.value.errors[0].message


def test_an_outcome_of_a_message_nobody_sends_is_unreachable(tmp_path):
    """A rule waiting for the outcome of a message type no rule sends can never fire: a structure error."""
    path = tmp_path / "t.rules"
    path.write_text("message ping <integer n> as AM type 0x30.\ndefrule X : the send of a ping fails => do nothing.\n")
    with pytest.raises(RuleErrors) as info:
        load_program(path)
    [problem] = info.value.errors
    assert isinstance(problem, RuleStructureError) and "no rule sends one" in problem.message


def test_a_retry_parameter_override_is_checked(tmp_path):
    """Overriding the parameter a send retries by with a fraction or a negative number is refused by name."""
    path = tmp_path / "t.rules"
    path.write_text("message ping <integer n> as AM type 0x30.\nparameter tries := 3.\n"
                    "defrule X : boot => send 1 ping to neighbor 2 retrying up to tries times.\n")
    program = load_program(path)
    for bad in (-1, 2.5, 300):
        with pytest.raises(RuleErrors) as info:
            program.with_overrides({"tries": bad})
        assert "parameter tries is a number of retries" in info.value.errors[0].message
    assert program.with_overrides({"tries": 5}).params["tries"] == 5


def test_communication_forms_round_trip_through_the_printer():
    """Queued sends, send options, outcome triggers with all bindings, snoop triggers, status codes and the send
    status print back to text that parses to the same tree."""
    from motesim.lang import parse_text
    from motesim.lang.printer import print_file

    text = PING + QUEUE.split("\n", 1)[1].replace("message item", "message thing").replace(" item ", " thing ") + """
defrule S : snoop a ping <o, n> from the neighbor last => queue my ping to neighbor last with acknowledgement.
defrule T : the send of a ping <o, n> to the neighbor d fails with status st after k attempts
    => if st = ENOACK or st = EBUSY then resend my ping to neighbor d retrying up to 1 times;
    if the send status != SUCCESS then do nothing.
"""
    tree = parse_text(text)
    assert parse_text(print_file(tree)) == tree


def test_power_cycling_motes_with_queued_sends_does_not_crash(rule_network):
    """Motes switched off and on while reports wait in their queues keep running (a rebooted mote starts afresh)."""
    text = """
message item <integer n> as AM type 0x31.
integer count := 0.
timer tick.
defrule Go : boot => start timer tick every 50 ms.
defrule Tick : timer tick fires => count := count + 1;
    queue count item to neighbor 2 with acknowledgement retrying up to 3 times;
    queue count item to neighbor 3 with acknowledgement retrying up to 3 times.
defrule Lost : the send of an item fails with status st => do nothing.
"""
    net = rule_network(text, topology=TRIO)
    mote = net.sim.mote(2)
    for i in range(5):
        net.sim.call_at(0.3 + 0.4 * i, mote.turn_off)
        net.sim.call_at(0.5 + 0.4 * i, mote.turn_on)
    net.run(3.0)
    statuses = {o.status for o in net.outcomes(1)}
    assert "SUCCESS" in statuses and "ENOACK" in statuses


def test_the_send_status_is_what_the_send_got_at_once(rule_network):
    """'the send status' reads what the firing's latest send got: EINVAL for an address outside 16 bits, EBUSY
    when the queue is full, SUCCESS when it was accepted or queued (and, for a waiting send, once handed over)."""
    text = """
message item <integer n> as AM type 0x31.
parameter send_queue := 2.
integer bad := -1.
integer first := -1.
integer second := -1.
integer third := -1.
integer waited := -1.
integer invalid := -1.
defrule Go : boot ^ my id = 1 => queue 1 item to neighbor 2; first := the send status;
    queue 2 item to neighbor 2; second := the send status;
    queue 3 item to neighbor 2; third := the send status.
defrule Later : become an event owner => send 4 item to neighbor bad; invalid := the send status;
    send 5 item to vicinity; send 6 item to vicinity; waited := the send status.
"""
    net = rule_network(text, topology=PAIR).run(0.5).owner(1).run(1.0)
    states = {name: net.state(1, name) for name in ("first", "second", "third", "invalid", "waited")}
    assert states == {"first": 0, "second": 0, "third": 5, "invalid": 6, "waited": 0}

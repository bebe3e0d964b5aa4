"""What the send queue decides when a send leaves it: destinations ``named by E`` (taken at each hand-over, held at
the head while E names no mote), retry delays (``retrying up to N times after D``), the event of each unacknowledged
attempt; and ``the store status`` and typed locals (``let uint8 x := E``), with the checker's errors for their
misuse."""

from __future__ import annotations

from typing import Any

import pytest

from motesim.events import PacketSent
from motesim.kernel import TICKS_PER_SECOND
from motesim.lang import RuleErrors, RuleNameError, RuleStructureError, RuleTypeError, load_program, parse_text
from motesim.lang.printer import print_file

TRIO = [(1, 0.0, 0.0), (2, 10.0, 0.0), (3, 5.0, 8.0)]

ROUTED = """
message item <integer n> as AM type 0x31.
integer parent := 2.
defrule Go : become an event owner => queue 1 item to DEST; queue 2 item to DEST; queue 3 item to DEST; parent := 3.
defrule Count : receive an item n => do nothing.
"""


def _received(net: Any, mote: int) -> list[int]:
    return [f.bindings["n"] for f in net.firings("Count", mote)]


def test_a_destination_named_by_a_variable_is_taken_when_the_send_leaves_the_queue(rule_network):
    """Three items queued while parent is 2, then parent := 3: with 'named by parent' the first (handed over at
    once) goes to 2 and the two that waited in the queue go to 3; with 'neighbor parent' all three go to 2."""
    late = rule_network(ROUTED.replace("DEST", "the neighbor named by parent"), topology=TRIO).owner(1, 0.5).run(1.0)
    assert (_received(late, 2), _received(late, 3)) == ([1], [2, 3])
    assert [o.dest for o in late.outcomes(1)] == [2, 3, 3]
    early = rule_network(ROUTED.replace("DEST", "neighbor parent"), topology=TRIO).owner(1, 0.5).run(1.0)
    assert (_received(early, 2), _received(early, 3)) == ([1, 2, 3], [])


NO_ROUTE = """
message item <integer n> as AM type 0x31.
parameter no_route_retry := 200 ms.
integer parent := -1.
integer done := 0.
defrule Go : boot ^ my id = 1 => queue 1 item to the neighbor named by parent with acknowledgement;
    queue 2 item to neighbor 3.
defrule Route : become an event owner => parent := 2.
defrule Done : the send of an item to the neighbor d succeeds => done := done + d.
defrule Count : receive an item n => do nothing.
"""


def test_a_send_without_a_route_waits_at_the_head_until_one_appears(rule_network):
    """While parent is -1 the item stays at the head of its queue (listed as 'no route', no outcome, the item
    behind it waiting too); parent := 2 at 1 s makes it leave at the next no_route_retry (200 ms) check, acknowledged,
    and the item behind it follows."""
    net = rule_network(NO_ROUTE, topology=TRIO).run(0.9)
    engine = net.engine(1)
    assert net.outcomes(1) == [] and _received(net, 2) == []
    assert [(m, where) for m, _, _, where in engine.pending] == [("item", "no route"), ("item", "queued")]
    net.owner(1, at=1.0).run(1.0)
    [first] = net.firings("Count", 2)
    assert 1.0 <= first.time <= 1.0 + 200 / 1024 + 0.05
    assert [(o.values, o.status, o.dest) for o in net.outcomes(1)] == [((1,), "SUCCESS", 2), ((2,), "SUCCESS", 3)]
    assert engine.pending == [] and net.state(1, "done") == 5


REROUTE = """
message item <integer n> as AM type 0x31.
integer parent := 9.
timer change.
defrule Go : boot ^ my id = 1 => start timer change after 250 ms;
    queue 1 item to the neighbor named by parent with acknowledgement retrying up to 5 times after 100 ms.
defrule Change : timer change fires => parent := 2.
defrule Count : receive an item n => do nothing.
"""


def test_a_retransmission_goes_to_the_parent_of_the_moment(rule_network):
    """An item to an absent mote 9 is retried 100 ms after each missing ack (attempts at about 40 and 170 ms);
    once parent is 2 (at 244 ms) the next retry goes to 2 and is acknowledged there: 3 attempts, the outcome names
    mote 2."""
    net = rule_network(REROUTE, topology=TRIO).run(1.0)
    [outcome] = net.outcomes(1)
    assert (outcome.status, outcome.dest, outcome.attempts) == ("SUCCESS", 2, 3)
    assert _received(net, 2) == [1]


MISSED = """
message item <integer n> as AM type 0x31.
integer parent := 9.
integer misses := 0.
integer failed := 0.
defrule Go : boot ^ my id = 1 =>
    queue 1 item to the neighbor named by parent with acknowledgement retrying up to 4 times after 50 ms.
defrule Missed : the send of an item <n> to the neighbor d is not acknowledged after k attempts =>
    misses := misses * 10 + k; if k = 2 then parent := 2.
defrule Failed : the send of an item fails => failed := failed + 1.
defrule Count : receive an item n => do nothing.
"""


def test_each_unacknowledged_attempt_is_an_event_that_can_reroute_the_retry(rule_network):
    """'is not acknowledged' fires after each attempt without an ack (k = 1, then 2), before the delayed retry
    leaves; the rule that sets parent := 2 after the second makes the third attempt go to mote 2, acknowledged
    there: no failure, and the outcome names mote 2 after 3 attempts."""
    net = rule_network(MISSED, topology=TRIO).run(1.0)
    assert (net.state(1, "misses"), net.state(1, "failed")) == (12, 0)
    assert [f.bindings["d"] for f in net.firings("Missed", 1)] == [9, 9]
    [outcome] = net.outcomes(1)
    assert (outcome.status, outcome.dest, outcome.attempts) == ("SUCCESS", 2, 3) and _received(net, 2) == [1]


RETRY = """
message item <integer n> as AM type 0x31.
defrule Go : boot ^ my id = 1 => send 1 item to neighbor 9 with acknowledgement retrying up to 24 times DELAY.
"""
MS = 1000 / 1024  # a rule's ms are binary (TinyOS's TMilli)


def _attempt_gaps(rule_network: Any, delay: str, seed: int) -> list[float]:
    """The times (ms) between the starts of the 25 transmissions of one send to an absent mote."""
    net = rule_network(RETRY.replace("DELAY", delay), topology=TRIO[:2], seed=seed)
    starts: list[int] = []
    net.sim.bus.subscribe("radio.tx", lambda r: starts.append(r.time) if isinstance(r, PacketSent) else None)
    net.run(5.0)
    assert len(starts) == 25 and [o.status for o in net.outcomes(1)] == ["ENOACK"]
    return [(b - a) * 1000 / TICKS_PER_SECOND for a, b in zip(starts, starts[1:])]


def test_retries_wait_the_stated_delay_drawn_from_the_seed(rule_network):
    """'after 32 ms + jitter up to 32 ms' (CTP's retransmit window on a mica) adds a delay uniform on 32..63 binary
    ms (mean 46.4 ms) to each gap between attempts (frame, ack wait, MAC backoff): over 24 gaps the mean gap grows by
    40..53 ms against immediate retries (about 3 standard errors either side), no gap grows by more than 64 ms;
    the same seed gives the same gaps, another seed other gaps."""
    immediate = _attempt_gaps(rule_network, "", 1)
    delayed = _attempt_gaps(rule_network, "after 32 ms + jitter up to 32 ms", 1)
    mean = lambda xs: sum(xs) / len(xs)  # noqa: E731
    assert 40 < mean(delayed) - mean(immediate) < 53
    assert min(immediate) + 31 * MS < min(delayed) and max(delayed) < max(immediate) + 64 * MS
    assert _attempt_gaps(rule_network, "after 32 ms + jitter up to 32 ms", 1) == delayed
    assert _attempt_gaps(rule_network, "after 32 ms + jitter up to 32 ms", 2) != delayed


STORE = """
table t of struct <integer k, integer v> keyed by k holding at most 2.
integer s1 := -1.
integer s2 := -1.
integer s3 := -1.
integer s4 := -1.
integer s5 := -1.
defrule Go : boot => store <1, 10> in t; s1 := the store status; store <2, 20> in t; s2 := the store status;
    store <3, 30> in t; s3 := the store status; store <1, 11> in t; s4 := the store status;
    store <4, 40> in t evicting the entry with the least v; s5 := the store status.
"""


def test_the_store_status_says_whether_the_entry_was_stored(rule_network):
    """In a table of 2: the first two keys are stored (SUCCESS), a third is refused with ENOMEM (error_t 10) and
    the table is unchanged, an update of a held key succeeds, and a store that evicts succeeds."""
    net = rule_network(STORE, topology=TRIO[:1]).run(0.1)
    assert [net.state(1, f"s{i}") for i in range(1, 6)] == [0, 0, 10, 0, 0]
    assert sorted(net.state(1, "t")) == [2, 4]


TYPED = """
integer a := 0.
integer b := 0.
double c := 0.0.
long d := 0.
defrule Go : boot => let uint8 x := 250; x := x + 10; a := x;
    let int8 y := 127; y := y + 1; b := y;
    let double z := 3; c := z / 2;
    let w := 250; w := w + 10; d := w.
"""


def test_typed_locals_wrap_to_their_width_and_untyped_ones_do_not(rule_network):
    """A uint8 local holding 250 + 10 is 4, an int8 127 + 1 is -128, a double local makes 3 / 2 exact (1.5),
    and an untyped local keeps 260."""
    net = rule_network(TYPED, topology=TRIO[:1]).run(0.1)
    assert [net.state(1, n) for n in ("a", "b", "c", "d")] == [4, -128, 1.5, 260]


def _errors(tmp_path: Any, text: str) -> list[Any]:
    """The errors loading ``text`` as a rule file gives (it must give some)."""
    (tmp_path / "t.rules").write_text(text)
    with pytest.raises(RuleErrors) as info:
        load_program(tmp_path / "t.rules")
    return info.value.errors


@pytest.mark.parametrize("line, error, words", [
    ("defrule X : receive an item n => queue 1 item to the neighbor named by n.", RuleNameError, "local n"),
    ("defrule X : receive an item n => queue 1 item to the neighbor named by the received n.", RuleNameError,
     "the received n"),
    ("defrule X : boot => queue 1 item to neighbor 2 retrying up to 2 times after the send status.", RuleNameError,
     "the send status"),
    ("defrule X : boot => let t := 5; queue 1 item to neighbor 2 retrying up to 2 times after t.", RuleNameError,
     "local t"),
    ("defrule X : boot => queue 1 item to neighbor 2 retrying up to 2 times after 70000 ms.", RuleTypeError,
     "0 to 65535"),
    ("defrule X : boot => queue 1 item to neighbor 2 retrying up to 2 times after TRUE.", RuleTypeError,
     "milliseconds"),
    ("defrule X : boot => queue 1 item to the neighbor named by 1.5.", RuleTypeError, "mote id"),
    ("parameter no_route_retry := 0.\ndefrule X : boot => do nothing.", RuleTypeError, "no_route_retry"),
    ("defrule X : boot => let uint8 x := 256.", RuleTypeError, "does not fit in local x"),
    ("defrule X : boot => let uint8 x := 1; x := -1.", RuleTypeError, "does not fit in local x"),
    ("defrule X : boot => let integer x := 1.5.", RuleTypeError, "cannot assign a double"),
    ("defrule X : boot => let bool x := 1.", RuleTypeError, "cannot assign an integer to a bool"),
    ("defrule X : boot => if the store status then do nothing.", RuleTypeError, "true or false"),
    ("defrule X : boot => queue 1 item to neighbor 2.\ndefrule Y : the send of an item is not acknowledged => "
     "do nothing.", RuleStructureError, "asks for one"),
])
def test_misuse_is_one_located_error(tmp_path, line, error, words):
    """Each misuse of the new forms is one checker error of its kind, naming the problem, with a caret."""
    [problem] = _errors(tmp_path, "message item <integer n> as AM type 0x31.\n" + line + "\n")
    assert isinstance(problem, error) and words in problem.message, problem.format()
    assert problem.span is not None and problem.span.line >= 2 and "^" in problem.format()


def test_new_forms_round_trip_through_the_printer():
    """Destinations named by an expression, retry delays, typed locals, the store status and the per-attempt
    trigger print back to text that parses to the same tree."""
    text = ROUTED.replace("DEST", "the neighbor named by max(parent, 1) + 1 retrying up to 2 times after 32 ms + "
                          "jitter up to 32 ms") + """
table t of struct <integer k> keyed by k holding at most 2.
defrule S : boot => let uint8 x := 3; store <x> in t; if the store status = ENOMEM then x := 0.
defrule M : the send of an item <n> to the neighbor d is not acknowledged after k attempts => do nothing.
"""
    tree = parse_text(text)
    assert parse_text(print_file(tree)) == tree

"""Rule programs that pass the checker do not crash at run time: bad unicast addresses fail with EINVAL, failed
sends are not recorded as sent, integer constants are checked against their width."""

from __future__ import annotations

from pathlib import Path

import pytest

from motesim.lang import check_file

PING = "message ping <integer value> as AM type 0x30.\ninteger parent := -1.\nlong far := 70000.\n"


@pytest.mark.parametrize("dest", ["parent", "far"])
def test_unicast_to_an_invalid_address_fails_with_einval(rule_mote, dest: str) -> None:
    """`send 1 ping to neighbor parent` with parent = -1 (the usual "no parent yet"), or to 70000, is refused by
    AMSend with EINVAL: the mote runs on, and the send is listed as refused, not as sent."""
    mote = rule_mote(PING + f"defrule Go : boot => send 1 ping to neighbor {dest}.\n")
    mote.run(1.0)
    assert not mote.engine.sent
    assert [r[4] for r in mote.engine.refused] == ["EINVAL"]


@pytest.mark.parametrize("dest", ["65536", "70000"])
def test_constant_invalid_addresses_are_checker_errors(tmp_path: Path, dest: str) -> None:
    """A constant destination outside 0..65535 is a type error at its column."""
    path = tmp_path / "a.rules"
    path.write_text(PING + f"defrule Go : boot => send 1 ping to neighbor {dest}.\n")
    errors = check_file(path)
    assert len(errors) == 1 and "16-bit" in errors[0].message


def test_integer_constants_must_fit_16_bits(tmp_path: Path) -> None:
    """`integer x := 70000.` does not fit the documented 16 bits: listed; `long` takes it."""
    path = tmp_path / "a.rules"
    path.write_text("integer x := 70000.\nlong y := 70000.\ninteger z := -32768.\n")
    errors = check_file(path)
    assert len(errors) == 1 and "does not fit in x: an integer" in errors[0].message and errors[0].span.line == 1


def test_huge_values_are_sent_without_a_struct_error(rule_mote) -> None:
    """A double beyond float32 is sent as inf and an integer beyond int16 wraps (30000 * 4 as -11072), not a
    struct error."""
    huge = " * ".join(["big"] * 9)  # 30000^9 = 2e40, beyond float32
    source = ("message m <integer a> as AM type 0x31.\nmessage d <double b> as AM type 0x32.\n"
              "integer big := 30000.\n"
              f"defrule Go : become an event owner => send big * 4 m to vicinity; send {huge} d to vicinity.\n")
    mote = rule_mote(source)
    mote.run(0.5).owner().run(1.0)
    assert [s[1] for s in mote.engine.sent] == ["m", "d"] and not mote.engine.refused
    assert mote.engine.sent[0][3] == (120000 - 2 * 65536,)


def test_a_send_before_the_radio_started_waits_for_it(rule_mote) -> None:
    """A boot rule's send runs before the radio's startDone: it waits in the mote's send queue and goes out once
    the radio is on (recorded as sent then), never dropped and never refused."""
    mote = rule_mote("message m <integer a> as AM type 0x31.\ndefrule Go : boot => send 1 m to vicinity.\n")
    mote.run(1.0)
    [(time, name, _, values)] = mote.engine.sent
    assert (name, values) == ("m", (1,)) and time >= mote.sim.radio_startup / 1e10  # ticks: 1e10 per second
    assert not mote.engine.refused and [o.status for o in mote.engine.outcomes] == ["SUCCESS"]


def test_send_logs_keep_the_last_records_in_order(rule_mote, monkeypatch: pytest.MonkeyPatch) -> None:
    """The engine's send logs are bounded: with the limit at 3, a mote that sends seven messages lists its last
    three sends and outcomes, oldest first, as tuples and SendOutcomes."""
    from motesim.lang import runtime

    monkeypatch.setattr(runtime, "LOG_LIMIT", 3)
    source = ("message m <integer a> as AM type 0x31.\ninteger n := 0.\ntimer tick.\n"
              "defrule Go : boot => start timer tick every 100 ms.\n"
              "defrule Tick : timer tick fires => update my n as n + 1; send n m to vicinity.\n")
    mote = rule_mote(source)
    mote.run(0.75)
    assert [s[3] for s in mote.engine.sent] == [(5,), (6,), (7,)]
    assert [(o.values, o.status) for o in mote.engine.outcomes] == [((5,), "SUCCESS"), ((6,), "SUCCESS"),
                                                                    ((7,), "SUCCESS")]
    assert isinstance(mote.engine.outcomes[0], runtime.SendOutcome) and mote.engine.refused == []

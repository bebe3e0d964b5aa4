"""Integer widths the language states (int8 … uint32, ``integer`` = int16, ``long`` = int32): constants checked
against the width at compile time, naming the variable or field; every store wraps as C does (two's complement)."""

from __future__ import annotations

from pathlib import Path

import pytest

from motesim.lang import check_file
from motesim.lang.model import INT_RANGES, WRAP
from motesim.testing.harness import RuleMote, program_from


def _errors(tmp_path: Path, text: str) -> list[str]:
    path = tmp_path / "w.rules"
    path.write_text(text)
    return [e.message for e in check_file(path)]


def _mote(tmp_path: Path, text: str) -> RuleMote:
    path = tmp_path / "p.rules"
    path.write_text(text)
    return RuleMote(program_from([path], None, tmp_path)).boot()


@pytest.mark.parametrize("kind, low, high", [("int8", -128, 127), ("uint8", 0, 255), ("integer", -32768, 32767),
                                             ("int16", -32768, 32767), ("uint16", 0, 65535),
                                             ("long", -2**31, 2**31 - 1), ("int32", -2**31, 2**31 - 1),
                                             ("uint32", 0, 2**32 - 1)])
def test_each_width_takes_its_bounds_and_refuses_one_beyond(tmp_path: Path, kind: str, low: int, high: int) -> None:
    """The bounds of every integer type are accepted as initial values; one past either bound is one error that
    names the variable and the range."""
    assert _errors(tmp_path, f"{kind} a := {low}.\n{kind} b := {high}.\n") == []
    errors = _errors(tmp_path, f"{kind} a := {low - 1}.\n{kind} b := {high + 1}.\n")
    assert len(errors) == 2
    assert errors[0].startswith(f"{low - 1} does not fit in a: ") and f"{low}..{high}" in errors[0]
    assert errors[1].startswith(f"{high + 1} does not fit in b: ")


def test_constants_are_checked_wherever_they_are_stored(tmp_path: Path) -> None:
    """A constant (literal or parameter arithmetic) too wide for its place is reported for assignments, struct,
    list and table fields and message fields, each naming the place, in file order."""
    errors = _errors(tmp_path, """
parameter p := 200.
message m <uint8 a> as AM type 0x40.
uint8 x := 0.
struct s <int8 dx, int8 dy>.
list l of struct <uint16 v>.
table t of struct <integer id, uint8 v> keyed by id holding at most 2.
defrule R : boot =>
    x := p + 100;
    s.dx := 128;
    append <-1> to l list;
    store <1, 256> in t;
    store <40000, 1> in t;
    send 300 m to vicinity;
    x := p.
""")
    assert errors == [
        "300 does not fit in x: a uint8 holds 0..255",
        "128 does not fit in field dx of s: an int8 holds -128..127",
        "-1 does not fit in field v of list l: a uint16 holds 0..65535",
        "256 does not fit in field v of table t: a uint8 holds 0..255",
        "40000 does not fit in field id of table t: an integer holds -32768..32767",
        "300 does not fit in field a of message m: a uint8 holds 0..255",
    ]


def test_run_time_arithmetic_wraps_in_state_fields_and_messages(tmp_path: Path) -> None:
    """Values computed at run time wrap into their type: uint8 255 + 1 is 0, int8 127 + 1 is -128, uint16 0 - 1
    is 65535, integer 32767 * 2 is -2, a uint32 doubles modulo 2^32, a table field and a message field wrap."""
    m = _mote(tmp_path, """
message m <uint8 a, int8 b> as AM type 0x40.
uint8 u := 255.
int8 i := 127.
uint16 w := 0.
integer n := 32767.
uint32 big := 4000000000.
table t of struct <uint8 id, uint8 v> keyed by id holding at most 2.
defrule Go : become an event owner =>
    u := u + 1;
    i := i + 1;
    w := w - 1;
    n := n * 2;
    big := big * 2;
    store <my id + 255, u + 300> in t;
    send <u + 257, i - 1> m to vicinity.
""")
    m.run(0.5).owner().run(0.5)
    assert m.state("u") == 0 and m.state("i") == -128 and m.state("w") == 65535 and m.state("n") == -2
    assert m.state("big") == (8_000_000_000 % 2**32)
    assert m.state("t") == {0: {"id": 0, "v": 300 % 256}}  # my id is 1: 1 + 255 = 256 wraps to key 0
    assert m.engine.sent[0][3] == (1, 127)  # 0 + 257 -> 1, -128 - 1 -> 127


def test_a_local_integer_is_64_bit_so_a_loop_cannot_grow_it_without_bound(tmp_path: Path) -> None:
    """Squaring a local once per table entry wraps at 64 bits (C's int64_t) instead of growing a huge number."""
    m = _mote(tmp_path, """
table t of struct <integer id> keyed by id holding at most 16.
long out := 0.
defrule Go : boot =>
    store <1> in t; store <2> in t; store <3> in t; store <4> in t; store <5> in t; store <6> in t; store <7> in t;
    let x := 3;
    for each e in t do (x := x * x * x * x * x * x * x * x);
    out := x.
""")
    x = 3
    for _ in range(7):
        x = ((x ** 8 + 2**63) % 2**64) - 2**63
    assert m.state("out") == ((x + 2**31) % 2**32) - 2**31


def test_wrap_is_two_complement_for_every_type() -> None:
    """WRAP[t] maps any integer into t's range by arithmetic modulo 2^bits; doubles truncate, NaN is 0."""
    for kind, (low, high) in INT_RANGES.items():
        span = high - low + 1
        for v in (low, high, low - 1, high + 1, 0, -1, 3 * span + 5, -7 * span - 3):
            wrapped = WRAP[kind](v)
            assert low <= wrapped <= high and (wrapped - v) % span == 0
    assert WRAP["int8"](-3.9) == -3 and WRAP["int8"](float("nan")) == 0 and WRAP["uint8"](True) == 1

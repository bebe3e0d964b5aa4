"""How a rule table shows on ``mote.state``: a lazy view of the live table (no copy per ``store``), and on the
``mote.state`` topic, when someone listens, the full list of entries at every change, as before."""

from __future__ import annotations

from typing import Any

from motesim.lang.values import TableView
from motesim.radio.channel import UnitDiskChannel
from motesim.testing.harness import RuleNetwork, program_from

PROGRAM = """
message hello <uint16 n> as AM type 0x40.
table heard of struct <uint16 id, uint16 n> keyed by id holding at most 4.
timer tick.
uint16 n := 0.
defrule Start : boot => start timer tick after 100 ms.
defrule Tick : timer tick fires =>
    n := n + 1; send <n> hello to vicinity; if n < 5 then start timer tick after 100 ms.
defrule Hear : receive a hello <k> from the neighbor s =>
    store <s, k> in heard; if k = 5 then remove entry s from heard.
"""


def _network(listen: bool) -> tuple[RuleNetwork, list[Any]]:
    net = RuleNetwork(program_from([PROGRAM]), [(0, 0.0, 0.0), (1, 5.0, 0.0)], UnitDiskChannel(), seed=1)
    records: list[Any] = []
    if listen:
        net.sim.bus.subscribe("mote.state", lambda r: records.append(r) if r.name == "heard" else None)
    return net, records


def test_mote_state_holds_a_view_that_follows_the_table() -> None:
    """Without any mote.state listener the table's mote.state value is a TableView that reads the live table: equal to
    the list of its entries (copies: changing one does not change the table), with len, indexing, iteration, repr."""
    net, _ = _network(listen=False)
    net.run(0.45)
    view = net.sim.mote(1).state["heard"]
    assert isinstance(view, TableView)
    assert view == [{"id": 0, "n": 4}] and len(view) == 1 and view[0] == {"id": 0, "n": 4}
    assert list(view) == [{"id": 0, "n": 4}] and repr(view) == "[{'id': 0, 'n': 4}]"
    view[0]["n"] = 99
    assert net.state(1, "heard") == {0: {"id": 0, "n": 4}}
    net.run(0.6)  # the fifth hello removes the entry
    assert view == [] and len(view) == 0 and "heard=[]" in repr(net.sim.mote(1))


def test_a_listener_gets_every_change_as_a_full_list() -> None:
    """With a mote.state listener each change of the table is published once, as the list of all its entries at that
    moment (a copy that later changes do not touch), starting with the empty table at boot."""
    net, records = _network(listen=True)
    net.run(1.0)
    mine = [r.value for r in records if r.mote == 1]
    assert mine == [[]] + [[{"id": 0, "n": k}] for k in range(1, 6)] + [[]]
    assert all(type(v) is list for v in mine)

"""Anycast assignment (docs/anycast.md, "Assignment"): robots claim owners, a conflict is won by fewer hops then the
lower robot id, a released claim lets a robot pick again; and the hand-written robot on the nearest-owner field."""

from __future__ import annotations

from typing import Any

import pytest

from motesim.mission import Mission
from motesim.mission.anycast import fleet_row
from motesim.scenarios import ScenarioError, from_dict

NONE = 65535


def _mission(owners: list[dict[str, Any]], robots: list[dict[str, Any]], assign: str = "claims",
             max_time: float = 150.0, seed: int = 2) -> Mission:
    raw = {"run": {"max_time": max_time}, "field": {"width": 60.0, "height": 60.0},
           "topology": {"kind": "grid", "columns": 6, "rows": 6, "spacing": 10.0},
           "anycast": {"assign": assign, "owners": owners, "robots": robots}}
    return Mission(from_dict(raw, "assign-test"), seed=seed)


CORNERS = [{"x": 0.0, "y": 0.0}, {"x": 50.0, "y": 50.0}]
"""Two owners in opposite corners of the 6 x 6 grid."""
NEAR_FIRST = [{"x": 12.0, "y": 3.0, "heading": 180.0}, {"x": 3.0, "y": 22.0, "heading": 270.0}]
"""Two robots both nearer the first owner, the first of them nearer than the second."""


def test_two_robots_nearer_one_owner_go_to_different_owners() -> None:
    """Both robots start nearer the first owner: without assignment both go there; with claims the nearer one
    keeps it and the other, beaten, goes to the second owner."""
    shared = fleet_row(_run(_mission(CORNERS, NEAR_FIRST, assign="none")))
    m = _run(_mission(CORNERS, NEAR_FIRST))
    a, b = m.owners
    row = fleet_row(m)
    assert shared["shared_owner"] and shared["owners_reached"] == 1
    assert row["all_arrived"] and (row["r0_owner"], row["r1_owner"]) == (a, b)
    assert row["owners_reached"] == 2 and not row["shared_owner"]


def test_a_released_claim_lets_the_robot_pick_again() -> None:
    """The second owner ceases before the robot that claimed it arrives: its claim is released, it picks the only
    owner left (shared) and arrives there."""
    m = _mission([CORNERS[0], {**CORNERS[1], "end": 16.0}], NEAR_FIRST)  # before the robot can reach it
    m.sim.run(until=15.0)
    a, b = m.owners
    second = m.robots[1].mote
    assert second.state["target"] == b
    m.run()
    row = fleet_row(m)
    assert second.state["target"] == a
    assert row["all_arrived"] and row["r1_owner"] == a and row["shared_owner"]


def test_more_robots_than_owners_share() -> None:
    """Three robots and one owner: every robot claims it, two lose, none is left without an owner, all arrive."""
    m = _run(_mission([CORNERS[0]], NEAR_FIRST + [{"x": 40.0, "y": 10.0}], max_time=200.0))
    row = fleet_row(m)
    assert row["all_arrived"] and row["owners_reached"] == 1
    assert {m.robots[i].mote.state["target"] for i in range(3)} == {m.owners[0]}


def test_a_sensor_relays_a_claim_once_per_claim(rule_mote: Any) -> None:
    """A claim is flooded once per robot and sequence number: the same claim again is not sent on, a later one
    is, and the robot's query is answered with the count to the owner it claimed."""
    m = rule_mote("anycast-assign")
    m.receive("towards", 3, 4, 1, sender=7).receive("towards", 5, 2, 1, sender=8).run(1.0)
    m.receive("claim", 40, 5, 3, 1, sender=9).run(1.0)
    m.receive("claim", 40, 5, 3, 1, sender=10).run(1.0)
    m.assert_sent("claim", (40, 5, 3, 1), count=2)
    before = len([s for s in m.sends() if s.message == "towards"])
    m.receive("hopcount", 0x7FFF, sender=40).run(1.0)
    assert [s.values for s in m.sends() if s.message == "towards"][before:] == [(5, 3, 1), (5, 3, 1)]
    m.receive("claim", 40, 3, 6, 2, sender=9).run(1.0)
    m.assert_sent("claim", (40, 3, 6, 2), count=2)
    before = len([s for s in m.sends() if s.message == "towards"])
    m.receive("hopcount", 0x7FFF, sender=40).run(1.0)
    answered = [s.values for s in m.sends() if s.message == "towards"][before:]
    assert answered == [(3, 5, 1), (3, 5, 1)]


def test_the_hand_written_robot_follows_the_nearest_owner() -> None:
    """robot.firmware = "reference" runs on the anycast field: each robot reaches the owner on its side, the late
    one too (it queries when switched on)."""
    robots = [{"x": 5.0, "y": 20.0, "heading": 0.0, "firmware": "reference"},
              {"x": 55.0, "y": 30.0, "start": 40.0, "firmware": "reference"}]
    m = _run(_mission(CORNERS, robots, assign="none"))
    a, b = m.owners
    row = fleet_row(m)
    assert row["all_arrived"] and (row["r0_owner"], row["r1_owner"]) == (a, b)
    assert row["r1_mission_start"] >= 40.0


def test_assignment_is_refused_where_it_cannot_run() -> None:
    """Claims with the hand-written robot, and claims in a scenario without owners or robots, name the key."""
    with pytest.raises(ScenarioError, match="hand-written robot"):
        _mission(CORNERS, [{"firmware": "reference"}])
    with pytest.raises(ScenarioError, match=r"anycast\.assign = 'claims' needs \[\[anycast\.owners\]\]"):
        Mission(from_dict({"anycast": {"assign": "claims"}}))


def _run(m: Mission) -> Mission:
    m.run()
    return m

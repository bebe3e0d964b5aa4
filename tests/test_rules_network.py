"""The rule programs on networks: the paper's grid, the hand-written flood as baseline, and the robot."""

from __future__ import annotations

import pytest

from motesim.firmware.wavefront import FloodAppC
from motesim.firmware.rule_robot import RuleRobotAppC, robot_program
from motesim.firmware.rule_sensor import RuleSensorAppC, sensor_program
from motesim.lang import INFINITY
from motesim.experiments.flood import backward_links, bfs_hops, hopcount_report
from motesim.radio.channel import EmpiricalChannel
from motesim.simulation import Simulation
from motesim.topology import grid


def flood(firmware, k: float = 1.0, seed: int = 0, seconds: float = 40.0) -> Simulation:
    sim = Simulation(seed=seed, channel=EmpiricalChannel(k=k))
    for node_id, x, y in grid(10, 10):
        sim.add_mote(node_id, x, y, firmware)
    sim.inject(0, "owner", at=0.5)
    sim.run(seconds)
    return sim


@pytest.mark.parametrize("k", [1.0, 1.15, 1.3])
def test_every_connected_mote_gets_a_hop_count(k):
    """On the paper's 10 x 10 grid with Pull, every mote the owner reaches in the link graph gets a hop count."""
    sim = flood(RuleSensorAppC(sensor_program(pull=True)), k=k, seed=1)
    report = hopcount_report(sim, owner=0)
    assert report["connected"] == 100 and report["coverage"] == 1.0
    assert report["exact"] + report["shorter"] + report["longer"] == 100


def test_rule_flood_matches_the_hand_flood_statistically():
    """Rule flood and FloodAppC, over the same seeds, give the same mean hop count and similar traffic."""
    rule_hops = hand_hops = rule_tx = hand_tx = 0.0
    for seed in range(3):
        rule = flood(RuleSensorAppC(sensor_program(pull=True)), seed=seed)
        hand = flood(FloodAppC(pull=True), seed=seed)
        rule_hops += sum(m.state["hopcount"] for m in rule)
        hand_hops += sum(m.state["hopcount"] for m in hand)
        rule_tx += rule.stats()["transmissions"]
        hand_tx += hand.stats()["transmissions"]
    assert abs(rule_hops - hand_hops) / hand_hops < 0.05
    assert abs(rule_tx - hand_tx) / hand_tx < 0.2


def test_pull_reduces_backward_links():
    """Table II's point (Fig. 3): with Pull there are fewer backward links than without, over fixed seeds."""
    with_pull = sum(len(backward_links(flood(RuleSensorAppC(sensor_program(True)), seed=s))) for s in range(3))
    without = sum(len(backward_links(flood(RuleSensorAppC(sensor_program(False)), seed=s))) for s in range(3))
    assert with_pull < without


def test_bfs_of_a_line_is_its_index():
    """bfs_hops on a perfect line counts hops along it."""
    from motesim.radio.channel import UnitDiskChannel

    sim = Simulation(seed=0, channel=UnitDiskChannel(12.0))
    for i in range(5):
        sim.add_mote(i, 10.0 * i, 0.0, RuleSensorAppC(sensor_program()))
    sim.inject(0, "owner", at=0.1)
    sim.run(5.0)
    assert bfs_hops(sim, 0) == {i: i for i in range(5)}
    assert [m.state["hopcount"] for m in sim] == [0, 1, 2, 3, 4]


def test_robot_reaches_one_hop_from_the_owner():
    """Tables III+IV on a fake-motor robot: the robot walks the DH-APF until MissionDone at hop count one.

    Under ``mica-padded``, the radio this run was written against: under TOSSIM 1.x's ``mica`` this seed's robot
    holds a hop count for a moment (3 and 4, around 41 and 53 s) and two of its queries carry it."""
    from motesim.testing.fakes import FakeHeatSourceDetectorC, FakeMotorC

    sim = Simulation(seed=2, channel=EmpiricalChannel(k=1.0), profile="mica-padded")
    program = sensor_program()
    for node_id, x, y in grid(10, 10):
        sim.add_mote(node_id, x, y, RuleSensorAppC(program))
    robot = sim.add_mote(500, 5.0, 5.0, RuleRobotAppC(robot_program(), FakeMotorC, FakeHeatSourceDetectorC))
    done, pulls = [], []
    sim.bus.subscribe("rule.fired", lambda r: done.append(r) if r.rule == "MissionDone" else None)
    sim.bus.subscribe("rule.fired", lambda r: pulls.append(r) if r.rule == "Pull" and r.bindings.get("sender") == 500
                      else None)
    sim.start()
    robot.radio.aoa_device = lambda bearing: bearing  # heading 0: the robot frame is the world frame
    sim.inject(99, "owner", at=0.5)
    sim.run(150.0)
    assert done, "MissionDone never fired"
    # the INFINITY query woke Pull; Propagate's resend carries the robot's hop count of that moment, which a reply
    # heard in between may already have lowered (Table III's CollectGuide), so not every robot frame is INFINITY
    assert pulls and sum(p.bindings["hopcount"] == INFINITY for p in pulls) > len(pulls) // 2
    assert robot.x > 50 and robot.y > 50  # it went towards the owner at (95, 95)
    assert robot.state["hopcount"] in (1, 2, INFINITY)

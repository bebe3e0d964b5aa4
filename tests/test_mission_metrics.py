"""Metrics measured right on synthetic paths: l_t, jumps, l_r from parent chains, the oscillation index."""

import math

import pytest

from motesim.mission import Mission
from motesim.scenarios import load


def test_l_t_on_a_synthetic_path():
    """Driving a 3-4-5 right triangle's two legs measures l_t = 7 ft; a hand move (jump) is not counted."""
    mission = Mission(load("rect-grid", ["run.max_time=1.0", "run.flood_start=1000.0", "robot.x=10.0", "robot.y=10.0"]))
    robot, sim = mission.robot, mission.sim
    sim.start()
    robot.heading = 0.0
    robot.drive(3.0, 0.0, lambda s: None)
    sim.run(3.0)
    robot.heading = math.pi / 2
    robot.drive(4.0, 0.0, lambda s: None)
    sim.run(3.0)
    assert robot.position == pytest.approx((13.0, 14.0))
    assert robot.path_length() == pytest.approx(7.0)
    robot.move_to(50.0, 50.0)
    assert robot.path_length() == pytest.approx(7.0)
    robot.drive(5.0, 0.0, lambda s: None)
    sim.run(4.0)
    assert robot.path_length() == pytest.approx(12.0)


def test_l_r_follows_the_parent_chain_and_oscillation_index():
    """l_r sums the reversed routing path robot start -> parents -> owner; a zig-zag scores its turning per foot."""
    mission = Mission(load("rect-grid", ["run.max_time=1.0", "run.flood_start=1000.0", "robot.x=0.0", "robot.y=0.0"]))
    m = mission
    obs = m.observer
    obs.robot_first_parent = 0          # sensor 0 at (5, 5)
    obs.parents = {0: 11, 11: 99}       # (15, 15) then the owner (95, 95)
    obs.start_xy = (0.0, 0.0)
    path = m.routing_path()
    assert [p[0] for p in path] == [m.robot.id, 0, 11, 99]
    expected = math.hypot(5, 5) + math.hypot(10, 10) + math.hypot(80, 80)
    assert m.metrics().l_r == pytest.approx(expected)
    m.sim.start()
    robot = m.robot
    obs.start_time = 0
    for turn in (0.0, math.pi / 2, -math.pi / 2, math.pi / 2):
        robot.heading = turn
        robot.drive(10.0, 0.0, lambda s: None)
        m.sim.run(6.0)
    metrics = m.metrics()
    assert metrics.l_t == pytest.approx(40.0)
    # turns: 90 + 180 + 180 degrees over 40 ft
    assert metrics.oscillation == pytest.approx(450.0 / 40.0)
    assert metrics.steps == 4


def test_scripting_subscribe_pause_resume_and_move_robot():
    """A script subscribes to robot moves, pauses the mission from a listener, moves the robot by hand, resumes."""
    mission = Mission(load("rect-grid", ["run.max_time=200.0"]), seed=3)
    poses = []

    def on_pose(record):
        poses.append((record.x, record.y))
        if len(poses) == 5:
            mission.pause()

    mission.on("robot", on_pose)
    packets = []
    mission.on("packet", packets.append)
    partial = mission.run()
    assert len(poses) == 5 and not partial.arrived and packets
    mission.robot.move_to(60.0, 60.0)
    assert mission.robot.position == (60.0, 60.0)
    assert "Mote(" in repr(mission.sim.motes[17]) and "hopcount=" in repr(mission.sim.motes[17])
    assert "Robot(" in repr(mission.robot)
    final = mission.run()
    assert final.arrived and final.l_t < 150  # the hand move is not part of l_t

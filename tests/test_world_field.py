"""The world: temperature fall-off, impassable space, obstacles, walls and plugging into a simulation."""

import math

import pytest

from motesim import Simulation, UnitDiskChannel, grid
from motesim.world import HeatSource, Obstacle, World, WorldError


def test_heat_source_fall_off_is_documented_law():
    """A source reads its peak at the centre, half its excess at one scale, and follows 1/(1+(d/s)^2)."""
    world = World(ambient=20.0)
    world.add_fire(50, 50, peak=500, scale=8)
    assert world.temperature(50, 50) == pytest.approx(500)
    assert world.temperature(58, 50) == pytest.approx(20 + 480 / 2)
    assert world.temperature(50, 74) == pytest.approx(20 + 480 / (1 + 9))


def test_impassable_radius_matches_threshold():
    """The impassable radius of a lone source is where its temperature crosses the 100 °C threshold."""
    world = World()
    fire = world.add_fire(0, 0, peak=500, scale=8)
    radius = fire.radius_at(world.impassable, world.ambient)
    assert world.temperature(radius, 0) == pytest.approx(100.0)
    assert world.is_impassable(radius - 0.1, 0) and not world.is_impassable(radius + 0.1, 0)
    assert world.clearance(radius + 3, 0) == pytest.approx(3.0)


def test_hot_objects_and_obstacles_add_heat_and_point_away():
    """Movable hot objects and hot regions add to the field; the detector direction points away from the hottest."""

    class Thing:
        x, y, temperature, scale = 10.0, 0.0, 300.0, 2.0

    world = World()
    thing = world.add_object(Thing())
    assert world.temperature(10, 0) == pytest.approx(300)
    ex, ey = world.hottest_away(12, 0)
    assert (ex, ey) == pytest.approx((1.0, 0.0))
    thing.x = 50.0
    assert world.temperature(10, 0) < 30
    block = world.add_obstacle(shape="rect", x0=0, y0=0, x1=10, y1=10, temperature=200, scale=4)
    assert world.temperature(5, 5) >= 200
    assert block.signed_distance(5, 5) == pytest.approx(-5)
    assert block.signed_distance(13, 14) == pytest.approx(5)
    assert world.is_impassable(5, 5)


def test_walls_cut_segments():
    """A wall reports where a motion segment first meets it."""
    world = World()
    world.add_wall(10, -5, 10, 5)
    assert world.first_wall_hit(0, 0, 20, 0) == pytest.approx(0.5)
    assert world.first_wall_hit(0, 10, 20, 10) is None


def test_bad_world_parameters_are_named():
    """Unusable parameters raise WorldError naming the parameter."""
    with pytest.raises(WorldError, match="scale"):
        HeatSource(0, 0, 300, -1)
    with pytest.raises(WorldError, match="shape"):
        Obstacle(shape="blob")
    with pytest.raises(WorldError, match="threshold"):
        World(ambient=120)


def test_install_switches_off_obstacle_motes_and_serves_sensors():
    """install() turns off motes inside motes='off' obstacles and serves temperature/impassable readings."""
    sim = Simulation(seed=1, channel=UnitDiskChannel(12))
    for node_id, x, y in grid(3, 3, 10):
        sim.add_mote(node_id, x, y)
    world = World(width=30, height=30)
    world.add_obstacle(shape="circle", x=15, y=15, r=3, motes="off")
    world.add_fire(5, 5, peak=400, scale=2)
    off = world.install(sim)
    assert off == [4]
    sim.run(0.01)
    assert not sim.mote(4).on and sim.mote(3).on
    assert sim.mote(0).read_sensor("impassable") == 1
    assert sim.mote(8).read_sensor("impassable") == 0
    assert sim.mote(0).read_sensor("temperature") == pytest.approx(400)
    assert math.isfinite(sim.mote(8).read_sensor("temperature"))


def test_radio_blocking_obstacles_cut_links_also_after_moves():
    """A blocks_radio wall cuts every link crossing it, at attach time and when a mote moves."""
    import numpy as np

    from motesim.radio.channel import UnitDiskChannel
    from motesim.radio.obstruction import Obstruction, segments_cross_rect

    p = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 5.0]])
    q = np.array([[10.0, 0.0], [1.0, 0.0], [10.0, 5.0]])
    assert segments_cross_rect(p, q, (4, -1, 6, 1)).tolist() == [True, False, False]
    channel = UnitDiskChannel(radius=20)
    channel.add_effect(Obstruction((("rect", (4.0, -1.0, 6.0, 1.0)),)))
    sim = Simulation(seed=1, channel=channel)
    for node_id, x, y in ((0, 0, 0), (1, 10, 0), (2, 10, 5)):
        sim.add_mote(node_id, x, y)
    sim.start()
    assert sim.channel.link_prr(0, 1) == 0.0 and sim.channel.link_prr(0, 2) == 1.0
    sim.move(2, 10, 0.5)
    assert sim.channel.link_prr(0, 2) == 0.0
    sim.move(2, 10, 8)
    assert sim.channel.link_prr(2, 0) == 1.0

"""Tython's sim.exec and TOSSIM 2 drivers build their networks through the scenario builder's keys."""

from __future__ import annotations

import pytest

from motesim.mission.build import build_network
from motesim.scenarios import ScenarioError, load
from tossim_compat.sim_exec import network_scenario
from tossim_compat.tython import Tython, TythonError


def test_tython_options_are_scenario_keys():
    """-seed, -b, -s, -grid and -k become run.seed, run.boot_spread, run.booted and a corner-origin grid."""
    scn = network_scenario({"seed": "4", "b": "2", "s": "3", "grid": "12", "k": "1.3"}, 5)
    assert (scn["run.seed"], scn["run.boot_spread"], scn["run.booted"]) == (4, 2.0, 3)
    assert (scn["topology.kind"], scn["topology.origin"], scn["topology.columns"], scn["topology.rows"]) == \
        ("grid", "corner", 3, 2)
    assert (scn["radio.model"], scn["radio.k"], scn["energy.platform"]) == ("empirical", 1.3, "off")
    assert network_scenario({"r": "simple"}, 5)["radio.radius"] == 1e6
    assert network_scenario({}, 5)["topology.draw"] == "tython"


def test_tython_network_is_the_options_network():
    """sim.exec's -grid places mote i at ((i mod side) S, (i div side) S) and -s=N boots motes 0..N-1 only."""
    t = Tython()
    t.sim.exec("apps/CntToRfm/build/pc/main.exe", 5, "-b=0 -grid=12 -s=2")
    sim = t.simulation
    sim.run(0.5)
    assert [(m.x, m.y) for m in sim] == [(0.0, 0.0), (12.0, 0.0), (24.0, 0.0), (0.0, 12.0), (12.0, 12.0)]
    assert [m.on for m in sim] == [True, True, False, False, False]


def test_tython_value_beyond_its_keys_range_names_option_and_range():
    """An option outside its scenario key's range (-k=5000 against radio.k's 1e-3..1e3) is a TythonError."""
    with pytest.raises(TythonError, match=r"-k=5000 must be from 0.001 to 1000"):
        Tython().sim.exec("apps/CntToRfm/build/pc/main.exe", 2, "-k=5000")


def test_booted_key_keeps_the_rest_off():
    """run.booted = 3 boots the first three static motes of the topology; the others stay off."""
    scn = load("defaults", ["topology.columns=3", "topology.rows=2", "run.booted=3", "sensors.firmware=reference",
                            "energy.platform=off"])
    sim = build_network(scn, 1).sim
    sim.run(1.0)
    assert [m.on for m in sim] == [True, True, True, False, False, False]


def test_gain_model_is_a_drivers_and_ids_are_checked():
    """A scenario cannot choose radio.model = 'gain' (its links are a TOSSIM 2 driver's); topology.ids must name
    distinct motes of topology.kind = 'ids'."""
    with pytest.raises(ScenarioError, match="from a TOSSIM 2 driver"):
        build_network(load("defaults", ["radio.model=gain", "radio.profile=cc2420"]), 1)
    with pytest.raises(ScenarioError, match="names mote 3 twice"):
        load("defaults", ["topology.kind=ids", "topology.ids=[1, 3, 3]"])
    with pytest.raises(ScenarioError, match="topology.kind = 'ids'"):
        load("defaults", ["topology.ids=[1, 3]"])


def test_tossim2_network_is_the_drivers_nodes():
    """A TOSSIM 2 driver's nodes are the network's motes, by id, at (0, 0) and off until bootAtTime; a driver
    with no nodes runs out of events at once."""
    from tossim_compat.TOSSIM import Tossim

    t = Tossim([], app="Blink")
    for node in (7, 2, 40):
        t.getNode(node)
    t.getNode(2).bootAtTime(5)
    while t.time() < 10**9 and t.runNextEvent():  # 0.1 s
        pass
    sim = t.simulation
    assert sorted(sim.motes) == [2, 7, 40] and all(m.position == (0.0, 0.0) for m in sim)
    assert sim.motes[2].on and not sim.motes[7].on and not sim.motes[40].on
    assert Tossim([], app="Blink").runNextEvent() is False

"""Tython's names: a script moves a SimObject and motes, reacts to debug messages, and uses simutil timers."""

import pytest

from motesim import Simulation, UnitDiskChannel, grid
from motesim.nesc import Component, Configuration, Wiring
from motesim.tos import Boot, MainC, Read, SensorC, Timer, TimerMilliC
from motesim.world import World
from tossim_compat import DebugMsgEvent, RadioMsgSentEvent, simcore, simtime
from tossim_compat.simutil import CallAt, CallIn, Periodic


class ThermoC(Component):
    """Reads the temperature every 256 ms and says 'hot' in a dbg line above 100 °C."""

    uses = {"Boot": Boot, "Timer": Timer, "Temp": Read}

    def Boot_booted(self):
        self.Timer.startPeriodic(256)

    def Timer_fired(self):
        self.Temp.read()

    def Temp_readDone(self, error, value):
        if value > 100:
            self.mote.dbg("app", f"hot {value:.0f}")


class ThermoAppC(Configuration):
    def wire(self, w: Wiring):
        app = w.new(ThermoC)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.Timer, w.new(TimerMilliC).Timer)
        w.connect(app.Temp, w.new(SensorC, "temperature").Read)


@pytest.fixture(autouse=True)
def fresh_simcore():
    """Each test binds into a session of its own (no handlers left by other tests)."""
    from tossim_compat import Tython

    simcore.bind(Tython())


def build():
    sim = Simulation(seed=2, channel=UnitDiskChannel(15))
    for node_id, x, y in grid(3, 3, 10):
        sim.add_mote(node_id, x, y, ThermoAppC())
    world = World(width=30, height=30)
    world.install(sim)
    return sim, world


def test_script_moves_a_hot_simobject_and_reacts_to_debug_messages():
    """A hot SimObject moved next to mote 8 makes it print 'hot'; the handler turns that mote off and pauses."""
    sim, world = build()
    t = simcore.bind(sim, world)
    heard = []

    def on_debug(event):
        heard.append((event.getMoteID(), event.getMessage(), event.getTime()))
        simcore.motes[event.getMoteID()].turnOff()
        simcore.sim.pause()

    simcore.interp.addEventHandler(on_debug, DebugMsgEvent)
    fire = simcore.sim.newSimObject(x=-100, y=-100, temperature=400, scale=3)
    CallIn(2 * simtime.onesec, lambda: fire.moveTo(25, 25))
    simcore.comm.waitFor(10 * simtime.onesec)  # returns early: the handler paused the simulation
    assert heard and heard[0][0] == 8 and heard[0][1].startswith("hot")
    assert heard[0][2] >= 2 * simtime.onesec
    assert not simcore.motes[8].isOn() and simcore.motes[0].isOn()
    assert simcore.sim.getTossimTime() < 3 * simtime.onesec
    assert t.sim.getSimObjects() == [fire] and fire.getXCoord() == 25


def test_motes_move_and_timers_fire():
    """moveTo/getXCoord follow the mote; CallAt and Periodic (first call at once) fire at TOSSIM times; stop() ends a Periodic."""
    sim, world = build()
    t = simcore.bind(sim, world)
    motes = t.motes
    assert motes[4].getXCoord() == pytest.approx(15.0)
    motes[4].moveTo(1.0, 2.0)
    assert (motes[4].getXCoord(), motes[4].getYCoord()) == pytest.approx((1.0, 2.0))
    ticks = []
    periodic = Periodic(simtime.onesec, lambda event: ticks.append(event.getTime()))
    CallAt(3 * simtime.onesec + 1, lambda: periodic.stop())
    t.comm.waitFor(6 * simtime.onesec)
    assert ticks == [0, simtime.onesec, 2 * simtime.onesec, 3 * simtime.onesec]  # Tython: first call at once


def test_radio_knobs_and_sent_events():
    """setLossRate/getLossRate round-trip, setScalingFactor redraws links, RadioMsgSentEvent sees frames."""
    from motesim.firmware.wavefront import FloodAppC
    from motesim.radio.channel import EmpiricalChannel

    sim = Simulation(seed=5, channel=EmpiricalChannel(k=1.0))
    for node_id, x, y in grid(3, 3, 10):
        sim.add_mote(node_id, x, y, FloodAppC())
    t = simcore.bind(sim)
    sent = []
    t.interp.addEventHandler(lambda ev: sent.append(ev.getMoteID()), RadioMsgSentEvent)
    t.radio.setLossRate(0, 1, 1.0)
    assert t.radio.getLossRate(0, 1) == 1.0
    assert sim.channel.link_ber(0, 1) == 0.5
    t.radio.setScalingFactor(1.3)
    assert sim.channel.k == 1.3 and t.radio.getScalingFactor() == 1.3
    t.comm.setADCValue(4, 0, "impassable", 0)
    sim.inject(4, "owner", at=0.5)
    t.comm.waitFor(5 * simtime.onesec)
    assert 4 in sent

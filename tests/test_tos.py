"""TinyOS system components: dbg channels, pluggable Read sensors and injected external events."""

from __future__ import annotations

import io
from typing import Any

from motesim.firmware.tinyos2 import BlinkAppC
from motesim import EBUSY, SUCCESS, Component, Configuration, Simulation, UnitDiskChannel, Wiring
from motesim.tos import Boot, ExternalEventC, MainC, Notify, Read, SensorC


def test_dbg_prints_tossim_lines_only_on_enabled_channels() -> None:
    """dbg lines look like TOSSIM's ('0:0:0.244140625 DEBUG (3): ...') and only enabled channels print."""
    sim = Simulation(seed=1, channel=UnitDiskChannel(10))
    sim.add_mote(3, 0, 0, BlinkAppC())
    out = io.StringIO()
    sim.add_channel("BlinkC", out)
    sim.run(0.3)
    lines = out.getvalue().splitlines()
    assert lines == ["0:0:0.244140625 DEBUG (3): Timer 0 fired @ 0:0:0.244140625."]
    assert "Boot" not in out.getvalue()


class ReaderC(Component):
    uses = {"Boot": Boot, "Temp": Read, "Owner": Notify}

    def __init__(self, mote: Any) -> None:
        super().__init__(mote)
        self.values: list[tuple[int, float]] = []
        self.statuses: list[int] = []
        self.notified: list[Any] = []

    def Boot_booted(self) -> None:
        self.statuses.append(self.Temp.read())
        self.statuses.append(self.Temp.read())

    def Temp_readDone(self, error: int, value: float) -> None:
        self.values.append((error, value))

    def Owner_notify(self, value: Any) -> None:
        self.notified.append(value)


class ReaderAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        app = w.new(ReaderC)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.Temp, w.new(SensorC, "temperature").Read)
        w.connect(app.Owner, w.new(ExternalEventC, "owner").Notify)


def test_read_values_come_from_the_plugged_source_split_phase() -> None:
    """Read.read returns SUCCESS then EBUSY while pending; readDone carries the plugged source's value."""
    sim = Simulation(seed=1, channel=UnitDiskChannel(10))
    sim.add_mote(1, 4.0, 2.0, ReaderAppC())
    sim.set_sensor("temperature", lambda mote: 20.0 + mote.x)
    sim.run(0.01)
    app = sim.mote(1).wiring.components[0]
    assert app.statuses == [SUCCESS, EBUSY]
    assert app.values == [(SUCCESS, 24.0)]


def test_injected_external_event_reaches_the_firmware_at_its_time() -> None:
    """sim.inject(mote, 'owner', value, at) signals Notify.notify(value) at that simulated time."""
    sim = Simulation(seed=1, channel=UnitDiskChannel(10))
    sim.add_mote(1, 0, 0, ReaderAppC())
    times: list[int] = []
    sim.bus.subscribe("mote.external", lambda rec: times.append(rec.time))
    sim.inject(1, "owner", "fire!", at=2.5)
    sim.run(2.0)
    app = sim.mote(1).wiring.components[0]
    assert app.notified == []
    sim.run(1.0)
    assert app.notified == ["fire!"] and times == [25_000_000_000]

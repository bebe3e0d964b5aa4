"""The nesC-like component model: wiring checks, fan-out, tasks and power cycles."""

from __future__ import annotations

import pytest

from motesim.firmware.tinyos2 import BlinkAppC
from motesim import FAIL, SUCCESS, Component, Configuration, Simulation, UnitDiskChannel, Wiring, WiringError
from motesim.tos import Boot, Leds, LedsC, MainC, Timer, TimerMilliC


class UsesTimerC(Component):
    uses = {"Boot": Boot, "Timer": Timer}
    fired: list[int]

    def Boot_booted(self) -> None:
        self.fired = []
        self.Timer.startOneShot(10)

    def Timer_fired(self) -> None:
        self.fired.append(self.mote.kernel.now)


def one_mote(firmware: Configuration) -> Simulation:
    sim = Simulation(seed=1, channel=UnitDiskChannel(10))
    sim.add_mote(1, 0, 0, firmware)
    return sim


class Unwired(Configuration):
    def wire(self, w: Wiring) -> None:
        app = w.new(UsesTimerC)
        w.connect(app.Boot, w.singleton(MainC).Boot)


def test_unwired_used_interface_is_an_error_at_wiring_time() -> None:
    """Booting a configuration that leaves a used interface unwired raises WiringError naming it."""
    sim = one_mote(Unwired())
    with pytest.raises(WiringError, match=r"UsesTimerC\.Timer"):
        sim.run(1.0)


def test_wiring_twice_and_wrong_types_are_refused() -> None:
    """A used interface wired twice, or to a provider of another interface, is a WiringError."""

    class Twice(Configuration):
        def wire(self, w: Wiring) -> None:
            app = w.new(UsesTimerC)
            w.connect(app.Timer, w.new(TimerMilliC).Timer)
            w.connect(app.Timer, w.new(TimerMilliC).Timer)

    class WrongType(Configuration):
        def wire(self, w: Wiring) -> None:
            app = w.new(UsesTimerC)
            w.connect(app.Timer, w.singleton(LedsC).Leds)

    with pytest.raises(WiringError, match="wired twice"):
        one_mote(Twice()).run(1.0)
    with pytest.raises(WiringError, match="interface Timer is not Leds"):
        one_mote(WrongType()).run(1.0)


def test_events_fan_out_to_every_user_in_wiring_order() -> None:
    """Boot.booted reaches every component wired to MainC.Boot."""
    order: list[str] = []

    class A(Component):
        uses = {"Boot": Boot}

        def Boot_booted(self) -> None:
            order.append(self.label)

    class Two(Configuration):
        def wire(self, w: Wiring) -> None:
            for label in ("first", "second"):
                w.connect(w.new(A, label).Boot, w.singleton(MainC).Boot)

    one_mote(Two()).run(0.1)
    assert order == ["first", "second"]


def test_posted_task_runs_after_the_handler_and_is_not_queued_twice() -> None:
    """post() from a handler runs the task after the handler returns; a second post of a queued task is FAIL."""
    log: list[object] = []

    class Poster(Component):
        uses = {"Boot": Boot}

        def Boot_booted(self) -> None:
            log.append(self.post(self.work))
            log.append(self.post(self.work))
            log.append(self.post(self.other))
            log.append("handler done")

        def work(self) -> None:
            log.append("work")
            if log.count("work") == 1:
                log.append(self.post(self.work))

        def other(self) -> None:
            log.append("other")

    class App(Configuration):
        def wire(self, w: Wiring) -> None:
            w.connect(w.new(Poster).Boot, w.singleton(MainC).Boot)

    sim = one_mote(App())
    sim.run(0.001)
    assert log[:4] == [SUCCESS, FAIL, SUCCESS, "handler done"]
    assert log[4:7] == ["work", SUCCESS, "other"]
    assert log[7:] == ["work"]  # a task may repost itself once it has started running; FIFO after "other"


def test_timer_fires_on_binary_milliseconds() -> None:
    """A 10 ms one-shot TimerMilliC fires 10/1024 s after boot (TMilli is the binary millisecond)."""

    class App(Configuration):
        def wire(self, w: Wiring) -> None:
            app = w.new(UsesTimerC)
            w.connect(app.Boot, w.singleton(MainC).Boot)
            w.connect(app.Timer, w.new(TimerMilliC).Timer)

    sim = one_mote(App())
    sim.run(1.0)
    app = sim.mote(1).wiring.components[0]
    assert app.fired == [10 * 10_000_000_000 // 1024]


def test_blink_toggles_leds_like_tinyos_blink() -> None:
    """After 1.1 s Blink has toggled LED0 4 times, LED1 twice and LED2 once (binary-ms periods 250/500/1000)."""
    sim = one_mote(BlinkAppC())
    changes: list[int] = []
    sim.bus.subscribe("mote.leds", lambda rec: changes.append(rec.leds))
    sim.run(1.1)
    assert len(changes) == 7
    assert sim.mote(1).leds == 0b100


def test_power_cycle_drops_pending_events_and_reboots() -> None:
    """Turning a mote off cancels its timers; turning it on boots the firmware afresh."""
    sim = one_mote(BlinkAppC())
    boots: list[int] = []
    sim.bus.subscribe("mote.boot", lambda rec: boots.append(rec.time))
    sim.run(0.5)
    mote = sim.mote(1)
    mote.turn_off()
    leds_when_off = mote.leds
    sim.run(2.0)
    assert mote.leds == leds_when_off and not mote.on
    mote.turn_on()
    sim.run(0.1)
    assert mote.on and len(boots) == 2 and mote.leds == 0

"""TinyOS 2 system components for one mote: boot, timers, LEDs, sensors, external events, random numbers.

Naming follows TEP 3: public components end in ``C``. Timers count TinyOS's binary milliseconds (``TMilli``,
1024 per second, as on micaz and in TOSSIM 2); a Simulation built with ``timer_hz=1000`` makes them decimal.
"""

from __future__ import annotations

from typing import Any

from motesim.kernel.core import Event, Priority
from motesim.nesc import EBUSY, FAIL, SUCCESS, Component, ComponentMote, Status
from motesim.tos.interfaces import Boot, Leds, Notify, Random, Read, Timer



_TASK = Priority.TASK  # looked up once: an enum attribute costs a dictionary walk per access
_TIMER = Priority.TIMER


class MainC(Component):
    """Provides ``Boot``: signalled once the mote has powered up and every component's ``init`` has run."""

    provides = {"Boot": Boot}
    signals_boot = True

    def signal_boot(self) -> None:
        self.Boot.booted()


class TimerMilliC(Component):
    """A virtual millisecond timer (generic: one instance per user), one-shot or periodic, without drift."""

    provides = {"Timer": Timer}

    def __init__(self, mote: ComponentMote, label: str | None = None) -> None:
        super().__init__(mote, label)
        self._event: Event | None = None
        self._t0 = 0
        self._dt = 0
        self._periodic = False
        self._tick = mote.sim.timer_tick

    def _now_ms(self) -> int:
        return self.mote.kernel.now // self._tick

    def _arm(self, t0: int, dt: int, periodic: bool) -> None:
        if dt < 0:
            raise ValueError(f"Negative timer interval {dt}")
        if self._event is not None:
            self._event.cancel()
        self._t0, self._dt, self._periodic = t0, dt, periodic
        fire_at = max((t0 + dt) * self._tick, self.mote.kernel.now)
        self._event = self.mote.schedule_at(fire_at, self._fire, priority=_TIMER)

    def _fire(self) -> None:
        if self._periodic:
            self._t0 += self._dt
            self._event = self.mote.schedule_at(max((self._t0 + self._dt) * self._tick, self.mote.kernel.now),
                                                self._fire, priority=_TIMER)
        else:
            self._event = None
        self.Timer.fired()

    def Timer_startPeriodic(self, dt: int) -> None:
        self._arm(self._now_ms(), int(dt), True)

    def Timer_startOneShot(self, dt: int) -> None:
        self._arm(self._now_ms(), int(dt), False)

    def Timer_startPeriodicAt(self, t0: int, dt: int) -> None:
        self._arm(int(t0), int(dt), True)

    def Timer_startOneShotAt(self, t0: int, dt: int) -> None:
        self._arm(int(t0), int(dt), False)

    def Timer_stop(self) -> None:
        if self._event is not None:
            self._event.cancel()
            self._event = None

    def Timer_isRunning(self) -> bool:
        return self._event is not None and self._event.pending

    def Timer_isOneShot(self) -> bool:
        return not self._periodic

    def Timer_getNow(self) -> int:
        return self._now_ms()

    def Timer_gett0(self) -> int:
        return self._t0

    def Timer_getdt(self) -> int:
        return self._dt


class LedsC(Component):
    """Three LEDs; every change is published on ``mote.leds`` with the 3-bit value."""

    provides = {"Leds": Leds}

    def _set(self, value: int) -> None:
        self.mote.set_leds(value & 0x7)

    def _toggle(self, bit: int) -> None:
        self._set(self.mote.leds ^ bit)

    def Leds_led0On(self) -> None: self._set(self.mote.leds | 1)
    def Leds_led0Off(self) -> None: self._set(self.mote.leds & ~1)
    def Leds_led0Toggle(self) -> None: self._toggle(1)
    def Leds_led1On(self) -> None: self._set(self.mote.leds | 2)
    def Leds_led1Off(self) -> None: self._set(self.mote.leds & ~2)
    def Leds_led1Toggle(self) -> None: self._toggle(2)
    def Leds_led2On(self) -> None: self._set(self.mote.leds | 4)
    def Leds_led2Off(self) -> None: self._set(self.mote.leds & ~4)
    def Leds_led2Toggle(self) -> None: self._toggle(4)
    def Leds_get(self) -> int: return self.mote.leds
    def Leds_set(self, value: int) -> None: self._set(int(value))


class SensorC(Component):
    """A ``Read`` sensor (generic, named): the value comes from the mote's pluggable source for ``name``.

    ``read()`` returns EBUSY while a read is outstanding; ``readDone(SUCCESS, value)`` is signalled from a task
    ``latency`` ticks later (FAIL with value 0 when no source is plugged in for the name).
    """

    provides = {"Read": Read}

    def __init__(self, mote: ComponentMote, name: str = "temperature", latency: int = 0) -> None:
        super().__init__(mote, f"SensorC({name})")
        self.name = name
        self.latency = latency
        self._busy = False

    def Read_read(self) -> Status:
        if self._busy:
            return EBUSY
        self._busy = True
        self.mote.schedule(self.latency, self._done, priority=_TASK)
        return SUCCESS

    def _done(self) -> None:
        self._busy = False
        value = self.mote.read_sensor(self.name)
        if value is None:
            self.Read.readDone(FAIL, 0)
        else:
            self.Read.readDone(SUCCESS, value)


class ExternalEventC(Component):
    """Receives events injected from outside the mote by name (``sim.inject(mote, "owner")``): ``notify(value)``."""

    provides = {"Notify": Notify}

    def __init__(self, mote: ComponentMote, name: str = "owner") -> None:
        super().__init__(mote, f"ExternalEventC({name})")
        self.name = name
        self.enabled = True
        mote.register_external(name, self._deliver)

    def _deliver(self, value: Any) -> None:
        if self.enabled:
            self.Notify.notify(value)

    def Notify_enable(self) -> Status:
        self.enabled = True
        return SUCCESS

    def Notify_disable(self) -> Status:
        self.enabled = False
        return SUCCESS


class RandomC(Component):
    """Random numbers from the mote's own seeded stream (``app``)."""

    provides = {"Random": Random}

    def Random_rand16(self) -> int:
        return int(self.mote.rng("app").integers(0, 1 << 16))

    def Random_rand32(self) -> int:
        return int(self.mote.rng("app").integers(0, 1 << 32))

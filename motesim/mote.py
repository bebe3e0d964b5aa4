"""A mote: one TOS_NODE_ID running one firmware image, with its task queue, radio, LEDs, sensors and dbg.

Power is a real power cycle: :meth:`Mote.turn_off` drops every pending event of the mote (its timers, its radio's
backoff, its queued tasks) and :meth:`Mote.turn_on` boots the firmware afresh, as pulling a battery would.

Task semantics are TinyOS 2's (TEP 106): ``post`` queues a task to run after the current event handler returns,
in FIFO order, one task per scheduler turn; posting a task that is already queued returns FAIL.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from motesim.events import DebugLine, ExternalEvent, LedsChanged, MoteBooted, MotePower, StateChanged
from motesim.kernel.bus import EventBus
from motesim.kernel.clock import format_time
from motesim.kernel.core import Event, Priority, SimulationError
from motesim.nesc import FAIL, SUCCESS, Status
from motesim.nesc.component import Component, Configuration, Wiring

if TYPE_CHECKING:
    from motesim.simulation import Simulation

SensorSource = Callable[["Mote"], float | None]
_TASK = Priority.TASK  # looked up once: an enum attribute costs a dictionary walk per access


class Mote:
    """One node of the simulation. Made by :meth:`Simulation.add_mote`; not constructed directly."""

    def __init__(self, sim: "Simulation", node_id: int, index: int, x: float, y: float,
                 firmware: Configuration | None, boot_at: int | None) -> None:
        self.sim = sim
        self.kernel = sim.kernel
        self.id = node_id
        self.index = index
        self._start_xy = (float(x), float(y))
        self.heading = 0.0
        self.firmware = firmware
        self.boot_at = boot_at
        self.on = False
        self.booted = False
        self._epoch = 0
        self._guard = self._guarded  # one bound method for every scheduled event
        # the queue, and what post() checks for a task already queued: a list (rarely more than two tasks) costs
        # 56 bytes empty, against a deque's 600 and a set's 216
        self._tasks: list[Callable[[], Any]] = []
        self._task_event: Event | None = None
        self.leds = 0
        self.wiring: Wiring | None = None
        self.sensors: dict[str, SensorSource] = {}
        self._externals: dict[str, list[Callable[[Any], None]]] = {}
        self.state: dict[str, Any] = {}
        self.parents: dict[str, int | None] = {}
        self.tags: dict[str, Any] = {}
        self.rejected = 0
        self.rule_errors = 0
        """Firings of a rule program aborted by a run-time error (a division by zero, a missing entry read)."""
        """Frames the firmware dropped as malformed (:meth:`reject`): corrupted frames that passed the CRC."""
        self.handled = 0
        """Event handlers run (tasks, timers, deliveries, boots): the CPU model of :mod:`motesim.energy`."""
        self.radio = sim.medium.make_radio(self, index)
        self._topics: MoteTopics = sim.mote_topics

    # -- position ------------------------------------------------------------------------------------------
    @property
    def x(self) -> float:
        return float(self.sim.positions[self.index, 0])

    @property
    def y(self) -> float:
        return float(self.sim.positions[self.index, 1])

    @property
    def position(self) -> tuple[float, float]:
        return (self.x, self.y)

    # -- randomness and time -------------------------------------------------------------------------------
    def rng(self, purpose: str) -> np.random.Generator:
        """This mote's own random stream for ``purpose`` (independent of every other mote's)."""
        return self.kernel.random.for_mote(self.id, purpose)

    def schedule(self, delay: int, callback: Callable[..., Any], *args: Any, priority: int = Priority.DEFAULT) -> Event:
        """Schedule a callback that is dropped if the mote is turned off before it runs."""
        if delay < 0:
            raise SimulationError(f"Negative delay {delay}")
        kernel = self.kernel
        return kernel.push(kernel.now + delay, priority, self._guard, (self._epoch, callback, args))

    def schedule_at(self, time: int, callback: Callable[..., Any], *args: Any, priority: int = Priority.DEFAULT) -> Event:
        """:meth:`schedule` at absolute tick ``time`` (not before now)."""
        kernel = self.kernel
        if time < kernel.now:
            raise SimulationError(f"Time {time} is in the past (now is {kernel.now})")
        return kernel.push(time, priority, self._guard, (self._epoch, callback, args))

    def _guarded(self, epoch: int, callback: Callable[..., Any], args: tuple[Any, ...]) -> None:
        if epoch == self._epoch:
            self.handled += 1
            callback(*args)

    # -- tasks ---------------------------------------------------------------------------------------------
    def post(self, task: Callable[[], Any]) -> Status:
        """Post a task: SUCCESS, or FAIL when the same task is already queued (or the mote is off)."""
        if not self.on or task in self._tasks:
            return FAIL
        self._tasks.append(task)
        if self._task_event is None:
            self._task_event = self.schedule(0, self._run_task, priority=_TASK)
        return SUCCESS

    def _run_task(self) -> None:
        task = self._tasks.pop(0)
        if self._tasks:
            self._task_event = self.schedule(0, self._run_task, priority=_TASK)
        else:
            self._task_event = None
        task()

    @property
    def pending_tasks(self) -> int:
        return len(self._tasks)

    # -- life cycle ----------------------------------------------------------------------------------------
    def singleton(self, component_type: type[Component]) -> Any:
        """The mote's instance of a singleton component (during wiring, the one the configuration shares)."""
        if self.wiring is None:
            raise RuntimeError("singleton components exist only while or after the firmware is wired")
        return self.wiring.singleton(component_type)

    def power_on(self) -> None:
        """Boot the mote now: wire a fresh firmware image, run every component's init, then signal Boot.booted."""
        if self.on:
            return
        self.on = True
        self.booted = False
        self.leds = 0
        self.state = {}
        self.parents = {}
        self.handled += 1
        meter = self.sim.energy_meter
        if meter is not None:
            meter.mote_power(self.index, True)
        if self._topics.power.active:
            self._topics.power.publish(MotePower(self.kernel.now, self.id, True))
        if self.firmware is not None:
            self.wiring = Wiring(self)
            self.firmware.wire(self.wiring)
            self.wiring.check()
            for component in self.wiring.components:
                component.init()
        self.booted = True
        if self._topics.boot.active:
            self._topics.boot.publish(MoteBooted(self.kernel.now, self.id))
        if self.wiring is not None:
            for component in self.wiring.booting:
                component.signal_boot()

    def turn_off(self) -> None:
        """Cut the power: pending events, tasks and the radio's current frame are dropped."""
        if not self.on:
            return
        self.on = False
        self.booted = False
        self._epoch += 1
        self._tasks.clear()
        self._task_event = None
        self.radio.set_power(False)
        if self.sim.energy_meter is not None:
            self.sim.energy_meter.mote_power(self.index, False)
        if self._topics.power.active:
            self._topics.power.publish(MotePower(self.kernel.now, self.id, False))

    def turn_on(self, delay: int = 0) -> None:
        """Power the mote up (a fresh boot) ``delay`` ticks from now."""
        self.kernel.schedule(delay, self.power_on, priority=Priority.HARDWARE)

    # -- devices -------------------------------------------------------------------------------------------
    def set_leds(self, value: int) -> None:
        if value != self.leds:
            self.leds = value
            if self.sim.energy_meter is not None:
                self.sim.energy_meter.leds(self.index, value)
            if self._topics.leds.active:
                self._topics.leds.publish(LedsChanged(self.kernel.now, self.id, value))

    def read_sensor(self, name: str) -> float | None:
        source = self.sensors.get(name) or self.sim.sensor_sources.get(name)
        if self.sim.energy_meter is not None:
            self.sim.energy_meter.sensor_read(self.index)
        return None if source is None else source(self)

    def register_external(self, name: str, handler: Callable[[Any], None]) -> None:
        self._externals.setdefault(name, []).append(handler)

    def deliver_external(self, name: str, value: Any = None) -> bool:
        """Signal an injected event to the firmware's ExternalEventC(name) components; False if none listens."""
        handlers = self._externals.get(name, []) if self.on else []
        if self._topics.external.active:
            self._topics.external.publish(ExternalEvent(self.kernel.now, self.id, name, value))
        for handler in handlers:
            handler(value)
        return bool(handlers)

    def dbg(self, channel: str, text: str) -> None:
        """TOSSIM's ``dbg(channel, ...)``: printed when the channel is switched on, always published on the bus."""
        outputs = self.sim.dbg_outputs(channel)
        if not outputs and not self._topics.dbg.active:
            return
        line = f"{format_time(self.kernel.now)} DEBUG ({self.id}): {text}"
        for stream in outputs:
            stream.write(line + ("" if line.endswith("\n") else "\n"))
        if self._topics.dbg.active:
            self._topics.dbg.publish(DebugLine(self.kernel.now, self.id, channel, text.rstrip("\n"), line.rstrip("\n")))

    def reject(self, reason: str) -> None:
        """The firmware drops a received frame whose fields are out of range (a bit-error pattern the CRC-16 did
        not catch): counted in :attr:`rejected` and in ``Simulation.stats()["rejected"]``, logged on dbg channel
        ``rejected``."""
        self.rejected += 1
        self.dbg("rejected", reason)

    def set_state(self, name: str, value: Any, parent: int | None = None) -> None:
        """Record a firmware state variable (published on ``mote.state`` when it changes); ``parent`` names the
        mote the value came from (the hop count's parent arrow)."""
        if self.state.get(name, _MISSING) == value and parent == self.parents.get(name):
            return
        self.state[name] = value
        self.parents[name] = parent
        if self._topics.state.active:
            self._topics.state.publish(StateChanged(self.kernel.now, self.id, name, value, parent))

    def state_changed_in_place(self, name: str, parent: int | None, snapshot: Callable[[], Any]) -> None:
        """Record that a state value held live in ``state`` (a rule table's view) changed in place: published on
        ``mote.state`` like :meth:`set_state`, with the copy ``snapshot()`` made only when someone listens."""
        self.parents[name] = parent
        if self._topics.state.active:
            self._topics.state.publish(StateChanged(self.kernel.now, self.id, name, snapshot(), parent))

    def __repr__(self) -> str:
        shown = "".join(f", {k}={format_value(v)}" for k, v in list(self.state.items())[:4])
        return f"Mote({self.id}{shown}, {self.power_state}{', robot' if 'robot' in self.tags else ''})"

    def dbg_wanted(self, channel: str) -> bool:
        """Whether a :meth:`dbg` line on ``channel`` would be printed or published (firmware may skip formatting
        one otherwise)."""
        return bool(self.sim.dbg_outputs(channel)) or self._topics.dbg.active

    @property
    def power_state(self) -> str:
        """``booted``, ``booting`` (on, Boot.booted not yet signalled), ``not booted yet`` (its first boot is still
        to come) or ``off``."""
        if self.on:
            return "booted" if self.booted else "booting"
        pending = (self.boot_at is not None and not self.sim.started) or self.sim.boot_pending(self.id)
        return "not booted yet" if pending else "off"


_MISSING = object()


class MoteTopics:
    """The bus topics every mote publishes on, looked up once per simulation and shared by its motes (six
    references per mote would push a mote's attributes past what Python's shared-key instance dictionaries hold)."""

    __slots__ = ("dbg", "leds", "state", "boot", "power", "external")

    def __init__(self, bus: EventBus) -> None:
        self.dbg = bus.topic("mote.dbg", DebugLine)
        self.leds = bus.topic("mote.leds", LedsChanged)
        self.state = bus.topic("mote.state", StateChanged)
        self.boot = bus.topic("mote.boot", MoteBooted)
        self.power = bus.topic("mote.power", MotePower)
        self.external = bus.topic("mote.external", ExternalEvent)


def format_value(value: Any) -> str:
    """A state value for reprs: INFINITY (0x7FFF, no hop count yet) as ∞, floats short, long values cut."""
    if value == 0x7FFF and isinstance(value, int) and not isinstance(value, bool):
        return "∞"
    if isinstance(value, float):
        return f"{value:g}"
    text = repr(value)
    return text if len(text) <= 40 else text[:39] + "…"

"""Tython's scripting environment (TOSSIM 1.x, Demmer and Levis) over a motesim simulation.

One :class:`Tython` session holds Tython's objects: ``sim``, ``motes``, ``interp``, ``comm``, ``radio``,
``packets``, ``sensor``, ``random``. They exist before any simulation is loaded (``sim.exec`` loads one, ``bind``
attaches one built with motesim's own API) and stay the same objects afterwards, so ``from simcore import *`` at the
top of a script works as in Tython. See docs/tython.md for the whole surface and where motesim differs.

Time is TOSSIM's: 4,000,000 ticks per second (``simtime.onesec``); positions are feet.

How the simulation runs. In Tython the simulation runs in its own thread while the script goes on. Here it runs in
the foreground, exactly when Tython's would have made progress that the script can observe:

* ``sim.resume()`` / ``sim.pause()`` only change the state (as in Tython, pauses nest: two pauses need two
  resumes); ``sim.isPaused()`` reads it. ``sim.exec`` leaves the simulation running, as TOSSIM runs once connected.
* ``comm.waitFor(ticks)`` / ``comm.waitUntil(time)`` block the script while the running simulation advances to that
  time. A handler that pauses the simulation ends the wait early (nobody else could resume it); waiting while paused
  is an error (in Tython it would wait forever).
* When a script ends with the simulation running, it runs on (``finish()``: until paused, the mission's end, nothing
  left to do, or ``sim.run_limit`` simulated seconds). ``motesim shell --script`` does this, and so does a script run
  with plain ``python`` that called ``sim.exec``. In the interactive shell it runs after each command.
* ``sim.run(seconds=None)`` (a motesim addition) runs now, in the foreground, for that long or until paused, the
  mission's end, nothing left to do, or the run limit.

An exception in an event handler or timer pauses the simulation after the event in progress (the kernel is left
consistent) and is raised again from the call that was running it, with the handler's own traceback and a note
saying where the simulation stopped; ``sim.resume()`` continues from there. Ctrl-C pauses a foreground run.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time as _time
from typing import TYPE_CHECKING, Any, Callable, Iterator

import numpy as np

from motesim.kernel.clock import seconds_to_ticks, ticks_to_seconds
from motesim.kernel.core import Priority
from motesim.radio.medium import ACK_AM_TYPE
from tossim_compat.arguments import ScriptFileError, ScriptIndexError, ScriptTypeError, ScriptValueError
from tossim_compat._base import (
    DEFAULT_RUN_LIMIT,
    INFINITY,
    TythonError,
    _as_int,
    _call,
    _innermost_user_frame,
    _name,
    fmt_value,
    is_internal,
    number,
    read_variable,
    to_bytes,
)
from tossim_compat.comm import Commands
from tossim_compat.devices import Packets, Sensor, TythonRadio, TythonRandom
from tossim_compat.tython_events import (
    ADCDataReadyEvent,
    AttributeEvent,
    DebugMsgEvent,
    InterruptEvent,
    LedEvent,
    RadioMsgSentEvent,
    SimEvent,
    SimObjectEvent,
    TossimInitEvent,
    TOSMsg,
    UARTMsgSentEvent,
    TOSSIM_TICKS_PER_SECOND,
    TythonNotSupported,
    from_tossim,
    to_tossim,
)

if TYPE_CHECKING:
    from motesim.mote import Mote
    from motesim.simulation import Simulation
    from motesim.world import World



class MoteMovedEvent(AttributeEvent):
    """A mote moved (an AttributeEvent for its ``location``): ``getMoteID()``, ``getX()``, ``getY()``, ``getTime()``."""

    def __init__(self, owner: Any, mote: int, time: int, x: float, y: float) -> None:
        super().__init__(AttributeEvent.ATTRIBUTE_CHANGED, owner, "location", (x, y))
        self._mote = mote
        self._time = time

    def getMoteID(self) -> int:
        return self._mote

    def getTime(self) -> int:
        return self._time

    def getX(self) -> float:
        return float(self._value[0])

    def getY(self) -> float:
        return float(self._value[1])


# -- the session ------------------------------------------------------------------------------------------------
class Tython:
    """One Tython environment: its objects, the loaded simulation (if any), handlers and the run state."""

    def __init__(self, simulation: "Simulation | None" = None, world: "World | None" = None,
                 mission: Any = None) -> None:
        self.simulation: Simulation | None = None
        self.world: World | None = None
        self.mission: Any = None
        self.run_limit = DEFAULT_RUN_LIMIT
        self.argv: list[str] = []
        self.interactive = False  # a console: sim.resume() runs the simulation in the foreground
        self.managed = False  # a runner (motesim shell) finishes scripts; no atexit hook
        self._pause_count = 0
        self._handlers: dict[int, tuple[Callable[..., Any], type | None]] = {}
        self._next_handler = 0
        self._next_interrupt = 1
        self._taps: dict[str, Callable[[], None]] = {}
        self._failure: BaseException | None = None
        self._failure_where = ""
        self._running = False
        self._interrupted = False
        self._rate: float | None = None
        self.fast = False  # ignore real-time pacing (motesim shell --fast)
        self.adc_random = False  # TOSSIM's -a=random: readings ignore setADCValue
        self._delay = 0.0
        self.event_mask = 0xFFFF
        self.dbg_mask = (1 << 64) - 1
        self._dump: Any = None
        self.sim = Sim(self)
        self.motes = Motes(self)
        self.interp = Interp(self)
        self.comm = Commands(self)
        self.radio = TythonRadio(self)
        self.packets = Packets(self)
        self.sensor = Sensor(self)
        self.random = TythonRandom(self)
        if simulation is not None:
            self.attach(simulation, world, mission)

    # -- the simulation --------------------------------------------------------------------------------------
    def attach(self, simulation: "Simulation", world: "World | None" = None, mission: Any = None) -> None:
        """Make ``simulation`` the session's simulation (replacing any earlier one); it is running, as after
        ``sim.exec``."""
        self.detach()
        self.simulation = simulation
        self.world = world
        self.mission = mission
        self._pause_count = 0
        self._failure = None
        self.sim.objects = []
        self.sim._loader = None
        self.motes._cache.clear()
        self.packets._log.clear()
        self.radio._attached()
        movers = sys.modules.get("tossim_compat.movers")
        if movers is not None:
            movers.forget(self)  # their behaviours belonged to the previous simulation
        self._wrap_sensors()
        self._refresh_taps()
        self.deliver(TossimInitEvent(to_tossim(simulation.kernel.now), len(simulation)))

    def detach(self) -> None:
        for undo in self._taps.values():
            undo()
        self._taps.clear()
        self.simulation = None
        self.world = None
        self.mission = None

    def require(self, call: str = "") -> "Simulation":
        if self.simulation is None:
            what = f"{call}: " if call else ""
            raise TythonError(f"{what}no simulation is loaded: call sim.exec(firmware, nummotes) first "
                              f"(or tossim_compat.simcore.bind(simulation))")
        return self.simulation

    def __repr__(self) -> str:
        return f"Tython({self.sim!r})"

    def names(self) -> dict[str, Any]:
        """Tython's global names, as ``from simcore import *`` binds them."""
        return {"sim": self.sim, "motes": self.motes, "interp": self.interp, "comm": self.comm,
                "radio": self.radio, "packets": self.packets, "sensor": self.sensor, "random": self.random}

    # -- events ----------------------------------------------------------------------------------------------
    _TOPICS: dict[str, tuple[type, ...]] = {
        "mote.dbg": (DebugMsgEvent,), "radio.tx": (RadioMsgSentEvent,), "mote.leds": (LedEvent,),
        "mote.moved": (AttributeEvent,), "mote.power": (AttributeEvent,), "uart.tx": (UARTMsgSentEvent,),
        "robot.escape": (ADCDataReadyEvent,),
    }

    def _wanted(self, classes: tuple[type, ...]) -> bool:
        for _, cls in self._handlers.values():
            if cls is None or any(issubclass(c, cls) or issubclass(cls, c) for c in classes):
                return True
        return False

    def _refresh_taps(self) -> None:
        """Subscribe to the bus topics some handler (or the packet history) needs, and only to those."""
        sim = self.simulation
        if sim is None:
            return
        makers: dict[str, Callable[[Any], None]] = {
            "mote.dbg": self._on_dbg, "radio.tx": self._on_tx, "mote.leds": self._on_leds,
            "mote.moved": self._on_moved, "mote.power": self._on_power, "uart.tx": self._on_uart,
            "robot.escape": self._on_escape,
        }
        for topic, classes in self._TOPICS.items():
            need = topic == "radio.tx" or self._wanted(classes)
            if need and topic not in self._taps:
                self._taps[topic] = sim.bus.subscribe(topic, makers[topic])
            elif not need and topic in self._taps:
                self._taps.pop(topic)()
        if self._wanted((ADCDataReadyEvent,)):
            self._wrap_sensors()  # sources plugged in since the simulation was attached

    def _on_dbg(self, rec: Any) -> None:
        if self._dump is not None:
            self._dump.write(rec.text + "\n")
        if self.dbg_mask & Commands.dbg_mode(rec.channel):
            self.deliver(DebugMsgEvent(rec.mote, to_tossim(rec.time), rec.text, rec.channel))

    def _on_tx(self, rec: Any) -> None:
        if rec.am_type == ACK_AM_TYPE:  # TOSSIM 1.x sends a RadioMsgSentEvent per TOS_Msg (packetSent), not per ack
            return
        done = rec.time + rec.air_time
        sim = self.simulation
        assert sim is not None
        event = RadioMsgSentEvent(rec.mote, to_tossim(done), _tosmsg(rec, sim))
        self.packets._log.setdefault(rec.mote, []).append(event)
        if self._wanted((RadioMsgSentEvent,)):
            sim.kernel.schedule_at(done, self.deliver, event, priority=Priority.SCRIPT)

    def _on_leds(self, rec: Any) -> None:
        self.deliver(LedEvent(rec.mote, to_tossim(rec.time), rec.leds))

    def _on_moved(self, rec: Any) -> None:
        self.deliver(MoteMovedEvent(self.motes._get(rec.mote), rec.mote, to_tossim(rec.time), rec.x, rec.y))

    def _on_power(self, rec: Any) -> None:
        self.deliver(AttributeEvent(AttributeEvent.ATTRIBUTE_CHANGED, self.motes._get(rec.mote), "power",
                                    "on" if rec.on else "off"))

    def _on_uart(self, rec: Any) -> None:
        msg = TOSMsg(addr=rec.dest, type=rec.am_type, group=rec.group & 0xFF, data=rec.payload, crc=1)
        self.deliver(UARTMsgSentEvent(rec.mote, to_tossim(rec.time), msg))

    def _on_escape(self, rec: Any) -> None:
        """The robot read its heat-source detector (``robot.escape``): an ADC event with the (ex, ey) reading."""
        self._adc_event(rec.mote, rec.time, HEAT_DETECTOR, (rec.ex, rec.ey))

    def _adc_event(self, mote_id: int, time: int, name: str, value: Any) -> None:
        self.deliver(ADCDataReadyEvent(mote_id, to_tossim(time), self.comm.port_of(name), value, name))

    def _wrap_sensors(self) -> None:
        """Make every sensor source of the simulation, shared and per mote (the robot's thermometer, values set
        by setADCValue), report its readings as ADCDataReadyEvents."""
        sim = self.simulation
        if sim is None:
            return
        for table in [sim.sensor_sources, *(m.sensors for m in sim.motes.values() if m.sensors)]:
            for name, source in list(table.items()):
                if getattr(source, "_tython", None) is not self:
                    table[name] = self.adc_source(name, source)

    def adc_source(self, name: str, source: Callable[[Any], Any]) -> Callable[[Any], Any]:
        """Wrap a sensor source so that each reading is also an ADCDataReadyEvent (the value is unchanged)."""
        source = getattr(source, "__wrapped__", source)  # wrapped for an earlier session: report to this one

        def read(mote: Any) -> Any:
            value = source(mote)
            if self._handlers and value is not None and self._wanted((ADCDataReadyEvent,)):
                self._adc_event(mote.id, mote.kernel.now, name, value)
            return value
        read.__wrapped__ = source  # type: ignore[attr-defined]
        read._tython = self  # type: ignore[attr-defined]
        return read

    def deliver(self, event: SimEvent) -> None:
        """Hand ``event`` to every handler registered for its class (or for all events), unless masked."""
        am = type(event).AM_TYPE
        if am is not None and not (self.event_mask & am):
            return
        for ident, (fn, cls) in list(self._handlers.items()):
            if ident not in self._handlers or (cls is not None and not isinstance(event, cls)):
                continue
            self.call_handler(fn, event, f"the {type(event).__name__} handler {_name(fn)}")
        if self._delay:
            _time.sleep(self._delay)

    def call_handler(self, fn: Callable[..., Any], event: Any, where: str) -> None:
        """Call a handler; while the simulation runs, an exception pauses it and is kept to be raised again."""
        if not self._running:
            _call(fn, event)
            return
        try:
            _call(fn, event)
        except BaseException as exc:  # noqa: BLE001 - kept and raised again once the kernel is consistent
            if self._failure is None:
                tb = exc.__traceback__
                self._failure = exc.with_traceback(tb.tb_next if tb is not None and tb.tb_next else tb)
                self._failure_where = _innermost_user_frame(exc.__traceback__) or where
            self._pause_count = max(self._pause_count, 1)
            sim = self.simulation
            if sim is not None:
                sim.kernel.stop()

    # -- running ---------------------------------------------------------------------------------------------
    @property
    def paused(self) -> bool:
        return self._pause_count > 0

    def mission_over(self) -> bool:
        m = self.mission
        if m is None:
            return False
        if m.arrived or m.sim.now >= m.scenario["run.max_time"]:
            return True
        nav = m._robot_component() if hasattr(m, "_robot_component") else None
        return nav is not None and getattr(nav, "phase", None) == "done"

    def advance(self, until: int | None = None, *, to_end: bool = False, limit: float | None = None,
                call: str = "sim.run") -> str:
        """Run the simulation in the foreground. ``until`` (kernel ticks): stop there; else stop after ``limit``
        (default ``run_limit``) simulated seconds. Also stops when paused, when nothing is left to do and, with
        ``to_end``, at the mission's end. Returns why it stopped: ``time``, ``paused``, ``idle``, ``mission``,
        ``limit``."""
        sim = self.require(call)
        sim.start()
        kernel = sim.kernel
        if until is None:
            budget = self.run_limit if limit is None else float(limit)
            if not (budget >= 0 and math.isfinite(budget)):
                raise ScriptValueError(f"{call}: the run limit must be a non-negative number of seconds, got "
                                       f"{budget!r}")
            end, reason_at_end = kernel.now + seconds_to_ticks(budget), "limit"
        else:
            end, reason_at_end = max(until, kernel.now), "time"
        if to_end and self.mission is not None:
            end = min(end, max(kernel.now, seconds_to_ticks(self.mission.scenario["run.max_time"])))
        self._running = True
        self._interrupted = False
        previous = self._install_sigint()
        wall0, sim0 = _time.monotonic(), kernel.now
        rate = None if self.fast else self._rate
        try:
            while True:
                if self.paused:
                    return "paused"
                if to_end and self.mission_over():
                    return "mission"
                if kernel.now >= end:
                    return reason_at_end
                if kernel.peek() is None:
                    return "idle"
                step_end = end
                if rate:
                    step_end = min(end, kernel.now + seconds_to_ticks(0.05 * rate))
                kernel.run(until=step_end)
                if kernel.peek() is None and kernel.now > kernel.last_event_time and until is None:
                    kernel.now = kernel.last_event_time  # nothing was left: the clock does not run on empty
                self._raise_failure()
                if self._interrupted:
                    self._pause_count = max(self._pause_count, 1)
                    if not self.interactive:
                        raise KeyboardInterrupt  # a script: Ctrl-C ends it (the simulation is paused, consistent)
                    return "paused"
                if rate:
                    ahead = ticks_to_seconds(kernel.now - sim0) / rate - (_time.monotonic() - wall0)
                    if ahead > 0:
                        _time.sleep(ahead)
        finally:
            self._running = False
            if previous is not None:
                signal.signal(signal.SIGINT, previous)

    def _install_sigint(self) -> Any:
        if threading.current_thread() is not threading.main_thread():
            return None

        def on_sigint(signum: int, frame: Any) -> None:
            self._interrupted = True
            if self.simulation is not None:
                self.simulation.kernel.stop()
        try:
            return signal.signal(signal.SIGINT, on_sigint)
        except ValueError:
            return None

    def _raise_failure(self) -> None:
        exc = self._failure
        if exc is None:
            return
        self._failure = None
        sim = self.simulation
        when = f"t = {to_tossim(sim.kernel.now)} ticks ({sim.now:.6f} s)" if sim is not None else "now"
        exc.add_note(f"[tython] raised in {self._failure_where} while the simulation ran; it is paused at {when}, "
                     f"consistent: sim.resume() continues it")
        raise exc

    def status(self, reason: str, call: str) -> str:
        """One line saying why a foreground run stopped (for the interactive shell)."""
        sim = self.require(call)
        at = f"t = {sim.now:.3f} s"
        if reason == "paused":
            return f"{call}: paused at {at}{' (Ctrl-C)' if self._interrupted else ''}; sim.resume() continues"
        if reason == "mission":
            m = self.mission
            how = "the robot arrived" if m.arrived else "run.max_time" if sim.now >= m.scenario["run.max_time"] \
                else "the robot gave up"
            return f"{call}: the mission is over at {at} ({how}); sim.run(seconds) runs on"
        if reason == "idle":
            return f"{call}: nothing left to do at {at}"
        if reason == "limit":
            return f"{call}: paused at the run limit ({self.run_limit:g} simulated s) at {at}; sim.run_limit changes it"
        return f"{call}: stopped at {at}"

    def finish(self) -> str:
        """A script ended: a running simulation runs on until paused, the mission's end, nothing left to do or
        the run limit; returns why it stopped (``""`` if it was not running)."""
        if self.simulation is None or self.paused:
            return ""
        return self.advance(to_end=True, call="the end of the script")


HEAT_DETECTOR = "heat_detector"
"""The sensor name of the robot's heat-source detector in ADCDataReadyEvents."""


def _tosmsg(rec: Any, sim: "Simulation") -> TOSMsg:
    return TOSMsg(addr=rec.dest, type=rec.am_type, group=sim.am_group & 0xFF, data=rec.payload)


# -- sim ---------------------------------------------------------------------------------------------------------
class Sim:
    """``sim``: load a network, run it, and the world's SimObjects. Times are TOSSIM ticks (4 MHz).

    sim.exec(firmware, nummotes, args)  load a network (a configuration, rule files, a scenario, a TinyOS app)
    sim.resume() / sim.pause()          run / pause (pauses nest); sim.isPaused()
    sim.run(seconds=None)               (motesim) run now: that long, or to the mission's end / the run limit
    sim.getTossimTime()                 now, in ticks (simtime.onesec = 4,000,000)
    sim.newSimObject(size, x, y)        a SimObject (keyword temperature=: a heat source); getSimObjects()
    sim.stop() / sim.reset() / sim.exit(code)
    sim.dumpDBG(file) / stopDBGDump()   every dbg line to a file
    sim.run_limit                       simulated seconds a run without an end goes on for
    """

    def __init__(self, session: Tython) -> None:
        self._t = session
        self.objects: list[SimObject] = []
        self._loader: Any = None

    @property
    def argv(self) -> list[str]:
        return self._t.argv

    @property
    def run_limit(self) -> float:
        """Simulated seconds a run without an end goes on for before it stops (default 3600)."""
        return self._t.run_limit

    @run_limit.setter
    def run_limit(self, seconds: float) -> None:
        if not (isinstance(seconds, (int, float)) and seconds >= 0 and math.isfinite(seconds)):
            raise ScriptValueError(f"sim.run_limit must be a non-negative number of seconds, got {seconds!r}")
        self._t.run_limit = float(seconds)

    def exec(self, firmware: Any, nummotes: int | None = None, args: str | None = None) -> None:
        """Load a firmware image and build ``nummotes`` motes (see docs/tython.md for the forms of ``firmware``:
        a motesim configuration, ``module:Class``, rule files, a scenario, or a TinyOS app path)."""
        from tossim_compat.sim_exec import load_image

        if self._t.simulation is not None and self._loader is not None and self._loader.get("exec_done"):
            raise TythonError("sim.exec: a simulation is already running (Tython: 'Process already running'); "
                              "call sim.stop() and sim.reset() first")
        image = load_image(firmware, nummotes, args)
        self._t.attach(image.simulation, image.world, image.mission)
        self._loader = {"firmware": firmware, "nummotes": nummotes, "args": args, "exec_done": True}
        if image.rate is not None:
            self._t._rate = image.rate
        if image.run_limit is not None:
            self._t.run_limit = image.run_limit
        self._t.adc_random = image.adc_random
        caller = sys._getframe(1).f_globals.get("__name__")
        if not self._t.managed and caller == "__main__" and getattr(sys.modules.get("__main__"), "__file__", None):
            _register_atexit(self._t)

    def reset(self) -> None:
        """Forget the simulation (Tython: TinyViz's state is cleared); ``sim.exec`` loads the next one."""
        self._t.detach()
        self._t._pause_count = 0
        self._loader = None
        self.objects = []

    def stop(self) -> None:
        """Stop the simulation process (Tython: kill TOSSIM): it is paused and cannot be resumed; sim.reset()
        then sim.exec() start another."""
        self._t._pause_count = max(self._t._pause_count, 1)
        if self._loader is None:
            self._loader = {}
        self._loader["exec_done"] = False
        if self._t.simulation is not None:
            self._t.simulation.kernel.stop()

    def exit(self, errcode: int = 0) -> None:
        """Leave the script (and the shell) with status ``errcode``."""
        raise SystemExit(int(errcode))

    def pause(self) -> None:
        """Pause the simulation (pauses nest: each needs its resume); a handler's pause takes effect after the
        event it handles."""
        self._t._pause_count += 1
        if self._t.simulation is not None:
            self._t.simulation.kernel.stop()

    def resume(self) -> None:
        """Undo one pause; when none is left the simulation runs again: in a script it advances while the script
        waits (``comm.waitFor``, the end of the script); in the interactive shell it runs now, in the foreground,
        until paused (Ctrl-C or a handler), the mission's end, or the run limit."""
        t = self._t
        if self._loader is not None and not self._loader.get("exec_done", True):
            raise TythonError("sim.resume: the simulation was stopped (sim.stop()); sim.reset() and sim.exec(...) "
                              "start another")
        t._pause_count = max(0, t._pause_count - 1)
        if (t.interactive or (not t.managed and getattr(sys, "ps1", None) is not None)) and not t.paused and \
                t.simulation is not None:
            reason = t.advance(to_end=True, call="sim.resume")
            if reason == "limit":
                t._pause_count = 1
            print(t.status(reason, "sim.resume"), file=sys.stderr)

    def isPaused(self) -> bool:
        """Whether the simulation is paused."""
        return self._t.paused

    def run(self, seconds: float | None = None) -> str:
        """(motesim) Run now for ``seconds`` simulated seconds, or until paused, the mission's end, nothing left
        to do or ``run_limit``; resumes a paused simulation first. Returns why it stopped."""
        t = self._t
        t._pause_count = 0
        if seconds is None:
            reason = t.advance(to_end=True, call="sim.run")
        else:
            if not (isinstance(seconds, (int, float)) and seconds >= 0 and math.isfinite(seconds)):
                raise ScriptValueError(f"sim.run: seconds must be a non-negative number, got {seconds!r}")
            sim = t.require("sim.run")
            reason = t.advance(sim.kernel.now + seconds_to_ticks(seconds), call="sim.run")
        if reason == "limit":
            print(f"sim.run: stopped at the run limit ({t.run_limit:g} simulated s; the simulation would run on); "
                  f"sim.run(seconds) or sim.run_limit change it", file=sys.stderr)
        return reason

    def getTossimTime(self) -> int:
        """Simulated time now, in TOSSIM ticks (4 MHz)."""
        sim = self._t.simulation
        return 0 if sim is None else to_tossim(sim.kernel.now)

    def setSimDelay(self, delay_ms: float) -> None:
        """Wait ``delay_ms`` milliseconds of real time after each event delivered to the script."""
        from tossim_compat.arguments import real

        self._t._delay = real("sim.setSimDelay", delay_ms, 0.0, 3_600_000.0, "the delay (ms)") / 1000.0

    def getWorldWidth(self) -> int:
        """The world's width in feet (TinyViz's 100 without a world)."""
        w = self._t.world
        return 100 if w is None else int(w.width)

    def getWorldHeight(self) -> int:
        """The world's height in feet (TinyViz's 100 without a world)."""
        w = self._t.world
        return 100 if w is None else int(w.height)

    def dumpDBG(self, filename: str) -> None:
        """Write every dbg message to a new file ``filename`` until ``stopDBGDump()``."""
        import os

        if self._t._dump is not None:
            raise ScriptFileError("sim.dumpDBG: already dumping DBG output")
        from tossim_compat.arguments import text

        text("sim.dumpDBG", filename, "the file name", 4096)
        if os.path.lexists(filename):
            raise ScriptFileError(f"sim.dumpDBG: file {filename} already exists")
        try:
            fd = os.open(filename, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o666)  # never via a link
        except OSError as exc:
            raise ScriptFileError(f"sim.dumpDBG: cannot create {filename}: {exc.strerror or exc}") from None
        self._t._dump = os.fdopen(fd, "w", encoding="utf-8")
        if self._t.simulation is not None and "mote.dbg" not in self._t._taps:
            self._t._taps["mote.dbg"] = self._t.simulation.bus.subscribe("mote.dbg", self._t._on_dbg)

    def stopDBGDump(self) -> None:
        if self._t._dump is None:
            raise ScriptFileError("sim.stopDBGDump: not dumping debug output")
        self._t._dump.close()
        self._t._dump = None
        self._t._refresh_taps()

    def newSimObject(self, *args: Any, **attributes: Any) -> "SimObject":
        """``newSimObject()`` (size 2, a random place in the world) or ``newSimObject(size, x, y)``; keyword
        attributes (motesim): one with ``temperature`` (°C) is a heat source of the world (``scale``: fall-off, ft)."""
        size = attributes.pop("size", None)
        x = attributes.pop("x", None)
        y = attributes.pop("y", None)
        if args:
            if len(args) != 3 or size is not None or x is not None or y is not None:
                raise ScriptTypeError(f"sim.newSimObject takes () or (size, x, y), got {len(args)} positional "
                                f"argument(s) {args!r}")
            size, x, y = args
        if x is None or y is None:
            if x is not None or y is not None:
                raise ScriptTypeError("sim.newSimObject: give both x and y, or neither (a random place)")
            rng = self._t.random._rng
            x, y = rng.uniform(0, self.getWorldWidth()), rng.uniform(0, self.getWorldHeight())
        x, y = number(x, "sim.newSimObject: x"), number(y, "sim.newSimObject: y")
        obj = SimObject(self._t, len(self.objects), x, y, 2 if size is None else size, attributes)
        self.objects.append(obj)
        if self._t.world is not None:
            self._t.world.add_object(obj)
        self._t.deliver(SimObjectEvent(SimObjectEvent.OBJECT_ADDED, obj))
        return obj

    def removeSimObject(self, obj: "SimObject") -> None:
        if obj in self.objects:
            self.objects.remove(obj)
        world = self._t.world
        if world is not None and obj in world.objects:
            world.objects.remove(obj)
        self._t.deliver(SimObjectEvent(SimObjectEvent.OBJECT_REMOVED, obj))

    def getSimObjects(self) -> list["SimObject"]:
        """The SimObjects made with newSimObject, in order."""
        return list(self.objects)

    def loadPlugin(self, name: str) -> None:
        raise TythonNotSupported(f"sim.loadPlugin({name!r})", "TinyViz plug-ins are Java GUI components")

    def __repr__(self) -> str:
        sim = self._t.simulation
        if sim is None:
            return "<Tython sim: no simulation loaded (sim.exec(firmware, nummotes))>"
        state = "paused" if self._t.paused else "running"
        return f"<Tython sim: {len(sim)} motes, {state}, t={to_tossim(sim.kernel.now)} ticks ({sim.now:.3f} s)>"


_ATEXIT: set[int] = set()


def _register_atexit(session: Tython) -> None:
    """A plain ``python`` script that loaded its own simulation: when it ends normally, a running simulation runs
    on, as it would in Tython."""
    import atexit

    if id(session) in _ATEXIT:
        return
    _ATEXIT.add(id(session))

    def finish() -> None:
        if getattr(sys, "last_value", None) is not None or getattr(sys, "last_exc", None) is not None:
            return
        try:
            session.finish()
        except BaseException as exc:  # noqa: BLE001 - atexit: report, do not hide
            import traceback

            traceback.print_exception(exc)
    atexit.register(finish)


# -- SimObjects and motes ----------------------------------------------------------------------------------------
class SimObject:
    """A TinyViz/Tython simulation object: a position (feet), a size and attributes."""

    def __init__(self, session: Tython, ident: int, x: float, y: float, size: Any, attributes: dict[str, Any]) -> None:
        self._t = session
        self.id = ident
        self.x = float(x)
        self.y = float(y)
        self.size = size
        self.attributes: dict[str, Any] = dict(attributes)
        self.name = str(self.attributes.get("name", f"simobject{ident}"))

    @property
    def temperature(self) -> float | None:
        value = self.attributes.get("temperature")
        return None if value is None else float(value)

    @property
    def scale(self) -> float:
        return float(self.attributes.get("scale", 5.0))

    def getID(self) -> int:
        return self.id

    def getXCoord(self) -> float:
        return self.x

    def getYCoord(self) -> float:
        return self.y

    def getCoord(self) -> str:
        return f"({self.getXCoord()}, {self.getYCoord()})"

    def moveTo(self, x: float, y: float) -> None:
        self.x, self.y = number(x, "moveTo: x"), number(y, "moveTo: y")

    setCoord = moveTo

    def move(self, dx: float, dy: float) -> None:
        self.moveTo(self.getXCoord() + number(dx, "move: dx"), self.getYCoord() + number(dy, "move: dy"))

    moveBy = move

    def getDistance(self, *where: Any) -> float:
        """Distance (feet) to another SimObject or mote, to mote id ``n``, or to the point (x, y)."""
        if len(where) == 2:
            x, y = number(where[0], "getDistance: x"), number(where[1], "getDistance: y")
        elif len(where) == 1 and isinstance(where[0], SimObject):
            x, y = where[0].getXCoord(), where[0].getYCoord()
        elif len(where) == 1 and isinstance(where[0], int) and not isinstance(where[0], bool):
            other = self._t.motes[where[0]]
            x, y = other.getXCoord(), other.getYCoord()
        else:
            raise ScriptTypeError(f"getDistance takes a SimObject, a mote id, or x and y, got {where!r}")
        return math.hypot(self.getXCoord() - x, self.getYCoord() - y)

    def addAttribute(self, name: str, value: Any) -> None:
        from tossim_compat.tython_events import AttributeEvent

        self.attributes[name] = value
        self._t.deliver(AttributeEvent(AttributeEvent.ATTRIBUTE_ADDED, self, name, value))

    setAttribute = addAttribute

    def getAttribute(self, name: str) -> Any:
        return self.attributes.get(name)

    def removeAttribute(self, name: str) -> None:
        from tossim_compat.tython_events import AttributeEvent

        self.attributes.pop(name, None)
        self._t.deliver(AttributeEvent(AttributeEvent.ATTRIBUTE_REMOVED, self, name))

    def addAttributeChangedEvent(self, attribute: Any) -> None:
        """Attribute changes are delivered as AttributeEvents already."""

    def isSelected(self) -> bool:
        raise TythonNotSupported("isSelected()", "selection is part of TinyViz's GUI")

    def setSelected(self) -> None:
        raise TythonNotSupported("setSelected()", "selection is part of TinyViz's GUI")

    def setUnselected(self) -> None:
        raise TythonNotSupported("setUnselected()", "selection is part of TinyViz's GUI")

    def __repr__(self) -> str:
        attrs = ", ".join(f"{k}={v!r}" for k, v in self.attributes.items())
        return f"SimObject({self.id}, x={self.x:g}, y={self.y:g}{', ' + attrs if attrs else ''})"


class MoteObject(SimObject):
    """``motes[i]``: one mote seen through Tython (a SimObject with power, variables and a label)."""

    def __init__(self, session: Tython, mote: "Mote") -> None:
        super().__init__(session, mote.id, 0.0, 0.0, 1, {})
        self.mote = mote
        self.label: tuple[str, int, int] | None = None

    @property
    def _sim(self) -> "Simulation":
        return self.mote.sim

    def getID(self) -> int:
        return self.mote.id

    def getXCoord(self) -> float:
        return self.mote.x if self._sim.started else self.mote._start_xy[0]

    def getYCoord(self) -> float:
        return self.mote.y if self._sim.started else self.mote._start_xy[1]

    def moveTo(self, x: float, y: float) -> None:
        x = number(x, f"motes[{self.getID()}].moveTo: x")
        y = number(y, f"motes[{self.getID()}].moveTo: y")
        robot = self.mote.tags.get("robot")
        if robot is not None:
            robot.move_to(x, y)
        elif self._t.radio._disabled:
            self._sim.start()
            self._sim.positions[self.mote.index] = (float(x), float(y))
        else:
            self._sim.move(self.mote.id, x, y)

    setCoord = moveTo

    def move(self, dx: float, dy: float) -> None:
        self.moveTo(self.getXCoord() + number(dx, "move: dx"), self.getYCoord() + number(dy, "move: dy"))

    moveBy = move

    def _boot_pending(self) -> bool:
        m = self.mote
        if m.on:
            return False
        if not self._sim.started:
            return m.boot_at is not None
        return self._sim.boot_pending(m.id)

    def turnOn(self) -> None:
        if not self.isOn():
            self.mote.turn_on()

    def turnOff(self) -> None:
        if self.mote.on:
            self.mote.turn_off()
        else:
            self._sim.keep_off(self.mote.id)  # not booted yet: it will not boot

    def isOn(self) -> bool:
        return self.mote.on or self._boot_pending()

    def isBooted(self) -> bool:
        return self.mote.booted

    def setLabel(self, label: str, xoff: int = 0, yoff: int = 0) -> None:
        """The label TinyViz would draw beside the mote; motesim shows it in the mote's repr."""
        self.label = (str(label), int(xoff), int(yoff))

    def getState(self) -> dict[str, Any]:
        return dict(self.mote.state)

    # mote frame variables
    def _value(self, var: str) -> Any:
        return read_variable(self.mote, var)

    def getBytes(self, var: str, length: int | None = None, offset: int = 0) -> bytes:
        data = to_bytes(self._value(var))
        if length is None:
            return data
        return data[offset:offset + int(length)]

    def getLong(self, var: str) -> int:
        return _as_int(self._value(var), 64, var)

    def getInt(self, var: str) -> int:
        return _as_int(self._value(var), 32, var)

    def getShort(self, var: str) -> int:
        return _as_int(self._value(var), 16, var)

    def getByte(self, var: str) -> int:
        data = self.getBytes(var)
        if not data:
            raise ScriptIndexError(f"{var} is not a valid variable (it has length 0)")
        return data[0] - 256 if data[0] > 127 else data[0]

    def __repr__(self) -> str:
        m = self.mote
        power = "on" if m.on or self._boot_pending() else "off"
        booted = "booted" if m.booted else "not booted"
        shown = "".join(f" {k}={fmt_value(v)}" for k, v in list(m.state.items())[:4])
        robot = " robot" if "robot" in m.tags else ""
        label = f" label={self.label[0]!r}" if self.label else ""
        return (f"Mote {m.id}:{robot} [power={power}, {booted}] [pos={self.getXCoord():.0f},{self.getYCoord():.0f}]"
                f"{shown}{label}")


class Motes:
    """``motes``: a sequence of the motes in id order; ``motes[i]`` is mote id ``i`` when that id exists,
    negative indexes count from the end, slices give lists."""

    def __init__(self, session: Tython) -> None:
        self._t = session
        self._cache: dict[int, MoteObject] = {}

    def _get(self, node_id: int) -> MoteObject:
        obj = self._cache.get(node_id)
        if obj is None:
            sim = self._t.require("motes")
            obj = MoteObject(self._t, sim.mote(node_id))
            self._cache[node_id] = obj
        return obj

    def _ids(self) -> list[int]:
        sim = self._t.simulation
        return [] if sim is None else list(sim.motes)

    def __getitem__(self, index: Any) -> Any:
        ids = self._ids()
        if isinstance(index, slice):
            return [self._get(i) for i in ids[index]]
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
            raise ScriptTypeError(f"motes indices must be integers or slices, not {type(index).__name__}")
        sim = self._t.require("motes")
        index = int(index)
        if index >= 0 and index in sim.motes:
            return self._get(index)
        if -len(ids) <= index < 0:
            return self._get(ids[index])
        raise ScriptIndexError(f"motes[{index}]: no such mote (ids {_ranges(ids)})")

    def __iter__(self) -> Iterator[MoteObject]:
        return (self._get(i) for i in self._ids())

    def __len__(self) -> int:
        return len(self._ids())

    def __repr__(self) -> str:
        if self._t.simulation is None:
            return "motes: none loaded (sim.exec(firmware, nummotes))"
        return "[" + ",\n ".join(repr(m) for m in self) + "]"


def _ranges(ids: list[int]) -> str:
    if not ids:
        return "none"
    out: list[str] = []
    start = prev = ids[0]
    ends: list[int | None] = [*ids[1:], None]
    for i in ends:
        if i is not None and i == prev + 1:
            prev = i
            continue
        out.append(str(start) if start == prev else f"{start}..{prev}")
        if i is not None:
            start = prev = i
    return ", ".join(out)


# -- interp ------------------------------------------------------------------------------------------------------
class Interp:
    """``interp``: event handlers and interrupts."""

    def __init__(self, session: Tython) -> None:
        self._t = session

    def addEventHandler(self, handler: Callable[..., Any], event_class: type | None = None) -> int:
        """Call ``handler(event)`` for every event of ``event_class`` (a class of net.tinyos.sim.event), or for
        every event when it is omitted; returns the id for ``removeEventHandler``."""
        if not callable(handler):
            raise ScriptTypeError(f"addEventHandler: the handler must be callable, got {handler!r}")
        if event_class is not None and not (isinstance(event_class, type) and issubclass(event_class, SimEvent)):
            raise ScriptTypeError(f"addEventHandler: {event_class!r} is not an event class of net.tinyos.sim.event")
        t = self._t
        ident = t._next_handler
        t._next_handler += 1
        t._handlers[ident] = (handler, event_class)
        t._refresh_taps()
        return ident

    def removeEventHandler(self, ident: int) -> None:
        if self._t._handlers.pop(ident, None) is None:
            raise ScriptIndexError(f"No event handler with id {ident}")
        self._t._refresh_taps()

    def getInterruptID(self) -> int:
        t = self._t
        ident = t._next_interrupt
        t._next_interrupt += 1
        return ident

    def interruptInFuture(self, time: float, ident: int) -> None:
        """Deliver an InterruptEvent with ``ident`` at TOSSIM time ``time`` (at once if that time has passed)."""
        sim = self._t.require("interp.interruptInFuture")
        when = max(from_tossim(time, "interruptInFuture: time"), sim.kernel.now)
        sim.kernel.schedule_at(when, self._fire, int(ident), priority=Priority.SCRIPT)

    def _fire(self, ident: int) -> None:
        sim = self._t.simulation
        if sim is not None:
            self._t.deliver(InterruptEvent(to_tossim(sim.kernel.now), ident))

    def getTime(self) -> int:
        return self._t.sim.getTossimTime()

    def __repr__(self) -> str:
        return f"<Tython interp: {len(self._t._handlers)} event handler(s)>"


__all__ = ["INFINITY", "Commands", "MoteMovedEvent", "MoteObject", "Motes", "Packets", "Sensor", "SimObject",
           "TOSSIM_TICKS_PER_SECOND", "Tython", "TythonError", "TythonRadio", "TythonRandom", "fmt_value", "from_tossim",
           "is_internal", "number", "to_tossim"]

"""The Simulation: one kernel, one medium and channel model, and the motes, with a scripting-friendly API.

    sim = Simulation(seed=1, channel=EmpiricalChannel(k=1.0), profile="mica")
    for node_id, (x, y) in enumerate(grid(10, 10, spacing=10.0)):
        sim.add_mote(node_id, x, y, FloodAppC())
    sim.inject(0, "owner", at=1.0)
    sim.run(30.0)                       # seconds

Times at this API are seconds (floats) and positions feet; the kernel underneath counts integer ticks.
"""

from __future__ import annotations

import ctypes
import math
from typing import Any, Callable, Iterable, TextIO

import numpy as np

from motesim.energy.accounting import EnergyMeter, MoteEnergy
from motesim.energy.model import EnergyModelError, platform_named
from motesim.events import MoteMoved
from motesim.kernel.clock import TICKS_PER_SECOND, seconds_to_ticks, ticks_to_seconds
from motesim.kernel.core import Kernel, Priority, SimulationError
from motesim.mote import Mote, MoteTopics, SensorSource
from motesim.nesc.component import Configuration
from motesim.radio.channel import ChannelModel, EmpiricalChannel
from motesim.radio.lpl import LowPowerListening, LplError
from motesim.radio.models import bit_error_medium
from motesim.radio.message import DEFAULT_AM_GROUP, TOSH_DATA_LENGTH
from motesim.radio.profiles import RadioProfile, profile_named


class Simulation:
    """A network of motes over one radio medium. See the module docstring for a tour."""

    def __init__(self, seed: int = 0, channel: ChannelModel | None = None, profile: str | RadioProfile = "mica",
                 *, data_length: int = TOSH_DATA_LENGTH, timer_hz: int = 1024, am_group: int = DEFAULT_AM_GROUP,
                 boot_spread: float = 0.0, medium: Callable[[Kernel, ChannelModel, RadioProfile], Any] | None = None,
                 lpl: LowPowerListening | None = None) -> None:
        if timer_hz <= 0 or TICKS_PER_SECOND % timer_hz:
            raise ValueError(f"timer_hz must divide {TICKS_PER_SECOND}, got {timer_hz}")
        if not 0 < data_length <= 114:
            raise ValueError(f"data_length (TOSH_DATA_LENGTH) must be 1..114, got {data_length}")
        self.kernel = Kernel(seed)
        self.bus = self.kernel.bus
        self.mote_topics = MoteTopics(self.bus)
        self.profile = profile_named(profile) if isinstance(profile, str) else profile
        self.channel: ChannelModel = channel if channel is not None else EmpiricalChannel()
        # the radio seam (docs/radio.md): a medium makes each mote's radio; default TOSSIM 1.x's bit-error air
        self.medium = (medium or bit_error_medium)(self.kernel, self.channel, self.profile)
        if lpl is not None:  # low-power listening (motesim.radio.lpl): a medium option
            if not hasattr(self.medium, "set_lpl"):
                raise LplError(f"low-power listening needs the bit-error medium; {type(self.medium).__name__} "
                               "has none")
            self.medium.set_lpl(lpl)
        self.energy_meter: EnergyMeter | None = None
        self.data_length = data_length
        self.timer_tick = TICKS_PER_SECOND // timer_hz
        self.am_group = am_group
        self.radio_startup = seconds_to_ticks(0.001)
        self.boot_spread = boot_spread
        self.motes: dict[int, Mote] = {}
        self._by_index: list[Mote] = []
        self._xy: list[tuple[float, float]] = []
        self.positions = np.zeros((0, 2))
        self.sensor_sources: dict[str, SensorSource] = {}
        self._dbg: dict[str, list[TextIO]] = {}
        self._started = False
        self._boot_events: dict[int, Any] = {}
        self._moved_topic = self.bus.topic("mote.moved", MoteMoved)
        self.metadata: dict[str, Any] = {}

    @property
    def started(self) -> bool:
        """True once :meth:`start` has drawn the links and scheduled the boots (the first run starts it)."""
        return self._started

    # -- building ------------------------------------------------------------------------------------------
    def add_mote(self, node_id: int, x: float, y: float, firmware: Configuration | None = None,
                 boot_at: float | None = None, powered: bool = True) -> Mote:
        """Add a mote at (x, y) feet that boots ``firmware`` at ``boot_at`` seconds (default: 0 plus a random
        offset in [0, boot_spread)); ``powered=False`` leaves it off until ``mote.turn_on()``. Motes must be
        added before the simulation first runs."""
        if self._started:
            raise SimulationError("add every mote before the simulation starts running")
        if isinstance(node_id, bool) or not isinstance(node_id, (int, np.integer)) or not 0 <= node_id < 0xFFFF:
            raise ValueError(f"Mote id must be an integer in 0..65534, got {node_id!r}")
        if node_id in self.motes:
            raise ValueError(f"Duplicate mote id {node_id}")
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"Mote {node_id}: position must be finite, got ({x!r}, {y!r})")
        if boot_at is None:
            offset = float(self.kernel.random.once("mote", int(node_id), "boot").uniform(0, self.boot_spread)) \
                if self.boot_spread > 0 else 0.0
            boot_ticks = seconds_to_ticks(offset)
        else:
            boot_ticks = seconds_to_ticks(boot_at)
        mote = Mote(self, int(node_id), len(self._by_index), x, y, firmware, boot_ticks if powered else None)
        self.motes[mote.id] = mote
        self._by_index.append(mote)
        self._xy.append((float(x), float(y)))
        return mote

    def mote(self, node_id: int) -> Mote:
        try:
            return self.motes[node_id]
        except KeyError:
            raise KeyError(f"No mote with id {node_id}") from None

    def mote_at_index(self, index: int) -> Mote:
        return self._by_index[index]

    def start(self) -> None:
        """Draw the radio links and schedule the boots; done automatically by the first run."""
        if self._started:
            return
        self._started = True
        self.positions = np.array(self._xy, dtype=float).reshape(-1, 2)
        self.medium.attach([m.radio for m in self._by_index], self.positions)
        if self.energy_meter is not None:
            self.energy_meter.attach(len(self._by_index))
        channel = self.medium.channel
        if channel is not None:  # the channel keeps the positions up to date as motes move: share its array
            self.positions = channel.positions
        release_freed_memory()
        for mote in self._by_index:
            if mote.boot_at is not None:
                self._boot_events[mote.id] = self.kernel.schedule_at(mote.boot_at, mote.power_on,
                                                                     priority=Priority.HARDWARE)

    # -- running -------------------------------------------------------------------------------------------
    @property
    def now(self) -> float:
        """Simulated time in seconds."""
        return ticks_to_seconds(self.kernel.now)

    def run(self, duration: float | None = None, *, until: float | None = None) -> int:
        """Run for ``duration`` seconds (or until absolute time ``until``, or until nothing is left to do)."""
        self.start()
        if duration is not None and until is not None:
            raise ValueError("give either a duration or an absolute time, not both")
        if duration is not None:
            return self.kernel.run(until=self.kernel.now + seconds_to_ticks(duration))
        if until is not None:
            if seconds_to_ticks(until) < self.kernel.now:
                raise SimulationError(f"Cannot run until {until} s: now is already {self.now:.6f} s")
            return self.kernel.run(until=seconds_to_ticks(until))
        return self.kernel.run()

    def run_until(self, condition: Callable[[], bool], timeout: float, check_every: float = 0.1) -> bool:
        """Run until ``condition()`` holds (checked every ``check_every`` simulated seconds) or ``timeout``
        seconds pass; returns whether the condition held."""
        self.start()
        deadline = self.kernel.now + seconds_to_ticks(timeout)
        step = max(1, seconds_to_ticks(check_every))
        while self.kernel.now < deadline:
            if condition():
                return True
            self.kernel.run(until=min(deadline, self.kernel.now + step))
        return condition()

    def step(self) -> bool:
        """Run exactly one kernel event."""
        self.start()
        return self.kernel.step()

    def call_at(self, time: float, callback: Callable[..., Any], *args: Any) -> None:
        """Run ``callback(*args)`` at absolute simulated time ``time`` seconds (after the motes' own events)."""
        self.kernel.schedule_at(seconds_to_ticks(time), callback, *args, priority=Priority.SCRIPT)

    def call_in(self, delay: float, callback: Callable[..., Any], *args: Any) -> None:
        self.kernel.schedule(seconds_to_ticks(delay), callback, *args, priority=Priority.SCRIPT)

    # -- interacting ---------------------------------------------------------------------------------------
    def inject(self, node_id: int, name: str, value: Any = None, at: float | None = None) -> None:
        """Deliver the external event ``name`` (e.g. ``"owner"``) to a mote, now or at ``at`` seconds."""
        mote = self.mote(node_id)
        when = self.kernel.now if at is None else seconds_to_ticks(at)
        self.kernel.schedule_at(when, mote.deliver_external, name, value, priority=Priority.HARDWARE)

    def move(self, node_id: int, x: float, y: float, heading: float | None = None) -> None:
        """Move a mote to (x, y) feet now; its links are redrawn."""
        self.start()
        mote = self.mote(node_id)
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"Position must be finite, got ({x!r}, {y!r})")
        channel = self.medium.channel
        if channel is not None:
            channel.move(mote.index, float(x), float(y))
        else:
            self.positions[mote.index] = (float(x), float(y))
        if heading is not None:
            mote.heading = float(heading)
        if self._moved_topic.active:
            self._moved_topic.publish(MoteMoved(self.kernel.now, node_id, float(x), float(y), mote.heading))

    def keep_off(self, node_id: int) -> None:
        """Before the run starts: the mote will not boot (it stays off until ``turn_on``). Once running, this is
        ``turn_off``."""
        mote = self.mote(node_id)
        if self._started:
            boot = self._boot_events.pop(mote.id, None)
            if boot is not None and not mote.on:
                boot.cancel()  # started but not booted yet: it will not boot
            mote.turn_off()
        else:
            mote.boot_at = None

    def boot_pending(self, node_id: int) -> bool:
        """Whether the mote's first boot is still to come."""
        boot = self._boot_events.get(self.mote(node_id).id)
        return boot is not None and boot.pending

    def redraw_links(self) -> None:
        """Draw every radio link again from the current positions (after changing the channel's k, say)."""
        self.start()
        if self.medium.channel is not None:
            self.medium.channel.redraw()

    def set_sensor(self, name: str, source: SensorSource) -> None:
        """Plug a value source for sensor ``name`` into every mote (a mote's own ``sensors`` entry wins)."""
        self.sensor_sources[name] = source

    # -- dbg -----------------------------------------------------------------------------------------------
    def add_channel(self, name: str, stream: TextIO) -> None:
        """Print ``dbg`` lines of channel ``name`` to ``stream`` (TOSSIM's ``addChannel``)."""
        self._dbg.setdefault(name, []).append(stream)

    def remove_channel(self, name: str, stream: TextIO | None = None) -> None:
        if stream is None:
            self._dbg.pop(name, None)
        elif stream in self._dbg.get(name, []):
            self._dbg[name].remove(stream)

    def dbg_outputs(self, channel: str) -> list[TextIO]:
        return self._dbg.get(channel, [])

    # -- energy --------------------------------------------------------------------------------------------
    def enable_energy(self, platform: str = "auto") -> EnergyMeter:
        """Account every mote's energy (:mod:`motesim.energy`) on ``platform`` (``auto``: the radio profile's chip:
        mica2 for the mica profiles, telosb for cc2420); before the simulation first runs."""
        if self._started:
            raise SimulationError("enable energy accounting before the simulation starts running")
        if not hasattr(self.medium, "meter"):
            raise EnergyModelError(f"energy accounting needs the bit-error medium; {type(self.medium).__name__} "
                                   "tells no meter of its radios' states")
        meter = self.energy_meter = EnergyMeter(self, platform_named(platform, self.profile.name))
        self.medium.meter = meter
        return meter

    def energy(self) -> dict[int, MoteEnergy]:
        """Every mote's energy account so far (seconds per state, joules), by mote id."""
        if self.energy_meter is None:
            raise EnergyModelError("this simulation does not account energy: call enable_energy() before running "
                                   "(scenarios do: energy.platform)")
        return self.energy_meter.motes()

    # -- inspection ----------------------------------------------------------------------------------------
    def __iter__(self) -> Iterable[Mote]:
        return iter(self._by_index)

    def __len__(self) -> int:
        return len(self._by_index)

    def stats(self) -> dict[str, int]:
        """Radio counters (transmissions and reception outcomes), frames rejected, rule firings aborted by a
        run-time error of the program (``rule_errors``), and the kernel's event count."""
        counts = self.medium.stats()
        counts["rejected"] = sum(m.rejected for m in self.motes.values())
        counts["rule_errors"] = sum(m.rule_errors for m in self.motes.values())
        counts["events"] = self.kernel.events_run
        return counts

    def __repr__(self) -> str:
        return f"Simulation({len(self)} motes, t={self.now:.6f} s, seed={self.kernel.seed}, {self.profile.name})"


def _malloc_trim() -> Callable[[int], int] | None:
    try:
        return ctypes.CDLL(None).malloc_trim  # type: ignore[no-any-return]
    except (AttributeError, OSError):  # not glibc
        return None


_MALLOC_TRIM = _malloc_trim()


def release_freed_memory() -> None:
    """Give the C heap's free pages back to the operating system (glibc's ``malloc_trim``; elsewhere nothing).

    Drawing the links frees numpy temporaries (pairs, distances, draws). Once glibc has freed one large block it
    raises its mmap threshold, so the later temporaries come from the heap and their pages stay in the process,
    below the link arrays that are kept. The run reuses only part of it (its many small objects live in Python's
    own arenas), so without this much of it stays free, and resident, at the peak (docs/performance.md)."""
    if _MALLOC_TRIM is not None:
        _MALLOC_TRIM(0)

"""Per-mote energy accounting from state transitions: the radio, the CPU, the LEDs and the sensors.

:class:`EnergyMeter` keeps, for every radio, a coarse state (off, transmitting, on) and the tick it entered it;
the medium tells it when a radio's power or transmit flag changes (:meth:`EnergyMeter.flip`) and when a signal
starts or stops being audible there (:meth:`EnergyMeter.busy`, :meth:`EnergyMeter.quiet`: the 0 -> 1 and 1 -> 0
changes of the medium's ``n_active``). Nothing polls: a state's time is added when the state is left, and a reading
(:meth:`EnergyMeter.mote`) adds the open periods without changing anything, so reading as often as one likes gives
the same numbers.

An *on* radio is receiving while a signal is audible there (any frame, ack or noise-level signal: what keeps its
carrier sense busy) and listening otherwise. Under low-power listening (:mod:`motesim.radio.lpl`) an on radio is
asleep except for its channel checks and for the time from the check that caught a signal until that signal ends;
the sleep is counted as off. Every tick of a radio's life is in exactly one of transmitting, receiving, listening
and off, so the four add up to the time since the simulation started (tested, with motes switched off and on and a
moving robot).

The CPU and the rest follow the stated model of :mod:`motesim.energy.model`: a mote's CPU is active for a fixed time
per event handler it ran (:attr:`motesim.mote.Mote.handled`) plus, on the mica2, while its radio transmits or
receives, capped at its powered time; idle for the rest of its powered time; off while the mote is off. LEDs count
the time each is lit while the mote is powered; sensor reads are counted.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, Protocol

from motesim.events import register_topic
from motesim.kernel.clock import TICKS_PER_SECOND
from motesim.energy.model import Platform
from motesim.radio.lpl import LowPowerListening

if TYPE_CHECKING:
    from motesim.kernel.bus import EventBus
    from motesim.kernel.core import Kernel


class MeteredMote(Protocol):
    """What the meter reads of a mote (:class:`motesim.mote.Mote` is one): its id and how many event handlers it
    ran."""

    id: int
    handled: int


class MeteredSimulation(Protocol):
    """What the meter uses of its simulation (:class:`motesim.simulation.Simulation` is one): the clock, the bus,
    the medium and its motes by radio index."""

    kernel: "Kernel"
    bus: "EventBus"
    medium: Any

    def mote_at_index(self, index: int) -> MeteredMote: ...

OFF, TX, ON = range(3)


@dataclass(frozen=True, slots=True)
class MoteEnergy:
    """One mote's time in each state (seconds) and energy (joules) from the simulation's start to ``time`` (kernel
    ticks); also the record of the bus topic ``mote.energy``."""

    time: int
    mote: int
    radio_tx: float
    radio_rx: float
    radio_listen: float
    radio_off: float
    cpu_active: float
    cpu_idle: float
    cpu_off: float
    leds: float
    """LED-seconds: the time each LED was lit, summed over the LEDs."""
    sensor_reads: int
    handlers: int
    radio_j: float
    cpu_j: float
    leds_j: float
    sensor_j: float
    joules: float
    """The mote's total: radio, CPU, LEDs and sensors."""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


register_topic("mote.energy", MoteEnergy, "a mote's energy account so far (seconds per state, joules)")


class EnergyMeter:
    """The energy accounts of one simulation's motes (see the module docstring). Made by
    :meth:`Simulation.enable_energy <motesim.simulation.Simulation.enable_energy>`."""

    def __init__(self, sim: MeteredSimulation, platform: Platform) -> None:
        self.sim = sim
        self.platform = platform
        self.lpl: LowPowerListening | None = getattr(sim.medium, "lpl", None)
        self._kernel = sim.kernel
        self._topic = sim.bus.topic("mote.energy", MoteEnergy)
        self.origin = 0
        self._radio_on: list[bool] = []
        self._transmitting: list[bool] = []
        self._n_active: list[int] = []
        self.attach(0)

    def attach(self, count: int) -> None:
        """Start the accounts of ``count`` radios now, every radio and mote off (:meth:`Simulation.start`)."""
        medium = self.sim.medium
        self._radio_on, self._transmitting, self._n_active = medium.radio_on, medium.transmitting, medium.n_active
        now = self.origin = self._kernel.now
        self.state = [OFF] * count
        self.since = [now] * count
        self.totals = [[0, 0, 0, 0] for _ in range(count)]  # tx, rx, listen, off (ticks)
        self.busy_since = [now] * count
        self.period_rx = [0] * count  # receiving in the current on period
        self.period_checks = [0] * count  # LPL: check instants inside audible signals in the current on period
        self.period_last = [-1] * count  # LPL: the last such check instant
        lpl = self.lpl
        self.phase = [0] * count if lpl is None else [
            int(self._kernel.random.once("mote", self.sim.mote_at_index(i).id, "lpl").integers(0, lpl.interval))
            for i in range(count)]
        self.mote_on = [False] * count
        self.mote_since = [now] * count
        self.mote_ticks = [0] * count
        self.led_state = [0] * count
        self.led_since = [now] * count
        self.led_ticks = [0] * count
        self.reads = [0] * count
        for index in range(count):  # a radio already on (rare before the first run)
            self.flip(index)

    # -- the radio (called by the medium) ---------------------------------------------------------------------
    def busy(self, indices: list[int], now: int) -> None:
        """A signal became audible on a quiet channel at each of the radios ``indices`` (one call per frame)."""
        busy_since = self.busy_since
        for index in indices:
            busy_since[index] = now

    def quiet(self, indices: list[int], now: int) -> None:
        """The last audible signal at each of the radios ``indices`` ended (one call per frame that ended)."""
        state = self.state
        if self.lpl is None:  # inlined: a frame on cc2420 ends at some 150 receivers
            busy_since, since, period_rx = self.busy_since, self.since, self.period_rx
            for index in indices:
                if state[index] == ON:
                    busy, on = busy_since[index], since[index]
                    period_rx[index] += now - (busy if busy > on else on)
            return
        for index in indices:
            if state[index] == ON:
                self._close_signal(index, now)

    def _close_signal(self, index: int, now: int) -> None:
        """With low-power listening: the receiving and the checks caught of the signal that ended at ``index``."""
        lpl = self.lpl
        assert lpl is not None
        start = max(self.busy_since[index], self.since[index])
        phase = self.phase[index]
        self.period_rx[index] += lpl.awake(start, now, phase)
        caught = lpl.checks(start, now, phase)
        if caught:
            self.period_checks[index] += caught
            self.period_last[index] = lpl.last_check(now, phase)

    def flip(self, index: int) -> None:
        """Radio ``index``'s power or transmit flag may have changed: account the state it leaves."""
        new = OFF if not self._radio_on[index] else TX if self._transmitting[index] else ON
        old = self.state[index]
        if new == old:
            return
        now = self._kernel.now
        totals = self.totals[index]
        if old == ON:
            rx, listen, sleep = self._on_period(index, now)
            totals[1] += rx
            totals[2] += listen
            totals[3] += sleep
            self.period_rx[index] = self.period_checks[index] = 0
            self.period_last[index] = -1
        else:
            totals[0 if old == TX else 3] += now - self.since[index]
        self.state[index] = new
        self.since[index] = now

    def _on_period(self, index: int, now: int) -> tuple[int, int, int]:
        """Receiving, listening and (LPL) sleeping ticks of radio ``index``'s current on period up to ``now``,
        the open signal included; changes nothing."""
        start = self.since[index]
        rx, checks, last = self.period_rx[index], self.period_checks[index], self.period_last[index]
        open_signal = self._n_active[index] > 0
        lpl = self.lpl
        if lpl is None:
            if open_signal:
                rx += now - max(self.busy_since[index], start)
            return rx, now - start - rx, 0
        phase = self.phase[index]
        if open_signal:
            signal = max(self.busy_since[index], start)
            rx += lpl.awake(signal, now, phase)
            caught = lpl.checks(signal, now, phase)
            if caught:
                checks += caught
                last = lpl.last_check(now, phase)
        free = lpl.checks(start, now, phase) - checks
        listen = free * lpl.check
        final = lpl.last_check(now, phase)
        if free and final >= start and final != last:  # the last check may still be running: cut it at now
            listen -= max(0, final + lpl.check - now)
        return rx, listen, now - start - rx - listen

    def radio_ticks(self, index: int) -> tuple[int, int, int, int]:
        """Radio ``index``'s transmitting, receiving, listening and off ticks up to now."""
        now = self._kernel.now
        tx, rx, listen, off = self.totals[index]
        state = self.state[index]
        if state == ON:
            a, b, c = self._on_period(index, now)
            rx, listen, off = rx + a, listen + b, off + c
        elif state == TX:
            tx += now - self.since[index]
        else:
            off += now - self.since[index]
        return tx, rx, listen, off

    # -- the mote (called by Mote) ----------------------------------------------------------------------------
    def mote_power(self, index: int, on: bool) -> None:
        if on == self.mote_on[index]:
            return
        now = self._kernel.now
        if not on:
            self.mote_ticks[index] += now - self.mote_since[index]
            self.leds(index, 0)
        self.mote_on[index] = on
        self.mote_since[index] = now

    def leds(self, index: int, value: int) -> None:
        now = self._kernel.now
        self.led_ticks[index] += (now - self.led_since[index]) * bin(self.led_state[index] & 7).count("1")
        self.led_state[index] = value if self.mote_on[index] else 0
        self.led_since[index] = now

    def sensor_read(self, index: int) -> None:
        self.reads[index] += 1

    # -- readings ---------------------------------------------------------------------------------------------
    def mote(self, index: int) -> MoteEnergy:
        """Mote ``index``'s (radio index) times and energy up to now."""
        now = self._kernel.now
        p = self.platform
        tick = 1.0 / TICKS_PER_SECOND
        tx, rx, listen, off = (t * tick for t in self.radio_ticks(index))
        powered = self.mote_ticks[index] + (now - self.mote_since[index] if self.mote_on[index] else 0)
        total = (now - self.origin) * tick
        on = powered * tick
        handlers = self.sim.mote_at_index(index).handled
        active = min(on, handlers * p.handler_seconds + (tx + rx if p.cpu_with_radio else 0.0))
        leds = (self.led_ticks[index] + (now - self.led_since[index]) * bin(self.led_state[index] & 7).count("1")) \
            * tick
        volts = p.voltage / 1000.0  # mA x s x V = mJ
        radio_j = volts * (p.radio_tx * tx + p.radio_rx * (rx + listen) + p.radio_off * off)
        cpu_j = volts * (p.cpu_active * active + p.cpu_idle * (on - active))
        leds_j = volts * p.led * leds
        sensor_j = volts * p.sensor_board * on + self.reads[index] * p.sensor_read_mj / 1000.0
        return MoteEnergy(
            time=now, mote=self.sim.mote_at_index(index).id, radio_tx=tx, radio_rx=rx, radio_listen=listen,
            radio_off=off, cpu_active=active, cpu_idle=on - active, cpu_off=total - on, leds=leds,
            sensor_reads=self.reads[index], handlers=handlers, radio_j=radio_j, cpu_j=cpu_j, leds_j=leds_j,
            sensor_j=sensor_j, joules=radio_j + cpu_j + leds_j + sensor_j)

    def motes(self) -> dict[int, MoteEnergy]:
        """Every mote's :class:`MoteEnergy`, by mote id."""
        out = {}
        for index in range(len(self.state)):
            energy = self.mote(index)
            out[energy.mote] = energy
        return out

    def publish(self) -> None:
        """One ``mote.energy`` record per mote, if anyone listens (a mission calls it between its slices)."""
        if not self._topic.active:
            return
        for energy in self.motes().values():
            self._topic.publish(energy)


def energy_columns(energy: dict[int, MoteEnergy], static: list[int] | None = None) -> dict[str, Any]:
    """The energy of a result row: every mote's joules as one ``id=J`` string, the total and the radios' share,
    and (given the static sensors' ids) the static sensors' total, largest, radios' share and listening seconds."""
    row: dict[str, Any] = {
        "energy_j": round(sum(e.joules for e in energy.values()), 6),
        "energy_radio_j": round(sum(e.radio_j for e in energy.values()), 6),
        "energy_per_mote": " ".join(f"{node}={e.joules:.6f}" for node, e in sorted(energy.items())),
    }
    if static is not None:
        values = [energy[node].joules for node in static if node in energy]
        row["static_energy_j"] = round(sum(values), 6)
        row["static_energy_max_j"] = round(max(values), 6) if values else 0.0
        row["static_radio_j"] = round(sum(energy[node].radio_j for node in static if node in energy), 6)
        row["static_listen_s"] = round(sum(energy[node].radio_listen for node in static if node in energy), 6)
    return row

"""Tython's ``comm`` object: TOSSIM's commands (see :mod:`tossim_compat.tython`)."""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING, Any, Callable

from motesim.kernel.core import Priority
from tossim_compat.arguments import ScriptKeyError, ScriptTypeError, ScriptValueError
from tossim_compat._base import TythonError, number, read_variable, to_bytes
from tossim_compat.tython_events import (
    TOSMsg,
    VariableRequestResponse,
    VariableResolveResponse,
    from_tossim,
    to_tossim,
)

if TYPE_CHECKING:
    from motesim.simulation import Simulation
    from tossim_compat.tython import Tython


# -- comm --------------------------------------------------------------------------------------------------------
class Commands:
    """``comm``: TOSSIM's commands (times are TOSSIM ticks; a time in the past means now)."""

    DBG_BOOT, DBG_CLOCK, DBG_TASK, DBG_SCHED, DBG_SENSOR, DBG_LED, DBG_CRYPTO, DBG_ROUTE = (1 << i for i in range(8))
    DBG_AM, DBG_CRC, DBG_PACKET, DBG_ENCODE, DBG_RADIO, DBG_LOG, DBG_ADC, DBG_I2C = (1 << i for i in range(8, 16))
    DBG_UART, DBG_PROG, DBG_SOUNDER, DBG_TIME = (1 << i for i in range(16, 20))
    DBG_SIM, DBG_QUEUE, DBG_SIMRADIO, DBG_HARD, DBG_MEM = (1 << i for i in range(21, 26))
    DBG_USR1, DBG_USR2, DBG_USR3, DBG_TEMP, DBG_ERROR = (1 << i for i in range(27, 32))
    DBG_NONE = 0
    DBG_ALL = ~0

    @staticmethod
    def dbg_mode(channel: str) -> int:
        """The DBG mode bit of a dbg channel: ``DBG_<CHANNEL>`` when that mode exists (``"am"``, ``"usr2"``),
        else DBG_USR1 (an application's own channel)."""
        return int(getattr(Commands, "DBG_" + channel.upper(), Commands.DBG_USR1)) if channel else Commands.DBG_USR1

    def __init__(self, session: Tython) -> None:
        self._t = session
        self.port_names: dict[int, str] = {1: "photo", 2: "temperature"}  # TinyOS 1.x mica ADC ports
        self._vars: list[tuple[int, int, int, str]] = []  # (addr, length, mote, var)
        self._next_addr = 0x1000

    def _when(self, time: float, call: str) -> tuple["Simulation", int]:
        sim = self._t.require(call)
        return sim, max(from_tossim(time, f"{call}: time"), sim.kernel.now)

    def _at(self, time: float, call: str, fn: Callable[[], None]) -> None:
        sim, when = self._when(time, call)
        if when <= sim.kernel.now:
            fn()
        else:
            sim.kernel.schedule_at(when, fn, priority=Priority.HARDWARE)

    def _port(self, port: int | str) -> str:
        if isinstance(port, str):
            return port
        return self.port_names.setdefault(int(port), f"adc{int(port)}")  # the number is taken from now on

    def port_of(self, sensor: str) -> int:
        """The ADC port number of a sensor, as ADCDataReadyEvent's ``get_port()`` gives it: 1 photo, 2 temperature
        (mica), ``adc<N>`` N; any other sensor gets the next free number from 3 on first use (in ``port_names``,
        so ``setADCValue`` takes it back)."""
        for number_, name in self.port_names.items():
            if name == sensor:
                return number_
        if sensor.startswith("adc") and sensor[3:].isdigit():
            return int(sensor[3:])
        number_ = 3
        while number_ in self.port_names:
            number_ += 1
        self.port_names[number_] = sensor
        return number_

    def setADCValue(self, mote_id: int, time: float, port: int | str, value: float) -> None:
        """From TOSSIM time ``time`` on, mote ``mote_id``'s sensor ``port`` reads ``value`` (``port``: a sensor
        name such as ``"temperature"``, or an ADC port number, named by ``comm.port_names`` or ``"adc<port>"``)."""
        mote = self._t.require("comm.setADCValue").mote(mote_id)
        if self._t.adc_random:
            raise TythonError("comm.setADCValue: the network runs TOSSIM's random ADC model (-a=random), which "
                              "ignores set values; load it with -a=generic")
        name = self._port(port)
        value = number(value, "comm.setADCValue: value")

        def apply() -> None:
            reading = float(value)
            mote.sensors[name] = self._t.adc_source(name, lambda _m: reading)
        self.port_of(name)
        self._at(time, "comm.setADCValue", apply)

    def turnMoteOn(self, mote_id: int, time: float) -> None:
        mote = self._t.motes[mote_id]
        self._at(time, "comm.turnMoteOn", mote.turnOn)

    def turnMoteOff(self, mote_id: int, time: float) -> None:
        mote = self._t.motes[mote_id]
        self._at(time, "comm.turnMoteOff", mote.turnOff)

    def setLinkBitErrorProbability(self, src: int, time: float, dest: int, probability: float) -> None:
        """From ``time`` on, the link src -> dest has bit-error rate ``probability``."""
        if not (isinstance(probability, (int, float)) and 0.0 <= probability <= 0.5):
            raise ScriptValueError(f"comm.setLinkBitErrorProbability: the bit-error rate must be in [0, 0.5], got "
                             f"{probability!r}")
        sim = self._t.require("comm.setLinkBitErrorProbability")
        si, di = sim.mote(src).index, sim.mote(dest).index

        def apply() -> None:
            sim.start()
            sim.channel.set_link(si, di, float(probability))
        self._at(time, "comm.setLinkBitErrorProbability", apply)

    def _frame(self, msg: TOSMsg, call: str) -> tuple["Simulation", bytes]:
        """A TOSMsg as a motesim frame (its addr, type and data; the simulation's group; source 0xFFFE, no mote)."""
        from motesim.radio.message import Message

        if not isinstance(msg, TOSMsg):
            raise ScriptTypeError(f"{call}: the message must be a TOSMsg, got {msg!r}")
        sim = self._t.require(call)
        data = msg.dataGet()
        if len(data) > sim.data_length:
            raise ScriptValueError(f"{call}: {len(data)} data bytes exceed TOSH_DATA_LENGTH ({sim.data_length})")
        m = Message(sim.data_length)
        m.set_header(dest=msg.get_addr(), am_type=msg.get_type(), group=sim.am_group, src=0xFFFE)
        m.payload_length = len(data)
        m.payload(len(data))[:] = data
        return sim, m.to_frame()

    def sendRadioMessage(self, mote_id: int, time: float, msg: TOSMsg) -> None:
        """Deliver ``msg`` (a TOSMsg) to mote ``mote_id`` at ``time`` as if it had arrived over the radio."""
        sim, frame = self._frame(msg, "comm.sendRadioMessage")
        mote = sim.mote(mote_id)

        def arrive() -> None:
            handler: Any = mote.radio.on_receive
            if mote.on and mote.radio.on and handler is not None:
                handler(frame, mote.index, 0.0, None)
        self._at(time, "comm.sendRadioMessage", arrive)

    def sendUARTMessage(self, mote_id: int, time: float, msg: TOSMsg) -> None:
        """Deliver ``msg`` (a TOSMsg) to mote ``mote_id`` at ``time`` through its serial port (TOSSIM's
        UARTMsgSendCommand): its receivers for the message's type get it when it is addressed to the mote or
        broadcast (the default), whatever its radio is doing; a mote that is off drops it."""
        from motesim.tos.uart import uart_of

        sim, frame = self._frame(msg, "comm.sendUARTMessage")
        mote = sim.mote(mote_id)

        def arrive() -> None:
            if mote.on and mote.wiring is not None:
                uart_of(mote).receive(frame)
        self._at(time, "comm.sendUARTMessage", arrive)

    def setSimRate(self, rate: float) -> None:
        """Run at ``rate`` times real time (TOSSIM's -l); 0 or None: as fast as possible."""
        if rate is None or rate == 0:
            self._t._rate = None
            return
        if not (isinstance(rate, (int, float)) and rate > 0 and math.isfinite(rate)):
            raise ScriptValueError(f"comm.setSimRate: the rate must be a positive number, got {rate!r}")
        self._t._rate = float(rate)

    def setDBG(self, mask: int) -> None:
        """Which DBG modes reach DebugMsgEvent handlers (an OR of ``comm.DBG_*``; see :meth:`dbg_mode`)."""
        self._t.dbg_mask = int(number(mask, "comm.setDBG: mask")) & ((1 << 64) - 1)

    def setEventMask(self, mask: int) -> None:
        """Deliver only the events whose ``AM_TYPE`` bit is in ``mask`` (SimDriver's own events always)."""
        self._t.event_mask = int(number(mask, "comm.setEventMask: mask")) & 0xFFFF

    def getInterruptID(self) -> int:
        return self._t.interp.getInterruptID()

    def interruptInFuture(self, time: float, ident: int) -> None:
        self._t.interp.interruptInFuture(time, ident)

    def waitUntil(self, time: float) -> None:
        """Block the script until TOSSIM time ``time``, the simulation running meanwhile (see the module doc)."""
        t = self._t
        sim = t.require("comm.waitUntil")
        until = from_tossim(time, "comm.waitUntil: time")
        if t.paused:
            raise TythonError(f"comm.waitUntil({int(time)}): the simulation is paused, so the time would never come "
                              f"(Tython waits forever); call sim.resume() first")
        if until <= sim.kernel.now:
            return
        self.interruptInFuture(to_tossim(until), self.getInterruptID())  # as Tython: handlers see it
        reason = t.advance(until, call="comm.waitUntil")
        if t.interactive and reason != "time":
            print(t.status(reason, "comm.waitUntil"), file=sys.stderr)

    def waitFor(self, ticks: float) -> None:
        """Block the script for ``ticks`` TOSSIM ticks of simulated time."""
        sim = self._t.require("comm.waitFor")
        from_tossim(ticks, "comm.waitFor: duration")
        self.waitUntil(to_tossim(sim.kernel.now) + ticks)

    def resolveVariable(self, mote_id: int, name: str) -> VariableResolveResponse:
        """An address for mote ``mote_id``'s variable ``name`` (motesim gives each variable a region of its own)."""
        sim = self._t.require("comm.resolveVariable")
        mote = sim.mote(mote_id)
        length = len(to_bytes(read_variable(mote, name)))
        for addr, ln, m, var in self._vars:
            if m == mote_id and var == name:
                return VariableResolveResponse(mote_id, to_tossim(sim.kernel.now), addr, ln)
        addr = self._next_addr
        self._next_addr += max(256, length)
        self._vars.append((addr, max(256, length), mote_id, name))
        return VariableResolveResponse(mote_id, to_tossim(sim.kernel.now), addr, length)

    def requestVariable(self, addr: int, length: int) -> VariableRequestResponse:
        sim = self._t.require("comm.requestVariable")
        for base, ln, mote_id, var in self._vars:
            if base <= addr < base + ln:
                data = to_bytes(read_variable(sim.mote(mote_id), var))
                off = addr - base
                return VariableRequestResponse(mote_id, to_tossim(sim.kernel.now), data[off:off + int(length)])
        raise ScriptKeyError(f"comm.requestVariable: address {addr:#x} was not given by comm.resolveVariable")

    def __repr__(self) -> str:
        return "<Tython comm>"


__all__ = ["Commands"]

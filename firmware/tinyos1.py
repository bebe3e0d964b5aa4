"""motesim ports of the TinyOS 1.x applications the tinyos-1.x Tython scripts run (``apps/<Name>``).

Each keeps its TinyOS 1.x component names and variables, so ``motes[i].getInt("Counter$state")`` reads what it did:

* CntToLeds: a 4 Hz Counter shown on the three LEDs. CntToRfm: the Counter sent as an IntMsg (AM type 4: ``val``,
  ``src``, little-endian 16-bit) every tick. CntToLedsAndRfm: both.
* RfmToLeds: received IntMsgs shown on the LEDs.
* SenseToLeds: the photo sensor (ADC port 1, ``"photo"``) read at 2 Hz, its top three bits of a 10-bit reading on
  the LEDs. SenseToRfm: the reading sent as an IntMsg.
* Oscilloscope: the photo sensor read at 8 Hz; every 10 readings go out of the serial port (UARTComm: to
  ``TOS_UART_ADDR``) as an OscopeMsg (AM type 10: ``sourceMoteID``, ``lastSampleNumber``, ``channel`` 1, ``data[10]``,
  little-endian 16-bit), the yellow LED toggling per message and the red one on while a reading is above 0x300; an
  OscopeResetMsg (AM type 32) arriving on the serial port resets the reading counter. The radio stays off.
(Blink is the one Blink, TinyOS 2's :class:`motesim.firmware.tinyos2.BlinkAppC`: three LEDs at 250, 500 and 1000
binary ms, where TinyOS 1.x's BlinkM toggles the red LED once a second.)

And LinkProbe (not a TinyOS 1.x application, not in :data:`APPS`: the collision-free link probe of the TOSSIM 1.x
comparison, ``benchmarks/compare_tossim1.py``, whose nesC twin ``LinkProbeM.nc`` runs on the real TOSSIM 1.x with
the same names): booted at tick i (mote i), every mote runs a periodic timer of 64 binary ms (one slot) and mote i
broadcasts one LinkProbeMsg (AM type 42: ``src``, ``seq``, then ``length - 4`` pattern bytes
``(src + seq + j) & 0xff``, little-endian 16-bit fields) when the timer has fired a number of times congruent to i
modulo the round's 100 slots, unless its previous send is still pending. So in a network of at most 100 motes no
two frames overlap: every loss is the link's own.
"""

from __future__ import annotations

import struct
from typing import Any

from motesim.nesc import SUCCESS, Component, Configuration, Status, Wiring
from motesim.radio.message import AM_BROADCAST_ADDR, Message
from motesim.tos import (
    AMReceiverC,
    AMSend,
    AMSenderC,
    ActiveMessageC,
    Boot,
    Leds,
    LedsC,
    MainC,
    Read,
    Receive,
    SensorC,
    SplitControl,
    Timer,
    TimerMilliC,
    TOS_UART_ADDR,
)

AM_INTMSG = 4
_INTMSG = struct.Struct("<HH")


class Counter(Component):
    """TinyOS 1.x's Counter: ``state`` counts timer ticks (250 ms) and is shown or sent by the wired outputs."""

    Timer: Any

    uses = {"Boot": Boot, "Timer": Timer}

    def __init__(self, mote: Any, period_ms: int = 250) -> None:
        super().__init__(mote)
        self.state = 0
        self.period_ms = period_ms
        self.outputs: list[Any] = []

    def Boot_booted(self) -> None:
        self.Timer.startPeriodic(self.period_ms)

    def Timer_fired(self) -> None:
        self.state = (self.state + 1) & 0xFFFF
        self.mote.set_state("counter", self.state)
        for output in self.outputs:
            output(self.state)


class IntToLeds(Component):
    """Shows the low three bits of a value on LEDs 0..2."""

    Leds: Any

    uses = {"Leds": Leds}

    def output(self, value: int) -> None:
        self.Leds.set(value & 0x7)


class IntToRfm(Component):
    """Broadcasts a value as an IntMsg (``val``, ``src``); a value arriving while a send is pending is dropped."""

    RadioControl: Any
    AMSend: Any

    uses = {"RadioControl": SplitControl, "AMSend": AMSend, "Boot": Boot}

    def __init__(self, mote: Any) -> None:
        super().__init__(mote)
        self.pending = False
        self._msg = Message(mote.sim.data_length)

    def Boot_booted(self) -> None:
        self.RadioControl.start()

    def RadioControl_startDone(self, error: Status) -> None:
        if error != SUCCESS:
            self.RadioControl.start()

    def RadioControl_stopDone(self, error: Status) -> None:
        pass

    def output(self, value: int) -> None:
        if self.pending:
            return
        _INTMSG.pack_into(self.AMSend.getPayload(self._msg, _INTMSG.size), 0, value & 0xFFFF, self.mote.id & 0xFFFF)
        self.pending = self.AMSend.send(AM_BROADCAST_ADDR, self._msg, _INTMSG.size) == SUCCESS

    def AMSend_sendDone(self, msg: Message, error: Status) -> None:
        self.pending = False


class RfmToIntM(Component):
    """Receives IntMsgs and shows their value on the LEDs."""

    RadioControl: Any
    Leds: Any

    uses = {"Boot": Boot, "RadioControl": SplitControl, "Receive": Receive, "Leds": Leds}

    def __init__(self, mote: Any) -> None:
        super().__init__(mote)
        self.last = 0

    def Boot_booted(self) -> None:
        self.RadioControl.start()

    def RadioControl_startDone(self, error: Status) -> None:
        if error != SUCCESS:
            self.RadioControl.start()

    def RadioControl_stopDone(self, error: Status) -> None:
        pass

    def Receive_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        if length >= 2:
            self.last = int.from_bytes(bytes(payload[:2]), "little")
            self.Leds.set(self.last & 0x7)
        return msg


class _Sampler(Component):
    """Reads its ADC every ``period_ms`` binary ms from boot; :meth:`sampled` gets each successful reading."""

    Timer: Any
    ADC: Any

    uses = {"Boot": Boot, "Timer": Timer, "ADC": Read}
    period_ms = 500

    def Boot_booted(self) -> None:
        self.Timer.startPeriodic(self.period_ms)

    def Timer_fired(self) -> None:
        self.ADC.read()

    def ADC_readDone(self, error: Status, value: float | None) -> None:
        if error == SUCCESS and value is not None:
            self.sampled(int(value))

    def sampled(self, value: int) -> None:
        raise NotImplementedError


class SenseM(_Sampler):
    """Reads the photo sensor every 500 ms; the outputs get the reading (0..1023) scaled by ``shift``."""

    def __init__(self, mote: Any, shift: int = 7) -> None:
        super().__init__(mote)
        self.shift = shift
        self.value = 0
        self.outputs: list[Any] = []

    def sampled(self, value: int) -> None:
        self.value = value & 0x3FF
        for output in self.outputs:
            output(self.value >> self.shift)


AM_OSCOPEMSG = 10
AM_OSCOPERESETMSG = 32
OSCOPE_BUFFER_SIZE = 10
_OSCOPE_HEAD = struct.Struct("<HHH")


class OscilloscopeM(_Sampler):
    """TinyOS 1.x's OscilloscopeM: photo readings in double-buffered OscopeMsgs sent to the UART (see above)."""

    Leds: Any
    DataMsg: Any

    uses = {**_Sampler.uses, "Leds": Leds, "DataMsg": AMSend, "ResetCounterMsg": Receive}
    period_ms = 125

    def __init__(self, mote: Any) -> None:
        super().__init__(mote)
        self.packetReadingNumber = 0
        self.readingNumber = 0
        self.currentMsg = 0
        self.msg = [Message(mote.sim.data_length), Message(mote.sim.data_length)]

    def sampled(self, value: int) -> None:
        data = value & 0xFFFF
        if self.packetReadingNumber < OSCOPE_BUFFER_SIZE:
            payload = self.DataMsg.getPayload(self.msg[self.currentMsg], _OSCOPE_HEAD.size + 2 * OSCOPE_BUFFER_SIZE)
            struct.pack_into("<H", payload, _OSCOPE_HEAD.size + 2 * self.packetReadingNumber, data)
        self.packetReadingNumber += 1
        self.readingNumber = (self.readingNumber + 1) & 0xFFFF
        if self.packetReadingNumber == OSCOPE_BUFFER_SIZE:
            self.post(self._data_task)
        if data > 0x0300:
            self.Leds.led0On()
        else:
            self.Leds.led0Off()

    def _data_task(self) -> None:
        msg = self.msg[self.currentMsg]
        length = _OSCOPE_HEAD.size + 2 * OSCOPE_BUFFER_SIZE
        self.packetReadingNumber = 0
        _OSCOPE_HEAD.pack_into(self.DataMsg.getPayload(msg, length), 0, self.mote.id & 0xFFFF, self.readingNumber, 1)
        if self.DataMsg.send(TOS_UART_ADDR, msg, length) == SUCCESS:
            self.currentMsg ^= 1
            self.Leds.led2Toggle()

    def DataMsg_sendDone(self, msg: Message, error: Status) -> None:
        pass

    def ResetCounterMsg_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        self.readingNumber = 0
        return msg


class OscilloscopeAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        app = w.new(OscilloscopeM)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.Timer, w.new(TimerMilliC).Timer)
        w.connect(app.ADC, w.new(SensorC, "photo").Read)
        w.connect(app.Leds, w.singleton(LedsC).Leds)
        w.connect(app.DataMsg, w.new(AMSenderC, AM_OSCOPEMSG).AMSend)
        w.connect(app.ResetCounterMsg, w.new(AMReceiverC, AM_OSCOPERESETMSG).Receive)


def _counter(w: Wiring) -> Counter:
    counter = w.new(Counter)
    w.connect(counter.Boot, w.singleton(MainC).Boot)
    w.connect(counter.Timer, w.new(TimerMilliC).Timer)
    return counter


def _leds(w: Wiring) -> IntToLeds:
    leds = w.new(IntToLeds)
    w.connect(leds.Leds, w.singleton(LedsC).Leds)
    return leds


def _rfm(w: Wiring) -> IntToRfm:
    rfm = w.new(IntToRfm)
    w.connect(rfm.Boot, w.singleton(MainC).Boot)
    w.connect(rfm.RadioControl, w.singleton(ActiveMessageC).SplitControl)
    w.connect(rfm.AMSend, w.new(AMSenderC, AM_INTMSG).AMSend)
    return rfm


def _sense(w: Wiring, shift: int) -> SenseM:
    sense = w.new(SenseM, shift=shift)
    w.connect(sense.Boot, w.singleton(MainC).Boot)
    w.connect(sense.Timer, w.new(TimerMilliC).Timer)
    w.connect(sense.ADC, w.new(SensorC, "photo").Read)
    return sense


class CntToLedsAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        _counter(w).outputs.append(_leds(w).output)


class CntToRfmAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        _counter(w).outputs.append(_rfm(w).output)


class CntToLedsAndRfmAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        counter = _counter(w)
        counter.outputs += [_leds(w).output, _rfm(w).output]


class RfmToLedsAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        app = w.new(RfmToIntM)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.RadioControl, w.singleton(ActiveMessageC).SplitControl)
        w.connect(app.Receive, w.new(AMReceiverC, AM_INTMSG).Receive)
        w.connect(app.Leds, w.singleton(LedsC).Leds)


class SenseToLedsAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        _sense(w, 7).outputs.append(_leds(w).output)


class SenseToRfmAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        _sense(w, 0).outputs.append(_rfm(w).output)


# -- LinkProbe ---------------------------------------------------------------------------------------------------
AM_LINKPROBEMSG = 42
LINKPROBE_PERIOD = 64
LINKPROBE_SLOTS = 100
_LINKPROBE_HEAD = struct.Struct("<HH")


class LinkProbeM(Component):
    """The probe's module: ``fires`` counts timer slots, ``seq`` the frames sent."""

    Timer: Any
    SendMsg: Any
    CommControl: Any

    uses = {"Boot": Boot, "Timer": Timer, "SendMsg": AMSend, "CommControl": SplitControl}

    def __init__(self, mote: Any, length: int = 4) -> None:
        super().__init__(mote)
        if not 4 <= length <= mote.sim.data_length:
            raise ValueError(f"LinkProbe: payload length must be 4..{mote.sim.data_length}, got {length!r}")
        self.length = length
        self.fires = 0
        self.seq = 0
        self.pending = False
        self._msg = Message(mote.sim.data_length)

    def Boot_booted(self) -> None:
        self.CommControl.start()
        self.Timer.startPeriodic(LINKPROBE_PERIOD)

    def CommControl_startDone(self, error: Status) -> None:
        pass

    def CommControl_stopDone(self, error: Status) -> None:
        pass

    def Timer_fired(self) -> None:
        self.fires = (self.fires + 1) & 0xFFFF
        if self.fires % LINKPROBE_SLOTS != self.mote.id % LINKPROBE_SLOTS or self.pending:
            return
        payload = self.SendMsg.getPayload(self._msg, self.length)
        src = self.mote.id & 0xFFFF
        _LINKPROBE_HEAD.pack_into(payload, 0, src, self.seq)
        for j in range(self.length - 4):
            payload[4 + j] = (src + self.seq + j) & 0xFF
        if self.SendMsg.send(AM_BROADCAST_ADDR, self._msg, self.length) == SUCCESS:
            self.pending = True
            self.seq = (self.seq + 1) & 0xFFFF

    def SendMsg_sendDone(self, msg: Message, error: Status) -> None:
        self.pending = False


class LinkProbeAppC(Configuration):
    """LinkProbe with a ``length``-byte payload (4 by default, as CntToLedsAndRfm's IntMsg)."""

    def __init__(self, length: int = 4) -> None:
        super().__init__(length=length)

    def wire(self, w: Wiring) -> None:
        app = w.new(LinkProbeM, length=self.params["length"])
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.Timer, w.new(TimerMilliC).Timer)
        w.connect(app.CommControl, w.singleton(ActiveMessageC).SplitControl)
        w.connect(app.SendMsg, w.new(AMSenderC, AM_LINKPROBEMSG).AMSend)


APPS: dict[str, type[Configuration]] = {
    "CntToLeds": CntToLedsAppC, "CntToRfm": CntToRfmAppC, "CntToLedsAndRfm": CntToLedsAndRfmAppC,
    "RfmToLeds": RfmToLedsAppC, "SenseToLeds": SenseToLedsAppC, "SenseToRfm": SenseToRfmAppC,
    "Oscilloscope": OscilloscopeAppC,
}

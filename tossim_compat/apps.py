"""motesim ports of the TinyOS 1.x applications the tinyos-1.x Tython scripts run (``apps/<Name>``).

Each keeps its TinyOS 1.x component names and variables, so ``motes[i].getInt("Counter$state")`` reads what it did:

* CntToLeds: a 4 Hz Counter shown on the three LEDs. CntToRfm: the Counter sent as an IntMsg (AM type 4: ``val``,
  ``src``, little-endian 16-bit) every tick. CntToLedsAndRfm: both.
* RfmToLeds: received IntMsgs shown on the LEDs.
* SenseToLeds: the photo sensor (ADC port 1, ``"photo"``) read at 2 Hz, its top three bits of a 10-bit reading on
  the LEDs. SenseToRfm: the reading sent as an IntMsg.
(Blink is :class:`motesim.firmware.blink.BlinkAppC`.)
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


class SenseM(Component):
    """Reads the photo sensor every 500 ms; the outputs get the reading (0..1023) scaled by ``shift``."""

    Timer: Any
    ADC: Any

    uses = {"Boot": Boot, "Timer": Timer, "ADC": Read}

    def __init__(self, mote: Any, shift: int = 7) -> None:
        super().__init__(mote)
        self.shift = shift
        self.value = 0
        self.outputs: list[Any] = []

    def Boot_booted(self) -> None:
        self.Timer.startPeriodic(500)

    def Timer_fired(self) -> None:
        self.ADC.read()

    def ADC_readDone(self, error: Status, value: float | None) -> None:
        if error != SUCCESS or value is None:
            return
        self.value = int(value) & 0x3FF
        for output in self.outputs:
            output(self.value >> self.shift)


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


APPS: dict[str, type[Configuration]] = {
    "CntToLeds": CntToLedsAppC, "CntToRfm": CntToRfmAppC, "CntToLedsAndRfm": CntToLedsAndRfmAppC,
    "RfmToLeds": RfmToLedsAppC, "SenseToLeds": SenseToLedsAppC, "SenseToRfm": SenseToRfmAppC,
}

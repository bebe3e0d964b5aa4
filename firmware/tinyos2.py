"""tinyos-main's applications ported as configurations: Blink, RadioCountToLeds, the tutorial's BlinkToRadio, and
``apps/tests/TestSimComm`` (the radio model's hidden-terminal test, which prints each reception's strength).

Same timers (TMilli is binary: ``startPeriodic(250)`` is 250/1024 s), the same AM types and nx (big-endian)
payloads, and the same ``dbg`` strings on the same channels as the nesC sources at tinyos-main c4fcab7
(``apps/Blink/BlinkC.nc``, ``apps/RadioCountToLeds/RadioCountToLedsC.nc``,
``apps/tutorials/BlinkToRadio/BlinkToRadioC.nc``, ``apps/tests/TestSimComm/TestCommC.nc``). Component state a TOSSIM script reads with
``getVariable("RadioCountToLedsC.counter")`` is the component's attribute of that name.
"""

from __future__ import annotations

import struct
from typing import Any

from motesim.kernel.clock import format_time
from motesim.nesc import SUCCESS, Component, Configuration, Status, Wiring
from motesim.radio.message import AM_BROADCAST_ADDR, Message
from motesim.radio.tossim2.packet import TossimActiveMessageC, TossimPacket
from motesim.tos import (AMPacket, AMReceiverC, AMSend, AMSenderC, ActiveMessageC, Boot, Leds, LedsC, MainC,
                         PacketAcknowledgements, Random, RandomC, Receive, SplitControl, Timer, TimerMilliC)

AM_RADIO_COUNT_MSG = 6
AM_BLINKTORADIO = 6
AM_TEST = 133
TIMER_PERIOD_MILLI = 250
_U16 = struct.Struct(">H")        # nx_uint16_t
_BLINK_TO_RADIO = struct.Struct(">HH")  # nodeid, counter


class LedsP(LedsC):
    """tos/system/LedsP.nc: the three LEDs, with its dbg line on channel LedsC after every change
    ("LEDS: Led0 on.")."""

    def _show(self, n: int) -> None:
        mote = self.mote
        if not mote.dbg_wanted("LedsC"):
            return  # nobody listens: skip formatting the line
        mote.dbg("LedsC", f"LEDS: Led{n} {'on' if self.mote.leds >> n & 1 else 'off'}.\n")

    def Leds_led0On(self) -> None: super().Leds_led0On(); self._show(0)  # noqa: E702
    def Leds_led0Off(self) -> None: super().Leds_led0Off(); self._show(0)  # noqa: E702
    def Leds_led0Toggle(self) -> None: super().Leds_led0Toggle(); self._show(0)  # noqa: E702
    def Leds_led1On(self) -> None: super().Leds_led1On(); self._show(1)  # noqa: E702
    def Leds_led1Off(self) -> None: super().Leds_led1Off(); self._show(1)  # noqa: E702
    def Leds_led1Toggle(self) -> None: super().Leds_led1Toggle(); self._show(1)  # noqa: E702
    def Leds_led2On(self) -> None: super().Leds_led2On(); self._show(2)  # noqa: E702
    def Leds_led2Off(self) -> None: super().Leds_led2Off(); self._show(2)  # noqa: E702
    def Leds_led2Toggle(self) -> None: super().Leds_led2Toggle(); self._show(2)  # noqa: E702

    def Leds_set(self, value: int) -> None:
        for n in range(3):
            on = bool(int(value) >> n & 1)
            getattr(self, f"Leds_led{n}{'On' if on else 'Off'}")()


def _set_leds(leds: Any, value: int) -> None:
    (leds.led0On if value & 1 else leds.led0Off)()
    (leds.led1On if value & 2 else leds.led1Off)()
    (leds.led2On if value & 4 else leds.led2Off)()


class BlinkC(Component):
    """apps/Blink: timers at 250, 500 and 1000 binary ms toggle LEDs 0, 1 and 2."""

    uses = {"Boot": Boot, "Timer0": Timer, "Timer1": Timer, "Timer2": Timer, "Leds": Leds}

    def Boot_booted(self) -> None:
        self.Timer0.startPeriodic(250)
        self.Timer1.startPeriodic(500)
        self.Timer2.startPeriodic(1000)

    def Timer0_fired(self) -> None:
        self.mote.dbg("BlinkC", f"Timer 0 fired @ {format_time(self.mote.kernel.now)}.\n")
        self.Leds.led0Toggle()

    def Timer1_fired(self) -> None:
        self.mote.dbg("BlinkC", f"Timer 1 fired @ {format_time(self.mote.kernel.now)} \n")
        self.Leds.led1Toggle()

    def Timer2_fired(self) -> None:
        self.mote.dbg("BlinkC", f"Timer 2 fired @ {format_time(self.mote.kernel.now)}.\n")
        self.Leds.led2Toggle()


class BlinkAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        app = w.new(BlinkC)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        for name in ("Timer0", "Timer1", "Timer2"):
            w.connect(app.port(name), w.new(TimerMilliC).Timer)
        w.connect(app.Leds, w.singleton(LedsP).Leds)


class RadioCountToLedsC(Component):
    """apps/RadioCountToLeds: every 250 binary ms count up and broadcast the counter; show received counters."""

    uses = {"Boot": Boot, "AMControl": SplitControl, "AMSend": AMSend, "Receive": Receive,
            "MilliTimer": Timer, "Leds": Leds}
    nesc_variables = {"locked": "unsigned char", "counter": "unsigned short", "packet": "unknown"}

    def __init__(self, mote, label: str | None = None) -> None:  # type: ignore[no-untyped-def]
        super().__init__(mote, label)
        self.packet = Message(mote.sim.data_length)
        self.locked = False
        self.counter = 0

    def Boot_booted(self) -> None:
        self.AMControl.start()

    def AMControl_startDone(self, err: Status) -> None:
        if err == SUCCESS:
            self.MilliTimer.startPeriodic(250)
        else:
            self.AMControl.start()

    def AMControl_stopDone(self, err: Status) -> None:
        pass

    def MilliTimer_fired(self) -> None:
        self.counter = (self.counter + 1) & 0xFFFF
        self.mote.dbg("RadioCountToLedsC", f"RadioCountToLedsC: timer fired, counter is {self.counter}.\n")
        if self.locked:
            return
        payload = self.AMSend.getPayload(self.packet, 2)
        if payload is None:
            return
        _U16.pack_into(payload, 0, self.counter)
        if self.AMSend.send(AM_BROADCAST_ADDR, self.packet, 2) == SUCCESS:
            self.mote.dbg("RadioCountToLedsC", "RadioCountToLedsC: packet sent.\n")
            self.locked = True

    def Receive_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        self.mote.dbg("RadioCountToLedsC", f"Received packet of length {length}.\n")
        if length != 2:
            return msg
        _set_leds(self.Leds, _U16.unpack_from(payload)[0])
        return msg

    def AMSend_sendDone(self, msg: Message, error: Status) -> None:
        if msg is self.packet:
            self.locked = False


class RadioCountToLedsAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        app = w.new(RadioCountToLedsC)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.AMControl, w.singleton(ActiveMessageC).SplitControl)
        w.connect(app.AMSend, w.new(AMSenderC, AM_RADIO_COUNT_MSG).AMSend)
        w.connect(app.Receive, w.new(AMReceiverC, AM_RADIO_COUNT_MSG).Receive)
        w.connect(app.MilliTimer, w.new(TimerMilliC).Timer)
        w.connect(app.Leds, w.singleton(LedsP).Leds)


class BlinkToRadioC(Component):
    """apps/tutorials/BlinkToRadio: broadcast (node id, counter) every 250 binary ms; show received counters."""

    uses = {"Boot": Boot, "AMControl": SplitControl, "AMSend": AMSend, "Receive": Receive, "Timer0": Timer,
            "Leds": Leds}
    nesc_variables = {"busy": "unsigned char", "counter": "unsigned short", "pkt": "unknown"}

    def __init__(self, mote, label: str | None = None) -> None:  # type: ignore[no-untyped-def]
        super().__init__(mote, label)
        self.pkt = Message(mote.sim.data_length)
        self.busy = False
        self.counter = 0

    def Boot_booted(self) -> None:
        self.AMControl.start()

    def AMControl_startDone(self, err: Status) -> None:
        if err == SUCCESS:
            self.Timer0.startPeriodic(TIMER_PERIOD_MILLI)
        else:
            self.AMControl.start()

    def AMControl_stopDone(self, err: Status) -> None:
        pass

    def Timer0_fired(self) -> None:
        self.counter = (self.counter + 1) & 0xFFFF
        if self.busy:
            return
        payload = self.AMSend.getPayload(self.pkt, _BLINK_TO_RADIO.size)
        if payload is None:
            return
        _BLINK_TO_RADIO.pack_into(payload, 0, self.mote.id & 0xFFFF, self.counter)
        if self.AMSend.send(AM_BROADCAST_ADDR, self.pkt, _BLINK_TO_RADIO.size) == SUCCESS:
            self.busy = True

    def AMSend_sendDone(self, msg: Message, err: Status) -> None:
        if msg is self.pkt:
            self.busy = False

    def Receive_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        if length == _BLINK_TO_RADIO.size:
            _set_leds(self.Leds, _BLINK_TO_RADIO.unpack_from(payload)[1])
        return msg


class BlinkToRadioAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        app = w.new(BlinkToRadioC)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.AMControl, w.singleton(ActiveMessageC).SplitControl)
        w.connect(app.AMSend, w.new(AMSenderC, AM_BLINKTORADIO).AMSend)
        w.connect(app.Receive, w.new(AMReceiverC, AM_BLINKTORADIO).Receive)
        w.connect(app.Timer0, w.new(TimerMilliC).Timer)
        w.connect(app.Leds, w.singleton(LedsP).Leds)


class TestCommC(Component):
    """apps/tests/TestSimComm: motes 1 and 3 send to mote 2 every 128 binary ms with an ack request; every
    reception prints its source and TossimPacket strength on channel TestComm."""

    uses = {"Boot": Boot, "Timer": Timer, "Receive": Receive, "AMSend": AMSend, "Random": Random,
            "SplitControl": SplitControl, "AMPacket": AMPacket, "PacketAcknowledgements": PacketAcknowledgements,
            "TossimPacket": TossimPacket}
    nesc_variables = {"packet": "unknown", "busy": "unsigned char"}

    def __init__(self, mote, label: str | None = None) -> None:  # type: ignore[no-untyped-def]
        super().__init__(mote, label)
        self.packet = Message(mote.sim.data_length)
        self.busy = False

    def _now(self) -> str:
        return format_time(self.mote.kernel.now)

    def Boot_booted(self) -> None:
        self.mote.dbg("TestComm", f"Booted @ {self._now()}.\n")
        self.SplitControl.start()

    def SplitControl_startDone(self, err: Status) -> None:
        if self.mote.id in (1, 3):
            self.Timer.startPeriodic(128)

    def SplitControl_stopDone(self, err: Status) -> None:
        pass

    def Timer_fired(self) -> None:
        if self.busy:
            self.mote.dbg("TestComm", f"Send when busy at @ {self._now()}\n")
            return
        self.PacketAcknowledgements.requestAck(self.packet)
        if self.AMSend.send(2, self.packet, self.AMSend.maxPayloadLength()) == SUCCESS:
            self.mote.dbg("TestComm", f"Send succeeded @ {self._now()}\n")
            self.busy = True
        else:
            self.mote.dbg("TestComm", f"Send failed at @ {self._now()}\n")

    def AMSend_sendDone(self, msg: Message, error: Status) -> None:
        acked = "ACK" if self.PacketAcknowledgements.wasAcked(msg) else "NOACK"
        self.mote.dbg("TestComm", f"Send completed with {acked} @ {self._now()}\n")
        self.busy = False

    def Receive_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        self.mote.dbg("TestComm", f"Received message from {self.AMPacket.source(msg)} @ {self._now()} with "
                                  f"strength {self.TossimPacket.strength(msg)}\n")
        return msg


class TestCommAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        app = w.new(TestCommC)
        sender = w.new(AMSenderC, AM_TEST)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.SplitControl, w.singleton(ActiveMessageC).SplitControl)
        w.connect(app.Timer, w.new(TimerMilliC).Timer)
        w.connect(app.AMSend, sender.AMSend)
        w.connect(app.Receive, w.new(AMReceiverC, AM_TEST).Receive)
        w.connect(app.Random, w.singleton(RandomC).Random)
        w.connect(app.AMPacket, sender.AMPacket)
        w.connect(app.PacketAcknowledgements, sender.Acks)
        w.connect(app.TossimPacket, w.singleton(TossimActiveMessageC).TossimPacket)


APPS: dict[str, type[Configuration]] = {
    "Blink": BlinkAppC,
    "RadioCountToLeds": RadioCountToLedsAppC,
    "BlinkToRadio": BlinkToRadioAppC,
    "TestSimComm": TestCommAppC,
}

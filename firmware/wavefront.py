"""The paper's distributed wavefront (Table I) written directly as components, with Table II's Pull as an option.

Behaviour, rule by rule:

* Impassable: while the ``vicinity`` sensor reads impassable (non-zero) the mote ignores everything.
* Initiate: the ``owner`` external event makes the mote send hop count -1 to itself (loopback).
* Ignore: a received count no more than one hop from mine does nothing.
* Push: a received count ``h <= mine - 2`` makes ``mine := h + 1``, remembers the sender as parent and starts
  Propagate.
* Pull (``pull=True``): a received count ``h >= mine + 2`` starts Propagate.
* Propagate: wait a backoff (half of the window plus a jitter in [0, window/2)), broadcast my count, wait another
  backoff, broadcast it again. Activating Propagate while it runs restarts it (a nesC one-shot timer restart).

Messages are AM type :data:`AM_HOPCOUNT` with a 2-byte little-endian signed payload; INFINITY is 0x7FFF.
"""

from __future__ import annotations

import struct

from motesim.mote import Mote
from motesim.nesc import SUCCESS, Component, Configuration, Status, Wiring
from motesim.radio.message import AM_BROADCAST_ADDR, Message
from motesim.tos import (
    AMReceiverC,
    AMSend,
    AMSenderC,
    ActiveMessageC,
    Boot,
    ExternalEventC,
    Leds,
    LedsC,
    MainC,
    Notify,
    Read,
    Receive,
    SensorC,
    SplitControl,
    Timer,
    TimerMilliC,
)

AM_HOPCOUNT = 0x21
INFINITY = 0x7FFF
_HOPCOUNT = struct.Struct("<h")


class FloodC(Component):
    uses = {"Boot": Boot, "RadioControl": SplitControl, "AMSend": AMSend, "Receive": Receive, "Timer": Timer,
            "Leds": Leds, "Owner": Notify, "Vicinity": Read}

    def __init__(self, mote: Mote, window_ms: int = 128, pull: bool = False) -> None:
        super().__init__(mote)
        self.window_ms = window_ms
        self.pull = pull
        self.hopcount = INFINITY
        self.parent: int | None = None
        self.impassable = False
        self._sends_left = 0
        self._msg = Message(mote.sim.data_length)
        self._busy = False
        self._rng = mote.rng("app")

    # boot and radio
    def Boot_booted(self) -> None:
        self.mote.set_state("hopcount", INFINITY)
        self.RadioControl.start()
        self.Vicinity.read()

    def RadioControl_startDone(self, error: Status) -> None:
        if error != SUCCESS:
            self.RadioControl.start()

    def RadioControl_stopDone(self, error: Status) -> None:
        pass

    def Vicinity_readDone(self, error: Status, value: float) -> None:
        self.impassable = error == SUCCESS and bool(value)

    # the rules
    def Owner_notify(self, value: object) -> None:
        if self.impassable:
            return
        self._send(self.mote.id, -1)

    def Receive_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        if self.impassable or length < 2:
            return msg
        (h,) = _HOPCOUNT.unpack_from(payload)
        if h < 0 and msg.src != self.mote.id:  # only the owner's loop-back carries -1; the CRC let a bad frame by
            self.mote.reject(f"hopcount from {msg.src}: {h} is negative")
            return msg
        mine = self.hopcount
        if h <= mine - 2:
            self.hopcount = h + 1
            self.parent = msg.src if msg.src != self.mote.id else None
            self.mote.set_state("hopcount", self.hopcount, self.parent)
            self.Leds.set(self.hopcount & 0x7)
            self._propagate()
        elif self.pull and h >= mine + 2 and mine != INFINITY:
            self._propagate()
        return msg

    def _propagate(self) -> None:
        self._sends_left = 2
        self.Timer.startOneShot(self._backoff())

    def _backoff(self) -> int:
        half = self.window_ms // 2
        return half + int(self._rng.integers(0, max(1, half)))

    def Timer_fired(self) -> None:
        if self._sends_left <= 0:
            return
        if self._busy:
            self.Timer.startOneShot(self._backoff())
            return
        if self._send(AM_BROADCAST_ADDR, self.hopcount) == SUCCESS:
            self._sends_left -= 1
        if self._sends_left > 0:
            self.Timer.startOneShot(self._backoff())

    def _send(self, dest: int, value: int) -> Status:
        if self._busy:
            return Status.EBUSY
        _HOPCOUNT.pack_into(self.AMSend.getPayload(self._msg, 2), 0, value)
        status = self.AMSend.send(dest, self._msg, 2)
        self._busy = status == SUCCESS
        return status

    def AMSend_sendDone(self, msg: Message, error: Status) -> None:
        self._busy = False


class FloodAppC(Configuration):
    """The hand-written flood: ``FloodAppC(window_ms=128, pull=False)``."""

    def wire(self, w: Wiring) -> None:
        app = w.new(FloodC, **self.params)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.RadioControl, w.singleton(ActiveMessageC).SplitControl)
        w.connect(app.AMSend, w.new(AMSenderC, AM_HOPCOUNT).AMSend)
        w.connect(app.Receive, w.new(AMReceiverC, AM_HOPCOUNT).Receive)
        w.connect(app.Timer, w.new(TimerMilliC).Timer)
        w.connect(app.Leds, w.singleton(LedsC).Leds)
        w.connect(app.Owner, w.new(ExternalEventC, "owner").Notify)
        w.connect(app.Vicinity, w.new(SensorC, "impassable").Read)

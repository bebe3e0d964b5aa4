"""The mote's serial port (UART), as TinyOS 1.x's GenericComm uses it on the pc platform (TOSSIM 1.x).

In TinyOS 1.x an active message addressed to ``TOS_UART_ADDR`` (0x007E) does not go on the air: AMStandard's send
task hands it to the UART (``UARTFramedPacket``), and everything that arrives on the serial line is dispatched to
the same ``ReceiveMsg[type]`` handlers as radio messages (after AMStandard's filter: addressed to the mote or
broadcast; a serial cable is no shared medium, so the group is set to the mote's own). motesim's
:class:`~motesim.tos.am.ActiveMessageC` does the same with :class:`UARTC`, the mote's one serial port:

* ``send(sender, msg)``: the frame goes out at once (``uart.tx`` is published, which Tython reports as a
  UARTMsgSentEvent, as TOSSIM's ``TOSH_uart_send`` does) and ``sendDone(SUCCESS)`` is signalled to the sender from
  a task :data:`UART_SEND_DELAY` later (TOSSIM's 1600 ticks of 4 MHz, 0.4 ms). Frames queue in FIFO order, one on
  the line at a time. The port works whether the radio is on or off, but not on a mote without power (a power
  cycle drops what was queued, with the rest of the mote's state).
* ``receive(frame)``: a frame arriving on the serial line (``uart.rx``; Tython's ``comm.sendUARTMessage``).

Firmware in TinyOS 2's style wires the serial stack explicitly instead (TEP 113's names): ``SerialAMSenderC(am_type)``
provides ``AMSend`` over the UART whatever the address (one message outstanding, EBUSY for a second, ESIZE for too
long), ``SerialAMReceiverC(am_type)`` provides ``Receive`` for every frame of that type arriving on the serial line
(the serial stack does not filter by address).

The UART is created on first use, so a firmware that never touches it has none (and nothing of a radio run
changes).
"""

from __future__ import annotations

from collections import deque
from typing import Any

from motesim.events import UartMsg
from motesim.kernel.clock import seconds_to_ticks
from motesim.kernel.core import Priority
from motesim.nesc import EBUSY, EINVAL, ESIZE, FAIL, SUCCESS, Component, ComponentMote, Status
from motesim.radio.message import AM_BROADCAST_ADDR, HEADER_LENGTH, Message
from motesim.tos.interfaces import AMSend, Receive


TOS_UART_ADDR = 0x007E
"""TinyOS 1.x's ``TOS_UART_ADDR`` (tos/types/AM.h): an active message sent to it goes out of the serial port."""

UART_SEND_DELAY = seconds_to_ticks(1600 / 4_000_000)
"""Kernel ticks from a UART send to its sendDone: TOSSIM 1.x's ``UART_SEND_DELAY``, 1600 ticks of its 4 MHz clock."""


class SerialDispatch:
    """Mixed into the component that hands frames from the serial line to the mote's AM receivers
    (:class:`~motesim.tos.am.ActiveMessageC`): the UART finds it among the mote's components."""

    def serial_receive(self, frame: bytes) -> None:
        raise NotImplementedError


class UARTC(Component):
    """The mote's serial port (singleton): FIFO send with a fixed per-frame delay, and receive into the AM layer."""

    def __init__(self, mote: ComponentMote, label: str | None = None) -> None:
        super().__init__(mote, label)
        self._queue: deque[tuple[Any, Message]] = deque()
        self._receivers: dict[int, list[Any]] = {}
        bus = mote.kernel.bus
        self._tx = bus.topic("uart.tx", UartMsg)
        self._rx = bus.topic("uart.rx", UartMsg)

    def send(self, sender: Any, msg: Message) -> Status:
        """Send a stamped message; ``sender.send_done(msg, SUCCESS)`` follows. Always SUCCESS: the queue is the
        senders' (each AMSenderC has one message outstanding)."""
        self._queue.append((sender, msg))
        if len(self._queue) == 1:
            self._start()
        return SUCCESS

    def _start(self) -> None:
        _, msg = self._queue[0]
        if self._tx.active:
            self._tx.publish(UartMsg(self.mote.kernel.now, self.mote.id, msg.dest, msg.am_type, msg.group,
                                     msg.payload_bytes()))
        self.mote.schedule(UART_SEND_DELAY, self._done, priority=Priority.TASK)

    def _done(self) -> None:
        sender, msg = self._queue.popleft()
        if self._queue:
            self._start()
        sender.send_done(msg, SUCCESS)

    @property
    def pending(self) -> int:
        """Frames queued or on the line."""
        return len(self._queue)

    def register_receiver(self, am_type: int, receiver: Any) -> None:
        self._receivers.setdefault(am_type, []).append(receiver)

    def receive(self, frame: bytes) -> bool:
        """A frame (``motesim.radio.message`` layout) arrives on the serial line: dispatched to the
        SerialAMReceiverCs of its type, and to the mote's AM receivers when it is addressed to the mote or broadcast.
        False when the mote is off or nothing received it."""
        mote = self.mote
        if not mote.on or len(frame) < HEADER_LENGTH + 2:
            return False
        dest = int.from_bytes(frame[6:8], "little")
        if self._rx.active:
            self._rx.publish(UartMsg(mote.kernel.now, mote.id, dest, frame[11],
                                     int.from_bytes(frame[4:6], "little"), bytes(frame[HEADER_LENGTH:-2])))
        serial = self._receivers.get(frame[11], ())
        for receiver in serial:
            receiver.receive(Message.from_frame(frame, mote.sim.data_length))
        if dest not in (mote.id, AM_BROADCAST_ADDR):
            return bool(serial)
        am = next((c for c in (mote.wiring.components if mote.wiring else ()) if isinstance(c, SerialDispatch)), None)
        if am is not None:
            am.serial_receive(frame)
        return am is not None or bool(serial)


class SerialAMSenderC(Component):
    """Sends messages of one AM type out of the serial port (generic: ``SerialAMSenderC(am_type)``)."""

    provides = {"AMSend": AMSend}

    def __init__(self, mote: ComponentMote, am_type: int) -> None:
        super().__init__(mote, f"SerialAMSenderC({am_type:#04x})")
        if not 0 <= am_type <= 255:
            raise ValueError(f"AM type must be 0..255, got {am_type}")
        self.am_type = am_type
        self._outstanding: Message | None = None

    def AMSend_send(self, addr: int, msg: Message, length: int) -> Status:
        addr, length = int(addr), int(length)
        if self._outstanding is not None:
            return EBUSY
        if not 0 <= length <= self.mote.sim.data_length:
            return ESIZE
        if not 0 <= addr <= 0xFFFF:
            return EINVAL
        msg.payload_length = length
        msg.set_header(dest=addr, src=self.mote.id, am_type=self.am_type, group=self.mote.sim.am_group)
        self._outstanding = msg
        return uart_of(self.mote).send(self, msg)

    def AMSend_cancel(self, msg: Message) -> Status:
        return FAIL  # a frame handed to the UART goes out

    def AMSend_maxPayloadLength(self) -> int:
        return self.mote.sim.data_length

    def AMSend_getPayload(self, msg: Message, length: int) -> memoryview | None:
        return None if length > msg.max_payload else msg.payload(length)

    def send_done(self, msg: Message, status: Status) -> None:
        if self._outstanding is msg:
            self._outstanding = None
        self.AMSend.sendDone(msg, status)


class SerialAMReceiverC(Component):
    """Receives the frames of one AM type arriving on the serial port (generic: ``SerialAMReceiverC(am_type)``)."""

    provides = {"Receive": Receive}

    def __init__(self, mote: ComponentMote, am_type: int) -> None:
        super().__init__(mote, f"SerialAMReceiverC({am_type:#04x})")
        self.am_type = am_type
        uart_of(mote).register_receiver(am_type, self)

    def receive(self, msg: Message) -> None:
        msg.time = self.mote.kernel.now
        self.Receive.receive(msg, msg.payload(msg.payload_length), msg.payload_length)


def uart_of(mote: ComponentMote) -> UARTC:
    """The mote's UART (made on first use); the mote must have been wired (booted at least once)."""
    return mote.singleton(UARTC)


__all__ = ["SerialAMReceiverC", "SerialAMSenderC", "SerialDispatch", "TOS_UART_ADDR", "UARTC", "UART_SEND_DELAY", "UartMsg", "uart_of"]

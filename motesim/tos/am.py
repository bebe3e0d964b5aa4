"""Active messages (TEP 116): ActiveMessageC, AMSenderC, AMReceiverC and AMSnooperC over the mote's radio.

ActiveMessageC is the mote's singleton: ``SplitControl`` switches the radio, it stamps headers (source, group,
sequence number), dispatches received frames by AM type to the matching ``Receive`` (``AMSnooperC`` sees frames
addressed to others), and serialises senders through one queue (TinyOS's AMQueueP, round robin). Each AMSenderC
has one outstanding message: a second ``send`` before ``sendDone`` returns EBUSY. ``sendDone`` is always
signalled, from a task, for every accepted send. A message sent to the mote's own address is looped back to its
receivers without touching the air; one sent to ``TOS_UART_ADDR`` (0x007E) goes out of the mote's serial port
instead (TinyOS 1.x's GenericComm; :mod:`motesim.tos.uart`), and frames arriving there reach the same receivers.
"""

from __future__ import annotations

from typing import Any

from motesim.events import SendDone
from motesim.kernel.core import Priority
from motesim.nesc import EBUSY, ECANCEL, EINVAL, EOFF, ESIZE, FAIL, SUCCESS, Component, ComponentMote, Status
from motesim.radio.message import AM_BROADCAST_ADDR, HEADER_LENGTH, Message
from motesim.tos.interfaces import AMPacket, AMSend, Packet, PacketAcknowledgements, Receive, SplitControl
from motesim.tos.uart import TOS_UART_ADDR, SerialDispatch, uart_of



_TASK = Priority.TASK  # looked up once: an enum attribute costs a dictionary walk per access


class _PacketCommands:
    """Packet, AMPacket and PacketAcknowledgements commands, shared by every AM component."""

    mote: ComponentMote

    def _max_payload(self) -> int:
        return self.mote.sim.data_length

    def Packet_clear(self, msg: Message) -> None: msg.clear()
    def Packet_payloadLength(self, msg: Message) -> int: return msg.payload_length
    def Packet_setPayloadLength(self, msg: Message, length: int) -> None: msg.payload_length = int(length)
    def Packet_maxPayloadLength(self) -> int: return self._max_payload()

    def Packet_getPayload(self, msg: Message, length: int) -> memoryview | None:
        return None if length > msg.max_payload else msg.payload(length)

    def AMPacket_address(self) -> int: return self.mote.id
    def AMPacket_destination(self, msg: Message) -> int: return msg.dest
    def AMPacket_source(self, msg: Message) -> int: return msg.src
    def AMPacket_setDestination(self, msg: Message, addr: int) -> None: msg.set_header(dest=addr)
    def AMPacket_setSource(self, msg: Message, addr: int) -> None: msg.set_header(src=addr)
    def AMPacket_isForMe(self, msg: Message) -> bool: return msg.dest in (self.mote.id, AM_BROADCAST_ADDR)
    def AMPacket_type(self, msg: Message) -> int: return msg.am_type
    def AMPacket_setType(self, msg: Message, am_type: int) -> None: msg.set_header(am_type=am_type)
    def AMPacket_group(self, msg: Message) -> int: return msg.group
    def AMPacket_setGroup(self, msg: Message, group: int) -> None: msg.set_header(group=group)
    def AMPacket_localGroup(self) -> int: return self.mote.sim.am_group

    def PacketAcknowledgements_requestAck(self, msg: Message) -> Status:
        msg.set_ack_request(True)
        return SUCCESS

    def PacketAcknowledgements_noAck(self, msg: Message) -> Status:
        msg.set_ack_request(False)
        return SUCCESS

    def PacketAcknowledgements_wasAcked(self, msg: Message) -> bool: return msg.acked


class ActiveMessageC(_PacketCommands, SerialDispatch, Component):
    """The mote's AM layer (singleton): radio power, the send queue, receive dispatch by AM type."""

    provides = {"SplitControl": SplitControl, "Packet": Packet, "AMPacket": AMPacket,
                "PacketAcknowledgements": PacketAcknowledgements}

    def __init__(self, mote: ComponentMote, label: str | None = None) -> None:
        super().__init__(mote, label)
        self._receivers: dict[int, list[Any]] = {}
        self._snoopers: dict[int, list[Any]] = {}
        self._queue: list[tuple[Any, Message]] = []  # not a deque: short, and 56 bytes instead of 600 when empty
        self._current: tuple[Any, Message] | None = None
        self._dsn = mote.radio.draw(0, 256)
        self._starting = False
        self._send_done_topic = mote.kernel.bus.topic("radio.send_done", SendDone)
        mote.radio.on_receive = self._radio_receive

    # -- SplitControl --------------------------------------------------------------------------------------
    def SplitControl_start(self) -> Status:
        if self.mote.radio.on:
            return EALREADY_
        if self._starting:
            return EBUSY
        self._starting = True
        self.mote.schedule(self.mote.sim.radio_startup, self._started, priority=_TASK)
        return SUCCESS

    def _started(self) -> None:
        self._starting = False
        self.mote.radio.set_power(True)
        self.SplitControl.startDone(SUCCESS)

    def SplitControl_stop(self) -> Status:
        if not self.mote.radio.on:
            return EALREADY_
        self.mote.schedule(0, self._stopped, priority=_TASK)
        return SUCCESS

    def _stopped(self) -> None:
        in_flight = ([self._current] if self._current else []) + list(self._queue)
        self._current = None
        self._queue.clear()
        self.mote.radio.set_power(False)
        for sender, msg in in_flight:
            sender.send_done(msg, ECANCEL)
        self.SplitControl.stopDone(SUCCESS)

    # -- sending -------------------------------------------------------------------------------------------
    def register_receiver(self, am_type: int, receiver: Any, snoop: bool = False) -> None:
        table = self._snoopers if snoop else self._receivers
        table.setdefault(am_type, []).append(receiver)

    def enqueue(self, sender: Any, addr: int, msg: Message, length: int, am_type: int) -> Status:
        if length > self.mote.sim.data_length or length < 0:
            return ESIZE
        if not 0 <= addr <= 0xFFFF:  # am_addr_t is 16 bits; a C caller could not even express this address
            return EINVAL
        if addr == self.mote.id:
            self._stamp(msg, addr, length, am_type)
            self.mote.schedule(0, self._loopback, sender, msg, priority=_TASK)
            return SUCCESS
        if addr == TOS_UART_ADDR:  # the serial port, not the air (and no radio sequence number)
            msg.payload_length = length
            msg.acked = False
            msg.set_header(dest=addr, src=self.mote.id, am_type=am_type, group=self.mote.sim.am_group)
            return uart_of(self.mote).send(sender, msg)
        if not self.mote.radio.on:
            return EOFF
        self._stamp(msg, addr, length, am_type)
        self._queue.append((sender, msg))
        if self._current is None:
            self._next()
        return SUCCESS

    def _stamp(self, msg: Message, addr: int, length: int, am_type: int) -> None:
        msg.payload_length = length
        msg.acked = False
        msg.set_header(dest=addr, src=self.mote.id, am_type=am_type, group=self.mote.sim.am_group, dsn=self._dsn)
        self._dsn = (self._dsn + 1) & 0xFF

    def _next(self) -> None:
        while self._queue:
            sender, msg = self._queue.pop(0)
            self._current = (sender, msg)
            status = self.mote.radio.send(msg.to_frame(), self._radio_done)
            if status == SUCCESS:
                return
            self._current = None
            self.mote.schedule(0, sender.send_done, msg, status, priority=_TASK)
        self._current = None

    def _radio_done(self, status: Status, acked: bool) -> None:
        current = self._current
        self._current = None
        if current is not None:
            sender, msg = current
            msg.acked = acked
            self.mote.schedule(0, sender.send_done, msg, status, priority=_TASK)
        if self._queue:
            self._next()

    def cancel(self, sender: Any, msg: Message) -> Status:
        for i, (s, m) in enumerate(self._queue):
            if s is sender and m is msg:
                del self._queue[i]
                self.mote.schedule(0, sender.send_done, msg, ECANCEL, priority=_TASK)
                return SUCCESS
        if self._current is not None and self._current[1] is msg:
            return self.mote.radio.cancel()
        return FAIL

    def _loopback(self, sender: Any, msg: Message) -> None:
        frame = msg.to_frame()
        msg.acked = msg.ack_requested  # a message to myself arrives for certain: an ack asked for is an ack had
        sender.send_done(msg, SUCCESS)
        self._dispatch(frame, 0.0, None)

    # -- receiving -----------------------------------------------------------------------------------------
    def _radio_receive(self, frame: bytes, sender_index: int, ber: float, aoa: float | None, rssi: float = 0.0,
                       lqi: int = 0) -> None:
        """The radio's receive handler: dispatch by AM type to the receivers (or snoopers) of the frame's type."""
        mote = self.mote
        sim = mote.sim
        if frame[4] | frame[5] << 8 != sim.am_group:
            return
        dest = frame[6] | frame[7] << 8
        targets = (self._receivers if dest == mote.id or dest == AM_BROADCAST_ADDR else self._snoopers).get(frame[11])
        if not targets:
            return
        data_length = sim.data_length
        now = mote.kernel.now
        received = Message.received
        for receiver in targets:
            receiver.receive(received(frame, data_length, now, ber, aoa, rssi, lqi))

    def _dispatch(self, frame: bytes, ber: float, aoa: float | None, rssi: float = 0.0, lqi: int = 0) -> None:
        self._radio_receive(frame, -1, ber, aoa, rssi, lqi)

    def serial_receive(self, frame: bytes) -> None:
        """A frame from the UART: the group is set to the mote's own (a serial line is no shared medium, as in
        TinyOS 1.x's AMStandard), then it is dispatched like a radio frame."""
        group = self.mote.sim.am_group
        frame = frame[:4] + group.to_bytes(2, "little") + frame[6:]
        self._dispatch(frame, 0.0, None)

    def send_done_record(self, msg: Message, status: Status) -> None:
        topic = self._send_done_topic
        if topic.active:
            topic.publish(SendDone(self.mote.kernel.now, self.mote.id, msg.dest, msg.am_type, status.name, msg.acked))


EALREADY_ = Status.EALREADY


class AMSenderC(_PacketCommands, Component):
    """Sends messages of one AM type (generic: ``AMSenderC(am_type)``); one outstanding message at a time."""

    provides = {"AMSend": AMSend, "Packet": Packet, "AMPacket": AMPacket,
                "Acks": PacketAcknowledgements}

    def __init__(self, mote: ComponentMote, am_type: int) -> None:
        super().__init__(mote, f"AMSenderC({am_type:#04x})")
        if not 0 <= am_type <= 255:
            raise ValueError(f"AM type must be 0..255, got {am_type}")
        self.am_type = am_type
        self._am: ActiveMessageC = mote.singleton(ActiveMessageC)
        self._outstanding: Message | None = None

    def AMSend_send(self, addr: int, msg: Message, length: int) -> Status:
        if self._outstanding is not None:
            return EBUSY
        status = self._am.enqueue(self, int(addr), msg, int(length), self.am_type)
        if status == SUCCESS:
            self._outstanding = msg
        return status

    def AMSend_cancel(self, msg: Message) -> Status:
        return self._am.cancel(self, msg)

    def AMSend_maxPayloadLength(self) -> int:
        return self.mote.sim.data_length

    def AMSend_getPayload(self, msg: Message, length: int) -> memoryview | None:
        return None if length > msg.max_payload else msg.payload(length)

    def Acks_requestAck(self, msg: Message) -> Status: return self.PacketAcknowledgements_requestAck(msg)
    def Acks_noAck(self, msg: Message) -> Status: return self.PacketAcknowledgements_noAck(msg)
    def Acks_wasAcked(self, msg: Message) -> bool: return msg.acked

    def send_done(self, msg: Message, status: Status) -> None:
        if self._outstanding is msg:
            self._outstanding = None
        self._am.send_done_record(msg, status)
        self.AMSend.sendDone(msg, status)


class AMReceiverC(Component):
    """Receives messages of one AM type addressed to this mote or broadcast (generic: ``AMReceiverC(am_type)``)."""

    provides = {"Receive": Receive}
    snoop = False

    def __init__(self, mote: ComponentMote, am_type: int) -> None:
        super().__init__(mote, f"{type(self).__name__}({am_type:#04x})")
        self.am_type = am_type
        mote.singleton(ActiveMessageC).register_receiver(am_type, self, snoop=self.snoop)

    def receive(self, msg: Message) -> None:
        self.Receive.receive(msg, msg.payload(msg.payload_length), msg.payload_length)


class AMSnooperC(AMReceiverC):
    """Overhears messages of one AM type addressed to other motes."""

    snoop = True


__all__ = ["AMReceiverC", "AMSenderC", "AMSnooperC", "ActiveMessageC", "HEADER_LENGTH"]

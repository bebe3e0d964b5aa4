"""Tython's event classes (``net.tinyos.sim.event``) and TOSSIM 1.x's ``TOSMsg``, built from motesim bus records.

Times are TOSSIM 1.x ticks (4 MHz, ``simtime.onesec``). Each TOSSIM event class has the bit ``AM_TYPE`` of TOSSIM's
GuiMsg.h (``comm.setEventMask`` takes an OR of them); the SimDriver-internal events (AttributeEvent, the SimObject
events) have none and are never masked.
"""

from __future__ import annotations

from typing import Any, Sequence

from motesim.kernel.clock import TICKS_PER_SECOND
from tossim_compat.arguments import ScriptIndexError, ScriptTypeError, ScriptValueError

TOSSIM_TICKS_PER_SECOND = 4_000_000
_SCALE = TICKS_PER_SECOND // TOSSIM_TICKS_PER_SECOND  # motesim ticks per TOSSIM tick (2500)


def to_tossim(ticks: int) -> int:
    """motesim kernel ticks to TOSSIM ticks (rounded down)."""
    return ticks // _SCALE


def from_tossim(tossim_ticks: float, what: str = "time") -> int:
    """TOSSIM ticks to motesim kernel ticks; ``what`` names the value in the error."""
    if isinstance(tossim_ticks, bool) or not isinstance(tossim_ticks, (int, float)):
        raise ScriptTypeError(f"{what} must be a number of TOSSIM ticks (4 MHz), got {tossim_ticks!r}")
    if tossim_ticks < 0 or tossim_ticks != tossim_ticks or tossim_ticks in (float("inf"), float("-inf")):
        raise ScriptValueError(f"{what} must be a non-negative finite number of TOSSIM ticks (4 MHz), got "
                               f"{tossim_ticks!r}")
    return int(round(tossim_ticks * _SCALE))


class TythonNotSupported(NotImplementedError):
    """A Tython call that needs TinyViz (a GUI or one of its plug-ins), which motesim does not have."""

    def __init__(self, call: str, why: str = "it needs TinyViz, which motesim does not have") -> None:
        super().__init__(f"{call} is not supported in motesim: {why}")
        self.call = call


# -- TOSMsg ------------------------------------------------------------------------------------------------------
class TOSMsg:
    """TinyOS 1.x's ``TOS_Msg`` as MIG's ``net.tinyos.message.TOSMsg``: ``addr``, ``type``, ``group``, ``length``,
    ``data`` (signed bytes, as Java's ``byte[]``), ``crc``; ``get_x()`` / ``set_x(v)`` for each field."""

    def __init__(self, addr: int = 0xFFFF, type: int = 0, group: int = 0x7D, data: Sequence[int] | bytes = b"",
                 crc: int | None = None) -> None:
        self._addr = int(addr) & 0xFFFF
        self._type = int(type) & 0xFF
        self._group = int(group) & 0xFF
        self._data = bytes(data) if isinstance(data, bytes) else bytes(b & 0xFF for b in data)
        self._crc = None if crc is None else int(crc) & 0xFFFF

    @classmethod
    def from_frame(cls, frame: bytes) -> "TOSMsg":
        """A motesim frame (``motesim.radio.message`` layout) as a TOSMsg."""
        import binascii

        payload = bytes(frame[12:-2])
        return cls(addr=int.from_bytes(frame[6:8], "little"), type=frame[11],
                   group=int.from_bytes(frame[4:6], "little") & 0xFF, data=payload,
                   crc=binascii.crc_hqx(bytes(frame[1:-2]), 0))

    def get_addr(self) -> int:
        return self._addr

    def get_type(self) -> int:
        return self._type

    def get_group(self) -> int:
        return self._group

    def get_length(self) -> int:
        return len(self._data)

    def get_data(self) -> list[int]:
        return [b - 256 if b > 127 else b for b in self._data]

    def getElement_data(self, index: int) -> int:
        return self.get_data()[index]

    def get_crc(self) -> int:
        """The CRC-CCITT of the transmitted fields (addr, type, group, length, data), as TinyOS 1.x's radio
        stack computes it, unless the message was given one."""
        if self._crc is None:
            import binascii
            import struct

            head = struct.pack("<HBBB", self._addr, self._type, self._group, len(self._data))
            return binascii.crc_hqx(head + self._data, 0)
        return self._crc

    def dataGet(self) -> bytes:
        return self._data

    def amType(self) -> int:
        return self._type

    def set_addr(self, value: int) -> None:
        self._addr = int(value) & 0xFFFF

    def set_type(self, value: int) -> None:
        self._type = int(value) & 0xFF

    def set_group(self, value: int) -> None:
        self._group = int(value) & 0xFF

    def set_data(self, value: Sequence[int] | bytes) -> None:
        self._data = bytes(b & 0xFF for b in value)

    def set_length(self, value: int) -> None:
        self._data = (self._data + bytes(int(value)))[:int(value)]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, TOSMsg) and (self._addr, self._type, self._group, self._data) == \
            (other._addr, other._type, other._group, other._data)

    def __hash__(self) -> int:
        return hash((self._addr, self._type, self._group, self._data))

    def __repr__(self) -> str:
        return (f"TOSMsg(addr={self._addr:#06x}, type={self._type}, group={self._group:#04x}, "
                f"length={len(self._data)}, data={self._data.hex(' ')})")

    __str__ = __repr__


# -- events ------------------------------------------------------------------------------------------------------
class SimEvent:
    """Base of every Tython event."""

    AM_TYPE: int | None = None

    def __repr__(self) -> str:
        return f"{type(self).__name__}"

    __str__ = __repr__


class TossimEvent(SimEvent):
    """An event from the simulated motes: ``getMoteID()`` and ``getTime()`` (TOSSIM ticks)."""

    def __init__(self, mote: int, time: int) -> None:
        self._mote = int(mote)
        self._time = int(time)

    def getMoteID(self) -> int:
        return self._mote

    def getTime(self) -> int:
        return self._time

    def __repr__(self) -> str:
        return f"{type(self).__name__} [mote {self._mote}] [time {self._time}]"

    __str__ = __repr__


class DebugMsgEvent(TossimEvent):
    """A ``dbg`` line: ``getMessage()`` (its text), ``getChannel()`` (motesim's dbg channel)."""

    AM_TYPE = 1

    def __init__(self, mote: int, time: int, message: str, channel: str = "") -> None:
        super().__init__(mote, time)
        self._message = message.strip()
        self._channel = channel

    def getMessage(self) -> str:
        return self._message

    def getChannel(self) -> str:
        return self._channel

    def __repr__(self) -> str:
        return f"DebugMsgEvent [{self._mote}: {self._message}]"

    __str__ = __repr__


class _MessageEvent(TossimEvent):
    def __init__(self, mote: int, time: int, message: TOSMsg) -> None:
        super().__init__(mote, time)
        self._message = message

    def getMessage(self) -> TOSMsg:
        return self._message

    def __repr__(self) -> str:
        return f"{type(self).__name__} [mote {self._mote}] [{self._message}]"

    __str__ = __repr__


class RadioMsgSentEvent(_MessageEvent):
    """A mote finished sending a radio packet (``getTime()`` is when the send completed): ``getMessage()`` is
    a :class:`TOSMsg`."""

    AM_TYPE = 1 << 1


class UARTMsgSentEvent(_MessageEvent):
    """A mote sent a message out of its serial port (an active message to ``TOS_UART_ADDR``, 0x007E), reported
    when the send starts as TOSSIM's ``TOSH_uart_send`` does: ``getMessage()`` is a :class:`TOSMsg` whose CRC is
    1 (TinyOS 1.x's pc UART fakes the CRC as passed)."""

    AM_TYPE = 1 << 2


class ADCDataReadyEvent(TossimEvent):
    """A sensor read completed (GuiMsg.h's ``ADCDataReadyEvent``: ``port``, ``data``): ``get_port()`` is the ADC
    port number (1 photo, 2 temperature, ``adc<N>`` N, other sensors numbered from 3 by ``comm.port_names``),
    ``get_data()`` the reading (an ADC count as an int; a motesim sensor's value in its own units: °C, or the heat
    detector's (ex, ey)). motesim adds ``get_sensor()`` (the sensor's name)."""

    AM_TYPE = 1 << 3

    def __init__(self, mote: int, time: int, port: int, data: Any, sensor: str = "") -> None:
        super().__init__(mote, time)
        self._port = int(port)
        self._data = int(data) if isinstance(data, float) and data.is_integer() else data
        self._sensor = sensor

    def get_port(self) -> int:
        return self._port

    def get_data(self) -> Any:
        return self._data

    def get_sensor(self) -> str:
        return self._sensor

    def __repr__(self) -> str:
        return (f"ADCDataReadyEvent [mote {self._mote}] [time {self._time}] [port {self._port} ({self._sensor})] "
                f"[data {self._data}]")

    __str__ = __repr__


class TossimInitEvent(TossimEvent):
    """The simulation was loaded (``sim.exec``) or bound: ``getNumMotes()``."""

    AM_TYPE = 1 << 4

    def __init__(self, time: int, num_motes: int) -> None:
        super().__init__(0, time)
        self._num = int(num_motes)

    def getNumMotes(self) -> int:
        return self._num

    def get_numMotes(self) -> int:
        return self._num

    def __repr__(self) -> str:
        return f"TossimInitEvent [numMotes {self._num}]"

    __str__ = __repr__


class InterruptEvent(TossimEvent):
    """An interrupt scheduled with ``interp.interruptInFuture(time, id)``: ``get_id()``."""

    AM_TYPE = 1 << 5

    def __init__(self, time: int, ident: int) -> None:
        super().__init__(0, time)
        self._id = int(ident)

    def get_id(self) -> int:
        return self._id

    def __repr__(self) -> str:
        return f"InterruptEvent [time {self._time}] [id {self._id}]"

    __str__ = __repr__


class LedEvent(TossimEvent):
    """A mote's LEDs changed: ``redLedOn()`` / ``greenLedOn()`` / ``yellowLedOn()`` (LED 0, 1, 2)."""

    AM_TYPE = 1 << 6

    def __init__(self, mote: int, time: int, leds: int) -> None:
        super().__init__(mote, time)
        self._leds = int(leds)

    def redLedOn(self) -> bool:
        return bool(self._leds & 1)

    def greenLedOn(self) -> bool:
        return bool(self._leds & 2)

    def yellowLedOn(self) -> bool:
        return bool(self._leds & 4)

    def get_red(self) -> int:
        return int(self.redLedOn())

    def get_green(self) -> int:
        return int(self.greenLedOn())

    def get_yellow(self) -> int:
        return int(self.yellowLedOn())

    def shortString(self) -> str:
        return ("R" if self.redLedOn() else "") + ("G" if self.greenLedOn() else "") + ("Y" if self.yellowLedOn() else "")

    def __repr__(self) -> str:
        return (f"LedEvent [time {self._time}] [mote {self._mote}][red {self.get_red()}][green {self.get_green()}]"
                f"[yellow {self.get_yellow()}]")

    __str__ = __repr__


class AttributeEvent(SimEvent):
    """(SimDriver-internal) an attribute of a SimObject or mote changed: ``getOwner()``, ``getAttribute()`` (its
    name), ``getType()``; motesim sends it for ``power`` (turned on or off) and ``location`` (moved)."""

    ATTRIBUTE_ADDED = 0
    ATTRIBUTE_REMOVED = 1
    ATTRIBUTE_CHANGED = 2

    def __init__(self, kind: int, owner: Any, attribute: str, value: Any = None) -> None:
        self._type = kind
        self._owner = owner
        self._attribute = attribute
        self._value = value

    def getAttribute(self) -> str:
        return self._attribute

    def getOwner(self) -> Any:
        return self._owner

    def getType(self) -> int:
        return self._type

    def getValue(self) -> Any:
        return self._value

    def __repr__(self) -> str:
        kind = {0: "added", 1: "removed", 2: "changed"}.get(self._type, str(self._type))
        return f"AttributeEvent [type={kind}] [owner={self._owner}] [attribute={self._attribute}={self._value!r}]"

    __str__ = __repr__


class SimObjectEvent(SimEvent):
    """(SimDriver-internal) a SimObject was added or removed: ``getSimObject()``, ``getType()``."""

    OBJECT_ADDED = 0
    OBJECT_REMOVED = 1

    def __init__(self, kind: int, obj: Any) -> None:
        self._type = kind
        self._obj = obj

    def getSimObject(self) -> Any:
        return self._obj

    def getType(self) -> int:
        return self._type

    def __repr__(self) -> str:
        return f"SimObjectEvent [type={'added' if self._type == 0 else 'removed'}] [simObject={self._obj}]"

    __str__ = __repr__


class SimObjectDraggedEvent(SimEvent):
    """(TinyViz) an object was dragged in the GUI: never delivered in motesim, which has no GUI."""


class SimObjectsSelectedEvent(SimEvent):
    """(TinyViz) objects were selected in the GUI: never delivered in motesim, which has no GUI."""

    def __init__(self, selected: Any = ()) -> None:
        self._selected = set(selected)

    def getSelectedSimObjects(self) -> set[Any]:
        return set(self._selected)


class VariableResolveResponse(TossimEvent):
    """The answer to ``comm.resolveVariable``: ``get_addr()`` and ``get_length()``."""

    def __init__(self, mote: int, time: int, addr: int, length: int) -> None:
        super().__init__(mote, time)
        self._addr = addr
        self._length = length

    def get_addr(self) -> int:
        return self._addr

    def get_length(self) -> int:
        return self._length

    def __repr__(self) -> str:
        return f"VariableResolveResponse [{self._addr}/{self._length}]"

    __str__ = __repr__


class VariableRequestResponse(TossimEvent):
    """The answer to ``comm.requestVariable``: ``get_value()`` (bytes) and little-endian readers."""

    def __init__(self, mote: int, time: int, value: bytes) -> None:
        super().__init__(mote, time)
        self._value = bytes(value)

    def get_length(self) -> int:
        return len(self._value)

    def get_value(self) -> list[int]:
        return [b - 256 if b > 127 else b for b in self._value]

    def _int(self, index: int, size: int) -> int:
        chunk = self._value[index * size:(index + 1) * size]
        if len(chunk) < size:
            raise ScriptIndexError(f"the response holds {len(self._value)} bytes, no {size}-byte value at index "
                                   f"{index}")
        return int.from_bytes(chunk, "little", signed=True)

    def getByte_value(self, index: int) -> int:
        return self._int(index, 1)

    def getShort_value(self, index: int) -> int:
        return self._int(index, 2)

    def getInt_value(self, index: int) -> int:
        return self._int(index, 4)

    def getLong_value(self, index: int) -> int:
        return self._int(index, 8)


EVENT_CLASSES: tuple[type[SimEvent], ...] = (
    ADCDataReadyEvent, AttributeEvent, DebugMsgEvent, InterruptEvent, LedEvent, RadioMsgSentEvent,
    SimObjectDraggedEvent, SimObjectEvent, SimObjectsSelectedEvent, TossimInitEvent, UARTMsgSentEvent,
)

__all__ = ["SimEvent", "TossimEvent", "TOSMsg", "TythonNotSupported", *(c.__name__ for c in EVENT_CLASSES),
           "VariableRequestResponse", "VariableResolveResponse"]

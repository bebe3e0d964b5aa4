"""TinyOS 2's ``message_t`` for the CC2420, byte for byte.

Layout of :attr:`Message.buffer` (little-endian multi-byte fields, as the CC2420 stack stores them)::

    offset  size  field
    0       1     length   (MPDU length: header after this byte + payload + 2-byte CRC)
    1       2     fcf      (frame control: data frame, PAN-ID compression, 16-bit addresses, ack request bit 5)
    3       1     dsn      (data sequence number)
    4       2     destpan  (the AM group)
    6       2     dest
    8       2     src
    10      1     network  (6LoWPAN dispatch 0x3f, "TinyOS network")
    11      1     type     (AM type)
    12      N     payload  (0..TOSH_DATA_LENGTH bytes, 28 by default)
    12+N    2     CRC-16 CCITT (``binascii.crc_hqx``, seed 0) over bytes 1..12+N-1

Metadata (RSSI, LQI, ack flag, CRC result, angle of arrival) lives outside the frame, as in TinyOS.
"""

from __future__ import annotations

import binascii
import struct

HEADER_LENGTH = 12
FOOTER_LENGTH = 2
TOSH_DATA_LENGTH = 28
AM_BROADCAST_ADDR = 0xFFFF
DEFAULT_AM_GROUP = 0x22
TINYOS_NETWORK = 0x3F
FCF_DATA = 0x0001
FCF_ACK_REQUEST = 0x0020
FCF_PANID_COMPRESSION = 0x0040
FCF_ADDR16 = 0x8800
FCF_DEFAULT = FCF_DATA | FCF_PANID_COMPRESSION | FCF_ADDR16

_HEADER = struct.Struct("<BHBHHHBB")
_ZEROS = [bytes(n) for n in range(114 + FOOTER_LENGTH + 1)]  # the zero tail of a rebuilt buffer, by length


class Message:
    """A ``message_t``: a fixed-size buffer holding header, payload and footer, plus metadata."""

    __slots__ = ("buffer", "payload_length", "max_payload", "rssi", "lqi", "acked", "_crc_ok", "_frame", "aoa", "ber",
                 "time")

    def __init__(self, max_payload: int = TOSH_DATA_LENGTH) -> None:
        if not 0 < max_payload <= 114:
            raise ValueError(f"TOSH_DATA_LENGTH must be 1..114 bytes, got {max_payload}")
        self.max_payload = max_payload
        self.buffer = bytearray(HEADER_LENGTH + max_payload + FOOTER_LENGTH)
        self.payload_length = 0
        self.rssi = 0.0
        self.lqi = 0
        self.acked = False
        self._crc_ok: bool | None = False
        self._frame: bytes | None = None
        self.aoa: float | None = None
        self.ber = 0.0
        self.time = 0
        self.set_header(fcf=FCF_DEFAULT, group=DEFAULT_AM_GROUP, network=TINYOS_NETWORK)

    @property
    def crc_ok(self) -> bool:
        """The CRC result of the frame this message was rebuilt from (checked on first read: most readers of a
        received message never ask)."""
        result = self._crc_ok
        if result is None:
            assert self._frame is not None
            result = self._crc_ok = crc_ok(self._frame)
            self._frame = None
        return result

    @crc_ok.setter
    def crc_ok(self, value: bool) -> None:
        self._crc_ok = bool(value)
        self._frame = None

    # -- header fields -------------------------------------------------------------------------------------
    def set_header(self, *, fcf: int | None = None, dsn: int | None = None, group: int | None = None,
                   dest: int | None = None, src: int | None = None, network: int | None = None,
                   am_type: int | None = None) -> None:
        length, cur_fcf, cur_dsn, cur_group, cur_dest, cur_src, cur_net, cur_type = _HEADER.unpack_from(self.buffer)
        _HEADER.pack_into(
            self.buffer, 0, length,
            cur_fcf if fcf is None else fcf, cur_dsn if dsn is None else dsn & 0xFF,
            cur_group if group is None else group, cur_dest if dest is None else dest,
            cur_src if src is None else src, cur_net if network is None else network,
            cur_type if am_type is None else am_type,
        )

    def header(self) -> dict[str, int]:
        length, fcf, dsn, group, dest, src, network, am_type = _HEADER.unpack_from(self.buffer)
        return {"length": length, "fcf": fcf, "dsn": dsn, "group": group, "dest": dest, "src": src,
                "network": network, "type": am_type}

    @property
    def dest(self) -> int:
        buffer = self.buffer
        return buffer[6] | buffer[7] << 8

    @property
    def src(self) -> int:
        buffer = self.buffer
        return buffer[8] | buffer[9] << 8

    @property
    def am_type(self) -> int:
        return self.buffer[11]

    @property
    def group(self) -> int:
        return int.from_bytes(self.buffer[4:6], "little")

    @property
    def ack_requested(self) -> bool:
        return bool(self.buffer[1] & FCF_ACK_REQUEST)

    def set_ack_request(self, on: bool) -> None:
        if on:
            self.buffer[1] |= FCF_ACK_REQUEST
        else:
            self.buffer[1] &= ~FCF_ACK_REQUEST & 0xFF

    # -- payload -------------------------------------------------------------------------------------------
    def payload(self, length: int | None = None) -> memoryview:
        """A writable view of the payload area (``length`` bytes, default the whole area)."""
        n = self.max_payload if length is None else length
        return memoryview(self.buffer)[HEADER_LENGTH : HEADER_LENGTH + n]

    def payload_bytes(self) -> bytes:
        return bytes(self.buffer[HEADER_LENGTH : HEADER_LENGTH + self.payload_length])

    def clear(self) -> None:
        self.buffer[:] = bytes(len(self.buffer))
        self.payload_length = 0
        self.acked = False
        self.crc_ok = False
        self.aoa = None
        self.set_header(fcf=FCF_DEFAULT, group=DEFAULT_AM_GROUP, network=TINYOS_NETWORK)

    # -- the frame on the air ------------------------------------------------------------------------------
    def frame_length(self) -> int:
        return HEADER_LENGTH + self.payload_length + FOOTER_LENGTH

    def to_frame(self) -> bytes:
        """Seal the frame: write the length byte and the CRC, and return the bytes that go on the air."""
        n = HEADER_LENGTH + self.payload_length
        self.buffer[0] = n - 1 + FOOTER_LENGTH
        crc = binascii.crc_hqx(bytes(self.buffer[1:n]), 0)
        frame = bytearray(self.buffer[:n])
        frame += crc.to_bytes(2, "little")
        return bytes(frame)

    @classmethod
    def from_frame(cls, frame: bytes, max_payload: int = TOSH_DATA_LENGTH) -> "Message":
        """Rebuild a message from received frame bytes (CRC result in ``crc_ok``)."""
        return cls.received(frame, max_payload, 0, 0.0, None, 0.0, 0)

    @classmethod
    def received(cls, frame: bytes, max_payload: int, time: int, ber: float, aoa: float | None, rssi: float,
                 lqi: int) -> "Message":
        """:meth:`from_frame` with the reception's metadata (tick, bit-error rate, angle of arrival, RSSI, LQI)."""
        payload_length = len(frame) - HEADER_LENGTH - FOOTER_LENGTH
        if payload_length < 0 or payload_length > max_payload:
            raise ValueError(f"frame of {len(frame)} bytes does not fit a message_t with {max_payload}-byte payload")
        msg = cls.__new__(cls)
        msg.max_payload = max_payload
        buffer = bytearray(frame)
        buffer[-FOOTER_LENGTH:] = _ZEROS[max_payload - payload_length + FOOTER_LENGTH]
        msg.buffer = buffer
        msg.payload_length = payload_length
        msg.rssi = rssi
        msg.lqi = lqi
        msg.acked = False
        msg._crc_ok = None
        msg._frame = frame
        msg.aoa = aoa
        msg.ber = ber
        msg.time = time
        return msg

    def __repr__(self) -> str:
        h = self.header()
        return (f"Message(src={h['src']}, dest={h['dest']:#06x}, type={h['type']:#04x}, "
                f"payload={self.payload_bytes().hex()})")


def crc_ok(frame: bytes) -> bool:
    """True when the frame's trailing CRC-16 CCITT matches its bytes after the length byte."""
    if len(frame) < HEADER_LENGTH + FOOTER_LENGTH:
        return False
    return binascii.crc_hqx(frame[1:-2], 0) == int.from_bytes(frame[-2:], "little")

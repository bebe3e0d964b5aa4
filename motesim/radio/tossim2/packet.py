"""TOSSIM 2's packet metadata accessors: ``TossimPacket`` (TossimActiveMessageC) and the CC2420 stack's
``CC2420Packet`` as TOSSIM builds it (``tos/chips/cc2420/packet/sim/CC2420PacketP.nc``).

The gain radio writes CpmModelC's metadata into every received ``message_t``: :attr:`Message.rssi` holds
``strength`` (dBm, signal plus noise power at the packet's start, floored to an ``int8_t``) and
:attr:`Message.lqi` the LQI drawn from ``sim_lqi``'s empirical table at the packet's end. Firmware reads them as
TOSSIM's does:

* ``TossimPacket.strength(msg)``: the metadata strength (dBm);
* ``CC2420Packet.getRssi(msg)``: strength + 45 (the CC2420's register offset), ``getLqi(msg)``: the *strength*,
  as TOSSIM's sim CC2420PacketP returns it (not the LQI: a TOSSIM quirk kept, so ported code behaves the same);
  the LQI itself is ``TossimPacket``'s motesim extension ``lqi(msg)``;
* ``getPower`` is 31, ``setPower`` is ignored, ``getNetwork``/``setNetwork`` the 6LoWPAN network byte.
"""

from __future__ import annotations

from motesim.nesc import Component, Interface
from motesim.radio.message import Message

CC2420_RSSI_OFFSET = 45


class TossimPacket(Interface):
    """tos/lib/tossim/TossimPacket.nc (plus ``lqi``)."""

    commands = ("strength", "lqi")


class CC2420Packet(Interface):
    """tos/chips/cc2420/interfaces/CC2420Packet.nc."""

    commands = ("getPower", "setPower", "getRssi", "getLqi", "getNetwork", "setNetwork")


def _int8(value: float) -> int:
    v = int(value) & 0xFF
    return v - 256 if v > 127 else v


class TossimActiveMessageC(Component):
    """Provides ``TossimPacket`` over the mote's received messages' metadata."""

    provides = {"TossimPacket": TossimPacket}

    def TossimPacket_strength(self, msg: Message) -> int:
        return _int8(msg.rssi)

    def TossimPacket_lqi(self, msg: Message) -> int:
        return int(msg.lqi) & 0xFF


class CC2420PacketC(Component):
    """Provides ``CC2420Packet`` as TOSSIM's sim version of CC2420PacketP."""

    provides = {"CC2420Packet": CC2420Packet}

    def CC2420Packet_getPower(self, msg: Message) -> int:
        return 31

    def CC2420Packet_setPower(self, msg: Message, power: int) -> None:
        pass

    def CC2420Packet_getRssi(self, msg: Message) -> int:
        return _int8(_int8(msg.rssi) + CC2420_RSSI_OFFSET)

    def CC2420Packet_getLqi(self, msg: Message) -> int:
        return _int8(msg.rssi) & 0xFF

    def CC2420Packet_getNetwork(self, msg: Message) -> int:
        return msg.buffer[10]

    def CC2420Packet_setNetwork(self, msg: Message, network: int) -> None:
        msg.buffer[10] = int(network) & 0xFF

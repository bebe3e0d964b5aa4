"""The fate of a frame at one receiver: the codes the bit-error medium keeps per receiver and their names, as
``radio.rx`` records (:class:`~motesim.events.PacketReception`) and ``Medium.stats()`` give them."""

PENDING, OK, CRC, NOISE, COLLISION, TRANSMITTING, OFF, SYNC, ACK = range(9)
OUTCOMES = ("pending", "ok", "crc", "noise", "collision", "transmitting", "off", "sync", "ack")
"""The name of each code, by code."""

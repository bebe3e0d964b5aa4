"""What a TOSSIM 1.x mica receiver reads beyond the per-byte statistics: early finishers and collided frames.

**Early finishers.** Receivers whose length byte decodes short finish early and spoil the frame for the others.
**Late finishers.** Receivers whose length byte decodes long read on past the frame, deaf, and zero-ack late.

MicaHighSpeedRadioM reads the length byte (the fifth of TinyOS 1.x's header) and, if it decodes to a value below 29,
reads that many payload bytes and the two CRC bytes. A receiver whose length byte decoded to L' below the frame's
real length L therefore finishes 3·(L − L') coded bytes early, fails its CRC and goes through its 5-byte ack slot
with zeros on the air (``ACK_SEND_STATE``) while the frame is still arriving at every other receiver. The lossy model
flips those zeros into 1s with the BER of each link from that receiver, and the receivers still reading hear the OR:
where a 1 lands on a 0 their decoder reads, the byte may decode wrong. This is what loses frames on links without any
bit error (none in a clique of BER-0 links, more where more lossy neighbours hear the same sender).

:func:`early_finishers` applies it to the receptions a medium has just drawn for one frame: which receivers with a
wrong byte had it in the length byte and decoded it short (exact: the byte's wrong decodes enumerated, see
:func:`~motesim.radio.secded.wrong_decodes`), then, bit for bit, the 1s their zero acks put on the coded bytes of each
intact reception they overlap (ack slot from one byte after the early finisher's last byte, 40 bits). The 1s are
OR-ed onto the coded bytes as that receiver got them, with its own bit errors: given that every byte decoded right,
each byte's errors are one of the decoder's harmless patterns (:func:`~motesim.radio.secded.harmless_errors`), drawn
with its chance, so a 1 that alone would be corrected spoils a byte whose one correctable error was already used. The
result is decoded and put through the real CRC-16: a reception spoiled this way fails its CRC or, rarely, passes it
with wrong payload bytes.

A wrong length byte that decodes to L' above L (for a 4-byte payload, nearly every wrong decode) makes the receiver
read 3·(min(L', 29) − L) coded bytes past the frame's CRC: it hears no new frame until then, and its ack slot (zeros)
comes that much later, over whatever is on the air by then. :func:`early_finishers` draws them from the same uniform
as the early ones and returns them; the medium makes them deaf and puts their zero acks on the air late.

**Collided frames.** A receiver locked onto a frame that another signal then overlaps reads on: the OR of the
signals' bits through the SEC-DED decoder, a length, then the CRC-16 over what it decoded against the two bytes it
decoded as the CRC. From the first overlapped byte on, the body it decoded is garbage, so the CRC-16 it computes is
uniform over its 2^16 values and independent of the two CRC bytes whatever their distribution: the frame passes with
probability exactly 2^-16 (:data:`FALSE_PASS`). :func:`false_pass_frame` is what such a receiver delivers: the frame
with every byte from the first overlapped one replaced by random values (the length kept), CRC resealed.
"""

from __future__ import annotations

import binascii
from typing import TYPE_CHECKING

import numpy as np

from motesim.radio.profiles import TOS1_OVERHEAD, effective_ber, secded_byte_ok
from motesim.radio.secded import decode, encode, harmless_errors, wrong_decodes

if TYPE_CHECKING:
    from motesim.radio.medium import Medium, Transmission

FALSE_PASS = 2.0 ** -16
"""The chance a collided frame's garbage passes the CRC-16 (module docstring)."""
ACK_SLOT_BYTES = 5
"""The bytes an acking (or zero-acking) receiver keeps its transmitter on (MicaHighSpeedRadioM: ACK_CNT + 1)."""
_TOS1_HEADER = 5  # addr (2), type, group, length
_WEIGHTS = np.arange(14)
_DATA_LENGTH = 29  # TinyOS 1.x's TOSH_DATA_LENGTH: a length byte decoding to this or more reads the full TOS_Msg


def tos1_bytes(frame: bytes, length: int) -> bytes:
    """The TinyOS 1.x bytes a motesim frame of ``length`` payload bytes is sent as: addr, type, group, length,
    payload, CRC-16 (CCITT, initial 0, over the first ``length + 5`` bytes, little-endian)."""
    body = bytes((frame[6], frame[7], frame[11], frame[4], length)) + frame[12:12 + length]
    return body + binascii.crc_hqx(body, 0).to_bytes(2, "little")


def early_finishers(medium: "Medium", tx: "Transmission", pending: list[int],
                    received: list[tuple[bytes | None, int]]) -> dict[int, int]:
    """Apply early finishers' zero acks to ``received`` (the receptions of ``tx`` at positions ``pending``, as
    :meth:`RadioProfile.corrupt` drew them), in place. Returns the late finishers: position -> the coded bytes
    each reads past the frame's CRC (its length byte decoded long)."""
    frame = tx.frame
    profile = medium.profile
    wire = profile.wire_bytes(len(frame))
    length = wire - TOS1_OVERHEAD
    late: dict[int, int] = {}
    if length <= 0:
        return late
    rows = [j for j, (data, errors) in enumerate(received) if data is not None and errors]
    if not rows:
        return late
    links = tx._links
    assert links is not None
    table = links.short_reads.get(length)
    if table is None:
        table = links.short_reads[length] = _read_chances(links.ber, length)
    positions = [pending[j] for j in rows]
    p_short, p_wrong, p_long = (column[positions] for column in table)
    sent = np.frombuffer(frame, dtype=np.uint8)
    bad = np.array([np.count_nonzero(np.frombuffer(received[j][0], dtype=np.uint8) != sent)  # type: ignore[arg-type]
                    for j in rows])
    rng = medium.rng
    draws = rng.random((2, len(rows)))
    # the length byte is one of the receiver's `bad` wrong bytes with chance bad / wire; wrong, it reads short with
    # chance p_short / p_wrong
    early = draws[0] * wire * p_wrong < bad * p_short
    # or, with chance p_long / p_wrong, reads long: L' from the same draw, rescaled
    for k in np.flatnonzero(~early & (draws[0] * wire * p_wrong < bad * (p_short + p_long))).tolist():
        u = (draws[0, k] * wire * p_wrong[k] / bad[k] - p_short[k]) / p_long[k]
        cumulative = np.cumsum(_read_lengths(links.ber[positions[k]], length)[1]) / p_long[k]
        extra = min(int(np.searchsorted(cumulative, u, side="right")), len(cumulative) - 1) + 1
        late[pending[rows[k]]] = 3 * extra
    if not early.any():
        return late
    coded = encode(tos1_bytes(frame, length))
    intact = [j for j, (data, _) in enumerate(received) if data is frame]
    heard_ones = np.zeros((len(intact), 3 * wire), dtype=np.uint8)
    for k in np.flatnonzero(early).tolist():
        cumulative = np.cumsum(_read_lengths(links.ber[positions[k]], length)[0]) / p_short[k]
        finished = min(int(np.searchsorted(cumulative, draws[1, k], side="right")), length - 1)
        start = 3 * (finished + TOS1_OVERHEAD) + 1
        stop = min(start + ACK_SLOT_BYTES, 3 * wire)
        if start >= stop:
            continue
        receivers, link_ber = medium.channel.audible(tx.receiver_list[pending[rows[k]]])
        for i, j in enumerate(intact):
            where = np.flatnonzero(receivers == tx.receiver_list[pending[j]])
            if not len(where) or link_ber[where[0]] <= 0.0:
                continue
            ones = rng.random((stop - start) * 8) < effective_ber(np.array(link_ber[where[0]]))
            if ones.any():
                heard_ones[i, start:stop] |= np.packbits(ones)
    for i in np.flatnonzero(heard_ones.any(axis=1)).tolist():
        j = intact[i]
        own = float(effective_ber(np.array(links.ber[pending[j]])))
        received[j] = _overlaid(frame, length, coded, heard_ones[i], _own_errors(coded, own, rng))
    return late


def _own_errors(coded: np.ndarray, ber: float, rng: np.random.Generator) -> np.ndarray:
    """The bit errors of a reception over a link with ``ber`` in ``coded`` (three coded bytes per byte), given that
    every byte decoded right: per byte one of the harmless error patterns of :func:`~motesim.radio.secded.
    harmless_errors`, drawn with its chance ``ber^w (1 - ber)^(13 - w)``."""
    errors = np.zeros_like(coded)
    if ber <= 0.0:
        return errors
    tables = harmless_errors()
    weights = np.array([len(t) * ber**w * (1.0 - ber) ** (13 - w) for w, t in enumerate(tables)])
    count = len(coded) // 3
    drawn = rng.choice(len(tables), size=count, p=weights / weights.sum())
    for byte, weight in enumerate(drawn.tolist()):
        if weight:
            table = tables[weight]
            errors[3 * byte:3 * byte + 3] = table[int(rng.integers(len(table)))]
    return errors


def _read_chances(ber: np.ndarray, length: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per link of bit-error rate ``ber``, for a length byte ``length``: the chance it decodes short (to some L'
    below it), the chance it decodes wrong at all, and the chance it decodes long. Cached per sender and length, so
    only these three columns are kept; a row's distribution over L' is :func:`_read_lengths`, drawn when needed."""
    short, long = _read_lengths(ber, length)
    return short.sum(axis=-1), 1.0 - secded_byte_ok(effective_ber(ber)), long.sum(axis=-1)


def _read_lengths(ber: np.ndarray, length: int) -> tuple[np.ndarray, np.ndarray]:
    """For links (or one link) of bit-error rate ``ber``: the chance of decoding a length byte ``length`` as each L'
    below it, and as each read length L' above it (L + 1 .. 29, a value of 29 or more reads the full TOS_Msg)."""
    flip = np.asarray(effective_ber(ber))[..., None]
    powers = flip ** _WEIGHTS * (1.0 - flip) ** (13 - _WEIGHTS)
    wrong = wrong_decodes(length)
    above = wrong[length + 1:].copy()
    if length + 1 <= _DATA_LENGTH:
        above[_DATA_LENGTH - length - 1] = above[_DATA_LENGTH - length - 1:].sum(axis=0)
        above = above[:_DATA_LENGTH - length]
    else:
        above = above[:0]
    return powers @ wrong[:length].T, powers @ above.T


def _overlaid(frame: bytes, length: int, coded: np.ndarray, ones: np.ndarray,
              errors: np.ndarray) -> tuple[bytes, int]:
    """The reception of ``frame`` when ``ones`` (a mask over its coded bytes) are OR-ed into its coded bytes as
    received, with their own harmless bit ``errors``: the frame itself if every byte still decodes right; else,
    through the real CRC, the frame with a broken CRC (failed) or with the wrong payload bytes and a resealed CRC (a
    false pass); and the number of wrong bits."""
    heard = (coded ^ errors) | ones
    sent = decode(coded)
    got = decode(heard)
    if got == sent:
        return frame, 0
    wrong = sum((a ^ b).bit_count() for a, b in zip(got, sent))
    if binascii.crc_hqx(got[:length + _TOS1_HEADER], 0) != int.from_bytes(got[-2:], "little"):
        return frame[:-2] + bytes(b ^ 0xFF for b in frame[-2:]), wrong
    body = bytearray(frame[:-2])
    body[12:12 + length] = got[_TOS1_HEADER:_TOS1_HEADER + length]
    return bytes(body) + binascii.crc_hqx(bytes(body[1:]), 0).to_bytes(2, "little"), wrong


def false_pass_frame(frame: bytes, first_wrong: int, rng: np.random.Generator) -> tuple[bytes, int]:
    """What a receiver delivers when a frame overlapped from TinyOS 1.x byte ``first_wrong`` on (0: addr) passes the
    CRC-16 anyway: the motesim frame with those bytes (addr, type, group, payload; the length kept) random, CRC
    resealed, and the number of wrong bits."""
    length = len(frame) - 14
    places = [6, 7, 11, 4] + list(range(12, 12 + length))  # TinyOS 1.x byte i (length skipped) -> motesim byte
    order = [0, 1, 2, 3] + [5 + i for i in range(length)]
    body = bytearray(frame[:-2])
    hit = [place for place, index in zip(places, order) if index >= first_wrong]
    for place, value in zip(hit, rng.integers(0, 256, size=len(hit)).tolist()):
        body[place] = value
    wrong = sum((a ^ b).bit_count() for a, b in zip(body, frame))
    return bytes(body) + binascii.crc_hqx(bytes(body[1:]), 0).to_bytes(2, "little"), wrong

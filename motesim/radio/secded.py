"""TinyOS 1.x's SEC-DED byte code (``tos/platform/pc/SecDedEncoding.nc``) as lookup tables.

A byte is sent as three coded bytes: parity, high and low. The decoder reads 13 of their 24 bits (5 parity bits and
the 8 data bits, one of each data bit's Manchester pair), computes the syndrome and flips the one bit whose column
it names (a data bit or a parity bit); any other syndrome leaves the value as it is. :func:`decode` is that decoder
on arrays of coded bytes, :func:`encode` the encoder, :func:`wrong_decodes` how many error patterns of each weight
turn a byte into each wrong value, :func:`harmless_errors` the error patterns that still decode right.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

_PARITY_OF_BIT = (0x5B, 0x58, 0x52, 0x51, 0x4A, 0x49, 0x13, 0x0B)
"""The encoder's parity contribution of data bits 0..7."""
_SYNDROME_OF_BIT = (0x01, 0x02, 0x04, 0x08, 0x10, 0x1F, 0x1C, 0x1A, 0x19, 0x16, 0x15, 0x0B, 0x07)
"""The decoder's syndrome column of each of its 13 bits (5 parity bits, then data bits 0..7)."""


def _encode_one(value: int) -> tuple[int, int, int]:
    parity = high = low = 0
    for bit in range(8):
        one = value >> bit & 1
        if one:
            parity ^= _PARITY_OF_BIT[bit]
        pair = (0x1 if one else 0x2) << (2 * (bit % 4))
        if bit < 4:
            low |= pair
        else:
            high |= pair
    if not parity & 0x40:
        parity |= 0x80
    if not parity & 0x50:
        parity |= 0x20
    if not parity & 0x0A:
        parity |= 0x04
    return parity, high, low


def _read_bits(parity: int, high: int, low: int) -> int:
    """The 13 bits the decoder reads, as its ``encoded_value`` (parity in bits 0..4, data bits in 5..12)."""
    data = 0
    for bit in range(4):
        data |= (low >> (2 * bit) & 1) << bit
        data |= (high >> (2 * bit) & 1) << (bit + 4)
    checks = (parity & 0x3) | ((parity & 0x18) >> 1) | ((parity & 0x40) >> 2)
    return data << 5 | checks


def _correct(encoded: int) -> int:
    syndrome = 0
    for bit, column in enumerate(_SYNDROME_OF_BIT):
        if encoded >> bit & 1:
            syndrome ^= column
    if syndrome in _SYNDROME_OF_BIT:
        encoded ^= 1 << _SYNDROME_OF_BIT.index(syndrome)
    return encoded >> 5 & 0xFF


ENCODE = np.array([_encode_one(v) for v in range(256)], dtype=np.uint8)
"""Row v: the three coded bytes (parity, high, low) of byte v."""
_PARITY_READ = np.array([_read_bits(p, 0, 0) for p in range(256)], dtype=np.int32)
_HIGH_READ = np.array([_read_bits(0, h, 0) for h in range(256)], dtype=np.int32)
_LOW_READ = np.array([_read_bits(0, 0, lo) for lo in range(256)], dtype=np.int32)
_DECODE13 = np.array([_correct(e) for e in range(1 << 13)], dtype=np.uint8)


def encode(data: bytes) -> np.ndarray:
    """The coded bytes of ``data`` on the air, three per byte (uint8)."""
    return ENCODE[np.frombuffer(data, dtype=np.uint8)].reshape(-1)


def decode(coded: np.ndarray) -> bytes:
    """What the decoder makes of coded bytes (a multiple of three, as uint8)."""
    triples = np.asarray(coded, dtype=np.uint8).reshape(-1, 3)
    read = _PARITY_READ[triples[:, 0]] | _HIGH_READ[triples[:, 1]] | _LOW_READ[triples[:, 2]]
    return _DECODE13[read].tobytes()


@lru_cache(maxsize=64)
def wrong_decodes(value: int) -> np.ndarray:
    """A (256, 14) table: entry [d, w] counts the error patterns of weight w over the decoder's 13 bits that make
    the coded ``value`` decode to d (d != value; row ``value`` is zero)."""
    sent = _read_bits(*_encode_one(value))
    counts = np.zeros((256, 14), dtype=np.int64)
    for pattern in range(1 << 13):
        got = int(_DECODE13[sent ^ pattern])
        if got != value:
            counts[got, pattern.bit_count()] += 1
    counts.flags.writeable = False
    return counts


def _mask_of_pattern(pattern: int) -> tuple[int, int, int]:
    """The coded bytes' bits (parity, high, low) that an error ``pattern`` over the decoder's 13 bits flips."""
    parity = (pattern & 0x3) | (pattern & 0xC) << 1 | (pattern & 0x10) << 2
    data = pattern >> 5
    high = low = 0
    for bit in range(4):
        low |= (data >> bit & 1) << (2 * bit)
        high |= (data >> (bit + 4) & 1) << (2 * bit)
    return parity, high, low


@lru_cache(maxsize=1)
def harmless_errors() -> tuple[np.ndarray, ...]:
    """The error patterns over the decoder's 13 bits after which a coded byte still decodes right (the same for
    every byte: the code is linear), by weight 0..13: per weight a (k, 3) array of their coded-byte masks."""
    masks: list[list[tuple[int, int, int]]] = [[] for _ in range(14)]
    for pattern in range(1 << 13):
        if _DECODE13[_read_bits(*_encode_one(0)) ^ pattern] == 0:
            masks[pattern.bit_count()].append(_mask_of_pattern(pattern))
    tables = tuple(np.array(m, dtype=np.uint8).reshape(-1, 3) for m in masks)
    for table in tables:
        table.flags.writeable = False
    return tables

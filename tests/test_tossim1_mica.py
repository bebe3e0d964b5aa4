"""The faithful ``mica`` radio: TOSSIM 1.x's frame, SEC-DED decoding, acquisition, acks on the air and MAC timing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from motesim import AM_BROADCAST_ADDR, SUCCESS, Simulation
from motesim.kernel.clock import TICKS_PER_SECOND
from motesim.radio.lossychannel import LossyChannel
from motesim.radio.nss import LossyTopology
from motesim.radio.mica_acquisition import acquisition_probability
from motesim.radio.profiles import MICA, effective_ber, secded_byte_ok
from probe import ProbeAppC, probe

BYTE_TIME = 200e-6  # 8 bits at 40 kbit/s


def _encode(value: int) -> tuple[int, int, int]:
    """SecDedEncoding's radio_encode_thread (tos/platform/pc/SecDedEncoding.nc): parity, high, low bytes."""
    parities = (0x5B, 0x58, 0x52, 0x51, 0x4A, 0x49, 0x13, 0x0B)
    parity = low = high = 0
    for bit in range(8):
        one = value >> bit & 1
        if one:
            parity ^= parities[bit]
        pair = (1 if one else 2) << (2 * (bit % 4))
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


def _decode(parity: int, high: int, low: int) -> int:
    """SecDedEncoding's radio_decode_thread: the byte it hands up."""
    value = 0
    for bit, (byte, mask) in enumerate([(low, 0x1), (low, 0x4), (low, 0x10), (low, 0x40),
                                        (high, 0x1), (high, 0x4), (high, 0x10), (high, 0x40)]):
        if byte & mask:
            value |= 1 << bit
    p = (parity & 0x3) | ((parity & 0x18) >> 1) | ((parity & 0x40) >> 2)
    encoded = value << 5 | p
    columns = (0x1, 0x2, 0x4, 0x8, 0x10, 0x1F, 0x1C, 0x1A, 0x19, 0x16, 0x15, 0xB, 0x7)
    syndrome = 0
    for bit, column in enumerate(columns):
        if encoded >> bit & 1:
            syndrome ^= column
    if syndrome in columns:
        encoded ^= 1 << columns.index(syndrome)
    return encoded >> 5 & 0xFF


def test_secded_byte_ok_matches_the_real_decoder_on_random_errors() -> None:
    """The exact per-byte decode probability agrees with TOSSIM 1.x's encoder and decoder run on 24-bit words
    with every bit flipped at BER 0.04 (20 000 words: within 4 binomial standard errors)."""
    rng = np.random.default_rng(5)
    ber, trials = 0.04, 20_000
    values = rng.integers(0, 256, trials)
    flips = (rng.random((trials, 24)) < ber).astype(np.int64)
    masks = flips @ (1 << np.arange(24))
    good = 0
    for value, mask in zip(values.tolist(), masks.tolist()):
        p, h, low = _encode(value)
        word = (p << 16 | h << 8 | low) ^ mask
        good += _decode(word >> 16 & 0xFF, word >> 8 & 0xFF, word & 0xFF) == value
    expected = float(secded_byte_ok(np.array(ber)))
    assert all(_decode(*_encode(v)) == v for v in range(256))
    assert abs(good / trials - expected) <= 4 * math.sqrt(expected * (1 - expected) / trials)


def test_air_time_is_the_real_frame_length() -> None:
    """A frame is on the air for 12 start bytes, 3 coded bytes per byte of payload + 7, and the 2-byte strength
    pulse: 47 byte times (9.4 ms) for a 4-byte payload, 122 (24.4 ms) for 29 bytes."""
    for payload, byte_times in ((4, 47), (29, 122)):
        assert MICA.air_time(payload + 14) / TICKS_PER_SECOND == pytest.approx(byte_times * BYTE_TIME)


def _star(ber: float, receivers: int, seed: int = 3) -> Simulation:
    links = {}
    for r in range(1, receivers + 1):
        links[(0, r)] = ber
        links[(r, 0)] = ber
    sim = Simulation(seed=seed, channel=LossyChannel(LossyTopology(receivers + 1, links)), profile="mica")
    sim.add_mote(0, 0.0, 0.0, ProbeAppC((5,), (5,)))
    for r in range(1, receivers + 1):
        sim.add_mote(r, 0.0, 0.0, ProbeAppC((5,), (5,)))
    return sim


@pytest.mark.parametrize("ber", [0.0, 0.004, 0.01])
def test_collision_free_prr_is_acquisition_times_every_byte_decoded(ber: float) -> None:
    """One sender, 40 receivers on links of one BER, 30 frames of 4 bytes: the delivery ratio is the acquisition
    probability times the SEC-DED byte probability to the 11th power, at TOSSIM's effective flip rate (4 standard
    errors)."""
    receivers, frames = 40, 30
    sim = _star(ber, receivers)
    sim.run(0.01)
    sender = probe(sim, 0)
    for _ in range(frames):
        assert sender.send(5, AM_BROADCAST_ADDR, b"\x00\x01\x02\x03") == SUCCESS
        sim.run(0.05)
    got = sum(len(probe(sim, i).received) for i in range(1, receivers + 1)) / (receivers * frames)
    flip = effective_ber(np.array(ber))
    expected = float(acquisition_probability(flip) * secded_byte_ok(flip) ** 11)
    assert abs(got - expected) <= 4 * math.sqrt(expected * (1 - expected) / (receivers * frames)) + 1e-9


def test_every_good_frame_to_a_mote_or_broadcast_is_acked_on_the_air() -> None:
    """A broadcast makes each receiver put 1 ms of ack on the air right after the frame, visible as ``radio.tx``
    records of AM type -1; a unicast is acked by its destination only, and its sender learns it."""
    sim = _star(0.0, 2)
    sent = []
    sim.bus.subscribe("radio.tx", sent.append)
    sim.run(0.01)
    sender = probe(sim, 0)
    assert sender.send(5, AM_BROADCAST_ADDR, b"\x01\x02\x03\x04") == SUCCESS
    sim.run(0.05)
    frame, acks = sent[0], sent[1:]
    assert frame.am_type == 5 and sorted(a.mote for a in acks) == [1, 2]
    assert all(a.am_type == -1 and a.time == frame.time + frame.air_time for a in acks)
    assert all(a.air_time / TICKS_PER_SECOND == pytest.approx(5 * BYTE_TIME) for a in acks)
    sent.clear()
    assert sender.send(5, 2, b"\x01\x02\x03\x04", ack=True) == SUCCESS
    sim.run(0.05)
    assert [r.mote for r in sent if r.am_type == -1] == [2]
    assert sender.done[-1][2] is True


def test_mac_waits_100_to_163_samples_from_the_mote_id_whatever_the_seed() -> None:
    """The first channel check comes 99 to 162 samples of 50 us after the send (ChannelMonC counts down to 1), and
    the wait is drawn from the mote id's RandomLFSR: the same under two seeds."""
    def first_waits(seed: int) -> list[float]:
        sim = _star(0.0, 8, seed=seed)
        sim.run(0.01)
        starts: dict[int, float] = {}
        sim.bus.subscribe("radio.tx", lambda r: starts.setdefault(r.mote, r.time / TICKS_PER_SECOND))
        t0 = sim.now
        for i in range(9):
            assert probe(sim, i).send(5, AM_BROADCAST_ADDR, b"\x00") == SUCCESS
        sim.run(0.0085)
        return [starts[i] - t0 for i in sorted(starts) if starts[i] - t0 < 0.0082]

    waits = first_waits(1)
    assert waits == first_waits(2) and len(waits) >= 1
    assert all(99 * 50e-6 <= w <= 162 * 50e-6 + 2e-4 for w in waits)


def test_secded_tables_decode_as_the_real_decoder() -> None:
    """motesim.radio.secded's encoder and table decoder agree with the transcribed SecDedEncoding on every byte and
    on 5 000 random 24-bit words."""
    from motesim.radio.secded import decode, encode

    assert all(tuple(encode(bytes([v])).tolist()) == _encode(v) for v in range(256))
    words = np.random.default_rng(9).integers(0, 1 << 24, 5_000).tolist()
    coded = np.array([(w >> 16 & 0xFF, w >> 8 & 0xFF, w & 0xFF) for w in words], dtype=np.uint8)
    assert list(decode(coded)) == [_decode(w >> 16 & 0xFF, w >> 8 & 0xFF, w & 0xFF) for w in words]

"""The exact chance that a TOSSIM 1.x mica receiver acquires a frame over a link with bit-error rate b.

TOSSIM 1.x's receive path (``tos/platform/pc/``), for a receiver searching an otherwise silent channel:

* **Samples.** ChannelMonC samples the channel every 200 ticks of the 4 MHz clock, i.e. every *other* bit of the
  40 kbit/s frame (a bit lasts 100 ticks): sample j reads bit 2j + p of the frame, p in {0, 1} the phase of the
  receiver's sample clock against the sender's bit clock. Before the frame the channel is silent (0); every bit of the
  frame arrives flipped with the link's BER, both ways, independently. The 12 raw start bytes
  (:data:`START_BYTES`) come in pairs of equal bits, so the sampled start bytes are the same at both phases.
* **Preamble.** In its idle state ChannelMonC shifts each sample into ``CM_search[0]``; when ``(CM_search[0] &
  0x777) == 0x707`` (the pattern ``111?000?111`` over the last 11 samples) it starts the start-symbol search: both
  search registers cleared, a budget of 30.
* **Start symbol.** Each further sample costs one of the budget; at 0 the search gives up (that sample is dropped) and
  the idle state goes on with ``CM_search[0]`` holding search register 0. Otherwise the sample is shifted into one of
  two 9-bit registers, alternately (``CM_lastBit``, not reset), and the start symbol is detected when that register
  reads ``0x135``: so two interleaved phases of one sample in four bits, 29 samples at most.
* **Bit clock.** RadioTimingC waits 400 ticks after the detection, then for the first 1 that a neighbour *sends*
  (not as received: no bit error) in the next 400 ticks, and SpiByteFifoC reads bits from 419 ticks after it (819
  ticks after the wait if none comes). The reading is byte-aligned with the frame's first coded byte (bit 96) when
  the detection came at sample 42 or 43, where the start bytes put it (:data:`ALIGNED_SAMPLES`): the wait then ends
  inside the zeros of the last start byte ``0f`` and the first 1 it meets is that byte's bit 4. A detection one
  sample early aligns only for the tenth of phases whose sample falls in the last 19 ticks of an odd bit, and has a
  chance below 10^-7 at BER <= 0.1; it is counted as a miss. Any other detection reads the frame shifted and fails
  its CRC.

:func:`detection_distribution` runs ChannelMonC's search as a Markov chain, exactly: the idle history (11 samples)
as one distribution, and per preamble detection time the two search registers as two independent distributions
(they read disjoint samples), with the give-up returning register 0's content to the idle state (register 0 is
either of the two with equal weight). The chance of acquisition is a polynomial in b of degree at most the number of
samples read (44): :func:`chebyshev_coefficients` interpolates it through 64 exact values over [0, 1], and
:func:`acquisition_probability` looks up the stored coefficients' values at TOSSIM's flip probabilities.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

START_BYTES = bytes((0xF0, 0xF0, 0xF0, 0xFF, 0x00, 0xFF, 0x0F, 0x00, 0xFF, 0x0F, 0x0F, 0x0F))
"""The raw bytes TOSSIM 1.x's mica radio sends before the coded frame (``hpl.c``'s ``TOSH_MHSR_start``)."""
PREAMBLE_MASK, PREAMBLE = 0x777, 0x707
START_SYMBOL = 0x135
SEARCH_BUDGET = 30
"""ChannelMonC's ``CM_startSymBits``: the 30th sample after the preamble ends a fruitless search."""
ALIGNED_SAMPLES = (42, 43)
"""The detection samples after which RadioTimingC's bit clock reads the frame from its first coded bit (module
docstring; :func:`read_start` derives them)."""
_FIRST_CODED_BIT = 8 * len(START_BYTES)
_HORIZON = max(ALIGNED_SAMPLES) + 1
_NODES = 64
_PREAMBLE_STATES = (np.arange(2048) & PREAMBLE_MASK) == PREAMBLE


def start_bits() -> np.ndarray:
    """The start bytes' bits, first sent first."""
    return np.unpackbits(np.frombuffer(START_BYTES, dtype=np.uint8))


def read_start(sample: int, phase: int, bits: np.ndarray) -> int:
    """The frame bit SpiByteFifoC's first read falls in when the start symbol was detected at ``sample`` (the sample
    at ``200·sample + phase`` ticks after the first bit began; ``phase`` in 1..199, off the bit edges) and the sender
    sends ``bits``: RadioTimingC's 400-tick wait, its window for the first sent 1, and the 419/819-tick offsets."""
    at = 200 * sample + phase + 400  # ticks after the first bit began
    first, last = at // 100 + 1, (at + 400 - 1) // 100  # bits that begin inside the window (at, at + 400)
    for bit in range(first, min(last, len(bits) - 1) + 1):
        if bits[bit]:
            return bit + 4
    return (at + 819) // 100


def detection_distribution(ber: np.ndarray, horizon: int = _HORIZON, phase: int = 0) -> np.ndarray:
    """A (horizon, len(ber)) array: entry [j, i] is the chance that a receiver over a link with bit-error rate
    ``ber[i]`` detects the start symbol at sample j (reading bit 2j + ``phase`` of the start bytes, then silence)."""
    b = np.asarray(ber, dtype=float)
    bits = np.zeros(max(2 * horizon + 2, _FIRST_CODED_BIT), dtype=np.uint8)
    bits[:_FIRST_CODED_BIT] = start_bits()
    idle = np.zeros((2048, len(b)))
    idle[0] = 1.0
    searches: list[list] = []  # [start sample, mass, register taking the odd samples, the other]
    detected = np.zeros((horizon, len(b)))
    for j in range(horizon):
        one = (1.0 - b) if bits[2 * j + phase] else b
        zero = 1.0 - one
        alive = []
        gave_up = np.zeros((512, len(b)))
        for search in searches:
            begun, mass, odd, even = search
            k = j - begun
            if k == SEARCH_BUDGET:
                # give up, dropping this sample: CM_search[0] is either register, equally likely; the other must not
                # have hit either
                gave_up += 0.5 * mass * (odd * even.sum(axis=0) + even * odd.sum(axis=0))
                continue
            register = odd if k % 2 else even
            shifted = np.empty_like(register)
            shifted[0::2] = zero * (register[:256] + register[256:])
            shifted[1::2] = one * (register[:256] + register[256:])
            detected[j] += mass * shifted[START_SYMBOL] * (even if k % 2 else odd).sum(axis=0)
            shifted[START_SYMBOL] = 0.0
            search[2 if k % 2 else 3] = shifted
            alive.append(search)
        searches = alive
        moved = np.empty_like(idle)
        moved[0::2] = zero * (idle[:1024] + idle[1024:])
        moved[1::2] = one * (idle[:1024] + idle[1024:])
        preamble = moved[_PREAMBLE_STATES].sum(axis=0)  # the new history shows the preamble: search
        moved[_PREAMBLE_STATES] = 0.0
        moved[:512] += gave_up
        idle = moved
        fresh = np.zeros((512, len(b)))
        fresh[0] = 1.0
        searches.append([j, preamble, fresh, fresh.copy()])
    return detected


def chebyshev_coefficients() -> np.ndarray:
    """The acquisition polynomial's Chebyshev coefficients over b in [0, 1], from :func:`detection_distribution` at
    64 Chebyshev points (exact for a polynomial of degree <= 63), the first :data:`_KEPT` of them (the rest are below
    10^-13): :data:`_COEFFICIENTS` is their stored value."""
    nodes = np.polynomial.chebyshev.chebpts2(_NODES) * 0.5 + 0.5
    values = detection_distribution(nodes)[list(ALIGNED_SAMPLES)].sum(axis=0)
    return np.polynomial.Chebyshev.fit(nodes, values, _NODES - 1, domain=[0.0, 1.0]).coef[:_KEPT]


_KEPT = 32
_COEFFICIENTS = np.array((
    0.17012323633102092, -0.31550256446540453, 0.25042658283381286, -0.1673599115617625, 0.09023007901738901,
    -0.03436441830103334, 0.003138681422674211, 0.008810013080294233, -0.009825186813673444, 0.006808672806208912,
    -0.003608320035545822, 0.0015190725504280968, -0.0004941796574767627, 0.00010625852104979382,
    -1.9067212545265941e-07, -1.352326513849514e-05, 8.167141509887177e-06, -3.2950093397915666e-06,
    1.0563988671119405e-06, -2.867907108435585e-07, 6.962345974597068e-08, -1.638292882615406e-08,
    4.099957522895046e-09, -1.1100313311708029e-09, 2.968639470304639e-10, -6.982999582121655e-11,
    1.305790440212611e-11, -1.7316132832892682e-12, 1.6567042338533128e-13, -5.297091237899392e-14,
    3.661224826195165e-14, -1.718268313543788e-14,
))
"""What :func:`chebyshev_coefficients` computes (about 0.7 CPU-s), stored; tests/test_tossim1_rx.py checks them."""


@lru_cache(maxsize=1)
def _table() -> tuple[np.ndarray, np.ndarray]:
    """The stored polynomial at every flip probability TOSSIM 1.x can apply (multiples of 10^-5, 0 to 1): one
    vectorised evaluation, so that a reception costs a lookup."""
    grid = np.arange(_STEPS + 1) / _STEPS
    values = np.clip(np.polynomial.chebyshev.chebval(2.0 * grid - 1.0, _COEFFICIENTS), 0.0, 1.0)
    values[0] = 1.0
    return grid, values


_STEPS = 100_000


def acquisition_probability(ber: np.ndarray) -> np.ndarray:
    """The chance a receiver acquires a frame over a link with ``ber`` (the flip probability TOSSIM 1.x applies, a
    multiple of 10^-5): detects its start symbol where the bit clock then reads the frame from its first coded bit
    (exact to 10^-12 there, 1 at BER 0; linear in between)."""
    grid, values = _table()
    return np.interp(np.asarray(ber, dtype=float), grid, values)

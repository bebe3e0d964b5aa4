"""Radio profiles: air time, CSMA parameters and how bit errors hit a frame.

``cc2420`` uses TOSSIM 2's CSMA defaults (tos/lib/tossim/sim_csma.h): 65536 symbols/s, 4 bits per symbol, a
12-symbol preamble, initial backoff 20-640 symbols, congestion backoff 20-160 symbols, 1 free CCA sample,
11-symbol rx/tx turnaround and a 34-symbol ack time. Bit errors hit the frame's bits directly (802.15.4 has no FEC).

``mica`` is TOSSIM 1.x's mica radio as ``make pc`` builds it (``tos/platform/pc``: MicaHighSpeedRadioM,
ChannelMonC, SecDedEncoding, SpiByteFifoC; docs/radio.md): 40 kbit/s; on the air the 12 raw start bytes, then
length + 7 bytes (5-byte header, payload, CRC-16) each SEC-DED coded into 3 bytes, then a 2-byte strength pulse;
every bit flips with the link's BER both ways. A frame is acquired with
:func:`~motesim.radio.mica_acquisition.acquisition_probability` (exact: ChannelMonC's search as a Markov chain) and each
coded byte decodes right with :func:`secded_byte_ok` (exact: the decoder's 13 used bits enumerated); wrong bytes
go to the real CRC check, which lets some through. A receiver whose length byte decoded short spoils the frame for
the others (:mod:`motesim.radio.mica_rx`, applied by the medium). The MAC is :class:`~motesim.radio.mica.MicaRadio`.

``mica-padded`` keeps the model motesim had before: frames padded to the 36-byte TOS_Msg, EmpiricalModel's 21:8
analysis of a codeword (no data-bit error, or one with its 5 checking parity bits intact), a 9-bit start symbol that
must arrive intact, 24-byte-time backoff units, acks not on the air. Under it a link drawn with loss L % loses L %
of frames, as the loss-to-BER table was computed for that frame.
"""

from __future__ import annotations

import binascii
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from motesim.kernel.clock import TICKS_PER_SECOND
from motesim.radio.message import FOOTER_LENGTH, HEADER_LENGTH
from motesim.radio.mica_acquisition import acquisition_probability
from motesim.radio.secded import wrong_decodes


@dataclass(frozen=True)
class RadioProfile:
    """Timing and error model of one radio; all durations in ticks unless named otherwise."""

    name: str
    bit_rate: float
    """Raw bits per second on the air."""
    coded_bits_per_byte: int
    preamble_bits: int
    min_frame_bytes: int
    init_backoff: tuple[int, int]
    """Initial backoff window in units of ``backoff_unit`` ticks: a uniform draw in [low, high)."""
    congestion_backoff: tuple[int, int]
    backoff_unit: int
    turnaround: int
    ack_time: int
    idle_bits_required: int
    """Channel counts as idle only after this many silent bit times (0: a single clear sample suffices)."""
    error_model: str
    """``raw`` (every frame bit flips with the link's BER), ``secded`` (``mica-padded``) or ``tossim1`` (``mica``;
    see the module docstring)."""
    start_symbol_bits: int = 0
    tail_bits: int = 0
    """Bits on the air after the frame (TOSSIM 1.x's strength pulse)."""
    mac: str = "csma"
    """The MAC a bit-error medium makes for this profile: ``csma`` (:class:`~motesim.radio.csma_radio.CsmaRadio`) or
    ``tossim1`` (:class:`~motesim.radio.mica.MicaRadio`)."""

    def air_time(self, frame_length: int) -> int:
        """Ticks on the air for a frame of ``frame_length`` bytes (header + payload + CRC)."""
        data_bytes = self.wire_bytes(frame_length)
        bits = self.preamble_bits + self.start_symbol_bits + data_bytes * self.coded_bits_per_byte + self.tail_bits
        return round(bits * TICKS_PER_SECOND / self.bit_rate)

    @property
    def bit_time(self) -> int:
        return round(TICKS_PER_SECOND / self.bit_rate)

    def wire_bytes(self, frame_length: int) -> int:
        """Data bytes on the air for a frame of ``frame_length`` bytes: TOSSIM 1.x sends payload + 7 (its 5-byte
        header and the CRC) whatever motesim's own header; padded profiles send at least ``min_frame_bytes``."""
        if self.error_model == "tossim1":
            return frame_length - HEADER_LENGTH - FOOTER_LENGTH + TOS1_OVERHEAD
        return max(frame_length, self.min_frame_bytes)

    def to_air(self, frame: bytes) -> bytes:
        """The bytes on the air for a sealed frame. CC2420: the frame itself. Fixed-size radios (mica's 36-byte
        TOS_Msg): zero padding up to the size, and a CRC over everything before it, length byte included."""
        if not self.min_frame_bytes:
            return frame
        body = frame[:-2] + bytes(max(0, self.min_frame_bytes - len(frame)))
        return body + binascii.crc_hqx(body, 0).to_bytes(2, "little")

    def check(self, wire: bytes) -> bool:
        """The receiver's CRC and length check on the bytes that arrived."""
        if len(wire) < 14:
            return False
        if not self.min_frame_bytes:
            return wire[0] == len(wire) - 1 and binascii.crc_hqx(wire[1:-2], 0) == int.from_bytes(wire[-2:], "little")
        if binascii.crc_hqx(wire[:-2], 0) != int.from_bytes(wire[-2:], "little"):
            return False
        return 13 <= wire[0] <= len(wire) - 1

    def from_air(self, wire: bytes) -> bytes:
        """Undo :meth:`to_air` after :meth:`check`: the compact frame its length byte describes, CRC resealed."""
        if not self.min_frame_bytes:
            return wire
        body = wire[: wire[0] + 1 - 2]
        return body + binascii.crc_hqx(body[1:], 0).to_bytes(2, "little")

    def error_rates(self, ber: np.ndarray) -> np.ndarray:
        """The probabilities :meth:`corrupt` draws its binomials with, one column per link of bit-error rate
        ``ber``: ``raw``, the BER itself (one row); ``secded``, the start symbol's bit-error rate (with a start
        symbol) then the chance that a 21:8 codeword arrives corrupted, ``1 - q**8 - 8 * ber * q**12`` for
        ``q = 1 - ber``. A medium computes them once per sender's links and gathers the receivers of each frame."""
        ber = np.asarray(ber, dtype=float)
        if self.error_model == "raw":
            return ber.reshape(1, -1)
        if self.error_model == "tossim1":
            return _tossim1_rates(ber)
        p_bad = self.codeword_rates(ber)
        assert p_bad is not None
        return np.stack((ber, p_bad)) if self.start_symbol_bits else p_bad.reshape(1, -1)

    def codeword_rates(self, ber: np.ndarray) -> np.ndarray | None:
        """The row :meth:`error_rates` adds to the BER itself: secded's chance of a corrupted 21:8 codeword per link,
        or None for the raw model. A medium keeps this per sender's links, not the whole :meth:`error_rates`
        (whose BER row would copy the links' own BER array)."""
        if self.error_model == "raw":
            return None
        ber = np.asarray(ber, dtype=float)
        if self.error_model == "tossim1":
            return _tossim1_rates(ber)
        q = 1.0 - ber
        return 1.0 - q**8 - 8 * ber * q**12

    def gather_rates(self, ber: np.ndarray, codeword: np.ndarray | None, positions: list[int]) -> np.ndarray:
        """``error_rates(ber)[:, positions]``, from the links' BER and their :meth:`codeword_rates`, without making
        the whole matrix: the same numbers."""
        if codeword is None:
            return np.asarray(ber, dtype=float).take(positions)[None, :]
        if codeword.ndim == 2:  # tossim1: both rows are per link already
            return codeword.take(positions, axis=1)
        if not self.start_symbol_bits:
            return codeword.take(positions)[None, :]
        rates = np.empty((2, len(positions)))
        rates[0] = ber.take(positions)  # an assignment converts a BER array of another float type, as asarray did
        codeword.take(positions, out=rates[1])
        return rates

    def corrupt(self, frame: bytes, ber: np.ndarray | None, rng: np.random.Generator,
                rates: np.ndarray | None = None) -> list[tuple[bytes | None, int]]:
        """Apply bit errors to one frame at several receivers (one BER each).

        Returns, per receiver, the received bytes (None when the frame was never detected: a start-symbol hit)
        and the number of data bits that arrived wrong. ``rates`` (optional) are those receivers' columns of
        :meth:`error_rates`, precomputed; then ``ber`` is not needed.
        """
        if rates is None:
            assert ber is not None
            rates = self.error_rates(ber)
        n = rates.shape[1]
        out: list[tuple[bytes | None, int]] = [(frame, 0)] * n
        length = len(frame)
        if self.error_model == "raw":
            nbits = length * 8
            flips = rng.binomial(_trials(n, nbits), rates[0]).tolist()
            flipped = [i for i in range(n) if flips[i]]
            if flipped:
                counts = [flips[i] for i in flipped]
                hit = _distinct_places(rng, np.array(counts), nbits)
                masks = np.packbits(hit, axis=1, bitorder="little")
                _apply(out, frame, masks, flipped, counts)
            return out
        # secded: start symbol, then one 21:8 codeword per wire byte; tossim1: acquisition, then SEC-DED bytes
        wire = self.wire_bytes(length)
        if self.error_model == "tossim1":
            draws = rng.binomial(_trials(n, 1, wire), rates.reshape(-1)).tolist()
            sync_errors, bad = draws[:n], draws[n:]
        elif self.start_symbol_bits:
            # One binomial call draws the start-symbol errors of every receiver, then the bad codewords of every
            # receiver: the same numbers, in the same order, as two calls (and half the numpy overhead).
            draws = rng.binomial(_trials(n, self.start_symbol_bits, wire), rates.reshape(-1)).tolist()
            sync_errors, bad = draws[:n], draws[n:]
        else:
            sync_errors, bad = [0] * n, rng.binomial(_trials(n, wire), rates[0]).tolist()
        rows: list[int] = []
        for i in range(n):
            if sync_errors[i]:
                out[i] = (None, 0)
            elif bad[i]:
                rows.append(i)
        if rows:
            hit = _distinct_places(rng, np.array([min(bad[i], length) for i in rows]), length)
            masks = np.where(hit, rng.integers(1, 256, size=hit.shape), 0).astype(np.uint8)
            _apply(out, frame, masks, rows, None)
        return out


TOS1_OVERHEAD = 7
"""TinyOS 1.x's bytes around the payload on the air: addr (2), type, group, length, CRC (2)."""

@lru_cache(maxsize=1)
def secded_weights() -> tuple[int, ...]:
    """How many error patterns of each weight (0..13) over the decoder's 13 bits still decode to the right byte
    (the same for every byte: the code is linear): all patterns less :func:`~motesim.radio.secded.wrong_decodes`."""
    wrong = wrong_decodes(0).sum(axis=0).tolist()
    return tuple(math.comb(13, weight) - wrong[weight] for weight in range(14))


def secded_byte_ok(ber: np.ndarray) -> np.ndarray:
    """The chance a SEC-DED coded byte decodes to the byte sent when every bit flips with ``ber`` (exact; the
    11 complement bits the decoder ignores do not matter)."""
    ber = np.asarray(ber, dtype=float)
    q = 1.0 - ber
    ok = np.zeros_like(ber)
    for weight, count in enumerate(secded_weights()):
        if count:
            ok += count * ber**weight * q ** (13 - weight)
    return ok


def effective_ber(ber: np.ndarray) -> np.ndarray:
    """The flip probability TOSSIM 1.x really applies: ``rand() % 100000 / 1e5 < ber``, i.e. ceil(ber * 1e5) / 1e5."""
    return np.ceil(np.asarray(ber, dtype=float) * 1e5 - 1e-9) / 1e5


def _tossim1_rates(ber: np.ndarray) -> np.ndarray:
    """Per link: the chance acquisition fails, then the chance a coded byte decodes wrong."""
    flip = effective_ber(ber)
    return np.stack((1.0 - acquisition_probability(flip), 1.0 - secded_byte_ok(flip)))


def _trials(count: int, *per_receiver: int) -> np.ndarray:
    """Trial counts for one vectorised binomial call: ``per_receiver[0]`` repeated ``count`` times, then the next."""
    key = (count, per_receiver)
    trials = _TRIALS.get(key)
    if trials is None:
        trials = np.repeat(np.array(per_receiver, dtype=np.int64), count)
        trials.flags.writeable = False
        _TRIALS[key] = trials
    return trials


_TRIALS: dict[tuple[int, tuple[int, ...]], np.ndarray] = {}


def _apply(out: list[tuple[bytes | None, int]], frame: bytes, masks: np.ndarray, rows: list[int],
           errors: list[int] | None) -> None:
    """Store ``frame ^ masks[j]`` as the reception of receiver ``rows[j]``, with its number of wrong bits (the
    mask's bit count unless ``errors`` gives them)."""
    length = len(frame)
    received = (masks ^ np.frombuffer(frame, dtype=np.uint8)).tobytes()
    flipped = masks.tobytes()
    for j, row in enumerate(rows):
        start = j * length
        wrong = errors[j] if errors is not None else int.from_bytes(flipped[start:start + length], "little").bit_count()
        out[row] = (received[start:start + length], wrong)


def _distinct_places(rng: np.random.Generator, counts: np.ndarray, size: int) -> np.ndarray:
    """A boolean (len(counts), size) matrix whose row i has counts[i] True cells at distinct uniform places."""
    ranks = rng.random((len(counts), size)).argsort(axis=1).argsort(axis=1)
    return ranks < counts[:, None]


def _symbols(count: int) -> int:
    return round(count * TICKS_PER_SECOND / 65536)


CC2420 = RadioProfile(
    name="cc2420",
    bit_rate=65536 * 4,
    coded_bits_per_byte=8,
    preamble_bits=12 * 4,
    min_frame_bytes=0,
    init_backoff=(20, 640),
    congestion_backoff=(20, 160),
    backoff_unit=_symbols(1),
    turnaround=_symbols(11),
    ack_time=_symbols(34),
    idle_bits_required=0,
    error_model="raw",
)

def _samples(count: int) -> int:
    """ChannelMonC's channel samples (every 200 ticks of TOSSIM 1.x's 4 MHz clock: 50 us) in kernel ticks."""
    return round(count * TICKS_PER_SECOND / 20_000)


MICA = RadioProfile(
    name="mica",
    bit_rate=40_000,
    coded_bits_per_byte=24,
    preamble_bits=12 * 8,
    min_frame_bytes=0,
    init_backoff=(99, 163),
    congestion_backoff=(49, 561),
    backoff_unit=_samples(1),
    turnaround=round(TICKS_PER_SECOND / 40_000),
    ack_time=round((5 * 8 * 100 + 150) * TICKS_PER_SECOND / 4_000_000),
    idle_bits_required=24,
    error_model="tossim1",
    tail_bits=2 * 8,
    mac="tossim1",
)

MICA_PADDED = RadioProfile(
    name="mica-padded",
    bit_rate=40_000,
    coded_bits_per_byte=24,
    preamble_bits=18 * 8,
    min_frame_bytes=36,
    init_backoff=(1, 64),
    congestion_backoff=(1, 32),
    backoff_unit=round(24 * TICKS_PER_SECOND / 40_000),
    turnaround=round(12 * TICKS_PER_SECOND / 40_000),
    ack_time=round(5 * 24 * TICKS_PER_SECOND / 40_000),
    idle_bits_required=12,
    error_model="secded",
    start_symbol_bits=9,
)

PROFILES: dict[str, RadioProfile] = {"cc2420": CC2420, "mica": MICA, "mica-padded": MICA_PADDED}


def profile_named(name: str) -> RadioProfile:
    """The profile called ``name``; ValueError listing the known ones otherwise."""
    try:
        return PROFILES[name]
    except KeyError:
        raise ValueError(f"Unknown radio profile {name!r} (known: {', '.join(sorted(PROFILES))})") from None

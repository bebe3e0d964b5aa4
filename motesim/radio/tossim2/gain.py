"""TOSSIM 2's gain radio: ``sim_gain`` links, ``CpmModelC`` reception and ``TossimPacketModelC`` CSMA.

Every directed link in the gain table carries a reception (no sensitivity cut-off) at power 0 dBm + gain. A
reception's fate, as CpmModelC decides it (read from tinyos-main's ``tos/lib/tossim/CpmModelC.nc``):

* at its start: lost if the receiver is off, if an SNR coin fails (noise = CPM noise power-summed with every
  outstanding reception at that receiver), if the receiver is locked on another reception, or if the receiver's
  last transmission ends inside it; otherwise the receiver locks onto it. Every outstanding reception at the
  receiver then flips an SIR coin (its power against the new one) and is lost if the coin fails;
* a sender going on the air loses every reception outstanding at it;
* at its end: a second SNR coin against noise plus the other outstanding receptions; the end of *any*
  reception unlocks the receiver (CpmModelC's ``receiving = 0``);
* the packet layer drops a good reception while its own radio is between a clear CCA and sendDone.

The coins use PRR = (1 - erfc(0.9794 (SNR - 2.3851) / sqrt 2) / 2) ^ 46. The channel is clear iff noise
power-summed with every outstanding reception is below the threshold (-72 dBm). CSMA timing follows
``sim_csma.h`` in TOSSIM's 10^10 ticks per second; see :class:`CsmaParams`.

Where TOSSIM runs one event per reception, :class:`GainMedium` decides one transmission at all its receivers
with numpy operations (one event at the start and one at the end); only the receptions that survive become
events of the receiving motes.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
from scipy.special import erfc

from motesim.errors import MotesimError
from motesim.kernel.clock import TICKS_PER_SECOND, format_time
from motesim.kernel.core import Event, Kernel, Priority
from motesim.nesc import EBUSY, EOFF, SUCCESS, Status
from motesim.radio.contract import SendDone, angle_of_arrival
from motesim.radio.csma import CsmaMac
from motesim.radio.message import AM_BROADCAST_ADDR, FCF_ACK_REQUEST
from motesim.radio.tossim2.lqi import lqi_of
from motesim.radio.tossim2.noise import NoiseBank, NoiseModel, ms_of
from motesim.safeio import InputFileError, read_text

if TYPE_CHECKING:
    from motesim.radio.contract import RadioMote

_RADIO = Priority.RADIO
_SQRT2 = math.sqrt(2.0)


def prr_from_snr(snr: np.ndarray | float) -> np.ndarray:
    """CpmModelC's ``prr_estimate_from_snr``: the CC2420 curve, 0 below about 0 dB, 1 above about 9 dB.

    Below -1 dB the curve is under 1e-90, far below the smallest non-zero uniform draw (2^-53): it is returned as
    0 without evaluating erfc, which changes a coin only when the draw is exactly 0.0."""
    x = np.asarray(snr, dtype=np.float64)
    out = np.zeros(x.shape)
    live = x > -1.0
    if live.any():
        out[live] = np.power(1.0 - 0.5 * erfc(0.9794 * (x[live] - 2.3851) / _SQRT2), 46)
    return out


def _prr1(snr: float) -> float:
    return (1.0 - 0.5 * math.erfc(0.9794 * (snr - 2.3851) / _SQRT2)) ** 46


@dataclass
class CsmaParams:
    """``sim_csma.h``'s parameters (TOSSIM's ``MAC`` object sets them); times in symbols unless noted."""

    init_high: int = 640
    init_low: int = 20
    high: int = 160
    low: int = 20
    symbols_per_sec: int = 65536
    bits_per_symbol: int = 4
    preamble_length: int = 12
    exponent_base: int = 1
    max_iterations: int = 0
    min_free_samples: int = 1
    rxtx_delay: int = 11
    ack_time: int = 34

    @property
    def symbol_ticks(self) -> int:
        """Ticks per symbol, truncated as TOSSIM's integer ``sim_ticks_per_sec() / symbols_per_sec`` (152 587)."""
        return TICKS_PER_SECOND // self.symbols_per_sec

    def air_symbols(self, length: int, ack: bool) -> int:
        """Symbols on the air for a packet of ``length`` bytes (payload + header 11 + footer 2)."""
        return (8 * length) // self.bits_per_symbol + self.preamble_length + (self.ack_time if ack else 0)


class GainLinks:
    """The gain table: directed links ``src -> dst`` with a gain in dB, by mote id (``Radio.add`` and friends)."""

    def __init__(self) -> None:
        self._out: dict[int, dict[int, float]] = {}
        self.version = 0

    def add(self, src: int, dst: int, gain: float) -> None:
        try:
            g = float(gain)
        except (TypeError, ValueError):
            raise GainFileError(f"Link {src} -> {dst}: gain must be a number of dB, got {gain!r}") from None
        if not math.isfinite(g):
            raise GainFileError(f"Link {src} -> {dst}: gain must be a finite number of dB, got {gain!r}")
        self._out.setdefault(int(src), {})[int(dst)] = g
        self.version += 1

    def remove(self, src: int, dst: int) -> None:
        if self._out.get(int(src), {}).pop(int(dst), None) is not None:
            self.version += 1

    def gain(self, src: int, dst: int) -> float:
        """The link's gain, or 0.0 when there is no link (as ``sim_gain_value``)."""
        return self._out.get(int(src), {}).get(int(dst), 0.0)

    def connected(self, src: int, dst: int) -> bool:
        return int(dst) in self._out.get(int(src), {})

    def out(self, src: int) -> dict[int, float]:
        return self._out.get(int(src), {})

    def __len__(self) -> int:
        return sum(len(d) for d in self._out.values())


def read_topology(path: str | os.PathLike[str],
                  links: GainLinks | None = None) -> tuple[GainLinks, dict[int, tuple[float, float]]]:
    """Read a TOSSIM topology file: ``gain SRC DST DB`` lines, ``noise NODE MEAN RANGE`` lines (returned), and the
    tutorial's bare ``SRC DST DB`` lines. Errors name the file, line and column."""
    links = links if links is not None else GainLinks()
    noise: dict[int, tuple[float, float]] = {}
    try:
        text = read_text(path, "topology file")
    except InputFileError as exc:
        raise GainFileError(str(exc)) from None
    for lineno, line in enumerate(text.splitlines(), 1):
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        kind = parts[0] if parts[0] in ("gain", "noise") else "gain"
        fields = parts[1:] if parts[0] in ("gain", "noise") else parts
        want = 3
        if len(fields) != want:
            col = line.find(parts[0]) + 1
            raise GainFileError(f"{path}, line {lineno}, column {col}: expected '{kind}' and {want} numbers, "
                                f"got {line.strip()[:80]!r}")
        ids = fields[:1 + (kind == "gain")]
        bad = next((f for f in ids if not _ID.fullmatch(f) or int(f) > 0xFFFE), None) or next(
            (f for f in fields if not _is_number(f)), None)
        if bad is not None:
            raise GainFileError(f"{path}, line {lineno}, column {line.find(bad) + 1}: {bad[:40]!r} is not a "
                                f"{'mote id (0 to 65534)' if bad in ids else 'finite number'}")
        if kind == "gain":
            links.add(int(fields[0]), int(fields[1]), float(fields[2]))
        else:
            noise[int(fields[0])] = (float(fields[1]), float(fields[2]))
    return links, noise


_ID = re.compile(r"[0-9]{1,5}")
_NUMBER = re.compile(r"[-+]?([0-9]{1,30}(\.[0-9]{0,30})?|\.[0-9]{1,30})([eE][-+]?[0-9]{1,3})?")


class GainFileError(MotesimError, ValueError):
    """A TOSSIM topology (gain) file that cannot be read; the message names the file, line and column."""


def _is_number(text: str) -> bool:
    """A decimal number of the file format (no ``nan``, ``inf``, ``1_0``) that is finite as a double."""
    return bool(_NUMBER.fullmatch(text)) and math.isfinite(float(text))


class _Air:
    """One transmission and its receptions: receiver indices, powers, and per-receiver fate."""

    __slots__ = ("sender", "frame", "end", "ack", "dest", "idx", "power", "mw", "rpower", "lost", "where",
                 "strength", "event")

    def __init__(self, sender: int, frame: bytes, end: int, ack: bool, dest: int, idx: np.ndarray,
                 power: np.ndarray, rpower: np.ndarray, n: int) -> None:
        self.sender = sender
        self.frame = frame
        self.end = end
        self.ack = ack
        self.dest = dest
        self.idx = idx
        self.power = power
        self.rpower = rpower
        self.mw = np.power(10.0, power / 10.0)
        self.lost = np.zeros(len(idx), dtype=bool)
        self.where = np.full(n, -1, dtype=np.int64)  # receiver index -> position in idx
        self.where[idx] = np.arange(len(idx))
        self.strength = np.zeros(len(idx), dtype=np.int8)
        self.event: Event | None = None


class GainMedium:
    """The air of the gain radio (see the module docstring). Made before the motes; links and noise models may
    be set until the first event runs."""

    kind = "gain"

    channel = None  # no position-based link model: the simulation keeps the positions

    def __init__(self, kernel: Kernel, links: GainLinks | None = None, csma: CsmaParams | None = None,
                 block_ms: int = 1000, mac: "Callable[[RadioMote, int, GainMedium], GainRadio] | None" = None) -> None:
        self.kernel = kernel
        self.mac = mac if mac is not None else GainRadio
        self.links = links if links is not None else GainLinks()
        self.csma = csma if csma is not None else CsmaParams()
        self.block_ms = block_ms
        self.rng = kernel.random.for_model("tossim2-gain")
        self.lqi_rng = kernel.random.for_model("tossim2-lqi")  # its own stream: LQI draws move no other coin
        self.radios: list[GainRadio] = []
        self.noise_models: dict[int, NoiseModel] = {}  # by mote id
        self.clear_threshold: dict[int, float] = {}    # by mote id, default -72 dBm
        self.bank: NoiseBank | None = None
        self._links_version = -1
        self._tables: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.active: list[_Air] = []
        self.link_ok: np.ndarray | None = None  # set to an N x N int array to count good receptions per link
        self.sent_by: np.ndarray | None = None
        self.counts = {"transmissions": 0, "receptions": 0, "ok": 0, "lost_start": 0, "lost_end": 0,
                       "dropped_transmitting": 0, "acks": 0}

    # -- the medium contract -------------------------------------------------------------------------------
    def make_radio(self, mote: "RadioMote", index: int) -> "GainRadio":
        radio = self.mac(mote, index, self)
        self.radios.append(radio)
        return radio

    def attach(self, radios: list[Any], positions: np.ndarray) -> None:
        n = len(radios)
        self.n = n
        self.id_of = np.array([r.mote.id for r in radios], dtype=np.int64)
        self.index_of = {int(i): k for k, i in enumerate(self.id_of)}
        self.running = np.zeros(n, dtype=bool)
        self.locked = np.zeros(n, dtype=bool)
        self.cpm_transmitting = np.zeros(n, dtype=bool)
        self.pm_transmitting = np.zeros(n, dtype=bool)
        self.tx_end = np.zeros(n, dtype=np.int64)
        self.inflow = np.zeros(n, dtype=np.float64)
        self.outstanding = np.zeros(n, dtype=np.int32)  # receptions in progress at each radio
        self.threshold = np.array([self.clear_threshold.get(int(i), -72.0) for i in self.id_of])
        self.bank = NoiseBank([self.noise_models.get(int(i)) for i in self.id_of],
                              self.kernel.random.for_model("tossim2-noise"), self.block_ms)
        self.positions = positions

    def set_radio_on(self, index: int, on: bool) -> None:
        self.running[index] = on

    def stats(self) -> dict[str, int]:
        return dict(self.counts)

    # -- links ---------------------------------------------------------------------------------------------
    def _links_of(self, sender: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._links_version != self.links.version:
            self._tables = [self._table(i) for i in range(self.n)]
            self._links_version = self.links.version
        return self._tables[sender]

    def _table(self, sender: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        src = int(self.id_of[sender])
        index_of = self.index_of
        pairs = [(index_of[d], g) for d, g in self.links.out(src).items() if d in index_of]
        idx = np.array([p[0] for p in pairs], dtype=np.int64)
        gain = np.array([p[1] for p in pairs], dtype=np.float64)
        rgain = np.array([self.links.gain(int(self.id_of[k]), src) for k in idx.tolist()], dtype=np.float64)
        return idx, gain, rgain

    # -- noise ---------------------------------------------------------------------------------------------
    def noise_dbm(self, index: int) -> float:
        """CPM noise at radio ``index`` now, power-summed with every reception outstanding there
        (CpmModelC's ``packetNoise``)."""
        assert self.bank is not None
        n = self.bank.noise_one(index, ms_of(self.kernel.now))
        return 10.0 * math.log10(10.0 ** (n / 10.0) + self.inflow[index])

    def clear(self, index: int) -> bool:
        return bool(self.noise_dbm(index) < self.threshold[index])

    def receiving(self, index: int) -> bool:
        return bool(self.locked[index])

    # -- a transmission ------------------------------------------------------------------------------------
    def put_on_air(self, sender: int, frame: bytes, air_time: int) -> None:
        """``putOnAirTo``: the frame reaches every linked receiver now and leaves the air ``air_time`` ticks later
        (TOSSIM's air time includes the ack time when the frame asks for one)."""
        assert self.bank is not None
        now = self.kernel.now
        end = now + air_time
        dest = int.from_bytes(frame[6:8], "little")
        ack = bool(int.from_bytes(frame[1:3], "little") & FCF_ACK_REQUEST) and dest != AM_BROADCAST_ADDR
        idx, gain, rgain = self._links_of(sender)
        air = _Air(sender, frame, end, ack, dest, idx, gain, rgain, self.n)
        self.counts["transmissions"] += 1
        if self.sent_by is not None:
            self.sent_by[sender] += 1
        if len(idx):
            rng = self.rng
            noise = self.bank.noise(idx, ms_of(now))
            noise_mw = np.power(10.0, noise / 10.0) + self.inflow[idx]
            snr = gain - 10.0 * np.log10(noise_mw)
            air.strength = np.clip(np.floor(10.0 * np.log10(air.mw + noise_mw)), -128, 127).astype(np.int8)
            lost = ~self.running[idx]
            lost |= ~(rng.random(len(idx)) < prr_from_snr(snr))
            lost |= self.locked[idx]
            t_end = self.tx_end[idx]
            lost |= self.cpm_transmitting[idx] & (now < t_end) & (t_end <= end)
            air.lost = lost
            self.locked[idx[~lost]] = True
            (crowded,) = np.nonzero(self.outstanding[idx])  # receivers with other receptions to flip SIR coins
            if len(crowded):
                where_c, gain_c = idx[crowded], gain[crowded]
                for other in self.active:
                    pos = other.where[where_c]
                    mine = np.nonzero(pos >= 0)[0]
                    if len(mine):
                        theirs = pos[mine]
                        coins = rng.random(len(mine))
                        fail = ~(coins < prr_from_snr(other.power[theirs] - gain_c[mine]))
                        other.lost[theirs[fail]] = True
            self.inflow[idx] += air.mw
            self.outstanding[idx] += 1
            self.counts["receptions"] += len(idx)
            self.counts["lost_start"] += int(lost.sum())
        if self.outstanding[sender]:
            for other in self.active:
                pos = int(other.where[sender])
                if pos >= 0:
                    other.lost[pos] = True
        self.tx_end[sender] = end
        self.active.append(air)
        air.event = self.kernel.push(end, _RADIO, self._end, (air,))

    def _end(self, air: _Air) -> None:
        assert self.bank is not None
        self.active.remove(air)
        idx = air.idx
        if not len(idx):
            return
        self.outstanding[idx] -= 1
        if self.active:
            self.inflow[idx] -= air.mw
        else:
            self.inflow[:] = 0.0  # nothing on the air: start again from exact zeros
        noise = self.bank.noise(idx, ms_of(self.kernel.now))
        noise_mw = np.power(10.0, noise / 10.0) + self.inflow[idx]
        snr = air.power - 10.0 * np.log10(noise_mw)
        before = air.lost
        lost = before | ~(self.rng.random(len(idx)) < prr_from_snr(snr))
        self.counts["lost_end"] += int((lost & ~before).sum())
        self.locked[idx] = False
        good = np.nonzero(~lost)[0]
        streams = self._snr_loss_streams()
        if streams:
            self._dbg_outcomes(streams, air, lost, before)
        if len(good):
            takers = good[~self.pm_transmitting[idx[good]]]
            self.counts["dropped_transmitting"] += len(good) - len(takers)
            radios = self.radios
            frame, sender = air.frame, air.sender
            strength = air.strength
            draws = self.lqi_rng.random(len(takers)).tolist()
            for pos, u, s in zip(takers.tolist(), draws, snr[takers].tolist()):
                radios[int(idx[pos])].deliver(frame, sender, int(strength[pos]), lqi_of(s, u))
            self.counts["ok"] += len(takers)
            if self.link_ok is not None:
                self.link_ok[sender, idx[takers]] += 1
        if air.ack and air.dest != AM_BROADCAST_ADDR:
            self._ack(air, lost)

    def _snr_loss_streams(self) -> list[Any]:
        """The dbg outputs of CpmModelC's end-of-reception lines (channels ``CpmModelC`` and ``SNRLoss``)."""
        if not self.radios:
            return []
        sim = self.radios[0].mote.sim
        streams = list(sim.dbg_outputs("SNRLoss"))
        streams += [s for s in sim.dbg_outputs("CpmModelC") if s not in streams]
        return streams

    def _dbg_outcomes(self, streams: list[Any], air: _Air, lost: np.ndarray, before: np.ndarray) -> None:
        """CpmModelC's ``sim_gain_receive_handle`` lines for every reception ending now, receiver by receiver:
        ``Packet from S to R``, the end coin's loss, then ``-signaling reception`` or ``  -packet was lost.``
        (the last without a header, TOSSIM's ``dbg_clear``)."""
        stamp = format_time(self.kernel.now)
        src = int(self.id_of[air.sender])
        parts = []
        for pos, k in enumerate(air.idx.tolist()):
            rid = int(self.id_of[k])
            head = f"{stamp} DEBUG ({rid}): "
            parts.append(f"{head}Packet from {src} to {rid}\n")
            if lost[pos]:
                if not before[pos]:
                    parts.append(f"{head} - lost packet from {src} as SNR was too low.\n")
                parts.append("  -packet was lost.\n")
            else:
                parts.append(f"{head}-signaling reception\n")
        text = "".join(parts)
        for stream in streams:
            stream.write(text)

    def _ack(self, air: _Air, lost: np.ndarray) -> None:
        """The destination acks a good reception (or a lost one with TOSSIM's 0.1 % false-positive rate); the ack
        arrives one tick later if the sender is still sending and an SNR coin on the reverse link succeeds."""
        k = self.index_of.get(air.dest)
        if k is None:
            return
        pos = int(air.where[k])
        if pos < 0:
            return
        if lost[pos] and not self.rng.random() < 0.001:
            return
        if not self.running[k] or self.pm_transmitting[k]:
            return
        self.kernel.push(self.kernel.now + 1, _RADIO, self._ack_arrives, (air, float(air.rpower[pos])))

    def _ack_arrives(self, air: _Air, power: float) -> None:
        radio = self.radios[air.sender]
        if radio.outgoing is not air.frame or not self.running[air.sender]:
            return
        if self.rng.random() < _prr1(power - self.noise_dbm(air.sender)):
            radio.acked = True
            self.counts["acks"] += 1


class GainRadio(CsmaMac):
    """``TossimPacketModelC`` on one mote: CSMA backoff and CCA, transmit, sendDone, receive over a GainMedium."""

    __slots__ = ("_length", "_ack", "_dest", "_backoffs", "_needed", "acked", "last_strength", "last_lqi")

    medium: GainMedium

    def __init__(self, mote: "RadioMote", index: int, medium: GainMedium) -> None:
        super().__init__(mote, index, medium)
        self._length = 0
        self._ack = False
        self._dest = AM_BROADCAST_ADDR
        self._backoffs = 0
        self._needed = 0
        self.acked = False
        self.last_strength = 0
        self.last_lqi = 0

    @property
    def outgoing(self) -> bytes | None:
        """The frame being sent (the medium's ack checks it is still the same frame)."""
        return self._frame

    def _powered_off(self) -> None:
        self.medium.pm_transmitting[self.index] = False

    def send(self, frame: bytes, done: SendDone) -> Status:
        """``Packet.send``: EOFF when not running, EBUSY while sending, else start CSMA."""
        if not self.on:
            return EOFF
        if self._frame is not None:
            return EBUSY
        csma = self.medium.csma
        self._frame = frame
        self._done = done
        self._length = len(frame) - 1  # the MPDU length byte: payload + 11 + 2, TOSSIM's sendingLength
        dest = int.from_bytes(frame[6:8], "little")
        self._dest = dest
        self._ack = bool(int.from_bytes(frame[1:3], "little") & FCF_ACK_REQUEST) and dest != AM_BROADCAST_ADDR
        self.acked = False
        self._backoffs = 0
        self._needed = csma.min_free_samples
        backoff = self.draw(0, csma.init_high - csma.init_low) + csma.init_low
        self._push(backoff * csma.symbol_ticks, self._sample)
        return SUCCESS

    def cancel(self) -> Status:
        return EBUSY  # TossimPacketModelC's cancel always fails

    def _push(self, delay: int, callback: Callable[[], None]) -> None:
        kernel = self._kernel
        self._event = kernel.push(kernel.now + delay, _RADIO, callback, ())

    def _sample(self) -> None:
        medium = self.medium
        csma = medium.csma
        self._backoffs += 1
        if medium.clear(self.index):
            self._needed -= 1
        else:
            self._needed = csma.min_free_samples
        if self._needed <= 0:
            medium.pm_transmitting[self.index] = True
            medium.cpm_transmitting[self.index] = True
            self._push(csma.rxtx_delay * csma.symbol_ticks, self._transmit)
        elif csma.max_iterations == 0 or self._backoffs <= csma.max_iterations:
            modulo = (csma.high - csma.low) * csma.exponent_base ** self._backoffs
            backoff = self.draw(0, max(1, modulo)) + csma.init_low
            self._push(backoff * csma.symbol_ticks, self._sample)
        else:
            self._finish(EBUSY, self.acked)

    def _transmit(self) -> None:
        assert self._frame is not None
        csma = self.medium.csma
        air_time = csma.air_symbols(self._length, self._ack) * csma.symbol_ticks
        end = self._kernel.now + air_time
        self.sent += 1
        self.medium.put_on_air(self.index, self._frame, air_time)
        self._event = self._kernel.push(end + csma.rxtx_delay * csma.symbol_ticks, _RADIO, self._transmit_done, ())

    def _transmit_done(self) -> None:
        self.medium.pm_transmitting[self.index] = False
        self._finish(SUCCESS if self.on else EOFF, self.acked)

    def deliver(self, frame: bytes, sender: int, strength: int, lqi: int = 0) -> None:
        """A good reception from radio ``sender``: handed to the AM layer in this event, as TOSSIM does, with
        CpmModelC's metadata: ``strength`` (dBm, signal plus noise at the packet's start) and ``lqi``."""
        self.received += 1
        self.last_strength = strength
        self.last_lqi = lqi
        self.last_aoa = None
        if self.aoa_device is not None:
            self.last_aoa = angle_of_arrival(self.medium.positions, sender, self.index, self.aoa_device)
        handler = self.on_receive
        if handler is not None:
            handler(frame, sender, 0.0, self.last_aoa, strength, lqi)


def gain_medium_factory(links: GainLinks | None = None, csma: CsmaParams | None = None,
                        block_ms: int = 1000) -> Callable[..., GainMedium]:
    """A ``medium=`` argument for :class:`~motesim.simulation.Simulation` that builds a GainMedium."""
    def make(kernel: Kernel, *_: Any) -> GainMedium:
        return GainMedium(kernel, links, csma, block_ms)
    return make



def _conforms(medium: GainMedium) -> "MacMedium":
    return medium  # mypy checks here that GainMedium offers the MAC seam


if TYPE_CHECKING:
    from motesim.radio.contract import MacMedium

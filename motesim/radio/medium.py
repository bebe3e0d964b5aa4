"""The shared air: transmissions in flight, collisions without capture, bit errors, and delivery.

As in TOSSIM 1.x, signals add up with no capture: any overlap at a receiver between two audible transmissions
(links at bit-error rate 0.5 included) corrupts both, so hidden terminals collide; under ``mica`` but where the
receiver does not read the overlapped bits (a frame's start bytes, its strength pulse), and with two data frames
starting within a few bits read as one garbled frame (:meth:`Medium._spoil`). A transmitting radio hears
nothing (half duplex); a radio that is off hears nothing. A frame that survives is put through the profile's bit
errors and handed to the receiving radio, whose CRC check has the last word.

Per receiver the medium keeps, in Python lists indexed by radio index: how many audible signals are arriving
(``n_active``), which frame it started hearing on a quiet channel (``sole_tx`` / ``sole_pos``: the one frame that
a newly arriving signal must mark as collided), whether it is transmitting, whether it is on, and when its channel
last went quiet (for mica's idle-bits carrier sense). Lists, not numpy arrays: a frame touches some 70 receivers
and a CCA poll one, sizes at which numpy's per-call overhead costs more than a Python loop.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np

from motesim.events import PacketReception, PacketSent
from motesim.kernel.bus import Columns
from motesim.kernel.clock import TICKS_PER_SECOND
from motesim.kernel.core import Kernel, Priority
from motesim.radio.channel import NOISE_BER, ChannelModel
from motesim.radio.message import AM_BROADCAST_ADDR, HEADER_LENGTH
from motesim.radio.outcomes import ACK, COLLISION, CRC, NOISE, OFF, OK, OUTCOMES, PENDING, SYNC, TRANSMITTING
from motesim.radio.mica_rx import FALSE_PASS, early_finishers, false_pass_frame
from motesim.radio.mica_acquisition import acquisition_probability
from motesim.radio.profiles import RadioProfile, effective_ber

if TYPE_CHECKING:
    from motesim.radio.contract import RadioMeter, RadioMote
    from motesim.radio.csma_radio import CsmaRadio
    from motesim.radio.lpl import LowPowerListening


_RADIO = Priority.RADIO  # looked up once: an enum attribute costs a dictionary walk per access
ACK_FRAME = b"\x55" * 5
"""What an acking mica receiver puts on the air: 5 bytes of 0x55 (shorter than a header: the medium treats it as
energy only)."""
ZERO_ACK_FRAME = b"\x00" * 5
"""What a mica receiver that lost the frame it was locked onto sends in its ack slot: 40 zero bits (energy only
where bit errors turn them into 1s: :meth:`Medium._zero_acks` puts it on the links heard as noise)."""
ACK_AIR_TIME = 5 * 8 * TICKS_PER_SECOND // 40_000
"""An ack's 40 bits at 40 kbit/s, in kernel ticks (1 ms)."""
LONG_READ = 227 / 256
"""The chance a garbled length byte reads 29 or more: MicaHighSpeedRadioM then reads all 36 bytes."""
HEAD_GRACE_BITS = 32
"""mica: a signal that ends within a frame's first 32 bits (its start bytes f0 f0 f0 ff) does not stop a receiver
from acquiring it: ChannelMonC's preamble test first reads the 0s of the fifth start byte, and ORed 1s on the first
four are lost on 1s or never read (measured in the real TOSSIM 1.x under load: docs/radio.md)."""
TAIL_GRACE_BITS = 16
"""mica: a signal that starts in a frame's last 16 bits (the strength pulse ff ff) does not spoil it: the receiver
has read the CRC by then (docs/radio.md)."""
ALIGNED_BITS = 2
"""mica: a data frame arriving over a lossy link less than this many bits after the frame a receiver hears alone
began makes the OR of two aligned start-byte patterns, which ChannelMonC reads as one start: the receiver locks onto
the garbage (acquired with the first frame's ``acquisition_probability``) and reads it as a collided frame."""
NEARLY_ALIGNED_BITS = 4
"""mica: from :data:`ALIGNED_BITS` to this many bits after, it locks with chance :data:`NEARLY_ALIGNED_LOCK`."""
NEARLY_ALIGNED_LOCK = 0.5
"""The lock chance of a nearly aligned pair relative to an aligned one: the real TOSSIM 1.x under load locked 0.319
of the pairs 2-3 bits apart and 0.628 of those 0-1 bit apart (development seeds, docs/radio.md)."""
ACK_AM_TYPE = -1
"""The ``am_type`` of an ack on the air in ``radio.tx`` records (a frame shorter than a header: energy only)."""


class Transmission:
    """One frame on the air and its fate at every receiver that can hear it.

    ``codes`` holds one outcome code per entry of ``receivers`` (a Python list: it is updated one receiver at a
    time); :attr:`outcome` gives the same codes as a numpy array.
    """

    __slots__ = ("seq", "sender", "frame", "receivers", "ber", "codes", "start", "end", "am_type", "dest", "_links",
                 "_intact", "receiver_list", "ber_list", "spoiled")

    def __init__(self, seq: int, sender: int, frame: bytes, receivers: np.ndarray, ber: np.ndarray,
                 start: int, end: int) -> None:
        self.seq = seq
        self.sender = sender
        self.frame = frame
        self.receivers = receivers
        self.ber = ber
        self.codes: list[int] = [PENDING] * len(receivers)
        self.start = start
        self.end = end
        if len(frame) > HEADER_LENGTH:
            self.dest = int.from_bytes(frame[6:8], "little")
            self.am_type = frame[11]
        else:  # an ack (motesim.radio.mica.ACK_FRAME)
            self.dest = AM_BROADCAST_ADDR
            self.am_type = ACK_AM_TYPE
        self._links: _SenderLinks | None = None
        self._intact: tuple[RadioProfile, bytes | None] | None = None
        # the links as Python lists while the frame is on the air: the per-receiver loops of Medium.begin and
        # Medium._settle beat numpy on some 70 receivers, and lists made per frame cost no memory between frames
        self.receiver_list: list[int] = receivers.tolist()
        self.ber_list: list[float] = ber.tolist()
        self.spoiled: list[tuple[int, int]] = []
        """Receivers (position, time) that had locked onto this frame (its start bytes through) when another signal
        spoiled it, under ``mica`` (kept only there)."""

    def intact_reception(self, profile: RadioProfile) -> bytes | None:
        """What a receiver with ``profile`` makes of this frame arriving without bit errors: the compact frame
        (:meth:`RadioProfile.from_air`) if it passes :meth:`RadioProfile.check`, else None. Computed once."""
        intact = self._intact
        if intact is None or intact[0] is not profile:
            frame = self.frame
            intact = (profile, profile.from_air(frame) if profile.check(frame) else None)
            self._intact = intact
        return intact[1]

    @property
    def outcome(self) -> np.ndarray:
        """The outcome code at every receiver (a snapshot, as ``uint8``)."""
        return np.array(self.codes, dtype=np.uint8)


class _SenderLinks:
    """What the medium derives from one sender's audible links, kept while :meth:`ChannelModel.audible` returns the
    same array objects (a model that changes links returns new arrays): the profile's error rates of every link,
    and the receivers' mote ids (made only when a trace needs them)."""

    __slots__ = ("receivers", "ber", "_mote_ids", "_rates", "_noise", "short_reads")

    def __init__(self, receivers: np.ndarray, ber: np.ndarray) -> None:
        self.receivers = receivers
        self.ber = ber
        self._mote_ids: list[int] | None = None
        self._rates: tuple[RadioProfile, np.ndarray | None] | None = None
        self._noise: _SenderLinks | None = None
        self.short_reads: dict[int, Any] = {}
        """mica: :func:`~motesim.radio.mica_rx.early_finishers`' per-link tables, by payload length."""

    def noise_links(self) -> "_SenderLinks":
        """The links among these heard as noise only (BER 0.5), made on first use."""
        if self._noise is None:
            keep = self.ber >= NOISE_BER
            self._noise = _SenderLinks(self.receivers[keep], self.ber[keep])
        return self._noise

    def error_rates(self, profile: RadioProfile, positions: list[int]) -> np.ndarray:
        """``profile.error_rates`` of the links at ``positions``; the codeword rates of every link are made on
        first use (again only if the profile changes), the BER row is read from the links' own array."""
        rates = self._rates
        if rates is None or rates[0] is not profile:
            rates = self._rates = (profile, profile.codeword_rates(self.ber))
        return profile.gather_rates(self.ber, rates[1], positions)

    def mote_ids(self, radios: list["CsmaRadio"]) -> list[int]:
        """The receivers' mote ids (made on first use: only a traced run needs them)."""
        ids = self._mote_ids
        if ids is None:
            ids = self._mote_ids = [radios[r].mote.id for r in self.receivers.tolist()]
        return ids


class Medium:
    """The air shared by all radios of one simulation."""

    def __init__(self, kernel: Kernel, channel: ChannelModel, profile: RadioProfile,
                 mac: "Callable[[RadioMote, int, Medium], CsmaRadio]") -> None:
        self.kernel = kernel
        self.mac = mac
        self.channel = channel
        self.profile = profile
        self.radios: list[CsmaRadio] = []
        self.rng = kernel.random.for_model("medium")
        self._active: dict[int, Transmission] = {}
        self._paused: dict[int, list[int]] = {}
        """mica: per frame on the air, the radios whose send countdown stopped when they began receiving it."""
        self._seq = 0
        self._counts = [0] * len(OUTCOMES)
        self._links: list[_SenderLinks | None] = []
        self.transmissions = 0
        self.acks_sent = 0
        """Acks and zero acks put on the air (``mica``): not counted in :attr:`transmissions`, the frames."""
        self._tx_topic = kernel.bus.topic("radio.tx", PacketSent)
        self._rx_topic = kernel.bus.topic("radio.rx", PacketReception)
        self.zero_acks = profile.mac == "tossim1"
        """TOSSIM 1.x's mica: a receiver that locked onto a frame and lost it sends 40 zero bits in its ack slot."""
        self._locked_after = profile.preamble_bits * profile.bit_time
        """A receiver has locked onto a frame once its start bytes are through (then a newcomer spoils, not prevents,
        the reception)."""
        byte = 8 * profile.bit_time
        self._length_byte_at = self._locked_after + 15 * byte  # addr, type, group, length: 5 coded bytes of 3
        self._long_read = self._locked_after + 36 * 3 * byte  # MicaHighSpeedRadioM reads the full TOS_Msg
        bit = profile.bit_time
        mica = self.zero_acks
        # -1 elsewhere: no grace (a signal ending before the frame began, or starting after it ended, is no overlap)
        self._head_grace = HEAD_GRACE_BITS * bit if mica else -1
        self._tail_grace = TAIL_GRACE_BITS * bit if mica else -1
        self._aligned = ALIGNED_BITS * bit if mica else -1
        self._nearly_aligned = NEARLY_ALIGNED_BITS * bit if mica else -1
        self.n_active: list[int] = []
        self.sole_tx: list[int] = []
        self.sole_pos: list[int] = []
        self.transmitting: list[bool] = []
        self.radio_on: list[bool] = []
        self.quiet_since: list[int] = []
        self.busy_until: list[int] = []
        """mica: the latest end among the signals arriving at each receiver (for the head grace)."""
        self.deaf_until: list[int] = []
        """mica: when a receiver locked onto a garbled frame stops reading it (new frames are ignored until then)."""
        self.meter: RadioMeter | None = None
        """The energy meter told of every radio's state changes (:mod:`motesim.energy`), if energy is accounted."""
        self.lpl: LowPowerListening | None = None
        self._preamble = 0
        self._allocate(0)

    def set_lpl(self, lpl: "LowPowerListening | None") -> None:
        """Low-power listening (:mod:`motesim.radio.lpl`): every frame goes on the air after a preamble of the check
        interval; a mica receiver locks onto the frame only once the preamble is through. None: no preamble."""
        shift = (lpl.interval if lpl is not None else 0) - self._preamble
        self.lpl = lpl
        self._preamble += shift
        self._locked_after += shift
        self._length_byte_at += shift
        self._long_read += shift
        if self._head_grace >= 0:
            self._head_grace += shift

    def _allocate(self, count: int) -> None:
        # Refilled in place, never replaced: radios keep references to the lists their carrier sense reads.
        self.n_active[:] = [0] * count
        self.sole_tx[:] = [-1] * count
        self.sole_pos[:] = [0] * count
        self.transmitting[:] = [False] * count
        self.radio_on[:] = [False] * count
        self.quiet_since[:] = [0] * count
        self.deaf_until[:] = [0] * count
        self.busy_until[:] = [0] * count
        self._links = [None] * count

    def attach(self, radios: list["CsmaRadio"], positions: np.ndarray) -> None:
        """Register every radio (index i = row i of ``positions``) and let the channel draw its links."""
        self.radios = radios
        self._allocate(len(radios))
        for radio in radios:
            self.radio_on[radio.index] = radio.on
        self.channel.attach(positions, self.kernel.random.for_model("channel"))

    @property
    def outcome_counts(self) -> np.ndarray:
        """How many receptions ended with each outcome (indexed like :data:`OUTCOMES`)."""
        return np.array(self._counts, dtype=np.int64)

    # -- transmission --------------------------------------------------------------------------------------
    def _sender_links(self, sender: int) -> _SenderLinks:
        receivers, ber = self.channel.audible(sender)
        links = self._links[sender]
        if links is None or links.receivers is not receivers or links.ber is not ber:
            links = _SenderLinks(receivers, ber)
            self._links[sender] = links
        return links

    def _start(self, sender: int, frame: bytes, links: _SenderLinks, air_time: int) -> Transmission:
        """What every transmission from ``sender`` begins with (a frame or an ack): a new sequence number, and the
        sender stops hearing, so whatever it was receiving is lost to half duplex."""
        now = self.kernel.now
        seq = self._seq
        self._seq += 1
        tx = Transmission(seq, sender, frame, links.receivers, links.ber, now, now + air_time)
        tx._links = links
        self.transmitting[sender] = True
        if self.meter is not None:
            self.meter.flip(sender)
        if self.n_active[sender]:
            self._spoil(sender, TRANSMITTING)
        return tx

    def put_on_air(self, sender: int, frame: bytes, air_time: int) -> Transmission:
        """Put ``frame`` on the air from radio ``sender`` now; it ends ``air_time`` ticks later."""
        air_time += self._preamble
        tx = self._start(sender, frame, self._sender_links(sender), air_time)
        self.transmissions += 1
        now, seq, meter = tx.start, tx.seq, self.meter
        n_active, sole_tx, sole_pos, transmitting = self.n_active, self.sole_tx, self.sole_pos, self.transmitting
        # A receiver already hearing a signal makes this frame collide there (unless the link is noise only or
        # the receiver is transmitting) and spoils the frame it was hearing alone; on a quiet channel this frame is
        # the one it hears alone.
        codes = tx.codes
        noise = NOISE_BER
        deaf = self.deaf_until  # mica: a receiver still reading a garbled frame ignores newcomers (0 elsewhere)
        woke: list[int] = []
        busy_until, head_by, end = self.busy_until, now + self._head_grace, tx.end
        for pos, receiver, ber in zip(range(len(codes)), tx.receiver_list, tx.ber_list):
            busy = n_active[receiver]
            # mica: what this receiver hears now ends within the frame's first start bytes (the head grace)
            graced = busy and busy_until[receiver] <= head_by
            if ber >= noise:
                codes[pos] = NOISE
            elif transmitting[receiver]:
                codes[pos] = TRANSMITTING
            elif (busy and not graced) or deaf[receiver] > now:
                codes[pos] = COLLISION
            if not busy:
                sole_tx[receiver] = seq
                sole_pos[receiver] = pos
                woke.append(receiver)
            else:
                if sole_tx[receiver] >= 0:
                    self._spoil(receiver, COLLISION, ber < noise)
                if graced:
                    sole_tx[receiver] = seq
                    sole_pos[receiver] = pos
            n_active[receiver] = busy + 1
            if busy_until[receiver] < end:
                busy_until[receiver] = end
        if meter is not None and woke:
            meter.busy(woke, now)
        if self.zero_acks:  # mica: ChannelMonC stops sampling, and its send countdown with it, while a mote receives
            radios = self.radios
            paused = [r for r, code in zip(tx.receiver_list, codes) if code == PENDING and radios[r].pause()]
            if paused:
                self._paused[seq] = paused
        self._active[seq] = tx
        if self._tx_topic.active:
            end = min(len(frame) - 2, frame[0] + 1 - 2)
            self._tx_topic.publish(PacketSent(now, self.radios[sender].mote.id, tx.dest, tx.am_type,
                                              bytes(frame[12:end]), len(frame), air_time, seq))
        self.kernel.push(tx.end, _RADIO, self._end, (tx,))
        return tx

    def put_ack_on_air(self, sender: int, frame: bytes, air_time: int, listener: int,
                       noise_only: bool = False) -> Transmission:
        """An ack (energy only) from radio ``sender``, read by radio ``listener`` (the unicast's sender, or -1):
        like :meth:`put_on_air` it collides with what its receivers hear and keeps their carrier sense busy, but
        only the listener has a reception to decide (outcome ``ack`` at every other receiver). ``noise_only``: it
        reaches only the receivers that hear ``sender`` as noise (a zero ack, :meth:`_zero_acks`)."""
        links = self._sender_links(sender)
        tx = self._start(sender, frame, links.noise_links() if noise_only else links, air_time)
        self.acks_sent += 1
        now, seq, meter = tx.start, tx.seq, self.meter
        n_active, sole_tx, sole_pos, transmitting = self.n_active, self.sole_tx, self.sole_pos, self.transmitting
        receivers = tx.receiver_list
        codes = tx.codes = [ACK] * len(receivers)
        heard_at = receivers.index(listener) if listener >= 0 and listener in receivers else -1
        if heard_at >= 0:  # the listener's outcome is decided by what it hears before this ack
            if tx.ber_list[heard_at] >= NOISE_BER:
                codes[heard_at] = NOISE
            elif transmitting[listener]:
                codes[heard_at] = TRANSMITTING
            elif n_active[listener]:
                codes[heard_at] = COLLISION
            else:
                codes[heard_at] = PENDING
        woke: list[int] | None = [] if meter is not None else None
        busy_until, end = self.busy_until, tx.end
        for pos, receiver in enumerate(receivers):
            if busy_until[receiver] < end:
                busy_until[receiver] = end
            busy = n_active[receiver]
            if busy:
                if sole_tx[receiver] >= 0:
                    self._spoil(receiver, COLLISION)
            else:
                sole_tx[receiver] = seq
                sole_pos[receiver] = pos
                if woke is not None:
                    woke.append(receiver)
            n_active[receiver] = busy + 1
        if woke:
            assert meter is not None
            meter.busy(woke, now)
        self._active[seq] = tx
        if self._tx_topic.active:
            self._tx_topic.publish(PacketSent(now, self.radios[sender].mote.id, tx.dest, ACK_AM_TYPE, b"",
                                              len(frame), air_time, seq))
        self.kernel.push(tx.end, _RADIO, self._end_ack, (tx, heard_at))
        return tx

    def _end_ack(self, tx: Transmission, pos: int) -> None:
        """An ack leaves the air: release its receivers; the listener (at position ``pos`` among them, -1: none), if
        nothing spoiled the ack there, reads it (every other receiver's outcome is ``ack`` from the start:
        :meth:`_spoil` changes pending codes only)."""
        del self._active[tx.seq]
        self.transmitting[tx.sender] = False
        meter = self.meter
        if meter is not None:
            meter.flip(tx.sender)
        now = self.kernel.now
        seq = tx.seq
        n_active, sole_tx, quiet_since = self.n_active, self.sole_tx, self.quiet_since
        quieted: list[int] = []
        for receiver in tx.receiver_list:
            active = n_active[receiver] - 1
            n_active[receiver] = active
            if not active:
                quiet_since[receiver] = now
                quieted.append(receiver)
            if sole_tx[receiver] == seq:
                sole_tx[receiver] = -1
        if meter is not None and quieted:
            meter.quiet(quieted, now)
        codes = tx.codes
        counts = self._counts
        others = len(codes)
        if pos >= 0:
            listener = tx.receiver_list[pos]
            others -= 1
            if codes[pos] == PENDING:
                if self.radio_on[listener]:
                    codes[pos] = ACK
                    self.radios[listener].ack_heard(tx.ber_list[pos])  # type: ignore[attr-defined]
                else:
                    codes[pos] = OFF
            counts[codes[pos]] += 1
        counts[ACK] += others
        if self._rx_topic.active:
            self._publish_receptions(tx, [])

    def _zero_acks(self, tx: Transmission, late: dict[int, int]) -> list[tuple[int, bytes, int]]:
        """TOSSIM 1.x's quirk (MicaHighSpeedRadioM's ACK_SEND_STATE): every receiver that acquired the frame but
        did not get it intact (a CRC failure, or a collision while it was locked onto the frame, acquired with
        :func:`~motesim.radio.mica_acquisition.acquisition_probability`) still switches to transmit for the 5-byte
        ack slot, sending 0 bits. Only bit errors turn them into energy: at the receivers that hear it as noise
        (BER 0.5), half of them arrive as 1s, which corrupts what those hear and keeps their carrier sense busy; over
        a link with few errors a stray 1 or two is left out. A receiver spoiled while locked passes the CRC on what
        it read with :data:`~motesim.radio.mica_rx.FALSE_PASS` and delivers that instead (returned as
        deliveries). ``late``: the late finishers (position -> coded bytes read past the CRC), whose slot is later."""
        codes = tx.codes
        now = self.kernel.now
        coded_byte = 8 * self.profile.bit_time
        # a late finisher's ack slot starts after the coded bytes it read past the CRC (the strength pulse's 2 first)
        lockers = [(i, now + max(0, late.get(i, 0) - 2) * coded_byte) for i, code in enumerate(codes) if code == CRC]
        passed: list[tuple[int, bytes, int]] = []
        if tx.spoiled:
            ber = tx.ber_list
            n = len(tx.spoiled)
            draws = self.rng.random((3, n))
            acquired = draws[0] < acquisition_probability(effective_ber(np.array([ber[pos] for pos, _ in tx.spoiled])))
            length_at = tx.start + self._length_byte_at
            byte = 24 * self.profile.bit_time  # one TinyOS 1.x byte, coded
            for (pos, when), got, u, v in zip(tx.spoiled, acquired.tolist(), draws[1].tolist(), draws[2].tolist()):
                if not got:
                    continue
                if v < FALSE_PASS:  # the garbage it read passed the CRC-16
                    first_wrong = max(0, (when - tx.start - self._locked_after) // byte)
                    data, wrong = false_pass_frame(tx.frame, first_wrong, self.rng)
                    if self.radios[tx.receiver_list[pos]].deliver(data, tx, ber[pos]):
                        codes[pos] = OK
                        passed.append((pos, data, wrong))
                        continue
                # spoiled before its length byte: garbage there makes the receiver read all 36 bytes
                long_read = when < length_at and u < LONG_READ
                lockers.append((pos, tx.start + self._long_read if long_read else now))
        receivers, radio_on, transmitting, deaf = tx.receiver_list, self.radio_on, self.transmitting, self.deaf_until
        for pos, until in lockers:
            receiver = receivers[pos]
            if until > now:
                deaf[receiver] = max(deaf[receiver], until)
                self.kernel.push(until, _RADIO, self._zero_ack, (receiver,))
            else:
                self._zero_ack(receiver)
        return passed

    def _zero_ack(self, receiver: int) -> None:
        if self.radio_on[receiver] and not self.transmitting[receiver]:
            self.put_ack_on_air(receiver, ZERO_ACK_FRAME, ACK_AIR_TIME, -1, noise_only=True)

    def _spoil(self, receiver: int, outcome: int, data: bool = False) -> None:
        """The frame this receiver was hearing alone (if any) is spoiled there (collision or half duplex). ``data``:
        the newcomer is a data frame heard over a lossy link (on mica it can make the receiver lock onto the pair).
        On mica a spoiling signal in the frame's strength pulse is harmless, and a frame spoiled after its start
        bytes, or by a data frame starting with it, leaves the receiver locked onto garbage (:meth:`_zero_acks`)."""
        seq = self.sole_tx[receiver]
        if seq < 0:
            return
        other = self._active.get(seq)
        if other is not None:
            pos = self.sole_pos[receiver]
            now = self.kernel.now
            if other.codes[pos] == PENDING and now < other.end - self._tail_grace:
                other.codes[pos] = outcome
                if self.zero_acks and outcome == COLLISION:
                    into = now - other.start
                    if into >= self._locked_after or (
                            data and into < self._nearly_aligned and other.am_type != ACK_AM_TYPE
                            and (into < self._aligned or self.rng.random() < NEARLY_ALIGNED_LOCK)):
                        other.spoiled.append((pos, now))
        self.sole_tx[receiver] = -1

    def _end(self, tx: Transmission) -> None:
        del self._active[tx.seq]
        self.transmitting[tx.sender] = False
        if self.meter is not None:
            self.meter.flip(tx.sender)
        if len(tx.receivers):
            self._settle(tx)
        self.radios[tx.sender].transmit_done(tx)

    def _settle(self, tx: Transmission) -> None:
        """Release the receivers of an ended frame and decide its fate at each."""
        now = self.kernel.now
        seq = tx.seq
        codes = tx.codes
        links = tx._links
        assert links is not None
        n_active, sole_tx, quiet_since, radio_on = self.n_active, self.sole_tx, self.quiet_since, self.radio_on
        pending: list[int] = []
        receivers = tx.receiver_list
        meter = self.meter
        quieted: list[int] = []
        for pos, receiver, code in zip(range(len(codes)), receivers, codes):
            active = n_active[receiver] - 1
            n_active[receiver] = active
            if not active:
                quiet_since[receiver] = now
                quieted.append(receiver)
            if sole_tx[receiver] == seq:
                sole_tx[receiver] = -1
            if code == PENDING:
                if radio_on[receiver]:
                    pending.append(pos)
                else:
                    codes[pos] = OFF
        if meter is not None and quieted:
            meter.quiet(quieted, now)
        publish = self._rx_topic.active
        deliveries: list[tuple[int, bytes, int]] = []
        late: dict[int, int] = {}
        if pending:
            profile = self.profile
            received = profile.corrupt(tx.frame, None, self.rng, links.error_rates(profile, pending))
            if self.zero_acks:
                late = early_finishers(self, tx, pending, received)
            radios = self.radios
            ber = tx.ber_list
            for i, (data, errors) in zip(pending, received):
                if data is None:
                    codes[i] = SYNC
                    continue
                codes[i] = OK if radios[receivers[i]].deliver(data, tx, ber[i]) else CRC
                if publish:
                    deliveries.append((i, data, errors))
        if self.zero_acks:
            deliveries += self._zero_acks(tx, late)
            paused = self._paused.pop(seq, None)
            if paused:  # ChannelMonC restarts after the reception and its ack slot (a late finisher's later)
                deaf, radios = self.deaf_until, self.radios
                for receiver in paused:
                    self.kernel.push(max(now, deaf[receiver]) + ACK_AIR_TIME, _RADIO, radios[receiver].resume, ())
        counts = self._counts
        for code in range(len(counts)):  # eight C-level scans beat one Python loop over some 70 codes
            counts[code] += codes.count(code)
        if publish:
            self._publish_receptions(tx, deliveries)

    def _publish_receptions(self, tx: Transmission, deliveries: list[tuple[int, bytes, int]]) -> None:
        """The frame's fate at every receiver, as one :class:`Columns` of ``PacketReception`` (no record objects)."""
        links = tx._links
        assert links is not None
        codes = tx.codes
        n = len(codes)
        radios, receivers = self.radios, tx.receiver_list
        same = {"time": self.kernel.now, "src": radios[tx.sender].mote.id, "am_type": tx.am_type, "seq": tx.seq,
                "rssi": None}
        each: dict[str, Sequence[Any]] = {"mote": links.mote_ids(radios),
                                          "outcome": list(map(OUTCOMES.__getitem__, codes)), "ber": tx.ber_list}
        # bit errors and angles of arrival are per-record columns only when some record has one
        bit_errors: list[int] | None = None
        aoa: list[float | None] | None = None
        for i, _, errors in deliveries:
            if errors:
                if bit_errors is None:
                    bit_errors = [0] * n
                bit_errors[i] = errors
            if codes[i] == OK:
                angle = radios[receivers[i]].last_aoa
                if angle is not None:
                    if aoa is None:
                        aoa = [None] * n
                    aoa[i] = angle
        if bit_errors is None:
            same["bit_errors"] = 0
        else:
            each["bit_errors"] = bit_errors
        if aoa is None:
            same["aoa"] = None
        else:
            each["aoa"] = aoa
        self._rx_topic.publish_many(Columns(PacketReception, n, same, each))

    # -- bookkeeping ---------------------------------------------------------------------------------------
    def make_radio(self, mote: "RadioMote", index: int) -> "CsmaRadio":
        """The radio of a new mote (the medium contract, docs/radio.md): one of the MAC this medium was given
        (:func:`motesim.radio.models.bit_error_medium` gives the one the profile names)."""
        return self.mac(mote, index, self)

    def clear(self, index: int) -> bool:
        """Carrier sense: nothing audible arriving, not transmitting, and the profile's idle bits of silence
        (:meth:`CsmaRadio._cca <motesim.radio.csma_radio.CsmaRadio._cca>` reads the same lists inline, it runs most
        often)."""
        idle = self.profile.idle_bits_required * self.profile.bit_time
        return not (self.n_active[index] or self.transmitting[index]
                    or self.kernel.now - self.quiet_since[index] < idle)

    def receiving(self, index: int) -> bool:
        return bool(self.n_active[index])

    def set_radio_on(self, index: int, on: bool) -> None:
        self.radio_on[index] = on
        if self.meter is not None:
            self.meter.flip(index)

    def stats(self) -> dict[str, int]:
        """Counts of transmissions and of every reception outcome so far (``ack`` only under ``mica``, the one
        profile that puts acks on the air)."""
        counts = {name: self._counts[i] for i, name in enumerate(OUTCOMES)
                  if name != "pending" and (name != "ack" or self.zero_acks)}
        counts["transmissions"] = self.transmissions
        if self.zero_acks:
            counts["acks_sent"] = self.acks_sent
        return counts


def _conforms(medium: Medium) -> "MacMedium":
    return medium  # mypy checks here that Medium offers the MAC seam


if TYPE_CHECKING:
    from motesim.radio.contract import MacMedium

"""One mote's radio chip and CSMA MAC: backoff, clear-channel assessment, transmit, acknowledgements, receive.

The radio is platform code (TOSSIM's C models), not a nesC component: :class:`~motesim.tos.am.ActiveMessageC`
drives it through :meth:`CsmaRadio.send` and gets ``send_done`` / ``receive`` callbacks. The MAC follows TOSSIM 2's
``TossimPacketModelC``: an initial backoff, then a CCA; a busy channel costs a congestion backoff and a new CCA
(without limit, like ``SIM_CSMA_MAX_ITERATIONS = 0``); a clear one starts the transmission after the rx/tx
turnaround. A unicast frame with the ack-request bit set waits the ack time; the ack arrives when the
destination received the frame, a 5-byte ack frame survives the reverse link's bit errors, and no other signal
is arriving at the sender as its frame ends (the ack would collide with it; acks themselves are not put on the
air).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

from motesim.kernel.core import Priority
from motesim.nesc import EBUSY, ECANCEL, EOFF, SUCCESS, Status
from motesim.radio.contract import SendDone, angle_of_arrival
from motesim.radio.csma import CsmaMac
from motesim.radio.message import AM_BROADCAST_ADDR
from motesim.radio.outcomes import OK

if TYPE_CHECKING:
    from motesim.radio.contract import RadioMote
    from motesim.radio.medium import Medium, Transmission

ACK_FRAME_BITS = 5 * 8
_RADIO = Priority.RADIO  # looked up once: an enum attribute costs a dictionary walk per access


class CsmaRadio(CsmaMac):
    """A half-duplex radio with CSMA on one mote, over a :class:`~motesim.radio.medium.Medium`."""

    # The attributes of a clear-channel poll first: a poll touches one or two cache lines of the radio instead of
    # the object and its separate attribute values (docs/performance.md).
    __slots__ = ("_n_active", "_transmitting", "_quiet_since", "_idle_ticks", "_draws", "_congestion_low",
                 "_congestion_span", "_backoff_unit", "_cca_callback", "_in_backoff", "_turnaround",
                 "_transmit_callback", "profile", "_acked")

    medium: "Medium"

    def __init__(self, mote: "RadioMote", index: int, medium: "Medium") -> None:
        super().__init__(mote, index, medium)
        profile = self.profile = medium.profile
        self._draws = self._uniform.buffer
        self._idle_ticks = profile.idle_bits_required * profile.bit_time
        self._turnaround = profile.turnaround
        self._congestion_low = profile.congestion_backoff[0]
        self._congestion_span = profile.congestion_backoff[1] - profile.congestion_backoff[0]
        self._backoff_unit = profile.backoff_unit
        self._cca_callback = self._cca
        # carrier sense reads the medium's per-radio lists (filled in place by Medium.attach, never replaced)
        self._n_active = medium.n_active
        self._transmitting = medium.transmitting
        self._quiet_since = medium.quiet_since
        self._transmit_callback = self._transmit
        self._in_backoff = False
        self._acked = False

    # -- sending -------------------------------------------------------------------------------------------
    def send(self, frame: bytes, done: SendDone) -> Status:
        """Start sending ``frame``; ``done(status, acked)`` follows. EBUSY while a frame is in progress, EOFF when off."""
        if not self.on:
            return EOFF
        if self._frame is not None:
            return EBUSY
        self._frame = self.profile.to_air(frame)
        self._done = done
        self._acked = False
        low, high = self.profile.init_backoff
        self._in_backoff = True
        self._schedule(self._uniform.integers(low, high) * self.profile.backoff_unit, self._cca)
        return SUCCESS

    def cancel(self) -> Status:
        """Abandon a frame still in backoff; ``done(ECANCEL)`` follows. FAIL-like EBUSY once it is on the air."""
        if self._frame is None or self._event is None or not self._in_backoff:
            return EBUSY
        self._event.cancel()
        self._finish(ECANCEL)
        return SUCCESS

    def pause(self) -> bool:
        """A reception begins: a MAC whose send countdown stops while it receives stops it (mica); here nothing."""
        return False

    def resume(self) -> None:
        """The reception :meth:`pause` stopped the countdown for is over."""

    def _schedule(self, delay: int, callback: Callable[[], None]) -> None:
        # Radio events need no power-cycle guard: set_power(False) cancels the one pending radio event.
        kernel = self._kernel
        self._event = kernel.push(kernel.now + delay, _RADIO, callback, ())

    def _cca(self) -> None:
        # Most events of a busy network are these polls, so this is written for speed: carrier sense reads the
        # medium's per-radio lists directly, the congestion backoff is BatchedUniform.integers inlined, and the
        # next poll reuses this poll's heap entry (popped by the kernel just before it called us) instead of a
        # new Event. ``now - quiet_since < idle_ticks`` is False when no idle bits are required (quiet_since <= now).
        kernel = self._kernel
        now = kernel.now
        index = self.index
        if self._n_active[index] or self._transmitting[index] or now - self._quiet_since[index] < self._idle_ticks:
            draws = self._draws
            if not draws:
                self._uniform.refill()
            time = now + (self._congestion_low + int(draws.pop() * self._congestion_span)) * self._backoff_unit
            callback = self._cca_callback
        else:
            self._in_backoff = False
            time, callback = now + self._turnaround, self._transmit_callback
        event = self._event
        assert event is not None
        kernel.repush(event, time, callback)  # the entry that just ran (the time is an int by construction)

    def _transmit(self) -> None:
        assert self._frame is not None
        self._event = None
        self.sent += 1
        self.medium.put_on_air(self.index, self._frame, self.profile.air_time(len(self._frame)))

    def transmit_done(self, tx: "Transmission") -> None:
        """Called by the medium when our frame leaves the air."""
        if self._frame is None or tx.frame is not self._frame:
            return
        wants_ack = tx.dest != AM_BROADCAST_ADDR and bool(tx.frame[1] & 0x20)
        if wants_ack:
            self._acked = self._ack_arrives(tx) and not self._ack_jammed()
            self._schedule(self.profile.ack_time, lambda: self._finish(SUCCESS))
        else:
            self._finish(SUCCESS)

    def _ack_jammed(self) -> bool:
        """Whether another signal is arriving here as our frame ends, so the ack that follows at once collides
        with it (no capture). Signals that would start during the ack window are not counted: on the air the ack
        would have kept those senders' carrier sense busy."""
        return bool(self.medium.n_active[self.index])

    def _ack_arrives(self, tx: "Transmission") -> bool:
        radios = self.medium.radios
        for pos, receiver in enumerate(tx.receivers.tolist()):
            if radios[receiver].mote.id == tx.dest:
                if tx.codes[pos] != OK:
                    return False
                ber = self.medium.channel.link_ber(receiver, self.index)
                self._uniform.sync()  # the ack draw comes from the MAC stream after its batched backoff draws
                return bool(self.rng.random() < (1.0 - ber) ** ACK_FRAME_BITS)
        return False

    def _finish(self, status: Status, acked: bool | None = None) -> None:
        self._in_backoff = False
        super()._finish(status, self._acked if acked is None else acked)

    # -- receiving -----------------------------------------------------------------------------------------
    def deliver(self, data: bytes, tx: "Transmission", ber: float) -> bool:
        """A frame arrived (possibly with bit errors); returns the CRC verdict and hands good frames upward."""
        profile = self.profile
        if data is tx.frame:
            compact = tx.intact_reception(profile)  # the same for every receiver the frame reached unharmed
        else:
            compact = profile.from_air(data) if profile.check(data) else None
        if compact is None:
            self.crc_errors += 1
            return False
        self.received += 1
        aoa = None
        if self.aoa_device is not None:
            aoa = angle_of_arrival(self.medium.channel.positions, tx.sender, self.index, self.aoa_device)
        self.last_aoa = aoa
        handler = self.on_receive
        if handler is not None:
            # Mote.schedule(0, handler, ..., priority=RADIO), inlined: one delivery per good reception
            mote = self.mote
            kernel = self._kernel
            kernel.push(kernel.now, _RADIO, mote._guard, (mote._epoch, handler, (compact, tx.sender, ber, aoa, 0.0, 0)))
        return True

"""TOSSIM 1.x's mica MAC as ``make pc`` builds it: MicaHighSpeedRadioM over ChannelMonC, with RandomLFSR.

* Send: ChannelMon's ``macDelay`` waits ``(rand() & 0x3f) + 100`` channel samples (50 us each); at the last one the
  channel is idle when the last 12 samples (600 us) were silent, and the frame goes on the air one bit time later.
  Busy: wait ``(rand() & 0x1ff) + 50`` samples and check again, without limit. ChannelMon counts down to 1, so a
  wait of W samples checks W - 1 samples later.
* ChannelMon counts only while it samples: a frame's reception stops it (:meth:`MicaRadio.pause`, from the medium
  as the frame starts) and the count goes on after the frame and its ack slot (:meth:`MicaRadio.resume`), over an
  empty sample history, so only what is heard after that makes the channel busy.
* After its frame the sender listens for an ack (150 ticks of the 4 MHz clock, then 5 byte times) before
  sendDone, broadcast or not; a unicast is acked when its destination's ack reached it with the 7 bits
  MicaHighSpeedRadioM compares intact and nothing else on the air there.
* After every good frame addressed to it or to broadcast a receiver puts 5 bytes of 0x55 (1 ms) on the air
  (:meth:`Medium.put_ack_on_air <motesim.radio.medium.Medium.put_ack_on_air>`): the ack interferes with other
  frames and keeps carrier sense busy like any signal.
* Random numbers: RandomLFSR seeded from the mote id (``shiftReg = 119 * 119 * (id + 1)``, ``mask = 137 * 29 *
  (id + 1)``), never from the simulation's seed, as TOSSIM 1.x does. One seed still fixes a run: the MAC's draws are
  a fixed function of the mote id, and the seed fixes everything else (boot times, links, bit errors).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from motesim.nesc import EBUSY, EOFF, SUCCESS, Status
from motesim.radio.medium import ACK_AIR_TIME, ACK_FRAME
from motesim.radio.message import AM_BROADCAST_ADDR
from motesim.radio.csma_radio import CsmaRadio

if TYPE_CHECKING:
    from motesim.radio.contract import RadioMote
    from motesim.radio.medium import Medium, Transmission
    from motesim.radio.contract import SendDone

ACK_BITS_CHECKED = 7
"""MicaHighSpeedRadioM's ``(data & 0x7f) == 0x55``: seven bits of the ack byte the sender reads must be right."""


class RandomLFSR:
    """TinyOS 1.x's ``RandomLFSR`` (tos/system/RandomLFSR.nc): a 16-bit LFSR seeded from the mote id."""

    __slots__ = ("shift", "mask")

    def __init__(self, mote_id: int) -> None:
        self.shift = (119 * 119 * (mote_id + 1)) & 0xFFFF
        self.mask = (137 * 29 * (mote_id + 1)) & 0xFFFF

    def rand(self) -> int:
        shift = self.shift
        end = shift & 0x8000
        shift = (shift << 1) & 0xFFFF
        if end:
            shift ^= 0x100B
        shift = (shift + 1) & 0xFFFF
        self.shift = shift
        return shift ^ self.mask


class MicaRadio(CsmaRadio):
    """The mica MAC on one mote (see the module docstring), over a bit-error :class:`~motesim.radio.medium.Medium`."""

    __slots__ = ("lfsr", "awaiting_ack_from", "_paused_left", "_resumed_at")

    def __init__(self, mote: "RadioMote", index: int, medium: "Medium") -> None:
        super().__init__(mote, index, medium)
        self.lfsr = RandomLFSR(mote.id)
        self.awaiting_ack_from = -1
        """The radio index whose ack this radio listens for (-1: none)."""
        self._paused_left = -1
        """Ticks of the send countdown left while ChannelMonC is stopped for a reception (-1: not paused)."""
        self._resumed_at = -1
        """When ChannelMonC last restarted after a reception: its sample history is empty from then."""

    def pause(self) -> bool:
        """A frame's reception begins (ChannelMonC stops sampling): a send countdown in progress stops with it."""
        event = self._event
        if not self._in_backoff or event is None or self._paused_left >= 0 or not event.pending:
            return False
        self._paused_left = event.time - self._kernel.now
        event.cancel()
        return True

    def resume(self) -> None:
        """ChannelMonC samples again (the reception and its ack slot are over): the countdown goes on from where
        it stopped, over an empty sample history."""
        left = self._paused_left
        if left < 0:
            return
        self._paused_left = -1
        self._resumed_at = self._kernel.now
        if self._frame is not None and self._in_backoff:
            self._schedule(left, self._cca)

    def send(self, frame: bytes, done: "SendDone") -> Status:
        if not self.on:
            return EOFF
        if self._frame is not None:
            return EBUSY
        self._frame = self.profile.to_air(frame)
        self._done = done
        self._acked = False
        self._in_backoff = True
        self._paused_left = -1  # a frame cancelled while paused leaves no countdown behind
        self._schedule(((self.lfsr.rand() & 0x3F) + 100 - 1) * self._backoff_unit, self._cca)
        return SUCCESS

    def _cca(self) -> None:
        kernel = self._kernel
        now = kernel.now
        index = self.index
        quiet = self._quiet_since[index]
        if self._n_active[index] or self._transmitting[index] or (now - quiet < self._idle_ticks
                                                                   and quiet > self._resumed_at):
            time = now + ((self.lfsr.rand() & 0x1FF) + 50 - 1) * self._backoff_unit
            callback = self._cca_callback
        else:
            self._in_backoff = False
            time, callback = now + self._turnaround, self._transmit_callback
        event = self._event
        assert event is not None
        kernel.repush(event, time, callback)

    def transmit_done(self, tx: "Transmission") -> None:
        """Our frame left the air: listen for the ack window, then sendDone (acked if the ack arrived). The
        destination, delivering the frame just before, set :attr:`awaiting_ack_from`."""
        if self._frame is None or tx.frame is not self._frame:
            return
        self._schedule(self.profile.ack_time, self._ack_window_over)

    def _ack_window_over(self) -> None:
        self.awaiting_ack_from = -1
        self._finish(SUCCESS)

    def ack_heard(self, ber: float) -> None:
        """The awaited destination's ack ended here with nothing else overlapping it."""
        if self.awaiting_ack_from >= 0:
            self._uniform.sync()
            if self.rng.random() < (1.0 - ber) ** ACK_BITS_CHECKED:
                self._acked = True

    def _powered_off(self) -> None:
        self.awaiting_ack_from = -1
        self._paused_left = -1

    def deliver(self, data: bytes, tx: "Transmission", ber: float) -> bool:
        """As :meth:`CsmaRadio.deliver`; a good frame to this mote or to broadcast is acked on the air."""
        good = super().deliver(data, tx, ber)
        if good and (tx.dest == self.mote.id or tx.dest == AM_BROADCAST_ADDR) and not self._transmitting[self.index]:
            listener = -1
            if tx.dest == self.mote.id:
                sender = self.medium.radios[tx.sender]
                if isinstance(sender, MicaRadio) and sender._frame is tx.frame:
                    sender.awaiting_ack_from = self.index
                    listener = tx.sender
            self.medium.put_ack_on_air(self.index, ACK_FRAME, ACK_AIR_TIME, listener)
        return good

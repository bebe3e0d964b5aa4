"""What every CSMA MAC of motesim shares: power, the frame in progress and its sendDone, the MAC's random stream,
the upward interface the AM layer drives, and the counters.

A MAC subclasses :class:`CsmaMac` and adds its backoff, carrier sense and transmission over its medium
(:class:`~motesim.radio.contract.MacMedium`): :class:`~motesim.radio.csma_radio.CsmaRadio` (bit-error media, mica and
CC2420 timing), :class:`~motesim.radio.tossim2.gain.GainRadio` (TOSSIM 2's ``TossimPacketModelC``) and
:class:`~motesim.radio.mica.MicaRadio` (TOSSIM 1.x's ``MicaHighSpeedRadioM`` and ``ChannelMonC``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

from motesim.kernel.core import Event
from motesim.kernel.rng import BatchedUniform
from motesim.radio.contract import ReceiveHandler, SendDone

if TYPE_CHECKING:
    from motesim.kernel.core import Kernel
    from motesim.radio.contract import RadioMote
    from motesim.nesc import Status

AoADevice = Callable[[float], float]


class CsmaMac:
    """The shared state and methods of a CSMA MAC on one mote (see the module docstring)."""

    __slots__ = ("mote", "index", "medium", "on", "rng", "_uniform", "_kernel", "_event", "_frame", "_done",
                 "on_receive", "aoa_device", "last_aoa", "sent", "received", "crc_errors")

    def __init__(self, mote: "RadioMote", index: int, medium: Any) -> None:
        self.mote = mote
        self.index = index
        self.medium = medium
        self.on = False
        self.rng = mote.rng("mac")
        self._uniform = BatchedUniform(self.rng)
        self._kernel: "Kernel" = mote.kernel
        self._event: Event | None = None
        self._frame: bytes | None = None
        """The frame being sent (as it goes on the air), None when idle."""
        self._done: SendDone | None = None
        self.on_receive: ReceiveHandler | None = None
        self.aoa_device: AoADevice | None = None
        self.last_aoa: float | None = None
        self.sent = 0
        self.received = 0
        self.crc_errors = 0

    def set_power(self, on: bool) -> None:
        """Switch the radio on or off; switching off abandons a send in progress (its sendDone is not signalled)."""
        self.on = on
        self.medium.set_radio_on(self.index, on)
        if not on:
            if self._event is not None:
                self._event.cancel()
            self._event = None
            self._frame = None
            self._done = None
            self._powered_off()

    def _powered_off(self) -> None:
        """What a MAC clears besides the shared state when its radio is switched off."""

    def draw(self, low: int, high: int) -> int:
        """A uniform integer in [low, high) from this radio's own stream (the mote's ``mac`` stream)."""
        return self._uniform.integers(low, high)

    @property
    def busy(self) -> bool:
        return self._frame is not None

    def _finish(self, status: "Status", acked: bool) -> None:
        """The send is over: forget the frame and signal ``done(status, acked)``."""
        done = self._done
        self._frame = None
        self._done = None
        self._event = None
        if done is not None:
            done(status, acked)

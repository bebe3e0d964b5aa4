"""The radio seam: what a medium and its radios promise each other and the rest of motesim.

Two media implement it: :class:`~motesim.radio.medium.Medium` (TOSSIM 1.x: bit-error rates per link, collisions
without capture, :class:`~motesim.radio.radio.Radio`'s mica/CC2420 CSMA) and
:class:`~motesim.radio.tossim2.gain.GainMedium` (TOSSIM 2: link gains, CPM noise, SNR/SIR coins and capture,
:class:`~motesim.radio.tossim2.gain.GainRadio`'s ``TossimPacketModelC`` CSMA). ``Simulation(medium=...)`` takes a
factory ``(kernel, channel, profile) -> medium``; the TOSSIM 1.x medium is the default.

A link model answers per directed link either a bit-error rate (TOSSIM 1.x) or a gain in dB (TOSSIM 2); the
medium decides whether the channel is clear (:meth:`MediumModel.clear` semantics differ: idle bits for mica,
power against a threshold for CPM) and every reception's outcome, and hands good frames to the receiving radio,
which passes ``(frame, sender_index, ber, aoa)`` to ``on_receive`` (the AM layer). The angle of arrival is the
medium-independent :func:`angle_of_arrival`, so robots hear bearings over either medium.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable, Protocol

import numpy as np

if TYPE_CHECKING:
    from motesim.mote import Mote
    from motesim.nesc import Status

ReceiveHandler = Callable[[bytes, int, float, "float | None"], None]


class RadioModel(Protocol):
    """A mote's radio as :class:`~motesim.tos.am.ActiveMessageC` drives it."""

    on: bool
    on_receive: ReceiveHandler | None
    aoa_device: Callable[[float], float] | None
    last_aoa: float | None

    def set_power(self, on: bool) -> None: ...
    def send(self, frame: bytes, done: Callable[["Status", bool], None]) -> "Status": ...
    def cancel(self) -> "Status": ...
    def draw(self, low: int, high: int) -> int: ...


class MediumModel(Protocol):
    """The shared air: makes each mote's radio, learns the motes' positions at start, keeps counters."""

    def make_radio(self, mote: "Mote", index: int) -> Any: ...
    def attach(self, radios: list[Any], positions: np.ndarray) -> None: ...
    def set_radio_on(self, index: int, on: bool) -> None: ...
    def stats(self) -> dict[str, int]: ...


def angle_of_arrival(positions: np.ndarray, sender: int, receiver: int, device: Callable[[float], float]) -> float:
    """What the receiver's AoA device reads for a frame from ``sender``: the device applied to the true bearing
    (radians, atan2 of the sender's offset from the receiver)."""
    sx, sy = positions[sender]
    rx, ry = positions[receiver]
    return device(math.atan2(sy - ry, sx - rx))

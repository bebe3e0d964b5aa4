"""The radio seam: what a medium and its MACs promise each other and the rest of motesim.

Three layers meet here. A **link model** (:class:`~motesim.radio.channel.ChannelModel`, or TOSSIM 2's gain table)
says who hears whom; a **medium** keeps the frames in flight and decides every reception's fate; a **MAC** (one
per mote, made by the medium from the MAC class it was given) runs CSMA over the medium.

* :class:`MacMedium` is everything a MAC may ask of its medium: put a frame on the air, whether the channel is
  clear at a radio, whether a reception is pending there, and power on/off. Each medium states its own meaning of
  "clear" (idle bits for the bit-error media, power against a threshold for CPM).
* :class:`RadioModel` is what the AM layer (:class:`~motesim.tos.am.ActiveMessageC`) drives. Good frames go up
  through one receive signature, :data:`ReceiveHandler`: ``(frame, sender_index, ber, aoa, strength, lqi)``;
  a medium without signal strengths passes 0 for both.
* :class:`RadioMeter` is what a medium tells the energy meter: when a signal starts and stops being audible at
  a radio, and when its power or transmit flag changes (energy is accounted from these transitions, never polled).
  Low-power listening (:mod:`motesim.radio.lpl`) is a medium option: the medium puts every frame's preamble on the
  air, the meter counts a sampling radio's checks and sleep.
* :class:`MediumModel` is what :class:`~motesim.simulation.Simulation` needs: make each mote's MAC, learn the
  motes at start, counters. ``channel`` is the medium's position-based link model, or None (the gain medium):
  then the simulation keeps the positions itself.

``Simulation(medium=...)`` takes a factory ``(kernel, channel, profile) -> medium``; the named radio models that
scenarios, ``motesim flood`` and ``tossim_compat`` choose from are in :mod:`motesim.radio.models`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable, Protocol

import numpy as np

if TYPE_CHECKING:
    from motesim.kernel.core import Kernel
    from motesim.nesc import Status
    from motesim.radio.channel import ChannelModel

ReceiveHandler = Callable[[bytes, int, float, "float | None", float, int], None]
"""frame, sender's radio index, link bit-error rate (0 when unknown), angle of arrival, strength (dBm), LQI."""
SendDone = Callable[["Status", bool], None]
"""status, acknowledged."""


class RadioMote(Protocol):
    """What a MAC and its medium use of the mote they serve (:class:`motesim.mote.Mote` is one): its id, clock
    and random streams, the simulation (for dbg outputs), and the guard that drops a delivery scheduled before
    the mote's last power cycle (``_guard(epoch, callback, args)`` runs ``callback(*args)`` if ``epoch`` is
    still ``_epoch``)."""

    id: int
    kernel: "Kernel"
    sim: Any
    _epoch: int

    @property
    def _guard(self) -> Callable[[int, Callable[..., Any], tuple[Any, ...]], None]: ...

    def rng(self, purpose: str) -> np.random.Generator: ...


class MacMedium(Protocol):
    """What a MAC asks of its medium."""

    kernel: "Kernel"

    def put_on_air(self, sender: int, frame: bytes, air_time: int) -> Any:
        """Radio ``sender`` starts sending ``frame`` now; it leaves the air ``air_time`` ticks later."""

    def clear(self, index: int) -> bool:
        """Whether radio ``index``'s clear-channel assessment finds the channel free now."""

    def receiving(self, index: int) -> bool:
        """Whether a reception is pending at radio ``index`` (a signal it may be decoding is on the air)."""

    def set_radio_on(self, index: int, on: bool) -> None: ...


class RadioMeter(Protocol):
    """What a medium tells an energy meter (:class:`motesim.energy.accounting.EnergyMeter`) of radio ``index``:
    a signal became audible on a quiet channel (``busy``), the last audible signal ended (``quiet``), each told
    once per frame for the radios ``indices`` it changed at (none of the meter's inputs changes in between); its
    power or transmit flag may have changed (``flip``). A medium with a meter calls these at every such change."""

    def busy(self, indices: list[int], now: int) -> None: ...
    def quiet(self, indices: list[int], now: int) -> None: ...
    def flip(self, index: int) -> None: ...


class RadioModel(Protocol):
    """A mote's radio as :class:`~motesim.tos.am.ActiveMessageC` drives it."""

    on: bool
    on_receive: ReceiveHandler | None
    aoa_device: Callable[[float], float] | None
    last_aoa: float | None

    def set_power(self, on: bool) -> None: ...
    def send(self, frame: bytes, done: SendDone) -> "Status": ...
    def cancel(self) -> "Status": ...
    def draw(self, low: int, high: int) -> int: ...


class MediumModel(Protocol):
    """The shared air: makes each mote's radio, learns the motes' positions at start, keeps counters."""

    @property
    def channel(self) -> "ChannelModel | None": ...

    def make_radio(self, mote: RadioMote, index: int) -> Any: ...
    def attach(self, radios: list[Any], positions: np.ndarray) -> None: ...
    def set_radio_on(self, index: int, on: bool) -> None: ...
    def stats(self) -> dict[str, int]: ...


def angle_of_arrival(positions: np.ndarray, sender: int, receiver: int, device: Callable[[float], float]) -> float:
    """What the receiver's AoA device reads for a frame from ``sender``: the device applied to the true bearing
    (radians, atan2 of the sender's offset from the receiver)."""
    sx, sy = positions[sender]
    rx, ry = positions[receiver]
    return device(math.atan2(sy - ry, sx - rx))

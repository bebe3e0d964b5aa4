"""Low-power listening: B-MAC-style preamble sampling (Polastre, Hill and Culler, SenSys 2004).

A radio that the firmware keeps on is really asleep, except for a short channel check every ``interval`` ticks
(one check of ``check`` ticks, at the mote's own phase ``phase + k * interval``). A sender puts a preamble of
``interval`` ticks on the air before each frame, so every neighbour's next check falls inside it: a check that
finds energy keeps the radio awake until the channel is quiet again, and the frame is received as it would be by
an always-on radio. What changes is the air (every frame is longer by the preamble, so it collides over a longer
time and keeps carrier sense busy longer, and its sendDone comes later) and the energy (the radio is on for the
checks, from the check that caught a signal until the signal ends, and while it transmits).

The medium puts the preamble on the air (:meth:`Medium.set_lpl <motesim.radio.medium.Medium.set_lpl>`); the
energy meter (:mod:`motesim.energy.accounting`) splits a listening radio's time into checks, receiving and sleep
with the arithmetic below. Acks go out at once, with no preamble (B-MAC acks while the receiver is awake).
"""

from __future__ import annotations

from dataclasses import dataclass

from motesim.errors import MotesimError
from motesim.kernel.clock import seconds_to_ticks


class LplError(MotesimError, ValueError):
    """Low-power-listening parameters that cannot work (a check not shorter than the interval, say)."""


@dataclass(frozen=True)
class LowPowerListening:
    """The check interval and the length of one channel check, in kernel ticks."""

    interval: int
    check: int

    def __post_init__(self) -> None:
        if self.interval <= 0:
            raise LplError(f"low-power listening: the check interval must be positive, got {self.interval} ticks")
        if not 0 < self.check < self.interval:
            raise LplError(f"low-power listening: a channel check ({self.check} ticks) must be positive and shorter "
                           f"than the check interval ({self.interval} ticks)")

    @classmethod
    def from_ms(cls, interval_ms: float, check_ms: float) -> "LowPowerListening | None":
        """From milliseconds; None when ``interval_ms`` is 0 (the radio listens all the time)."""
        if interval_ms == 0:
            return None
        return cls(seconds_to_ticks(interval_ms / 1000.0), seconds_to_ticks(check_ms / 1000.0))

    def first_check(self, time: int, phase: int) -> int:
        """The first check instant at or after ``time``."""
        return time + (phase - time) % self.interval

    def checks(self, start: int, end: int, phase: int) -> int:
        """How many check instants fall in ``[start, end)``."""
        first = self.first_check(start, phase)
        return 0 if first >= end else (end - 1 - first) // self.interval + 1

    def last_check(self, end: int, phase: int) -> int:
        """The last check instant before ``end``."""
        return end - 1 - (end - 1 - phase) % self.interval

    def awake(self, start: int, end: int, phase: int) -> int:
        """Ticks a sampling radio is awake receiving a signal audible over ``[start, end)``: from the first check
        that finds it until it ends (0 when it ends before that check)."""
        return max(0, end - self.first_check(start, phase))

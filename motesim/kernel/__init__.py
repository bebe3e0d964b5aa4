"""The discrete-event kernel: integer simulated time, one event heap, seeded random streams and the event bus.

Nothing in here knows about motes or radios; everything else in motesim is scheduled through a :class:`Kernel`.
"""

from motesim.kernel.bus import Columns, EventBus, Topic
from motesim.kernel.clock import (
    TICKS_PER_MILLI,
    TICKS_PER_SECOND,
    format_time,
    seconds_to_ticks,
    ticks_to_ns,
    ticks_to_seconds,
)
from motesim.kernel.core import Event, Kernel, Priority, SimulationError
from motesim.kernel.rng import RandomStreams

__all__ = [
    "TICKS_PER_MILLI",
    "TICKS_PER_SECOND",
    "Columns",
    "Event",
    "EventBus",
    "Kernel",
    "Priority",
    "RandomStreams",
    "SimulationError",
    "Topic",
    "format_time",
    "seconds_to_ticks",
    "ticks_to_ns",
    "ticks_to_seconds",
]

"""motesim: a Python emulator of TinyOS-style mote firmware for hybrid sensor networks.

The curated public API is re-exported here; everything else is importable from its module but may change.
"""

from motesim._version import __version__
from motesim.errors import MotesimError
from motesim.kernel import TICKS_PER_SECOND, Kernel, Priority, SimulationError, seconds_to_ticks, ticks_to_seconds
from motesim.mote import Mote
from motesim.nesc import (
    EBUSY,
    ECANCEL,
    ENOACK,
    EOFF,
    ESIZE,
    FAIL,
    SUCCESS,
    Component,
    Configuration,
    Interface,
    Status,
    Wiring,
    WiringError,
)
from motesim.radio.channel import EmpiricalChannel, UnitDiskChannel
from motesim.radio.message import AM_BROADCAST_ADDR, Message
from motesim.radio.profiles import CC2420, MICA, RadioProfile
from motesim.simulation import Simulation
from motesim.topology import Topology, TopologyError, disturbed_grid, grid, uniform_random

__all__ = [
    "AM_BROADCAST_ADDR",
    "CC2420",
    "EBUSY",
    "ECANCEL",
    "ENOACK",
    "EOFF",
    "ESIZE",
    "FAIL",
    "MICA",
    "SUCCESS",
    "TICKS_PER_SECOND",
    "Component",
    "Configuration",
    "EmpiricalChannel",
    "Interface",
    "Kernel",
    "Message",
    "Mote",
    "MotesimError",
    "Priority",
    "RadioProfile",
    "Simulation",
    "SimulationError",
    "Status",
    "Topology",
    "TopologyError",
    "UnitDiskChannel",
    "Wiring",
    "WiringError",
    "__version__",
    "disturbed_grid",
    "grid",
    "seconds_to_ticks",
    "ticks_to_seconds",
    "uniform_random",
]

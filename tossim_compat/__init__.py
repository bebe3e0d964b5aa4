"""TOSSIM 1.x's Tython scripting environment over motesim.

``tossim_compat.simcore`` holds Tython's objects (``sim``, ``motes``, ``interp``, ``comm``, ``radio``, ``packets``,
``sensor``, ``random``) from the first import; ``sim.exec(firmware, nummotes, args)`` loads a simulation and
``simcore.bind(simulation, world)`` attaches one built with motesim's API. ``simtime`` has the 4 MHz time units,
``simutil`` the timers and movers, ``tossim_compat.net.tinyos.sim.event`` the event classes; ``tossim_compat.names``
makes Tython's own module names importable. See docs/tython.md.
"""

from tossim_compat.events import (
    ADCDataReadyEvent,
    AttributeEvent,
    DebugMsgEvent,
    InterruptEvent,
    LedEvent,
    RadioMsgSentEvent,
    SimObjectEvent,
    TossimInitEvent,
    TOSMsg,
    TythonNotSupported,
    UARTMsgSentEvent,
)
from tossim_compat.tython import MoteMovedEvent, SimObject, Tython, TythonError

__all__ = ["ADCDataReadyEvent", "AttributeEvent", "DebugMsgEvent", "InterruptEvent", "LedEvent", "MoteMovedEvent",
           "RadioMsgSentEvent", "SimObject", "SimObjectEvent", "TOSMsg", "TossimInitEvent", "Tython", "TythonError",
           "TythonNotSupported", "UARTMsgSentEvent"]

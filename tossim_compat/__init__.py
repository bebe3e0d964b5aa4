"""TOSSIM- and Tython-compatible APIs over motesim.

``Tython(sim, world)`` holds Tython's names (``sim``, ``motes``, ``interp``, ``comm``, ``radio``);
``simcore.bind(sim)`` makes them module-level as in Tython scripts; ``simtime`` has the time units and ``simutil``
the ``CallIn`` / ``CallAt`` / ``Periodic`` timers. See :mod:`tossim_compat.tython` for what each name means.
"""

from tossim_compat.tython import (
    DebugMsgEvent,
    InterruptEvent,
    MoteMovedEvent,
    RadioMsgSentEvent,
    SimObject,
    Tython,
)
from tossim_compat.tython_events import (  # noqa: E402
    ADCDataReadyEvent,
    AttributeEvent,
    LedEvent,
    TOSMsg,
    TythonNotSupported,
    UARTMsgSentEvent,
)
from tossim_compat.tython import TythonError  # noqa: E402

__all__ = ["ADCDataReadyEvent", "DebugMsgEvent", "InterruptEvent", "MoteMovedEvent", "RadioMsgSentEvent", "SimObject",
           "Tython", "AttributeEvent", "LedEvent", "TOSMsg", "TythonError", "TythonNotSupported", "UARTMsgSentEvent"]

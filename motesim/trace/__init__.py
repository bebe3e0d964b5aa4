"""MCAP traces: recording (:class:`Recorder`, with its writer process), reading (:func:`open_trace`), replay, and
verification.

See ``docs/traces.md`` for the file layout, the topics and the command line.
"""

from motesim.trace.reader import (
    CorruptTrace,
    EmptyTrace,
    ForeignTrace,
    NotMcap,
    Trace,
    TraceError,
    TraceEvent,
    open_trace,
)
from motesim.trace.recorder import Recorder
from motesim.trace.writer import TraceWriteError

__all__ = ["CorruptTrace", "EmptyTrace", "ForeignTrace", "NotMcap", "Recorder", "Trace", "TraceError",
           "TraceEvent", "TraceWriteError", "open_trace"]

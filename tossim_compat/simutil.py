"""Tython's ``simutil``: ``CallAt`` / ``CallIn`` (one future call), ``Periodic`` (a repeated one) and the movers
``objmover`` / ``motemover`` (:mod:`tossim_compat.movers`). Times are TOSSIM ticks (``simtime``).

As in Tython they are built on ``interp.getInterruptID`` / ``interruptInFuture`` and an InterruptEvent handler, so
a script's own InterruptEvent (or catch-all) handlers see their interrupts too. They run on simcore's session, or on
the one given as ``tython=``.
"""

from __future__ import annotations

from typing import Any, Callable

from tossim_compat.arguments import ScriptTypeError, ScriptValueError
from tossim_compat import simcore, simtime
from tossim_compat.tython_events import InterruptEvent
from tossim_compat.tython import Tython, _call


def _session(tython: Tython | None) -> Tython:
    return tython if tython is not None else simcore.current


class CallAt:
    """Call ``callback(args)`` (or ``callback()`` when ``args`` is None) once, at TOSSIM time ``when``; ``cancel()``
    calls it off."""

    def __init__(self, when: float, callback: Callable[..., Any], args: Any = None, *,
                 tython: Tython | None = None) -> None:
        if not callable(callback):
            raise ScriptTypeError(f"{type(self).__name__}: the callback must be callable, got {callback!r}")
        t = _session(tython)
        interp = t.interp
        ident = interp.getInterruptID()
        self.interruptID = ident
        self.done = False

        def mycallback(event: InterruptEvent) -> None:
            if event.get_id() != ident:
                return
            self.done = True
            interp.removeEventHandler(self.eventID)
            if args is not None:
                callback(args)
            else:
                callback()
        self._interp = interp
        self.eventID = interp.addEventHandler(mycallback, InterruptEvent)
        interp.interruptInFuture(when, ident)

    def cancel(self) -> None:
        if not self.done:
            self.done = True
            self._interp.removeEventHandler(self.eventID)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(id={self.interruptID}, {'done' if self.done else 'pending'})"


class CallIn(CallAt):
    """Call ``callback(args)`` (or ``callback()``) once, ``delay`` TOSSIM ticks from now; ``cancel()``."""

    def __init__(self, delay: float, callback: Callable[..., Any], args: Any = None, *,
                 tython: Tython | None = None) -> None:
        from tossim_compat.tython import number

        t = _session(tython)
        super().__init__(t.sim.getTossimTime() + number(delay, "CallIn: delay (TOSSIM ticks)"), callback, args,
                         tython=t)


class Periodic:
    """Call ``callback(interruptEvent)`` every ``interval`` TOSSIM ticks until ``stop()``; the first call is at once
    (``call_immediate``, Tython's default) or one interval from now. (``args`` is accepted and, as in Tython,
    not passed.)"""

    def __init__(self, interval: float, callback: Callable[..., Any], args: Any = None, call_immediate: Any = 1, *,
                 tython: Tython | None = None) -> None:
        if not callable(callback):
            raise ScriptTypeError(f"Periodic: the callback must be callable, got {callback!r}")
        from tossim_compat.tython import number

        self.interval = int(number(interval, "Periodic: interval (TOSSIM ticks)"))
        if self.interval <= 0:
            raise ScriptValueError(f"Periodic: the interval must be a positive number of ticks, got {interval!r}")
        t = _session(tython)
        interp = t.interp
        self.callback = callback
        self.interruptID = interp.getInterruptID()
        self.stopped = 0
        self._interp = interp

        def mycallback(event: InterruptEvent) -> None:
            if event.get_id() != self.interruptID:
                return
            _call(self.callback, event)
            if not self.stopped:
                interp.interruptInFuture(event.getTime() + self.interval, self.interruptID)
        self.eventID = interp.addEventHandler(mycallback, InterruptEvent)
        if call_immediate:
            interp.interruptInFuture(0, self.interruptID)
        else:
            interp.interruptInFuture(t.sim.getTossimTime() + self.interval, self.interruptID)

    def is_stopped(self) -> int:
        return self.stopped

    def stop(self) -> None:
        if not self.stopped:
            self.stopped = 1
            self._interp.removeEventHandler(self.eventID)

    def __repr__(self) -> str:
        return f"Periodic(every {self.interval} ticks, {'stopped' if self.stopped else 'running'})"


from tossim_compat.movers import MoteMover, ObjMover, motemover, objmover  # noqa: E402  (they use the timers)

__all__ = ["CallAt", "CallIn", "MoteMover", "ObjMover", "Periodic", "motemover", "objmover", "simcore", "simtime"]

"""The event kernel: one heap of ``(time, priority, seq, event)`` entries, popped in that order.

``seq`` is a counter incremented for every scheduled event, so two events with the same time and priority run in
the order they were scheduled: ties break the same way every run. Cancelling an event marks it dead in place
(O(1)); dead entries are skipped when they reach the top of the heap.
"""

from __future__ import annotations

import gc
import heapq
from contextlib import contextmanager
from enum import IntEnum
from typing import Any, Callable, Iterator

from motesim.errors import EX_SOFTWARE, MotesimError
from motesim.kernel.bus import EventBus
from motesim.kernel.clock import format_time
from motesim.kernel.rng import RandomStreams


class SimulationError(MotesimError):
    """A misuse of the kernel (negative delay, scheduling in the past, running backwards)."""

    exit_status = EX_SOFTWARE  # a programming error: in a motesim command, motesim's own


class Priority(IntEnum):
    """Order of events that fall on the same tick: lower runs first.

    Hardware (radio edges, timer interrupts) comes before the TinyOS task scheduler, which comes before scripts and
    monitors, so that a script stopping at time t sees the state after every mote has handled its events at t.
    """

    HARDWARE = 0
    RADIO = 10
    TIMER = 20
    TASK = 30
    DEFAULT = 40
    SCRIPT = 50
    MONITOR = 60


_CANCELLED: tuple[()] = ()
_NO_FULL_PASSES = 1_000_000_000
_YOUNG_THRESHOLD = 20_000


@contextmanager
def _full_collections_paused() -> Iterator[None]:
    """Hold back the cyclic garbage collector's full passes (its oldest generation) and collect the youngest one
    less often, then restore its thresholds.

    Booting a network allocates millions of objects that live as long as the simulation, and every full pass walks
    all of them, several times during a boot. Scheduled events, frames and messages live for milliseconds of
    simulated time, thousands of allocations: with the default young threshold (700) every one of them is walked
    several times; every 20 000 allocations, most are freed (by reference counting) before a collection sees them. Cyclic garbage is still collected, later;
    older cyclic garbage waits for the first full pass after the run.
    """
    thresholds = gc.get_threshold()
    gc.set_threshold(max(thresholds[0], _YOUNG_THRESHOLD), thresholds[1], _NO_FULL_PASSES)
    try:
        yield
    finally:
        gc.set_threshold(*thresholds)


class Event(list):  # type: ignore[type-arg]
    """A scheduled callback, returned by :meth:`Kernel.schedule`; :meth:`cancel` stops it from running.

    It is the heap entry itself, ``[time, priority, seq, callback, args]``: a list compares by its items, and
    ``seq`` is unique, so the heap orders by (time, priority, seq) and never compares callbacks. Running or
    cancelling an event clears its callback slot.
    """

    __slots__ = ()

    @property
    def time(self) -> int:
        return self[0]

    @property
    def priority(self) -> int:
        return self[1]

    @property
    def seq(self) -> int:
        return self[2]

    @property
    def callback(self) -> Callable[..., Any] | None:
        return self[3]

    def cancel(self) -> None:
        """Stop this event from running; cancelling twice or after it ran is harmless."""
        if self[3] is not None:
            self[3] = None
            self[4] = _CANCELLED

    @property
    def cancelled(self) -> bool:
        return self[4] is _CANCELLED

    @property
    def pending(self) -> bool:
        """True until the event has run or been cancelled."""
        return self[3] is not None

    def __repr__(self) -> str:
        name = getattr(self[3], "__qualname__", "-")
        state = "cancelled" if self.cancelled else ("pending" if self.pending else "done")
        return f"Event(t={format_time(self[0])}, prio={self[1]}, seq={self[2]}, {name}, {state})"

    # Hashed by identity, so events can live in sets. Equality is the list's own: an event equals only itself,
    # since no two entries of a kernel share a ``seq``. (Overriding ``__eq__`` in Python would route every heap
    # comparison, ``<`` included, through a Python-level slot and make push and pop twice as slow.)
    __hash__ = object.__hash__  # type: ignore[assignment]  # list's __hash__ is None; identity is the point


class Kernel:
    """A discrete-event simulator with integer time (ticks, see :mod:`motesim.kernel.clock`).

    >>> k = Kernel(seed=1)
    >>> _ = k.schedule(5, print, "hello")
    >>> k.run()
    hello
    >>> k.now
    5
    """

    def __init__(self, seed: int = 0) -> None:
        self._heap: list[Event] = []
        self._seq = 0
        self.now: int = 0
        self.events_run: int = 0
        self.last_event_time: int = 0
        self.seed = seed
        self.random = RandomStreams(seed)
        self.bus = EventBus()
        self._stop_requested = False

    # -- scheduling -----------------------------------------------------------------------------------------
    def schedule(self, delay: int, callback: Callable[..., Any], *args: Any, priority: int = Priority.DEFAULT) -> Event:
        """Run ``callback(*args)`` ``delay`` ticks from now."""
        if delay < 0:
            raise SimulationError(f"Negative delay {delay}")
        return self.push(self.now + delay, priority, callback, args)

    def schedule_at(self, time: int, callback: Callable[..., Any], *args: Any, priority: int = Priority.DEFAULT) -> Event:
        """Run ``callback(*args)`` at absolute tick ``time`` (not before now)."""
        if time < self.now:
            raise SimulationError(f"Time {time} is in the past (now is {self.now})")
        return self.push(time, priority, callback, args)

    def push(self, time: int, priority: int, callback: Callable[..., Any], args: tuple[Any, ...]) -> Event:
        """:meth:`schedule_at` for the hot paths (radios, media, mote timers): priority and arguments positional,
        and ``time`` not checked against now, so the caller guarantees ``time >= now``."""
        if type(time) is not int:
            raise SimulationError(f"Time must be an integer number of ticks, got {time!r}")
        seq = self._seq
        self._seq = seq + 1
        event = Event((time, priority, seq, callback, args))
        heapq.heappush(self._heap, event)
        return event

    def repush(self, event: Event, time: int, callback: Callable[..., Any]) -> None:
        """Schedule an event that has just run again, in the same heap entry: ``callback`` with the same priority and
        arguments at ``time`` (an int, not before now), after every event scheduled so far for that time and
        priority (a fresh ``seq``). The radios' carrier-sense polls reuse their entry so: no new Event per poll."""
        seq = self._seq
        self._seq = seq + 1
        event[0] = time
        event[2] = seq
        event[3] = callback
        heapq.heappush(self._heap, event)

    # -- running --------------------------------------------------------------------------------------------
    def peek(self) -> int | None:
        """The time of the next live event, or None when nothing is scheduled."""
        heap = self._heap
        while heap and heap[0][3] is None:
            heapq.heappop(heap)
        return heap[0][0] if heap else None

    def step(self) -> bool:
        """Run the next live event; False when there was none."""
        heap = self._heap
        while heap:
            event = heapq.heappop(heap)
            callback = event[3]
            if callback is None:
                continue
            self.now = event[0]
            event[3] = None
            self.events_run += 1
            callback(*event[4])
            return True
        return False

    def run(self, until: int | None = None, max_events: int | None = None) -> int:
        """Run events in order until the heap is empty, time ``until`` is reached, :meth:`stop` is called or
        ``max_events`` have run. Events scheduled exactly at ``until`` run; the clock is then left at ``until``.
        Returns the number of events run.
        """
        if until is not None and until < self.now:
            raise SimulationError(f"Cannot run until {until}: now is already {self.now}")
        with _full_collections_paused():
            return self._run(until, max_events)

    def _run(self, until: int | None, max_events: int | None) -> int:
        heap = self._heap
        pop = heapq.heappop
        limit = float("inf") if until is None else until
        budget = -1 if max_events is None else max_events
        ran = 0
        self._stop_requested = False
        while heap and ran != budget and not self._stop_requested:
            event = heap[0]
            if event[0] > limit:
                break
            pop(heap)
            callback = event[3]
            if callback is None:
                continue
            self.now = event[0]
            event[3] = None
            ran += 1
            callback(*event[4])
        self.events_run += ran
        if ran:  # a run in slices (a progress bar) must not move it to the end of an empty slice
            self.last_event_time = self.now
        if until is not None and not self._stop_requested and (max_events is None or ran != budget):
            self.now = max(self.now, until)
        return ran

    def stop(self) -> None:
        """Make the current :meth:`run` return after the event being handled."""
        self._stop_requested = True

    @property
    def pending_events(self) -> int:
        """Number of heap entries, including cancelled ones not yet discarded."""
        return len(self._heap)

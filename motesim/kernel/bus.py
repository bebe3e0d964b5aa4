"""The event bus: named topics that observers (MCAP recorder, rule tracing, scripts, tests) subscribe to.

Publishing costs nothing when nobody listens: a publisher holds the :class:`Topic` and tests ``topic.active`` (a
plain attribute) before it builds a record, so an unobserved run never allocates one.

    sent = bus.topic("radio.tx")
    if sent.active:
        sent.publish(PacketSent(...))

A publisher with many records of one type at one instant (one frame's fate at every receiver) may hand them over
at once, column-wise, as :class:`Columns` with ``publish_many``: a listener subscribed with a ``many`` callable gets
the columns in one call (a recorder stores them as they are, and no record object is ever built), every other
listener gets the records one by one, in order, built on the way.

    rx.publish_many(Columns(PacketReception, 3, same={"time": t, "src": 4, ...},
                            each={"mote": [1, 2, 3], "outcome": ["ok", "crc", "noise"], ...}))
"""

from __future__ import annotations

from typing import Any, Callable, Iterator, Mapping, Sequence

Listener = Callable[[Any], None]
ManyListener = Callable[["Columns"], None]


class Columns(Sequence[Any]):
    """``n`` records of one type, column-wise: ``same`` maps a field to the value every record shares, ``each`` a
    field to a list of ``n`` values. Every field of ``record_type`` is in exactly one of the two. Indexing or
    iterating builds the records (``record_type(**fields)``); listeners that take columns read them directly and
    must not modify them (a publisher may hand the same list over again, in later publications)."""

    __slots__ = ("record_type", "n", "same", "each")

    def __init__(self, record_type: type, n: int, same: Mapping[str, Any], each: Mapping[str, Sequence[Any]]) -> None:
        if n < 0:
            raise ValueError(f"Negative record count {n}")
        for name, column in each.items():
            if len(column) != n:
                raise ValueError(f"column {name!r} holds {len(column)} values for {n} records")
        self.record_type = record_type
        self.n = n
        self.same = same
        self.each = each

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, index: Any) -> Any:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self.n))]
        if index < 0:
            index += self.n
        if not 0 <= index < self.n:
            raise IndexError(f"record {index} of {self.n}")
        return self.record_type(**self.same, **{name: column[index] for name, column in self.each.items()})

    def __iter__(self) -> Iterator[Any]:
        make, same, names = self.record_type, self.same, tuple(self.each)
        for row in zip(*self.each.values()) if names else ((),) * self.n:
            yield make(**same, **dict(zip(names, row)))

    def select(self, keep: Sequence[int]) -> "Columns":
        """The records at positions ``keep`` (in that order), still column-wise."""
        return Columns(self.record_type, len(keep), self.same,
                       {name: [column[i] for i in keep] for name, column in self.each.items()})

    def __repr__(self) -> str:
        return f"Columns({self.record_type.__name__}, n={self.n}, same={sorted(self.same)}, each={list(self.each)})"


class Topic:
    """One stream of records of one type. ``active`` is True while at least one listener is subscribed."""

    __slots__ = ("name", "record_type", "listeners", "many", "active")

    def __init__(self, name: str, record_type: type | None = None) -> None:
        self.name = name
        self.record_type = record_type
        self.listeners: list[Listener] = []
        self.many: list[ManyListener | None] = []
        self.active = False

    def publish(self, record: Any) -> None:
        """Deliver ``record`` to every listener, in subscription order."""
        for listener in self.listeners:
            listener(record)

    def publish_many(self, records: Columns) -> None:
        """Deliver several records of one instant: the columns in one call to listeners that take them, else the
        records one by one."""
        for listener, many in zip(self.listeners, self.many):
            if many is not None:
                many(records)
            else:
                for record in records:
                    listener(record)

    def __repr__(self) -> str:
        return f"Topic({self.name!r}, listeners={len(self.listeners)})"


class EventBus:
    """A registry of topics by name. Topics are created on first mention, by publishers or subscribers alike."""

    def __init__(self) -> None:
        self._topics: dict[str, Topic] = {}
        self._wildcard: list[tuple[Callable[[Topic], tuple[Listener, ManyListener | None]],
                                   list[Callable[[], None]]]] = []

    def topic(self, name: str, record_type: type | None = None) -> Topic:
        """The topic called ``name``, created if new; ``record_type`` documents (and for recorders, describes) it."""
        topic = self._topics.get(name)
        if topic is None:
            topic = Topic(name, record_type)
            self._topics[name] = topic
            for attach, undos in self._wildcard:
                undos.append(self._attach_each(topic, attach))
        elif record_type is not None and topic.record_type is None:
            topic.record_type = record_type
        return topic

    def subscribe(self, name: str, listener: Listener, many: ManyListener | None = None) -> Callable[[], None]:
        """Call ``listener(record)`` for every record published on ``name`` (and ``many(columns)``, if given, for
        the :class:`Columns` of :meth:`Topic.publish_many`); returns an unsubscribe function."""
        topic = self.topic(name)
        topic.listeners.append(listener)
        topic.many.append(many)
        topic.active = True

        def unsubscribe() -> None:
            for i, known in enumerate(topic.listeners):
                if known is listener:
                    del topic.listeners[i]
                    del topic.many[i]
                    break
            topic.active = bool(topic.listeners)

        return unsubscribe

    def subscribe_all(self, listener: Callable[[str, Any], None],
                      many: Callable[[str, Columns], None] | None = None) -> Callable[[], None]:
        """Call ``listener(topic_name, record)`` (and ``many(topic_name, columns)``, if given) for every
        topic, present and future; returns an unsubscribe function."""

        def attach(topic: Topic) -> tuple[Listener, ManyListener | None]:
            name = topic.name
            return (lambda record: listener(name, record)), (None if many is None else (lambda c: many(name, c)))

        return self.subscribe_each(attach)

    def subscribe_each(self, attach: Callable[[Topic], tuple[Listener, ManyListener | None]]) -> Callable[[], None]:
        """Subscribe to every topic, present and future, with the ``(listener, many)`` pair ``attach(topic)``
        makes for it (a recorder keeps per-topic state in them); returns an unsubscribe function."""
        undos = [self._attach_each(topic, attach) for topic in list(self._topics.values())]
        entry = (attach, undos)
        self._wildcard.append(entry)

        def unsubscribe() -> None:
            if entry in self._wildcard:
                self._wildcard.remove(entry)
            for undo in undos:
                undo()
            undos.clear()

        return unsubscribe

    def _attach_each(self, topic: Topic, attach: Callable[[Topic], tuple[Listener, ManyListener | None]]
                     ) -> Callable[[], None]:
        listener, many = attach(topic)
        return self.subscribe(topic.name, listener, many)

    def topics(self) -> dict[str, Topic]:
        """All topics known so far, by name."""
        return dict(self._topics)

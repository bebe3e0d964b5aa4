"""Seeded random streams: one root seed gives every mote and every model its own independent numpy Generator.

Streams are keyed by name, not by creation order: the stream of mote 7's MAC is derived from
``(root seed, "mote", 7, "mac")`` alone, so adding a random draw in one mote's code (or creating streams in another
order) never shifts the numbers another mote or model sees.
"""

from __future__ import annotations

import hashlib
from array import array
from typing import Any

import numpy as np
from numpy.random.bit_generator import ISpawnableSeedSequence


def _key_words(parts: tuple[object, ...]) -> list[int]:
    digest = hashlib.blake2b(repr(parts).encode(), digest_size=16).digest()
    return [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4)]


class KeyedSeed(ISpawnableSeedSequence):
    """``SeedSequence(entropy=root, spawn_key=<the key's words>)`` held as the root seed and the stream's key: the
    sequence is made only while it is used (seeding the generator, spawning). A kept SeedSequence holds its pool
    array, entropy and spawn-key integers, and a network has two streams per mote (docs/performance.md). A bit generator seeded with it draws the same numbers, and ``spawn``
    counts its children as the sequence would."""

    def __init__(self, root: int, key: tuple[object, ...]) -> None:
        self.entropy = root
        self.key = key
        self.n_children_spawned = 0

    @property
    def spawn_key(self) -> tuple[int, ...]:
        return tuple(_key_words(self.key))

    def sequence(self) -> np.random.SeedSequence:
        """The SeedSequence this stands for, in its current state (children spawned so far)."""
        return np.random.SeedSequence(entropy=self.entropy, spawn_key=self.spawn_key,
                                      n_children_spawned=self.n_children_spawned)

    def generate_state(self, n_words: int, dtype: Any = np.uint32) -> np.ndarray:
        return self.sequence().generate_state(n_words, dtype)

    def spawn(self, n_children: int) -> list[np.random.SeedSequence]:  # type: ignore[override]  # the stubs say
        # list[Self]: the children are the real sequences the stand-in's sequence would spawn
        children = self.sequence().spawn(n_children)
        self.n_children_spawned += n_children
        return children


class RandomStreams:
    """A factory of independent, reproducible ``numpy.random.Generator`` streams under one root seed."""

    def __init__(self, seed: int) -> None:
        if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"Seed must be a non-negative integer, got {seed!r}")
        self.seed = int(seed)
        self._streams: dict[tuple[object, ...], np.random.Generator] = {}

    def stream(self, *key: object) -> np.random.Generator:
        """The generator for ``key`` (e.g. ``("mote", 7, "mac")`` or ``("model", "channel")``), made on first use."""
        generator = self._streams.get(key)
        if generator is None:
            generator = self._streams[key] = self._make(key)
        return generator

    def _make(self, key: tuple[object, ...]) -> np.random.Generator:
        seed: Any = KeyedSeed(self.seed, key)  # numpy takes any ISeedSequence; its stubs name only SeedSequence
        return np.random.Generator(np.random.PCG64(seed))

    def once(self, *key: object) -> np.random.Generator:
        """A generator for ``key`` in the state :meth:`stream` would first return it, not kept: for a stream that
        is drawn from once (a mote's boot offset), so that it costs no memory for the rest of the run. A later
        :meth:`stream` of the same key starts from the beginning again."""
        generator = self._streams.get(key)
        return generator if generator is not None else self._make(key)

    def for_mote(self, mote_id: int, purpose: str) -> np.random.Generator:
        """The stream a mote uses for one purpose (``"mac"``, ``"app"``, ``"timer"`` ...)."""
        return self.stream("mote", int(mote_id), purpose)

    def for_model(self, name: str) -> np.random.Generator:
        """The stream a world model uses (``"channel"``, ``"topology"``, ``"aoa"`` ...)."""
        return self.stream("model", name)


class BatchedUniform:
    """Uniform integers from a Generator, drawn in batches: a numpy call costs microseconds, a list pop
    nanoseconds. Deterministic for a given generator, like the generator itself.

    The numbers come in blocks of :attr:`BLOCK` (256) consecutive draws of the generator, exactly as if each block
    were drawn at once, but a block is drawn :attr:`CHUNK` (32) numbers at a time, so a stream holds at most 256
    bytes of unused draws. Whoever draws from the same generator directly calls :meth:`sync` first: it completes
    the current block, leaving the generator where whole blocks leave it.

    ``buffer`` holds the unused draws in [0, 1), next one last, as packed doubles (an ``array``). A hot loop may
    inline :meth:`integers` as ``if not u.buffer: u.refill()`` then ``low + int(u.buffer.pop() * (high - low))``;
    the buffer object never changes.
    """

    BLOCK = 256
    CHUNK = 32

    __slots__ = ("_rng", "buffer", "_owed")

    def __init__(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self.buffer = array("d")
        self._owed = 0  # draws of the current block not made yet

    def refill(self) -> None:
        """Draw the next numbers into the (empty) buffer."""
        owed = self._owed or self.BLOCK
        count = min(self.CHUNK, owed)
        self._owed = owed - count
        self.buffer.frombytes(self._rng.random(count)[::-1].tobytes())

    def sync(self) -> None:
        """Draw the rest of the current block (queued behind the buffered draws), so that the generator stands
        where drawing whole blocks would have left it."""
        owed = self._owed
        if owed:
            self._owed = 0
            rest = array("d", self._rng.random(owed)[::-1].tobytes())
            rest.extend(self.buffer)
            self.buffer[:] = rest

    def integers(self, low: int, high: int) -> int:
        """A uniform integer in [low, high)."""
        buffer = self.buffer
        if not buffer:
            self.refill()
        return low + int(buffer.pop() * (high - low))

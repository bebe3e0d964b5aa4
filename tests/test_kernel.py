"""The event kernel: ordering, ties, cancellation, run limits and seeded randomness."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from motesim.kernel import Columns, Kernel, Priority, RandomStreams, SimulationError, format_time, seconds_to_ticks


def test_events_run_in_time_then_priority_then_insertion_order() -> None:
    """Events are popped by (time, priority, sequence), so ties break the same way every run."""
    k = Kernel()
    seen: list[str] = []
    k.schedule(10, seen.append, "late")
    k.schedule(5, seen.append, "task", priority=Priority.TASK)
    k.schedule(5, seen.append, "radio-1", priority=Priority.RADIO)
    k.schedule(5, seen.append, "radio-2", priority=Priority.RADIO)
    k.run()
    assert seen == ["radio-1", "radio-2", "task", "late"]
    assert k.now == 10


def test_cancelled_event_never_runs_and_peek_skips_it() -> None:
    """A cancelled event is skipped by run() and invisible to peek()."""
    k = Kernel()
    seen: list[int] = []
    first = k.schedule(1, seen.append, 1)
    k.schedule(2, seen.append, 2)
    first.cancel()
    assert k.peek() == 2
    k.run()
    assert seen == [2]


def test_run_until_stops_at_the_limit_and_runs_events_at_it() -> None:
    """run(until=t) runs events at exactly t, leaves later ones queued and sets the clock to t."""
    k = Kernel()
    seen: list[int] = []
    for t in (3, 5, 8):
        k.schedule_at(t, seen.append, t)
    k.run(until=5)
    assert seen == [3, 5] and k.now == 5
    k.run(until=6)
    assert k.now == 6 and seen == [3, 5]
    assert k.step() and seen == [3, 5, 8]
    assert not k.step()


def test_bad_delays_name_the_bad_value() -> None:
    """Negative delays, past times and non-integer times are refused with the offending value in the message."""
    k = Kernel()
    with pytest.raises(SimulationError, match="Negative delay -3"):
        k.schedule(-3, print)
    k.schedule(10, lambda: None)
    k.run()
    with pytest.raises(SimulationError, match="in the past"):
        k.schedule_at(5, print)
    with pytest.raises(SimulationError, match="integer"):
        k.schedule(1.5, print)  # type: ignore[arg-type]


def test_push_and_repush_schedule_like_schedule_at_in_the_same_order() -> None:
    """push runs at its time in (priority, insertion) order; repush reuses a run entry, after what is already due."""
    k = Kernel()
    ran: list[str] = []
    entries = []

    def poll() -> None:
        ran.append(f"poll@{k.now}")
        if k.now < 20:
            k.repush(entries[0], k.now + 10, poll)

    entries.append(k.push(10, Priority.RADIO, poll, ()))
    k.push(20, Priority.RADIO, ran.append, ("other@20",))
    k.push(20, Priority.HARDWARE, ran.append, ("hardware@20",))
    k.run()
    assert ran == ["poll@10", "hardware@20", "other@20", "poll@20"]
    assert k.pending_events == 0 and not entries[0].pending
    with pytest.raises(SimulationError, match="integer number of ticks, got 1.5"):
        k.push(1.5, Priority.RADIO, poll, ())  # type: ignore[arg-type]


def test_stop_returns_after_the_current_event() -> None:
    """stop() inside a handler ends run() after that handler; the rest stays queued."""
    k = Kernel()
    seen: list[int] = []
    k.schedule(1, lambda: (seen.append(1), k.stop()))
    k.schedule(2, seen.append, 2)
    k.run()
    assert seen == [1]
    k.run()
    assert seen == [1, 2]


def test_streams_are_independent_of_creation_order() -> None:
    """A mote's stream depends only on (seed, key), not on which other streams were made first."""
    a = RandomStreams(7)
    a.for_mote(1, "mac")
    first = a.for_mote(2, "mac").integers(0, 1 << 30, 5).tolist()
    b = RandomStreams(7)
    second = b.for_mote(2, "mac").integers(0, 1 << 30, 5).tolist()
    assert first == second
    assert RandomStreams(8).for_mote(2, "mac").integers(0, 1 << 30, 5).tolist() != first
    assert a.for_mote(2, "app").integers(0, 1 << 30, 5).tolist() != first


def test_streams_keep_no_seed_sequence_and_draw_what_the_seed_sequence_gives() -> None:
    """A stream's generator is seeded by a stand-in for SeedSequence(seed, spawn_key): the draws, spawned children
    and reported seed sequence are those of the real sequence (pinned from before the stand-in)."""
    rng = RandomStreams(7).for_mote(2, "mac")
    assert rng.integers(0, 1 << 30, 3).tolist() == [363048184, 734707071, 785095674]
    assert [int(c.integers(0, 1 << 30)) for c in rng.spawn(2)] == [885946462, 590132941]
    assert int(rng.spawn(1)[0].integers(0, 1 << 30)) == 425312273
    seed = rng.bit_generator.seed_seq
    assert (seed.entropy, seed.spawn_key, seed.n_children_spawned) == (
        7, (1530740030, 4163291657, 3979788176, 1051388217), 3)
    assert RandomStreams(7).for_mote(2, "mac").bit_generator.state == np.random.Generator(
        np.random.PCG64(np.random.SeedSequence(7, spawn_key=seed.spawn_key))).bit_generator.state


def test_seed_must_be_a_non_negative_integer() -> None:
    """Seeds that are negative or not integers are refused."""
    for bad in (-1, 1.5, "3", True):
        with pytest.raises(ValueError, match="Seed"):
            RandomStreams(bad)  # type: ignore[arg-type]


def test_time_formatting_matches_tossim() -> None:
    """format_time prints TOSSIM 2's H:M:S.nanoseconds prefix."""
    assert format_time(2441407450) == "0:0:0.244140745"
    assert format_time(seconds_to_ticks(3725.5)) == "1:2:5.500000000"


def test_bus_costs_nothing_without_listeners_and_unsubscribes() -> None:
    """A topic is inactive until subscribed; unsubscribe deactivates it; subscribe_all sees later topics."""
    k = Kernel()
    topic = k.bus.topic("x")
    assert not topic.active
    got: list[object] = []
    undo = k.bus.subscribe("x", got.append)
    assert topic.active
    topic.publish(1)
    undo()
    assert not topic.active
    topic.publish(2)
    everything: list[tuple[str, object]] = []
    undo_all = k.bus.subscribe_all(lambda name, rec: everything.append((name, rec)))
    k.bus.topic("later").publish(3)
    undo_all()
    k.bus.topic("later").publish(4)
    assert got == [1] and everything == [("later", 3)]


@dataclass(slots=True)
class Reading:
    """A record type for the Columns tests."""

    time: int
    mote: int
    value: float


def test_publish_many_hands_columns_to_column_listeners_and_records_to_the_others() -> None:
    """publish_many gives a column-taking listener the Columns in one call and every other listener the records."""
    k = Kernel()
    singles: list[Reading] = []
    columns: list[Columns] = []
    named: list[tuple[str, object]] = []
    k.bus.subscribe("rx", singles.append)
    k.bus.subscribe("rx", lambda r: None, many=columns.append)
    k.bus.subscribe_all(lambda n, r: named.append((n, r)), lambda n, c: named.append((n, c.n)))
    batch = Columns(Reading, 3, {"time": 5}, {"mote": [1, 2, 3], "value": [0.5, 1.5, 2.5]})
    k.bus.topic("rx").publish_many(batch)
    k.bus.topic("rx").publish(Reading(6, 4, 0.0))
    assert singles == [Reading(5, 1, 0.5), Reading(5, 2, 1.5), Reading(5, 3, 2.5), Reading(6, 4, 0.0)]
    assert columns == [batch] and named == [("rx", 3), ("rx", Reading(6, 4, 0.0))]


def test_columns_index_select_and_refuse_ragged_input() -> None:
    """Columns build records on indexing, select keeps chosen rows column-wise, and ragged columns are refused."""
    batch = Columns(Reading, 3, {"time": 5}, {"mote": [1, 2, 3], "value": [0.5, 1.5, 2.5]})
    assert batch[-1] == Reading(5, 3, 2.5) and batch[0:2] == [Reading(5, 1, 0.5), Reading(5, 2, 1.5)]
    picked = batch.select([2, 0])
    assert list(picked) == [Reading(5, 3, 2.5), Reading(5, 1, 0.5)] and picked.same == {"time": 5}
    with pytest.raises(IndexError):
        batch[3]
    with pytest.raises(ValueError, match="column 'value' holds 2 values for 3 records"):
        Columns(Reading, 3, {"time": 5}, {"mote": [1, 2, 3], "value": [0.5, 1.5]})
    with pytest.raises(ValueError, match="Negative record count -1"):
        Columns(Reading, -1, {}, {})

def test_batched_uniform_draws_whole_blocks_in_chunks_and_sync_completes_the_block() -> None:
    """BatchedUniform yields the numbers of 256-draw blocks, and after sync() a direct draw from its generator
    gets the number it would get had every block been drawn at once (the radio's ack draw)."""
    import numpy as np

    from motesim.kernel.rng import BatchedUniform

    def reference(seed: int, pops: list[int]) -> list[float]:
        rng, out, buffer = np.random.default_rng(seed), [], []
        for count in pops:
            for _ in range(count):
                if not buffer:
                    buffer = list(rng.random(256)[::-1])
                out.append(buffer.pop())
            out.append(float(rng.random()))  # a direct draw between batches of pops
        return out

    pops = [1, 31, 32, 33, 0, 200, 256, 300, 5]
    rng = np.random.default_rng(7)
    batched = BatchedUniform(rng)
    got: list[float] = []
    for count in pops:
        for _ in range(count):
            if not batched.buffer:
                batched.refill()
            got.append(batched.buffer.pop())
        batched.sync()
        got.append(float(rng.random()))
    assert got == reference(7, pops)
    lean = BatchedUniform(np.random.default_rng(7))
    lean.refill()
    assert len(lean.buffer) == BatchedUniform.CHUNK < 256  # the memory it holds between refills

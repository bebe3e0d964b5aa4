"""Benchmark of the aggregation protocol (rules/protocols/aggregation.rules, docs/protocols.md) on the paper's lossy
10 x 10 grid (10 ft spacing, empirical channel at k = 1, mica radio, sink at mote 45, readings 1..23): per seed, when
the sink's count, sum, maximum and minimum first became exact (convergence), the fraction of the time from then to
the end of the run that all four stayed exact, how often they left exactness and for how long, the parent changes
after convergence, and the messages per mote per minute (whole run, and from convergence on).

    python benchmarks/bench_aggregation.py [--seeds 5] [--seconds 400] [--param name=value ...]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from typing import Any

TICKS = 10**10
SINK = 45


def reading(mote_id: int) -> float:
    """The value mote ``mote_id`` aggregates (1..23 spread over the grid)."""
    return float((mote_id * 7) % 23 + 1)


@dataclass(frozen=True)
class Run:
    """One seed's figures (times in seconds; None: never exact)."""

    converged: float | None
    stable_from: float | None
    exact_fraction: float
    lapses: int
    longest_lapse: float
    switches_after: int
    messages: int
    per_mote_minute: float
    per_mote_minute_after: float
    final: tuple[Any, ...]
    weakest_link: float
    links_under_half: int


def truth(ids: list[int]) -> tuple[int, float, float, float]:
    values = [reading(i) for i in ids]
    return len(values), sum(values), max(values), min(values)


def tree_links(net: Any) -> tuple[float, int]:
    """The channel's true PRR of the tree's links at the end: the least over both directions of every mote's link
    to its parent, and how many links deliver under half the frames in one direction."""
    channel, index = net.sim.channel, {m.id: i for i, m in enumerate(net.sim)}
    worst, under = 1.0, 0
    for mote in net.sim:
        parent = mote.state["parent"]
        if parent < 0 or parent == mote.id:
            continue
        a, b = index[mote.id], index[parent]
        prr = min(channel.link_prr(a, b), channel.link_prr(b, a))
        worst, under = min(worst, prr), under + (prr < 0.5)
    return worst, under


def run(seed: int, seconds: float = 400.0, overrides: dict[str, Any] | None = None, owner_at: float = 0.5,
        off: tuple[int, float] | None = None) -> Run:
    """Run one seed and measure the sink's exactness from its first exact moment to ``seconds``; ``off`` = (mote,
    time) turns that mote off then, after which the truth leaves it out."""
    from motesim.lang import load_program, protocol_rules
    from motesim.radio.channel import EmpiricalChannel
    from motesim.testing.harness import RuleNetwork
    from motesim.topology import grid

    program = load_program(protocol_rules("aggregation"), overrides)
    net = RuleNetwork(program, grid(10, 10), EmpiricalChannel(k=1.0), seed,
                      sensors={"sample": lambda mote: reading(mote.id)})
    expected = truth([m.id for m in net.sim])
    names = ("count", "total", "high", "low")
    now = {name: None for name in names}
    exact: list[tuple[float, bool]] = []
    switches: list[float] = []

    def on_state(record: Any) -> None:
        if record.name == "switches":
            switches.append(record.time / TICKS)
        if record.mote == SINK and record.name in now:
            now[record.name] = record.value
            t = record.time / TICKS
            if exact and exact[-1][0] == t:  # one report assigns the four in turn: judge the last
                exact.pop()
            exact.append((t, tuple(now[n] for n in names) == expected))

    net.sim.bus.subscribe("mote.state", on_state)
    net.owner(SINK, at=owner_at)
    if off is not None:
        net.run(off[1])
        net.sim.mote(off[0]).turn_off()
        expected = truth([m.id for m in net.sim if m.id != off[0]])
        exact.append((off[1], tuple(now[n] for n in names) == expected))
    net.run(seconds - net.sim.now)
    weakest, under = tree_links(net)
    converged = next((t for t, ok in exact if ok), None)
    sends = net.sends()
    motes = len(list(net.sim))
    if converged is None:
        return Run(None, None, 0.0, 0, 0.0, 0, len(sends), len(sends) / motes / (seconds / 60), 0.0,
                   tuple(now[n] for n in names), weakest, under)
    good = 0.0
    lapses, longest, since, state = 0, 0.0, converged, True
    for t, ok in exact + [(seconds, not exact[-1][1])]:
        if t < converged or ok == state:
            continue
        if state:
            good += t - since
        else:
            lapses += 1
            longest = max(longest, t - since)
        since, state = t, ok
    stable_from = None
    for t, ok in reversed(exact):  # the start of the last exact stretch, if it lasts to the end
        if not ok:
            break
        stable_from = t
    after = [s for s in sends if s.time >= converged]
    span = seconds - converged
    return Run(converged - owner_at, None if stable_from is None else stable_from - owner_at, good / span if span > 0 else 1.0, lapses, longest,
               sum(t >= converged for t in switches), len(sends), len(sends) / motes / (seconds / 60),
               len(after) / motes / (span / 60) if span > 0 else 0.0, tuple(now[n] for n in names), weakest, under)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=400.0)
    parser.add_argument("--off", metavar="MOTE@SECONDS", help="turn a mote off at that time (e.g. 35@200)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter of aggregation.rules (e.g. refresh_period=60 s)")
    args = parser.parse_args()
    overrides = dict(p.split("=", 1) for p in args.param) or None
    off = (int(args.off.split("@")[0]), float(args.off.split("@")[1])) if args.off else None
    print(f"aggregation, 10 x 10 grid, empirical k = 1, sink {SINK}, {args.seconds:g} s, truth "
          f"{truth(list(range(100)))}" + (f", {overrides}" if overrides else ""))
    runs = []
    for seed in range(1, args.seeds + 1):
        t = time.perf_counter()
        r = run(seed, args.seconds, overrides, off=off)
        runs.append(r)
        conv = f"{r.converged:.1f} s" if r.converged is not None else "never"
        stable = f"{r.stable_from:.1f} s" if r.stable_from is not None else "-"
        print(f"  seed {seed}: first exact at {conv}, exact for good from {stable}; exact {100 * r.exact_fraction:.2f} % of the time after, "
              f"{r.lapses} lapses (longest {r.longest_lapse:.2f} s), {r.switches_after} parent changes after; "
              f"{r.messages} messages = {r.per_mote_minute:.2f} per mote per minute "
              f"({r.per_mote_minute_after:.2f} after convergence); end {r.final}; tree links: weakest PRR "
              f"{r.weakest_link:.2f} (either way), {r.links_under_half} under 0.5  "
              f"[{time.perf_counter() - t:.1f} s wall]")
    ok = [r for r in runs if r.converged is not None]
    print(f"  converged on {len(ok)} of {len(runs)}; stayed exact throughout on "
          f"{sum(r.lapses == 0 for r in ok)} of {len(runs)}")


if __name__ == "__main__":
    main()

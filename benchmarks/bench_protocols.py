"""Benchmark of the protocol library (rules/protocols/, docs/protocols.md) on the paper's lossy 10 x 10 grid
(empirical channel, k = 1, mica radio): per protocol, the load+compile time (warm, median), and per seed the
messages sent, the time to converge and the outcome.

    python benchmarks/bench_protocols.py [--seeds 5] [--only gossip trickle leader aggregation]

Convergence: gossip - the last mote to hear the rumor; Trickle - the last mote to take the new version (after it
is published at 40 s); leader - the last change of any mote's leader; aggregation - when the sink's count, sum,
max and min first became exact, and how much of the time to 400 s they stayed so (benchmarks/bench_aggregation.py
prints more).
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any, Callable

import numpy as np

TICKS = 10**10
PROTOCOLS = ("gossip", "trickle", "leader", "aggregation")


def load_time(name: str, repeat: int = 20) -> float:
    """Median ms to load, check and compile one protocol file (parser warm)."""
    from motesim.lang import compile_program, load_program, protocol_rules

    compile_program(load_program(protocol_rules(name)))
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        compile_program(load_program(protocol_rules(name)))
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1000


def _network(name: str, seed: int, topology: Any = None, overrides: dict[str, Any] | None = None) -> Any:
    from motesim.lang import load_program, protocol_rules
    from motesim.radio.channel import EmpiricalChannel
    from motesim.testing.harness import RuleNetwork
    from motesim.topology import grid

    program = load_program(protocol_rules(name), overrides)
    return RuleNetwork(program, topology if topology is not None else grid(10, 10), EmpiricalChannel(k=1.0), seed)


def _changes(net: Any, name: str) -> list[Any]:
    out: list[Any] = []
    net.sim.bus.subscribe("mote.state", lambda r: out.append(r) if r.name == name else None)
    return out


def gossip(seed: int, p: int = 70) -> str:
    net = _network("gossip", seed, overrides={"p": p})
    seen = _changes(net, "seq")
    net.owner(0, at=0.5).run(8.0)
    covered = {c.mote for c in seen if c.value == 1}
    last = max(c.time for c in seen if c.value == 1) / TICKS - 0.5
    return f"p={p}%: {len(covered)}/100 covered, {len(net.sends())} messages, last reached {last:.2f} s after start"


def trickle(seed: int) -> str:
    net = _network("trickle", seed)
    versions = _changes(net, "version")
    net.owner(0, at=40.0).run(80.0)
    got = [c.time / TICKS for c in versions if c.value == 1]
    after = [s for s in net.sends() if s.time >= 40.0]
    steady = [s for s in net.sends() if s.time >= 80.0 - 16.384]
    return (f"{len(got)}/100 updated, all within {max(got) - 40.0:.2f} s; {len(net.sends())} messages in 80 s "
            f"({len(after)} after the update; {len(steady)} in the last Imax interval, flooding would send 100)")


def leader(seed: int) -> str:
    from motesim.topology import grid

    ids = np.random.default_rng(seed).permutation(np.arange(100, 200))
    topology = [(int(i), x, y) for i, (_, x, y) in zip(ids, grid(10, 10))]
    net = _network("leader", seed, topology)
    changes = _changes(net, "leader")
    net.run(30.0)
    agreed = {m.state["leader"] for m in net.sim}
    settled = max(c.time for c in changes) / TICKS
    return f"leaders {sorted(agreed)}, {len(net.sends())} messages, converged at {settled:.2f} s"


def aggregation(seed: int, seconds: float = 400.0) -> str:
    from bench_aggregation import run  # benchmarks/bench_aggregation.py: the full figures

    r = run(seed, seconds)
    when = (f"first exact at {r.converged:.1f} s, then exact {100 * r.exact_fraction:.2f} % of the time to "
            f"{seconds:g} s ({r.lapses} lapses)" if r.converged is not None else "never exact")
    return (f"sink (count, sum, max, min) = {r.final} at {seconds:g} s; {when}; {r.messages} messages "
            f"({r.per_mote_minute:.2f} per mote per minute, {r.per_mote_minute_after:.2f} once converged)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--only", nargs="*", choices=PROTOCOLS, default=list(PROTOCOLS))
    args = parser.parse_args()
    runs: dict[str, Callable[[int], str]] = {"gossip": gossip, "trickle": trickle, "leader": leader,
                                             "aggregation": aggregation}
    for name in args.only:
        print(f"{name}: load+compile {load_time(name):.1f} ms (warm, median)")
        for seed in range(1, args.seeds + 1):
            t = time.perf_counter()
            line = runs[name](seed)
            print(f"  seed {seed}: {line}  [{time.perf_counter() - t:.1f} s wall]")


if __name__ == "__main__":
    main()

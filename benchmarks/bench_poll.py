"""Benchmark: what one clear-channel poll costs against how many radios take turns polling (memory locality).

Boots the default rule flood's network (disturbed grid, mica, seed 1) without running it, holds every channel busy,
and lets ``active`` randomly chosen radios poll: each poll finds the channel busy, draws a congestion backoff and
schedules the next poll, and the kernel's own pop loop runs them in time order. The code per poll is the same
whatever the sizes; what changes is how much memory the polls touch. Prints CPU microseconds per poll (the heap pop
included):

    python benchmarks/bench_poll.py 1000 --active 200 1000
    python benchmarks/bench_poll.py 4000 --active 200 1000 4000
"""

from __future__ import annotations

import argparse
import gc
import random
import time
from heapq import heappop


def bench(motes: int, active: int, polls: int) -> float:
    from motesim.firmware.rule_sensor import RuleSensorAppC
    from motesim.experiments.flood import build_flood, make_topology
    from motesim.kernel.core import Priority
    from motesim.lang import load_program, paper_rules
    from motesim.radio.channel import EmpiricalChannel

    program = load_program(paper_rules("wavefront", "pull"), {"window": "128 ms"})
    sim = build_flood(make_topology("disturbed-grid", motes, seed=1), lambda: RuleSensorAppC(program), seed=1,
                      channel=EmpiricalChannel(k=1.0))
    sim.start()
    kernel = sim.kernel
    rnd = random.Random(1)
    radios = rnd.sample([radio for radio in sim.medium.radios], min(active, motes))
    heap = kernel._heap
    heap.clear()
    for radio in radios:
        sim.medium.n_active[radio.index] = 1  # the channel stays busy: every poll backs off and polls again
        radio._event = kernel.push(rnd.randrange(10_000), Priority.RADIO, radio._cca, ())
    gc.collect()
    start = time.process_time()
    for _ in range(polls):
        event = heappop(heap)
        kernel.now = event[0]
        callback = event[3]
        event[3] = None
        callback()
    return (time.process_time() - start) / polls * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("motes", type=int)
    parser.add_argument("--active", type=int, nargs="+", default=[200])
    parser.add_argument("--polls", type=int, default=200_000)
    args = parser.parse_args()
    for active in args.active:
        print(f"motes {args.motes:>6}  radios polling {min(active, args.motes):>6}  "
              f"{bench(args.motes, active, args.polls):6.2f} us per poll", flush=True)


if __name__ == "__main__":
    main()

"""Benchmark of rules/protocols/collection.rules (run: ``python benchmarks/bench_collection.py [--seeds 5]``).

1. Loading and compiling the file, warm (parser built and cached): target < 100 ms, as for the paper's files.
2. Delivery on the 10 x 10 grid at 10 ft on the empirical channel at k = 1, sink mote 0 (a corner), two reports per
   mote: the fraction of the 198 reports that reach the sink (duplicates excluded), per seed, with the same
   protocol without retransmissions (``retries = 0``) for comparison; plus sink duplicates, reports given up,
   kernel events, wall and CPU time per run.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

from motesim.lang import protocol_rules

COLLECTION = protocol_rules("collection")[0]


def bench_compile(repeat: int = 20) -> float:
    from motesim.lang import compile_program, load_program

    compile_program(load_program(COLLECTION))  # cold: builds the LALR parser (or loads lark's cache)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        compile_program(load_program(COLLECTION))
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1000


def run(seed: int, **overrides: Any) -> dict[str, Any]:
    from motesim.radio.channel import EmpiricalChannel
    from motesim.testing.harness import RuleNetwork, program_from
    from motesim.topology import grid

    program = program_from([COLLECTION], overrides or None)
    net = RuleNetwork(program, grid(10, 10), EmpiricalChannel(k=1.0), seed=seed,
                      sensors={"sample": lambda mote: float(mote.id)})
    p = program.params
    wall, cpu = time.perf_counter(), time.process_time()
    net.run((p["warmup"] + p["reports"] * p["report_period"]) / 1024 + 40.0)
    expected = 99 * p["reports"]
    unique = {(f.bindings["o"], f.bindings["s"]) for f in net.firings("Collect", 0)}
    return {"delivered": len(unique), "expected": expected, "ratio": len(unique) / expected,
            "sink_duplicates": net.state(0, "duplicates"), "given_up": sum(net.states("lost").values()),
            "transmissions": net.sim.medium.transmissions, "events": net.sim.kernel.events_run, "wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds 1..N (default 5)")
    args = parser.parse_args()
    print(f"load + compile collection.rules (warm, median of 20): {bench_compile():.1f} ms")
    for label, overrides in (("collection", {}), ("no retransmissions", {"retries": 0})):
        ratios = []
        for seed in range(1, args.seeds + 1):
            r = run(seed, **overrides)
            ratios.append(r["ratio"])
            print(f"{label:19s} seed {seed}: {r['delivered']}/{r['expected']} = {r['ratio']:.3f}  sink duplicates "
                  f"{r['sink_duplicates']:3d}  given up {r['given_up']:3d}  frames {r['transmissions']:5d}  "
                  f"events {r['events']:6d}  "
                  f"wall {r['wall']:.1f} s  cpu {r['cpu']:.1f} s")
        print(f"{label:19s} delivery: min {min(ratios):.3f}  median {statistics.median(ratios):.3f}  "
              f"max {max(ratios):.3f}")


if __name__ == "__main__":
    main()

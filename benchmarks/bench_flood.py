"""Benchmark: flood N = 100, 1 000, 10 000 motes on a disturbed grid (empirical channel, CSMA).

Prints, per size: wall time (build and run separately), kernel events, events per wall second, simulated seconds
per wall second and peak memory (tracemalloc peak of Python allocations, plus the process's max RSS).

    python benchmarks/bench_flood.py            # all three sizes, mica profile
    python benchmarks/bench_flood.py 1000 --profile cc2420
"""

from __future__ import annotations

import argparse
import resource
import time
import tracemalloc

from motesim.firmware.wavefront import FloodAppC
from motesim.experiments.flood import build_flood, default_owner, make_topology, run_flood


def bench(motes: int, profile: str, seed: int, trace_memory: bool) -> dict[str, float]:
    if trace_memory:
        tracemalloc.start()
    t0 = time.perf_counter()
    topology = make_topology("disturbed-grid", motes, seed=seed)
    sim = build_flood(topology, FloodAppC, k=1.0, seed=seed, profile=profile)
    sim.start()
    t1 = time.perf_counter()
    c1 = time.process_time()
    result = run_flood(sim, default_owner(topology), limit=600.0)
    t2 = time.perf_counter()
    cpu = time.process_time() - c1
    peak = tracemalloc.get_traced_memory()[1] / 2**20 if trace_memory else float("nan")
    if trace_memory:
        tracemalloc.stop()
    run_wall = t2 - t1
    return {
        "motes": motes, "build_s": t1 - t0, "run_s": run_wall, "cpu_s": cpu, "events_per_cpu_s": result.events / cpu, "wall_s": t2 - t0, "events": result.events,
        "events_per_s": result.events / run_wall, "sim_s": result.sim_time, "sim_per_wall": result.sim_time / run_wall,
        "coverage": result.coverage, "messages": result.messages_sent, "peak_mib": peak,
        "converge_s": result.convergence_time or float("nan"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sizes", nargs="*", type=int, default=[100, 1000, 10000])
    parser.add_argument("--profile", default="mica")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--tracemalloc", action="store_true", help="also measure the Python heap peak (slower)")
    args = parser.parse_args()
    print(f"{'motes':>6} {'build s':>8} {'run s':>8} {'cpu s':>7} {'events':>9} {'events/s':>10} {'ev/cpu s':>10} "
          f"{'sim s':>7} {'sim/wall':>9} {'coverage':>9} {'msgs':>7} {'heap MiB':>9}")
    for size in args.sizes:
        r = bench(size, args.profile, args.seed, args.tracemalloc)
        print(f"{r['motes']:>6} {r['build_s']:>8.2f} {r['run_s']:>8.2f} {r['cpu_s']:>7.2f} {r['events']:>9} "
              f"{r['events_per_s']:>10,.0f} {r['events_per_cpu_s']:>10,.0f} "
              f"{r['sim_s']:>7.1f} {r['sim_per_wall']:>9.2f} {r['coverage']:>9.1%} {r['messages']:>7} "
              f"{r['peak_mib']:>9.1f}")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"process peak RSS: {rss:.0f} MiB ({args.profile} profile)")


if __name__ == "__main__":
    main()

"""Benchmark: flood N = 100, 1 000, 10 000 motes on a disturbed grid (empirical channel, CSMA).

Prints, per size: wall time (build and run separately), kernel events, events per wall second, simulated seconds
per wall second and peak memory (tracemalloc peak of Python allocations, plus the peak RSS). Each size and profile
runs in a process of its own (so the peak RSS is that run's), the profiles side by side, with the ratio of the first
profile's figures to the second's:

    python benchmarks/bench_flood.py            # all three sizes, mica beside mica-padded
    python benchmarks/bench_flood.py 1000 --profile cc2420
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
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


def run_child(size: int, profile: str, seed: int, trace_memory: bool) -> dict[str, float]:
    """One size under one profile in a fresh process; its figures, with that process's peak RSS."""
    argv = [sys.executable, __file__, str(size), "--profile", profile, "--seed", str(seed), "--child"]
    if trace_memory:
        argv.append("--tracemalloc")
    out = subprocess.run(argv, check=True, capture_output=True, text=True).stdout
    return dict(json.loads(out.splitlines()[-1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sizes", nargs="*", type=int, default=[100, 1000, 10000])
    parser.add_argument("--profile", nargs="+", default=["mica", "mica-padded"])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--tracemalloc", action="store_true", help="also measure the Python heap peak (slower)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        r = bench(args.sizes[0], args.profile[0], args.seed, args.tracemalloc)
        r["rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(json.dumps(r))
        return
    print(f"{'motes':>6} {'profile':>12} {'build s':>8} {'run s':>8} {'cpu s':>7} {'events':>9} {'events/s':>10} "
          f"{'ev/cpu s':>10} {'sim s':>7} {'sim/wall':>9} {'coverage':>9} {'msgs':>7} {'heap MiB':>9} {'RSS MiB':>8}")
    for size in args.sizes:
        rows = [run_child(size, profile, args.seed, args.tracemalloc) for profile in args.profile]
        for profile, r in zip(args.profile, rows):
            print(f"{r['motes']:>6} {profile:>12} {r['build_s']:>8.2f} {r['run_s']:>8.2f} {r['cpu_s']:>7.2f} "
                  f"{r['events']:>9} {r['events_per_s']:>10,.0f} {r['events_per_cpu_s']:>10,.0f} "
                  f"{r['sim_s']:>7.1f} {r['sim_per_wall']:>9.2f} {r['coverage']:>9.1%} {r['messages']:>7} "
                  f"{r['peak_mib']:>9.1f} {r['rss_mib']:>8.0f}", flush=True)
        if len(rows) > 1:
            a, b = rows[0], rows[1]
            print(f"{size:>6} {'ratio':>12} {'':>8} {a['run_s'] / b['run_s']:>8.2f} {a['cpu_s'] / b['cpu_s']:>7.2f} "
                  f"{a['events'] / b['events']:>9.2f} {'':>10} {'':>10} {a['sim_s'] / b['sim_s']:>7.2f} {'':>9} {'':>9} "
                  f"{a['messages'] / b['messages']:>7.2f} {'':>9} {a['rss_mib'] / b['rss_mib']:>8.2f}"
                  f"   ({args.profile[0]} / {args.profile[1]})", flush=True)


if __name__ == "__main__":
    main()

"""Benchmark: the CLI's default flood (the paper's rule files, Table I + Table II's Pull) on a disturbed grid.

Runs exactly what ``motesim flood --motes N --topology disturbed-grid`` runs (k = 1, mica, window 128 ms, seed 1)
and prints, per size: build and run wall time, run CPU time, kernel events, events per CPU second, CPU microseconds
per event, coverage and the process's peak RSS. One process per size keeps the peak RSS per size honest:

    python benchmarks/bench_rule_flood.py 1000
    python benchmarks/bench_rule_flood.py 16000

To compare with another checkout side by side, run it from both in one shell line, e.g.
``(cd /tmp/base && PYTHONPATH=. python benchmarks/bench_rule_flood.py 1000) & python benchmarks/bench_rule_flood.py 1000``.
"""

from __future__ import annotations

import argparse
import resource
import time


def bench(motes: int, seed: int, limit: float) -> dict[str, float]:
    from motesim.firmware.rule_sensor import RuleSensorAppC
    from motesim.experiments.flood import build_flood, default_owner, make_topology, run_flood
    from motesim.lang import load_program, paper_rules
    from motesim.radio.channel import EmpiricalChannel

    program = load_program(paper_rules("wavefront", "pull"), {"window": "128 ms"})
    t0, c0 = time.perf_counter(), time.process_time()
    topology = make_topology("disturbed-grid", motes, seed=seed)
    sim = build_flood(topology, lambda: RuleSensorAppC(program), seed=seed, channel=EmpiricalChannel(k=1.0))
    sim.start()
    t1, c1 = time.perf_counter(), time.process_time()
    result = run_flood(sim, default_owner(topology), limit=limit)
    t2, c2 = time.perf_counter(), time.process_time()
    cpu = c2 - c1
    return {"motes": motes, "build_s": t1 - t0, "build_cpu_s": c1 - c0, "run_s": t2 - t1, "cpu_s": cpu,
            "events": result.events, "events_per_cpu_s": result.events / cpu, "us_per_event": 1e6 * cpu / result.events,
            "coverage": result.coverage,
            "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sizes", nargs="*", type=int, default=[1000])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--limit", type=float, default=120.0)
    args = parser.parse_args()
    print(f"{'motes':>6} {'build s':>8} {'run s':>8} {'cpu s':>8} {'events':>9} {'ev/cpu s':>10} {'us/ev':>6} "
          f"{'coverage':>9} {'RSS MiB':>8}")
    for size in args.sizes:
        r = bench(size, args.seed, args.limit)
        print(f"{r['motes']:>6} {r['build_s']:>8.2f} {r['run_s']:>8.2f} {r['cpu_s']:>8.2f} {r['events']:>9} "
              f"{r['events_per_cpu_s']:>10,.0f} {r['us_per_event']:>6.2f} {r['coverage']:>9.1%} {r['rss_mib']:>8.0f}",
              flush=True)


if __name__ == "__main__":
    main()

"""Benchmark: the CLI's default flood (the paper's rule files, Table I + Table II's Pull) on a disturbed grid.

Runs exactly what ``motesim flood --motes N --topology disturbed-grid`` runs (k = 1, mica, window 128 ms, seed 1)
and prints, per size: build and run wall time, run CPU time, kernel events, events per CPU second, CPU microseconds
per event, coverage and the peak RSS. Each size and profile runs in a process of its own, which keeps the peak RSS
honest; the profiles (``--profile``, default the faithful ``mica`` beside ``mica-padded``) side by side, with the
ratio of the first's figures to the second's:

    python benchmarks/bench_rule_flood.py 1000
    python benchmarks/bench_rule_flood.py 16000 --profile mica

To compare with another checkout side by side, run it from both in one shell line, e.g.
``(cd /tmp/base && PYTHONPATH=. python benchmarks/bench_rule_flood.py 1000) & python benchmarks/bench_rule_flood.py 1000``.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time


def bench(motes: int, seed: int, limit: float, profile: str = "mica") -> dict[str, float]:
    from motesim.firmware.rule_sensor import RuleSensorAppC
    from motesim.experiments.flood import build_flood, default_owner, make_topology, run_flood
    from motesim.lang import load_program, paper_rules
    from motesim.radio.channel import EmpiricalChannel

    program = load_program(paper_rules("wavefront", "pull"), {"window": "128 ms"})
    t0, c0 = time.perf_counter(), time.process_time()
    topology = make_topology("disturbed-grid", motes, seed=seed)
    sim = build_flood(topology, lambda: RuleSensorAppC(program), seed=seed, channel=EmpiricalChannel(k=1.0),
                      profile=profile)
    sim.start()
    t1, c1 = time.perf_counter(), time.process_time()
    result = run_flood(sim, default_owner(topology), limit=limit)
    t2, c2 = time.perf_counter(), time.process_time()
    cpu = c2 - c1
    return {"motes": motes, "build_s": t1 - t0, "build_cpu_s": c1 - c0, "run_s": t2 - t1, "cpu_s": cpu,
            "events": result.events, "events_per_cpu_s": result.events / cpu, "us_per_event": 1e6 * cpu / result.events,
            "coverage": result.coverage,
            "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def run_child(size: int, seed: int, limit: float, profile: str) -> dict[str, float]:
    """One size under one profile in a fresh process."""
    argv = [sys.executable, __file__, str(size), "--seed", str(seed), "--limit", str(limit), "--profile", profile,
            "--child"]
    out = subprocess.run(argv, check=True, capture_output=True, text=True).stdout
    return dict(json.loads(out.splitlines()[-1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sizes", nargs="*", type=int, default=[1000])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--limit", type=float, default=120.0)
    parser.add_argument("--profile", nargs="+", default=["mica", "mica-padded"])
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(bench(args.sizes[0], args.seed, args.limit, args.profile[0])))
        return
    print(f"{'motes':>6} {'profile':>12} {'build s':>8} {'run s':>8} {'cpu s':>8} {'events':>9} {'ev/cpu s':>10} "
          f"{'us/ev':>6} {'coverage':>9} {'RSS MiB':>8}")
    for size in args.sizes:
        rows = [run_child(size, args.seed, args.limit, profile) for profile in args.profile]
        for profile, r in zip(args.profile, rows):
            print(f"{r['motes']:>6} {profile:>12} {r['build_s']:>8.2f} {r['run_s']:>8.2f} {r['cpu_s']:>8.2f} "
                  f"{r['events']:>9} {r['events_per_cpu_s']:>10,.0f} {r['us_per_event']:>6.2f} {r['coverage']:>9.1%} "
                  f"{r['rss_mib']:>8.0f}", flush=True)
        if len(rows) > 1:
            a, b = rows[0], rows[1]
            print(f"{size:>6} {'ratio':>12} {'':>8} {a['run_s'] / b['run_s']:>8.2f} {a['cpu_s'] / b['cpu_s']:>8.2f} "
                  f"{a['events'] / b['events']:>9.2f} {'':>10} {a['us_per_event'] / b['us_per_event']:>6.2f} {'':>9} "
                  f"{a['rss_mib'] / b['rss_mib']:>8.2f}   ({args.profile[0]} / {args.profile[1]})", flush=True)


if __name__ == "__main__":
    main()

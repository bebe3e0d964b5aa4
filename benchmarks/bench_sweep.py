"""Benchmark: the same sweep of real missions on 1 worker (in-process) and on 2 worker processes, side by side.

Each round runs the sweep once per worker count, interleaved, each into a fresh results store, and prints wall time,
CPU time (the runs' own, measured in their workers, plus this process's), runs/s and the machine's load average; the
speed-up is the ratio of median wall times (target: at least 1.8x on 2 workers). The rows of every configuration
are checked identical (timing columns aside). The verdict takes the median speed-up of the quiet rounds only (the
rest of the machine using under 0.3 cores), since a shared machine's load changes from one round to the next. On a shared machine the load average says how much of the 2 cores
the benchmark could have: CPU/wall near the worker count means it had them; "other processes" is the CPU the rest
of the machine used meanwhile (from /proc/stat), "steal" what the hypervisor gave to other VMs.

    python benchmarks/bench_sweep.py                      # rect-grid, radio.k = 1, 1.3, seeds 1-6: 12 runs, 5 rounds
    python benchmarks/bench_sweep.py --seeds 8 --rounds 5 --workers 1 2 4
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

TARGET = 1.8
QUIET = 0.3
"""A round is quiet when the rest of the machine used less than this many cores during each of its measurements."""


def machine_cpu() -> tuple[float, float] | None:
    """(busy, steal) CPU seconds of the whole machine so far, from /proc/stat (None elsewhere)."""
    try:
        fields = [int(x) for x in open("/proc/stat").readline().split()[1:]]
    except (OSError, ValueError):
        return None
    tick = os.sysconf("SC_CLK_TCK")
    user, nice, system, idle, iowait, irq, softirq, steal = (fields + [0] * 8)[:8]
    return (user + nice + system + irq + softirq) / tick, steal / tick


def measure(specs: list, jobs: int, folder: Path) -> tuple[float, float, float, tuple[float, float] | None,
                                                          list[dict]]:
    from motesim.experiments import ResultStore, run_sweep, strip_timing

    store = ResultStore(folder / f"jobs{jobs}-{time.perf_counter_ns()}.sqlite")
    machine0 = machine_cpu()
    cpu0, wall0 = time.process_time(), time.perf_counter()
    rows = run_sweep(specs, store, jobs=jobs, progress=False)
    wall = time.perf_counter() - wall0
    parent_cpu = time.process_time() - cpu0
    machine1 = machine_cpu()
    run_cpu = sum(row["cpu_seconds"] or 0.0 for row in rows)
    ours = parent_cpu + (run_cpu if jobs > 1 else 0.0)
    others = None
    if machine0 is not None and machine1 is not None:
        others = ((machine1[0] - machine0[0]) - ours) / wall, (machine1[1] - machine0[1]) / wall
    store.close()
    return wall, ours, run_cpu / len(rows), others, [strip_timing(row) for row in rows]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="rect-grid")
    parser.add_argument("--grid", default="radio.k=1,1.3", help="one KEY=V1,V2 axis (default radio.k=1,1.3)")
    parser.add_argument("--seeds", type=int, default=6, help="seeds per cell (default 6: 12 runs)")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()

    from motesim.experiments import expand

    import motesim.mission  # noqa: F401  imported before timing, as the pool's parent does

    key, values = args.grid.split("=", 1)
    specs = expand(args.scenario, {key: values.split(",")}, range(1, args.seeds + 1))
    print(f"sweep: {args.scenario} --grid {args.grid} --seeds {args.seeds}: {len(specs)} missions, "
          f"{args.rounds} rounds, workers {args.workers}; {os.cpu_count()} cores, load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    walls: dict[int, list[float]] = {jobs: [] for jobs in args.workers}
    per_run: dict[int, list[float]] = {jobs: [] for jobs in args.workers}
    busy: list[float] = []  # the most CPU other processes used during any configuration of each round (cores)
    reference = None
    with tempfile.TemporaryDirectory() as tmp:
        for round_ in range(1, args.rounds + 1):
            busy.append(0.0)
            for jobs in args.workers:
                wall, cpu, run_cpu, others, rows = measure(specs, jobs, Path(tmp))
                walls[jobs].append(wall)
                per_run[jobs].append(run_cpu)
                busy[-1] = max(busy[-1], others[0] if others is not None else 0.0)
                if reference is None:
                    reference = rows
                elif rows != reference:
                    print(f"ROWS DIFFER with {jobs} workers in round {round_}")
                    return 1
                print(f"round {round_}, {jobs} worker{'s' if jobs > 1 else ' '}: {wall:6.2f} s wall, {cpu:6.2f} s CPU "
                      f"(CPU/wall {cpu / wall:.2f}), {len(specs) / wall:5.2f} runs/s; load "
                      f"{os.getloadavg()[0]:.2f}" + ("" if others is None else
                      f", other processes used {max(others[0], 0.0):.2f} cores, steal {others[1]:.2f}"))
    base = statistics.median(walls[args.workers[0]])
    ok = True
    for jobs in args.workers[1:]:
        speedup = base / statistics.median(walls[jobs])
        paired = [a / b for a, b in zip(walls[args.workers[0]], walls[jobs])]
        quiet = [r for r, load in zip(paired, busy) if load < QUIET]
        print(f"{jobs} workers vs {args.workers[0]}: speed-up {speedup:.2f}x (median wall), paired by round "
              f"{' '.join(f'{r:.2f}' for r in paired)}; in the {len(quiet)} quiet round(s) (other processes below "
              f"{QUIET} cores) " + (f"median {statistics.median(quiet):.2f}x" if quiet else "-"))
        if jobs == 2:
            if quiet:
                met = statistics.median(quiet) >= TARGET
                ok = ok and met
                print(f"verdict: {'meets' if met else 'BELOW'} the {TARGET}x target on 2 workers (median of the "
                      f"quiet rounds)")
            else:
                print("verdict: no quiet round, the speed-up cannot be judged on this machine now (rerun later)")
    print("CPU per run (median): " + ", ".join(f"{statistics.median(per_run[jobs]):.3f} s on {jobs} worker(s)"
                                               for jobs in args.workers)
          + " -- equal figures mean the pool adds no work per run; the wall speed-up is then bounded by the "
            "cores the machine could give (CPU/wall above)")
    print(f"rows identical across all runs: yes ({len(reference or [])} rows); load average now "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

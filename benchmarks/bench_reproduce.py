"""Benchmark: how long ``motesim reproduce`` takes at 40 seeds on 2 cores, extrapolated from timed runs.

Runs every distinct condition of every experiment (shared conditions once, as the sweep does) for ``--seeds``
seeds in this process, timing each run's CPU and wall time, and the paper-style figures (a seed-1 mission per
shown panel). Prints per experiment the runs, CPU seconds per seed, and its share; then the extrapolation: the
CPU of one seed of every condition times 40, spread over 2 workers (the sweep's pool: perfect sharing, an upper
bound on the speed), plus the figures, against the 30-minute budget; and the same from the measured wall time
(a shared machine's load shows there). ``--sweep`` also runs ``motesim reproduce`` itself on the same seeds
(2 workers, no figures, a fresh store) and prints its wall time beside the in-process sum: the sweep's own
overhead (worker start, pickling, the store).

    nice -n 10 python benchmarks/bench_reproduce.py                   # 1 seed of every condition
    nice -n 10 python benchmarks/bench_reproduce.py --seeds 2 --only fig9-10 ablations
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

BUDGET_S = 30 * 60
TARGET_SEEDS = 40
CORES = 2


def main() -> int:
    from motesim.experiments.reproduce import EXPERIMENTS
    from motesim.experiments.runner import run_spec

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=1, help="seeds timed per condition (default 1)")
    parser.add_argument("--only", nargs="+", default=[], choices=[e.name for e in EXPERIMENTS], metavar="NAME")
    parser.add_argument("--no-figures", action="store_true", help="do not time the seed-1 figures")
    parser.add_argument("--sweep", action="store_true", help="also time `motesim reproduce` on the same seeds")
    args = parser.parse_args()
    chosen = [e for e in EXPERIMENTS if not args.only or e.name in args.only]
    seeds = list(range(1, args.seeds + 1))
    seen: set[str] = set()
    cpu: dict[str, float] = defaultdict(float)
    wall: dict[str, float] = defaultdict(float)
    runs: dict[str, int] = defaultdict(int)
    events: dict[str, int] = defaultdict(int)
    for e in chosen:
        for _, spec in e.specs(seeds):
            key = spec.key()
            if key in seen:  # a condition two experiments share runs once
                continue
            seen.add(key)
            c0, w0 = time.process_time(), time.perf_counter()
            row = run_spec(spec)
            cpu[e.name] += time.process_time() - c0
            wall[e.name] += time.perf_counter() - w0
            runs[e.name] += 1
            events[e.name] += int(row.get("events") or 0)
    figures: dict[str, float] = defaultdict(float)
    if not args.no_figures:
        from motesim.mission import Mission
        from motesim.scenarios import load

        for e in chosen:
            for label in list(e.conditions)[:e.panels]:
                scn, overrides, kind = e.conditions[label]
                if kind != "mission":
                    continue
                w0 = time.perf_counter()
                Mission(load(scn, list(overrides)), 1).run()  # the figure's mission; drawing it adds ~0.3 s
                figures[e.name] += time.perf_counter() - w0 + 0.3
    per_seed = {name: cpu[name] / len(seeds) for name in cpu}
    total = sum(per_seed.values())
    print(f"timed {sum(runs.values())} runs ({len(seeds)} seed(s) of {sum(runs.values()) // len(seeds)} distinct "
          f"conditions), CPU {sum(cpu.values()):.1f} s, wall {sum(wall.values()):.1f} s")
    print(f"{'experiment':16} {'runs/seed':>9} {'CPU s/seed':>10} {'s/run':>7} {'events/s':>10} {'share':>6} "
          f"{'figures s':>9}")
    for name in per_seed:
        n = runs[name] // len(seeds)
        rate = events[name] / cpu[name] if cpu[name] else 0.0
        print(f"{name:16} {n:9d} {per_seed[name]:10.1f} {cpu[name] / runs[name]:7.2f} {rate:10.0f} "
              f"{per_seed[name] / total:6.0%} {figures[name]:9.1f}")
    runs_40 = TARGET_SEEDS * sum(runs.values()) // len(seeds)
    sweep = TARGET_SEEDS * total / CORES
    fig = sum(figures.values())
    estimate = sweep + fig
    print(f"\nat {TARGET_SEEDS} seeds: {runs_40} runs, {TARGET_SEEDS * total / 60:.1f} CPU-min; on {CORES} cores "
          f"{sweep / 60:.1f} min of sweep + {fig / 60:.1f} min of figures = {estimate / 60:.1f} min wall "
          f"(budget {BUDGET_S / 60:.0f} min: {estimate / BUDGET_S:.2f} of it)")
    wall_estimate = TARGET_SEEDS * sum(wall.values()) / len(seeds) / CORES + fig
    print(f"from the measured wall time instead (this machine's load): {wall_estimate / 60:.1f} min")
    if args.sweep:
        import tempfile
        from pathlib import Path

        from motesim.experiments.reproduce import reproduce

        with tempfile.TemporaryDirectory() as tmp:
            w0 = time.perf_counter()
            reproduce(Path(tmp), seeds=len(seeds), jobs=CORES, only=[e.name for e in chosen], progress=False,
                      figures=False)
            swept = time.perf_counter() - w0
        ideal = sum(cpu.values()) / CORES
        print(f"motesim reproduce on the same {sum(runs.values())} runs, {CORES} workers: {swept:.1f} s wall against "
              f"{ideal:.1f} s of CPU / {CORES} ({swept / ideal:.2f}x); at {TARGET_SEEDS} seeds that is "
              f"{swept * TARGET_SEEDS / len(seeds) / 60 + fig / 60:.1f} min")
    if estimate > BUDGET_S:
        top = sorted(per_seed, key=per_seed.get, reverse=True)[:3]  # type: ignore[arg-type]
        print(f"over budget by {(estimate - BUDGET_S) / 60:.1f} min; most time in: "
              + ", ".join(f"{n} ({per_seed[n] / total:.0%})" for n in top))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

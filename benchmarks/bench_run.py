"""Benchmark: wall time of ``motesim run`` on the default scenario (fire-building), the README's main job.

Runs the command end to end in a fresh process (interpreter start, imports, flood, mission, metrics table, PNG
figure) ``--repeat`` times and prints each wall time plus the best and the median; the budget is 5 s. Also times
the mission alone in this process (build + run, no figure) over a few seeds. Each radio profile (``--profile``,
default the faithful ``mica`` beside ``mica-padded``) is run in turn, interleaved, in one run of the script.

    python benchmarks/bench_run.py                 # 3 repeats of `motesim run` per profile, seeds 1-5 in process
    python benchmarks/bench_run.py --repeat 5 --trace --profile mica
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BUDGET_S = 5.0


def time_cli(out: Path, trace: bool, profile: str) -> tuple[float, float]:
    """Wall and CPU seconds of one ``motesim run`` in a fresh process."""
    argv = [sys.executable, "-m", "motesim.cli.main", "run", "--out", str(out), "--set", f"radio.profile={profile}"]
    if trace:
        argv += ["--trace", str(out / "run.mcap")]
    t0, c0 = time.perf_counter(), resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.perf_counter() - t0, (c1.ru_utime + c1.ru_stime) - (c0.ru_utime + c0.ru_stime)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--trace", action="store_true", help="also write the MCAP trace")
    parser.add_argument("--seeds", type=int, default=5, help="in-process missions to time (seeds 1..N)")
    parser.add_argument("--profile", nargs="+", default=["mica", "mica-padded"])
    args = parser.parse_args()
    walls: dict[str, list[tuple[float, float]]] = {profile: [] for profile in args.profile}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for profile in args.profile:
                walls[profile].append(time_cli(Path(tmp), args.trace, profile))
    medians = {}
    for profile, runs in walls.items():
        for i, (wall, cpu) in enumerate(runs, 1):
            print(f"motesim run (fire-building, {profile}{', --trace' if args.trace else ''}) #{i}: {wall:.2f} s wall, "
                  f"{cpu:.2f} s CPU")
        times = [wall for wall, _ in runs]
        best, medians[profile] = min(times), statistics.median(times)
        verdict = "within" if medians[profile] < BUDGET_S else "OVER"
        print(f"{profile}: best {best:.2f} s, median {medians[profile]:.2f} s: {verdict} the {BUDGET_S:.0f} s budget")
    from motesim.mission import Mission

    for seed in range(1, args.seeds + 1):
        for profile in args.profile:
            t0 = time.perf_counter()
            mission = Mission.from_scenario("fire-building", seed=seed, overrides=[f"radio.profile={profile}"])
            built = time.perf_counter()
            c0 = time.process_time()
            metrics = mission.run()
            cpu = time.process_time() - c0
            done = time.perf_counter()
            print(f"seed {seed} {profile:>11}: build {built - t0:.2f} s, run {done - built:.2f} s wall {cpu:.2f} s CPU "
                  f"({mission.sim.now:.0f} simulated s, {mission.sim.kernel.events_run} events), "
                  f"arrived={metrics.arrived}, l_t/l_r={metrics.ratio:.2f}", flush=True)
    return 0 if max(medians.values()) < BUDGET_S else 1


if __name__ == "__main__":
    sys.exit(main())

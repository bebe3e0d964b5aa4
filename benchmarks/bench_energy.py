"""Benchmark and experiment: what energy accounting costs, and what it says about step sizes.

``cpu``: a mission (``rect-grid`` by default) with ``energy.platform = "off"`` and with the default accounting,
alternating in one process, ``--pairs`` times; prints each pair's CPU seconds of the mission (build and run) and
the ratio on/off (target: at most 1.10), and the median ratio. Both sides must give the same mission (same kernel
events, same steps): the meter only listens.

``steps``: the paper's "larger steps save the static sensors' energy" (Section V) on rect-grid: robot steps 5, 10,
15 and 20 ft, seeds 1..``--seeds``, with the always-on radio and with low-power listening (``radio.lpl_ms``,
default 100 ms); per step and mode the means over the seeds of the static sensors' energy (all of it, and the
radios' share), their messages, the time to arrive, and the paired test written in docs/energy.md.

    python benchmarks/bench_energy.py cpu --pairs 5
    python benchmarks/bench_energy.py steps --seeds 3
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from typing import Any

STEPS = (5.0, 10.0, 15.0, 20.0)


def mission_cpu(scenario: str, seed: int, overrides: list[str]) -> tuple[float, Any, int]:
    from motesim.mission import Mission

    t0 = time.process_time()
    mission = Mission.from_scenario(scenario, seed, overrides)
    metrics = mission.run()
    return time.process_time() - t0, metrics, mission.sim.kernel.events_run


def cpu(args: argparse.Namespace) -> int:
    ratios = []
    print(f"{args.scenario}, seed {args.seed}: CPU s of the mission, energy accounting off / on")
    for pair in range(args.pairs):
        off, m_off, e_off = mission_cpu(args.scenario, args.seed, ["energy.platform=off"])
        on, m_on, e_on = mission_cpu(args.scenario, args.seed, [])
        if (e_off, m_off.steps, m_off.l_t) != (e_on, m_on.steps, m_on.l_t):
            print(f"the missions differ: events {e_off} / {e_on}, steps {m_off.steps} / {m_on.steps}")
            return 1
        ratios.append(on / off)
        print(f"pair {pair + 1}: off {off:.3f} s, on {on:.3f} s, ratio {on / off:.3f} ({e_on} events)")
    median = statistics.median(ratios)
    print(f"median ratio on/off {median:.3f} (best pair {min(ratios):.3f}); target <= 1.10: "
          f"{'met' if median <= 1.10 else 'NOT met'}")
    return 0


def steps(args: argparse.Namespace) -> int:
    modes = {"always-on": [], f"lpl {args.lpl:g} ms": [f"radio.lpl_ms={args.lpl:g}"]}
    seeds = range(1, args.seeds + 1)
    results: dict[tuple[str, float], list[Any]] = {}
    for mode, extra in modes.items():
        for step in STEPS:
            rows = []
            for seed in seeds:
                _, metrics, _ = mission_cpu("rect-grid", seed, extra + [f"robot.step={step:g}"])
                rows.append(metrics)
            results[mode, step] = rows

    def mean(values: list[float]) -> float:
        return statistics.fmean(values)

    print(f"rect-grid, seeds 1-{args.seeds}: means over the seeds (static sensors only)")
    print("| radio | step (ft) | arrived | time to arrive (s) | static energy (J) | of it radio (J) | listening (s) | "
          "static messages |")
    print("|---|---|---|---|---|---|---|---|")
    for (mode, step), rows in results.items():
        arrived = sum(1 for r in rows if r.arrived)
        tta = [r.time_to_arrive for r in rows if r.time_to_arrive is not None]
        print(f"| {mode} | {step:g} | {arrived}/{len(rows)} | {mean(tta) if tta else math.nan:.1f} | "
              f"{mean([r.static_energy_j for r in rows]):.1f} | {mean([r.static_radio_j for r in rows]):.1f} | "
              f"{mean([r.static_listen_s for r in rows]):.0f} | {mean([r.messages for r in rows]):.0f} |")
    print()
    print("paired test per mode and measure: d = E(5 ft) - E(20 ft) per seed; the claim holds when mean(d) > 2 SE")
    for mode in modes:
        for name in ("static_energy_j", "static_radio_j", "messages"):
            small = [getattr(r, name) for r in results[mode, STEPS[0]]]
            large = [getattr(r, name) for r in results[mode, STEPS[-1]]]
            d = [a - b for a, b in zip(small, large)]
            se = statistics.stdev(d) / math.sqrt(len(d)) if len(d) > 1 else math.inf
            verdict = "holds" if statistics.fmean(d) > 2 * se else "not shown"
            print(f"{mode:>14} {name:>16}: mean d {statistics.fmean(d):9.2f}, SE {se:7.2f} -> {verdict}")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    p_cpu = sub.add_parser("cpu", help="CPU cost of energy accounting, off and on side by side")
    p_cpu.add_argument("--scenario", default="rect-grid")
    p_cpu.add_argument("--seed", type=int, default=1)
    p_cpu.add_argument("--pairs", type=int, default=5)
    p_steps = sub.add_parser("steps", help="static sensors' energy by robot step, always-on radio and LPL")
    p_steps.add_argument("--seeds", type=int, default=3)
    p_steps.add_argument("--lpl", type=float, default=100.0, help="radio.lpl_ms of the LPL runs")
    args = parser.parse_args()
    return cpu(args) if args.what == "cpu" else steps(args)


if __name__ == "__main__":
    sys.exit(main())

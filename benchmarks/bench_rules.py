"""Benchmarks of the rule language (run: ``python benchmarks/bench_rules.py [--motes 1000] [--repeat 3]``).

1. Loading and compiling the paper's four rule files, warm (parser built and cached): target < 100 ms.
2. The rule-based flood (wavefront + pull) on ~1000 motes against the hand-written FloodAppC, same seed,
   channel and simulated time: target within 2x wall time.
3. On the paper's 10 x 10 grid at k = 1, 1.15, 1.3 with Pull: coverage of the connected motes and the fraction
   whose hop count equals the BFS distance in the link graph (PRR >= 0.5, and PRR >= 0.1 for comparison), plus
   backward links (``--bfs-seeds 0`` skips it).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time


def bench_compile(repeat: int = 20) -> float:
    from motesim.lang import compile_program, load_program, paper_rules

    def once() -> None:
        compile_program(load_program(paper_rules("wavefront", "pull")))
        compile_program(load_program(paper_rules("robot", "escape")))

    once()  # cold: builds the LALR parser (or loads lark's cache)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        once()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1000


def bench_flood(motes: int, firmware: str, seed: int, seconds: float) -> tuple[float, dict[str, int], int]:
    from motesim.firmware.wavefront import FloodAppC
    from motesim.firmware.rule_sensor import RuleSensorAppC, sensor_program
    from motesim.radio.channel import EmpiricalChannel
    from motesim.simulation import Simulation
    from motesim.topology import grid

    side = math.isqrt(motes)
    columns, rows = side, math.ceil(motes / side)
    sim = Simulation(seed=seed, channel=EmpiricalChannel(k=1.0))
    app = RuleSensorAppC(sensor_program(pull=True)) if firmware == "rules" else FloodAppC(pull=True)
    for node_id, x, y in list(grid(columns, rows))[:motes]:
        sim.add_mote(node_id, x, y, app)
    sim.inject(0, "owner", at=0.5)
    sim.start()
    t = time.perf_counter()
    sim.run(seconds)
    wall = time.perf_counter() - t
    covered = sum(1 for m in sim if m.state.get("hopcount", 0x7FFF) != 0x7FFF)
    return wall, sim.stats(), covered


def bench_bfs(seeds: int, seconds: float = 60.0) -> None:
    from motesim.firmware.rule_sensor import RuleSensorAppC, sensor_program
    from motesim.experiments.flood import backward_links, hopcount_report
    from motesim.radio.channel import EmpiricalChannel
    from motesim.simulation import Simulation
    from motesim.topology import grid

    program = sensor_program(pull=True)
    for k in (1.0, 1.15, 1.3):
        rows = []
        for seed in range(seeds):
            sim = Simulation(seed=seed, channel=EmpiricalChannel(k=k))
            for node_id, x, y in grid(10, 10):
                sim.add_mote(node_id, x, y, RuleSensorAppC(program))
            sim.inject(0, "owner", at=0.5)
            sim.run(seconds)
            strict, loose = hopcount_report(sim, 0, 0.5), hopcount_report(sim, 0, 0.1)
            rows.append((strict["coverage"], strict["bfs_match"], strict["shorter"] / max(1, strict["connected"]),
                         loose["bfs_match"], len(backward_links(sim))))
        mean = [statistics.mean(column) for column in zip(*rows)]
        print(f"  k={k:<4} coverage {mean[0]:.3f}  BFS match (PRR>=0.5) {mean[1]:.3f} "
              f"[shorter than BFS {mean[2]:.3f}]  BFS match (PRR>=0.1) {mean[3]:.3f}  backward links {mean[4]:.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--motes", type=int, default=1000)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--bfs-seeds", type=int, default=5)
    args = parser.parse_args()
    ms = bench_compile()
    print(f"load+compile the four paper files (warm, median): {ms:.1f} ms  (target < 100 ms)")
    walls: dict[str, list[float]] = {"hand": [], "rules": []}
    for seed in range(args.repeat):
        for firmware in ("hand", "rules"):
            wall, stats, covered = bench_flood(args.motes, firmware, seed, args.seconds)
            walls[firmware].append(wall)
            print(f"  seed {seed} {firmware:5s}: {wall:6.2f} s wall, {stats['transmissions']} transmissions, "
                  f"{stats['events']} events, {covered}/{args.motes} covered")
    hand, rules = statistics.median(walls["hand"]), statistics.median(walls["rules"])
    print(f"flood on {args.motes} motes, {args.seconds:g} s simulated: hand {hand:.2f} s, rules {rules:.2f} s, "
          f"ratio {rules / hand:.2f}x  (target <= 2x)")
    if args.bfs_seeds:
        print(f"rule-based DH-APF on the 10 x 10 grid with Pull, {args.bfs_seeds} seeds, 60 s:")
        bench_bfs(args.bfs_seeds)


if __name__ == "__main__":
    main()

"""Measurement: how the robot's guides collections end under the quiet rule -- by the quiet gap G or by the maximum M.

Reruns the missions of some ``motesim reproduce`` conditions (default: the Eq. (2) conditions of ``fig9-10``) on the
given seeds and radio, and times every collection: from the robot's reset of its hop count to INFINITY (MoveAStep,
the query about to go out) to the step it then takes (``robot.force``). A collection that lasted M (to within one
TinyOS millisecond) ended by the maximum; a shorter one by the quiet gap. Prints per condition the collections, the
share that ended by M, and the median and 90th percentile of the slack M - duration of the quiet ones (how long
before M the quiet gap closed them).

    nice -n 10 python benchmarks/collection_ends.py --seed-start 21 --seeds 40 --set radio.profile=cc2420
    nice -n 10 python benchmarks/collection_ends.py --only fig11-12 --seeds 5 --condition 'corridors-grid k=1.0'
"""

from __future__ import annotations

import argparse
import statistics
from typing import Any

INFINITY = 0x7FFF


def collections(scn: Any, seed: int) -> tuple[list[int], int]:
    """The durations (kernel ticks) of one mission's guides collections, and M in ticks."""
    from motesim.kernel.clock import TICKS_PER_SECOND
    from motesim.mission import Mission
    from motesim.mission.firmware_choice import collection_ms

    mission = Mission(scn, seed)
    robot = mission.built.robot.id
    started: list[int | None] = [None]
    durations: list[int] = []

    def on_state(rec: Any) -> None:
        if rec.mote == robot and rec.name == "hopcount" and rec.value == INFINITY:
            started[0] = rec.time

    def on_force(rec: Any) -> None:
        if started[0] is not None:
            durations.append(rec.time - started[0])
        started[0] = None

    mission.sim.bus.subscribe("mote.state", on_state)
    mission.sim.bus.subscribe("robot.force", on_force)
    mission.run()
    _, collect_ms = collection_ms(scn)
    return durations, round(collect_ms * TICKS_PER_SECOND / 1024)


def main() -> int:
    from motesim.experiments.reproduce import EXPERIMENTS
    from motesim.kernel.clock import TICKS_PER_SECOND
    from motesim.scenarios import load

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--seed-start", type=int, default=21)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides")
    parser.add_argument("--only", nargs="+", default=["fig9-10"], choices=[e.name for e in EXPERIMENTS], metavar="NAME")
    parser.add_argument("--all-conditions", action="store_true", help="also the Eq. (1) and other conditions")
    parser.add_argument("--condition", action="append", default=[], metavar="LABEL",
                        help="only this condition (repeatable), e.g. 'rect-grid k=1.0'")
    args = parser.parse_args()
    ms = TICKS_PER_SECOND / 1024
    total_n = total_max = 0
    print(f"seeds {args.seed_start}-{args.seed_start + args.seeds - 1}, {' '.join(args.overrides) or 'defaults'}")
    print("| experiment | condition | collections | ended by M | quiet: slack before M, median / p90 (ms) |")
    print("|---|---|---|---|---|")
    for e in EXPERIMENTS:
        if e.name not in args.only:
            continue
        for label, (name, own, kind) in e.conditions.items():
            if kind != "mission" or (not args.all_conditions and label.endswith(" eq1")) or (
                    args.condition and label not in args.condition):
                continue
            scn = load(name, [*args.overrides, *own])
            if scn["robot.collection"] != "quiet":
                continue
            n = by_max = 0
            slack: list[float] = []
            for seed in range(args.seed_start, args.seed_start + args.seeds):
                durations, limit = collections(scn, seed)
                for d in durations:
                    n += 1
                    if d >= limit - ms:
                        by_max += 1
                    else:
                        slack.append((limit - d) / ms)
            total_n, total_max = total_n + n, total_max + by_max
            quiet = (f"{statistics.median(slack):.0f} / {statistics.quantiles(slack, n=10)[-1]:.0f}"
                     if len(slack) >= 2 else "-")
            print(f"| {e.name} | {label} | {n} | {by_max / n:.0%} | {quiet} |" if n else f"| {e.name} | {label} | 0 |")
    if total_n:
        print(f"all: {total_n} collections, {total_max / total_n:.1%} ended by M, "
              f"{1 - total_max / total_n:.1%} by the quiet gap")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

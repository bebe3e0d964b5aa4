"""Side by side in one run: the paper's flood on the `mica` radio and on `cc2420`, with its own model and without.

Three radios on the same grids and seeds: `mica` (TOSSIM 1.x's empirical channel, SEC-DED frames at 40 kbit/s),
`cc2420` (its link model, motesim/radio/cc2420.py: 802.15.4 O-QPSK curve over log-normal path loss, 250 kbit/s
frames) and `cc2420+table` (the cc2420 profile on the mica loss table: the named `radio.model = "empirical"`
option). Prints per radio and size the mean over the seeds of coverage, mean degree (links with PRR >= 0.5),
messages sent, receptions, collisions, convergence time and hop count = BFS share, and the CPU seconds of the runs
with their ratio to mica's.

    python benchmarks/compare_cc2420_mica.py                 # 10 x 10 and 20 x 20 grids at 10 ft, seeds 1-3
    python benchmarks/compare_cc2420_mica.py --sizes 100 --seeds 1
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from motesim.firmware.rule_sensor import RuleSensorAppC
from motesim.experiments.flood import build_flood, default_owner, make_topology, run_flood
from motesim.radio.channel import EmpiricalChannel

RADIOS = ("mica", "cc2420", "cc2420+table")


def run(radio: str, motes: int, seed: int) -> dict[str, Any]:
    topology = make_topology("grid", motes, 10.0, seed=seed)
    profile = "mica" if radio == "mica" else "cc2420"
    channel = EmpiricalChannel(k=1.0) if radio == "cc2420+table" else None
    cpu0 = time.process_time()
    sim = build_flood(topology, RuleSensorAppC.paper, seed=seed, profile=profile, channel=channel)
    result = run_flood(sim, default_owner(topology), limit=120.0)
    cpu = time.process_time() - cpu0
    return {"coverage": result.coverage, "degree": result.mean_degree, "messages": result.messages_sent,
            "receptions": result.receptions, "collisions": result.collisions,
            "converge": result.convergence_time if result.convergence_time is not None else float("nan"),
            "bfs": result.bfs_match if result.bfs_match is not None else float("nan"), "cpu": cpu}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", nargs="+", type=int, default=[100, 400])
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    args = parser.parse_args()
    print(f"{'radio':<13} {'motes':>5} {'coverage':>8} {'degree':>7} {'msgs':>6} {'receptions':>10} "
          f"{'collisions':>10} {'converge s':>10} {'hop=BFS':>7} {'cpu s':>7} {'cpu/mica':>8}")
    for motes in args.sizes:
        mica_cpu = None
        for radio in RADIOS:
            rows = [run(radio, motes, seed) for seed in args.seeds]
            mean = {key: float(np.mean([r[key] for r in rows])) for key in rows[0]}
            cpu = sum(r["cpu"] for r in rows)
            mica_cpu = cpu if radio == "mica" else mica_cpu
            assert mica_cpu is not None
            print(f"{radio:<13} {motes:>5} {mean['coverage']:>8.1%} {mean['degree']:>7.1f} {mean['messages']:>6.0f} "
                  f"{mean['receptions']:>10.0f} {mean['collisions']:>10.0f} {mean['converge']:>10.2f} "
                  f"{mean['bfs']:>7.1%} {cpu:>7.2f} {cpu / mica_cpu:>8.2f}")
    print(f"(means over seeds {', '.join(map(str, args.seeds))}; cpu s: the seeds' total)")


if __name__ == "__main__":
    main()

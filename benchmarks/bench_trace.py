"""Benchmark: the cost of tracing the 1000-mote flood, and the trace's size per 1000 events.

    python benchmarks/bench_trace.py [--motes 1000] [--repeat 3] [--limit 60]

Runs the hand-written flood (the paper's distributed wavefront) on a 10 ft grid of ``--motes`` motes three ways,
interleaved, ``--repeat`` times each: without a trace, with the default trace (every bus record plus the Foxglove
topics), and with ``--trace-omit-noise``. Prints the best wall-clock and CPU times, the overhead of tracing, the
file size, the number of records and the bytes per 1000 records. CPU time (``time.process_time``) is the steadier
figure on a shared machine.
"""

from __future__ import annotations

import argparse
import gc
import os
import tempfile
import time
from pathlib import Path
from typing import Any

from firmware.flood import FloodAppC
from motesim.flood import build_flood, default_owner, make_topology, run_flood
from motesim.trace import Recorder


def run_once(motes: int, limit: float, trace: Path | None, omit_noise: bool = False) -> dict[str, Any]:
    """One flood; returns wall and CPU seconds (building the network included) and the trace's figures."""
    gc.collect()  # the previous run's garbage is not this run's cost
    wall0, cpu0 = time.perf_counter(), time.process_time()
    topology = make_topology("grid", motes, 10.0, seed=1)
    sim = build_flood(topology, lambda: FloodAppC(), seed=1)
    recorder = Recorder(sim, trace, argv=["bench"], omit_noise=omit_noise) if trace is not None else None
    result = run_flood(sim, default_owner(topology), limit=limit)
    if recorder is not None:
        recorder.close(metrics=result.metrics())
    out: dict[str, Any] = {"wall": time.perf_counter() - wall0, "cpu": time.process_time() - cpu0,
                           "events": sim.kernel.events_run, "coverage": result.coverage}
    if recorder is not None and trace is not None:
        out.update(size=os.path.getsize(trace), records=recorder.records, messages=recorder.messages,
                   omitted=sum(recorder.omitted.values()))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--motes", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--limit", type=float, default=60.0, help="simulated seconds at most (default 60)")
    args = parser.parse_args()
    modes = {"no trace": None, "trace": False, "trace, omit noise": True}
    best: dict[str, dict[str, Any]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for mode, omit in modes.items():
                path = None if omit is None else Path(tmp) / "bench.mcap"
                figures = run_once(args.motes, args.limit, path, bool(omit))
                kept = best.get(mode)
                if kept is None:
                    best[mode] = figures
                else:
                    kept["wall"] = min(kept["wall"], figures["wall"])
                    kept["cpu"] = min(kept["cpu"], figures["cpu"])
    base = best["no trace"]
    print(f"flood on {args.motes} motes, best of {args.repeat}: {base['events']} kernel events, "
          f"coverage {base['coverage']:.1%}")
    print(f"{'mode':<20} {'wall s':>8} {'cpu s':>8} {'wall +%':>8} {'cpu +%':>8} {'records':>9} {'file KiB':>9} "
          f"{'B/1000 rec':>11}")
    for mode, f in best.items():
        if mode == "no trace":
            print(f"{mode:<20} {f['wall']:8.2f} {f['cpu']:8.2f} {'':>8} {'':>8}")
            continue
        wall = 100 * (f["wall"] / base["wall"] - 1)
        cpu = 100 * (f["cpu"] / base["cpu"] - 1)
        per = f["size"] / max(1, f["records"]) * 1000
        print(f"{mode:<20} {f['wall']:8.2f} {f['cpu']:8.2f} {wall:8.1f} {cpu:8.1f} {f['records']:9d} "
              f"{f['size'] / 1024:9.1f} {per:11.0f}")
        if f.get("omitted"):
            print(f"{'':<20} ({f['omitted']} noise receptions left out)")


if __name__ == "__main__":
    main()

"""Benchmark: the cost of tracing the 1000-mote flood, and the trace's size per 1000 events.

    python benchmarks/bench_trace.py [--motes 1000] [--repeat 9] [--limit 60] [--window 0.25]

Runs the hand-written flood (the paper's distributed wavefront) on a 10 ft grid of ``--motes`` motes, from building
the network to the end, in four ways, interleaved, ``--repeat`` times each: without a trace, with the default trace
(every bus record plus the Foxglove topics, the writer in its own process), the same with the writer in this
process, and with ``--trace-omit-noise``. Prints, per way: the best wall-clock time, the median over the repeats of
its ratio to the untraced run of the same repeat (the steadier figure on a shared machine), the simulation
process's CPU time and the writer process's, the file size, the number of records and the bytes per 1000 records.
"""

from __future__ import annotations

import argparse
import gc
import os
import resource
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from motesim.firmware.wavefront import FloodAppC
from motesim.experiments.flood import build_flood, default_owner, make_topology, run_flood
from motesim.trace import Recorder


def run_once(motes: int, limit: float, trace: Path | None, omit_noise: bool = False, background: bool = True,
             window: float = 0.25) -> dict[str, Any]:
    """One flood; returns wall and CPU seconds (building the network included) and the trace's figures."""
    gc.collect()  # the previous run's garbage is not this run's cost
    children0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    topology = make_topology("grid", motes, 10.0, seed=1)
    sim = build_flood(topology, lambda: FloodAppC(), seed=1)
    recorder = Recorder(sim, trace, argv=["bench"], omit_noise=omit_noise, background=background,
                        window=window) if trace is not None else None
    result = run_flood(sim, default_owner(topology), limit=limit)
    if recorder is not None:
        recorder.close(metrics=result.metrics())
    out: dict[str, Any] = {"wall": time.perf_counter() - wall0, "cpu": time.process_time() - cpu0,
                           "events": sim.kernel.events_run, "coverage": result.coverage}
    children1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out["writer"] = children1.ru_utime + children1.ru_stime - children0.ru_utime - children0.ru_stime
    if recorder is not None and trace is not None:
        out.update(size=os.path.getsize(trace), records=recorder.records, messages=recorder.messages,
                   omitted=sum(recorder.omitted.values()))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--motes", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument("--limit", type=float, default=60.0, help="simulated seconds at most (default 60)")
    parser.add_argument("--window", type=float, default=0.25, help="the recorder's window, simulated seconds")
    args = parser.parse_args()
    modes = {"no trace": None, "trace": (False, True), "trace, inline writer": (False, False),
             "trace, omit noise": (True, True)}
    runs: dict[str, list[dict[str, Any]]] = {mode: [] for mode in modes}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for mode, how in modes.items():
                path = None if how is None else Path(tmp) / "bench.mcap"
                omit, background = how or (False, True)
                runs[mode].append(run_once(args.motes, args.limit, path, omit, background, args.window))
    base = runs["no trace"]
    print(f"flood on {args.motes} motes, {args.repeat} repeats: {base[0]['events']} kernel events, "
          f"coverage {base[0]['coverage']:.1%}, window {args.window} s")
    print(f"{'mode':<22} {'wall s':>7} {'wall +%':>8} {'median +%':>10} {'cpu s':>7} {'writer s':>9} {'records':>8} "
          f"{'file KiB':>9} {'B/1000 rec':>11}")
    for mode, found in runs.items():
        wall = min(f["wall"] for f in found)
        cpu = min(f["cpu"] for f in found)
        if mode == "no trace":
            print(f"{mode:<22} {wall:7.2f} {'':>8} {'':>10} {cpu:7.2f}")
            continue
        best = 100 * (wall / min(f["wall"] for f in base) - 1)
        median = 100 * (statistics.median(f["wall"] / b["wall"] for f, b in zip(found, base)) - 1)
        writer = statistics.median(f["writer"] for f in found)
        last = found[-1]
        per = last["size"] / max(1, last["records"]) * 1000
        print(f"{mode:<22} {wall:7.2f} {best:8.1f} {median:10.1f} {cpu:7.2f} {writer:9.2f} {last['records']:8d} "
              f"{last['size'] / 1024:9.1f} {per:11.0f}")
        if last.get("omitted"):
            print(f"{'':<22} ({last['omitted']} noise receptions left out)")


if __name__ == "__main__":
    main()

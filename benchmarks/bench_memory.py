"""Benchmark: where a large rule flood's memory goes, phase by phase (the memory figures in docs/performance.md).

Runs the CLI's default flood (as ``bench_rule_flood.py``) and prints, after building, starting (the links drawn),
and every ``--every`` simulated seconds of the run, then after ``run_flood``'s measures: the process's resident
set (RSS), Python's small-object arenas (pymalloc: 1 MiB arenas and the bytes in use in them, from
``sys._debugmallocstats``) and, on glibc, the C heap (``mallinfo2``: bytes in use and bytes free but kept),
which holds numpy's arrays and Python's larger objects. RSS above arenas + C heap is code and libraries.

Each radio profile (``--profile``, default the faithful ``mica`` beside ``mica-padded``) runs in a process of its
own, one after the other in one run of the script:

    python benchmarks/bench_memory.py 16000
"""

from __future__ import annotations

import argparse
import ctypes
import os
import resource
import subprocess
import sys
import time
from typing import Any


class _MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in
                ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks",
                 "keepcost")]


def _mallinfo() -> Any:
    try:
        function = ctypes.CDLL(None).mallinfo2
    except AttributeError:  # not glibc (or older than 2.33)
        return None
    function.restype = _MallInfo2
    return function


MALLINFO = _mallinfo()
MIB = 1 << 20


def rss_mib() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def pymalloc() -> tuple[int, int]:
    """(arenas allocated, bytes in allocated blocks) from ``sys._debugmallocstats``, which writes to C stderr."""
    read, write = os.pipe()
    saved = os.dup(2)
    os.dup2(write, 2)
    try:
        sys._debugmallocstats()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(write)
    chunks = []
    while chunk := os.read(read, 1 << 16):
        chunks.append(chunk)
    os.close(read)
    arenas = used = 0
    for line in b"".join(chunks).decode().splitlines():
        if line.startswith("# arenas allocated current"):
            arenas = int(line.split("=")[1].replace(",", ""))
        elif line.startswith("# bytes in allocated blocks"):
            used = int(line.split("=")[1].replace(",", ""))
    return arenas, used


def report(phase: str) -> None:
    arenas, used = pymalloc()
    line = (f"{phase:>12} {time.process_time():8.1f} {rss_mib():8.1f} {arenas:7d} {used / MIB:8.1f}")
    if MALLINFO is not None:
        info = MALLINFO()
        line += f" {info.uordblks / MIB:8.1f} {info.fordblks / MIB:8.1f} {info.hblkhd / MIB:7.1f}"
    print(line, flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("motes", type=int, nargs="?", default=16000)
    parser.add_argument("--every", type=float, default=5.0, help="simulated seconds between reports")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--profile", nargs="+", default=["mica", "mica-padded"])
    args = parser.parse_args()
    if len(args.profile) > 1:
        for profile in args.profile:
            print(f"-- {profile}", flush=True)
            subprocess.run([sys.executable, __file__, str(args.motes), "--every", str(args.every), "--seed",
                            str(args.seed), "--profile", profile], check=True)
        return
    from motesim.firmware.rule_sensor import RuleSensorAppC
    from motesim.experiments.flood import build_flood, default_owner, make_topology, run_flood
    from motesim.lang import load_program, paper_rules
    from motesim.radio.channel import EmpiricalChannel

    print(f"{'phase':>12} {'cpu s':>8} {'RSS MiB':>8} {'arenas':>7} {'in use':>8}"
          + (f" {'C heap':>8} {'C free':>8} {'mmap':>7}" if MALLINFO is not None else ""))
    program = load_program(paper_rules("wavefront", "pull"), {"window": "128 ms"})
    report("imported")
    topology = make_topology("disturbed-grid", args.motes, seed=args.seed)
    sim = build_flood(topology, lambda: RuleSensorAppC(program), seed=args.seed, channel=EmpiricalChannel(k=1.0),
                      profile=args.profile[0])
    report("built")
    sim.start()
    report("started")
    due = [0.0]

    def progress(now: float, events: int, reached: int) -> None:
        if now >= due[0]:
            due[0] = now + args.every
            report(f"t={now:.1f} s")

    result = run_flood(sim, default_owner(topology), progress=progress)
    report("measured")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{args.motes} motes ({args.profile[0]}), {result.events} events, coverage {result.coverage:.1%}, peak RSS {peak:.0f} MiB "
          f"({peak * 1024 / args.motes:.1f} KiB per mote)")


if __name__ == "__main__":
    main()

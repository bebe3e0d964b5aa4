"""5 041 motes (71 x 71, 10-m grid, LinkLayerModel's mica2grid parameters) running RadioCountToLeds over the gain
radio with CPM noise (meyer-heavy, first 1 000 readings) through the TOSSIM API: past TOSSIM 2's compile-time cap
of 1 000 nodes. Links weaker than --min-gain (default -105 dB, at least 3 dB under the trace's quietest reading,
so never received) are not generated; every other link carries a reception as in TOSSIM.

    python benchmarks/bench_tossim2_5000.py [--seconds 10] [--side 71] [--min-gain -105]
"""

from __future__ import annotations

import argparse
import io
import resource
import time
from dataclasses import replace

from motesim.radio.tossim2.linkgain import generate, read_config
from motesim.radio.tossim2.shipped import path, read_text
from tossim_compat.TOSSIM import Tossim


class Count(io.TextIOBase):
    def __init__(self) -> None:
        self.sent = self.received = 0

    def write(self, s: str) -> int:
        if s.endswith("packet sent.\n"):
            self.sent += 1
        elif "Received packet" in s:
            self.received += 1
        return len(s)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--side", type=int, default=71)
    ap.add_argument("--min-gain", type=float, default=-105.0)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    c0 = time.process_time()
    config = replace(read_config(str(path("linklayermodel-config-mica2grid.txt"))),
                     grid_unit=10.0, number_of_nodes=args.side ** 2)
    topo = generate(config, seed=args.seed, min_gain=args.min_gain)
    c1 = time.process_time()
    t = Tossim([], app="RadioCountToLeds")
    t.randomSeed(args.seed)
    out = Count()
    t.addChannel("RadioCountToLedsC", out)
    r = t.radio()
    for s, d, g in zip(topo.src.tolist(), topo.dst.tolist(), topo.gain.tolist()):
        r.add(s, d, g)
    readings = [int(v) for v in read_text("meyer-heavy.txt").split()[:1000]]
    import random
    rng = random.Random(args.seed)
    for i in range(config.number_of_nodes):
        m = t.getNode(i)
        for v in readings:
            m.addNoiseTraceReading(v)
        m.createNoiseModel()
        m.bootAtTime(int(rng.random() * t.ticksPerSecond()))
    c2 = time.process_time()
    end = int(args.seconds * t.ticksPerSecond())
    events = 0
    while t.time() < end and t.runNextEvent():
        events += 1
    c3 = time.process_time()
    n = config.number_of_nodes
    print(f"{n} motes, {len(topo.gain)} links ({len(topo.gain) / n:.0f} per mote), {args.seconds:g} s simulated")
    print(f"  sends {out.sent}, receptions {out.received}, receptions/send {out.received / max(1, out.sent):.2f}, "
          f"events {events}")
    print(f"  CPU: topology {c1 - c0:.1f} s, setup {c2 - c1:.1f} s, run {c3 - c2:.1f} s "
          f"({events / max(1e-9, c3 - c2):,.0f} events/s); peak RSS "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()

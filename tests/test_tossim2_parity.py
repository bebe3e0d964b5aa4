"""Parity with the real TOSSIM 2 on issue 11's configuration, shortened: RadioCountToLeds on all 225 motes of
15-15-medium-mica2-grid.txt with meyer-heavy's first 1 000 readings, boot uniform in [0, 1) s, 8 simulated
seconds instead of 60 (the 60-s runs are benchmarks/bench_tossim2.py)."""

from __future__ import annotations

import io
import os
import random

from tossim_compat.TOSSIM import Tossim

DATA = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data")


class _Count(io.TextIOBase):
    def __init__(self) -> None:
        self.sent = self.received = 0

    def write(self, s: str) -> int:
        if s.endswith("packet sent.\n"):
            self.sent += 1
        elif "Received packet" in s:
            self.received += 1
        return len(s)


def test_receptions_per_send_within_three_percent_of_real_tossim() -> None:
    """Receptions per successful send stay within 3 % of the real TOSSIM 2's 5.93-6.02 (60-s runs, 5 seeds):
    here one seed over 8 s, about 7 000 sends, must land in [5.75, 6.20]."""
    t = Tossim([], app="RadioCountToLeds")
    t.randomSeed(2)
    out = _Count()
    t.addChannel("RadioCountToLedsC", out)
    r = t.radio()
    for line in open(os.path.join(DATA, "tossim-topologies", "15-15-medium-mica2-grid.txt")):
        s = line.split()
        if s and s[0] == "gain":
            r.add(int(s[1]), int(s[2]), float(s[3]))
    readings = [int(v) for v in open(os.path.join(DATA, "tossim-noise", "meyer-heavy.txt")).read().split()[:1000]]
    rng = random.Random(2)
    for i in range(225):
        m = t.getNode(i)
        for v in readings:
            m.addNoiseTraceReading(v)
        m.createNoiseModel()
        m.bootAtTime(int(rng.random() * t.ticksPerSecond()))
    while t.time() < 8 * t.ticksPerSecond():
        t.runNextEvent()
    assert out.sent > 6500
    assert 5.75 <= out.received / out.sent <= 6.20

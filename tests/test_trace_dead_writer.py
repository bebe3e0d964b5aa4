"""A dead trace writer (disk full, killed) ends the run with a clear error and never hangs."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from motesim.firmware.tinyos2 import BlinkAppC
from motesim.simulation import Simulation
from motesim.topology import grid
from motesim.trace import Recorder, TraceWriteError, open_trace

ROOT = Path(__file__).resolve().parents[1]


def _blink(n: int = 4) -> Simulation:
    sim = Simulation(seed=1)
    for node, x, y in grid(n, n):
        sim.add_mote(node, x, y, BlinkAppC())
    return sim


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_full_disk_is_a_clean_error_not_a_hang() -> None:
    """`motesim flood --trace /dev/full` exits 2 within seconds with one line naming the file and the cause."""
    done = subprocess.run([sys.executable, "-m", "motesim.cli.main", "flood", "--trace", "/dev/full"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "cannot write the trace /dev/full: No space left on device" in done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_killed_writer_stops_the_run_and_leaves_a_readable_prefix(tmp_path: Path) -> None:
    """Killing the writer process mid-run makes the next hand-over raise TraceWriteError (no deadlock), and the
    file holds a readable, incomplete trace of what was written before."""
    path = tmp_path / "dead.mcap"
    sim = _blink()
    recorder = Recorder(sim, path, argv=["blink"])
    sim.run(5.0)
    recorder.flush()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and (not path.exists() or path.stat().st_size < 1000):
        time.sleep(0.05)  # the writer process has written the flushed chunk
    process = recorder._link._process  # type: ignore[union-attr]
    os.kill(process.pid, signal.SIGKILL)
    process.wait(timeout=30)
    with pytest.raises(TraceWriteError, match="trace writer failed"):
        for _ in range(200):
            sim.run(sim.now + 1.0)
            recorder.flush()
    trace = open_trace(path)
    assert not trace.complete
    assert sum(1 for _ in trace.events()) > 0

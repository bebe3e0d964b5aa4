"""Crash safety: a run killed with SIGKILL leaves a trace readable up to about the last simulated second."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from motesim.trace import open_trace

ROOT = Path(__file__).resolve().parents[1]

CHILD = textwrap.dedent("""
    import sys
    from motesim.firmware.tinyos2 import BlinkAppC
    from motesim.simulation import Simulation
    from motesim.topology import grid
    from motesim.trace import Recorder

    sim = Simulation(seed=1)
    for node, x, y in grid(5, 5):
        sim.add_mote(node, x, y, BlinkAppC())
    recorder = Recorder(sim, sys.argv[1], argv=["blink"])
    for second in range(1, 100000):
        sim.call_at(float(second), lambda s=second: print(f"second {s}", flush=True))
    sim.run(100000.0)
""")


def wait_until_written(path: Path, quiet: float = 1.0, limit: float = 30.0) -> None:
    """Wait until the trace writer (a child of the killed run, which outlives it) has stopped writing the file."""
    deadline = time.monotonic() + limit
    size, since = -1, time.monotonic()
    while time.monotonic() < deadline:
        now = path.stat().st_size if path.exists() else -1
        if now != size:
            size, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return
        time.sleep(0.05)


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_sigkill_leaves_a_readable_prefix(tmp_path: Path) -> None:
    """Kill -9 a recording run after 3 simulated seconds: once its writer process has written what it was sent, the
    trace reads back to at least 2 s, with a warning."""
    path = tmp_path / "killed.mcap"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(path)], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        assert child.stdout is not None
        for line in child.stdout:
            if line.strip() == "second 3" or time.monotonic() > deadline:
                break
        assert child.poll() is None, child.stderr.read() if child.stderr else ""
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait(10)
    assert child.returncode == -signal.SIGKILL
    wait_until_written(path)
    trace = open_trace(path)
    assert not trace.complete
    span = trace.span
    assert span is not None and span[1] >= 1.9
    leds = list(trace.events(["mote.leds"]))
    assert len(leds) >= 25 * 7  # LED 0 toggles every 250 ms on each of 25 motes
    assert trace.argv == ["blink"] and "recovered" in (trace.warning or "")


FORGETFUL = textwrap.dedent("""
    import sys
    from motesim.firmware.tinyos2 import BlinkAppC
    from motesim.simulation import Simulation
    from motesim.topology import grid
    from motesim.trace import Recorder

    sim = Simulation(seed=1)
    for node, x, y in grid(3, 3):
        sim.add_mote(node, x, y, BlinkAppC())
    recorder = Recorder(sim, sys.argv[1], argv=["blink"])
    sim.run(2.0)
""")


def test_a_script_that_never_closes_its_recorder_exits_and_leaves_a_readable_trace(tmp_path: Path) -> None:
    """Exiting with the recorder open neither hangs on the writer process nor loses what was recorded."""
    path = tmp_path / "open.mcap"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run([sys.executable, "-c", FORGETFUL, str(path)], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    trace = open_trace(path)
    assert not trace.complete and trace.metrics is None
    assert len(list(trace.events(["mote.leds"]))) >= 9 * 7  # LED 0 toggles every 250 ms on each of 9 motes

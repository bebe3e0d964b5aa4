"""The tracing glue every simulating command uses: add_trace_argument and start_trace."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from motesim.firmware.flood import FloodAppC
from motesim.trace.cli import TraceOptionError
from motesim.simulation import Simulation
from motesim.trace import open_trace
from motesim.trace.cli import add_trace_argument, start_trace


def parse(*argv: str) -> argparse.Namespace:
    """Parse like a command module does, with ``args.argv`` set as motesim.cli.main sets it."""
    parser = argparse.ArgumentParser(prog="motesim demo")
    parser.add_argument("--seed", type=int, default=1)
    add_trace_argument(parser)
    args = parser.parse_args(list(argv))
    args.argv = ["demo", *argv]
    return args


def tiny_sim(seed: int = 1) -> Simulation:
    """Two flood motes, owner 0."""
    sim = Simulation(seed=seed)
    sim.add_mote(0, 0.0, 0.0, FloodAppC())
    sim.add_mote(1, 8.0, 0.0, FloodAppC())
    sim.inject(0, "owner", at=0.1)
    return sim


def test_no_trace_option_means_no_recorder() -> None:
    """Without --trace, start_trace returns None and the run is not observed."""
    assert start_trace(tiny_sim(), parse()) is None


def test_start_trace_records_argv_inputs_and_metrics(tmp_path: Path) -> None:
    """start_trace stores the command line, seed, inputs and extra metadata; close stores the metrics."""
    topo = tmp_path / "topo.txt"
    topo.write_text("0 0 0\n1 8 0\n")
    out = tmp_path / "run.mcap"
    args = parse("--seed", "4", "--trace", str(out), "--trace-omit-noise")
    sim = tiny_sim(seed=4)
    recorder = start_trace(sim, args, inputs=[topo], extra_metadata={"world": {"width": 10, "height": 10}})
    assert recorder is not None
    sim.run(2.0)
    recorder.close(metrics={"coverage": 1.0})
    trace = open_trace(out)
    assert trace.argv == ["demo", "--seed", "4", "--trace", str(out), "--trace-omit-noise"]
    assert trace.seed == "4" and trace.run["omit_noise"] == "true" and trace.metrics == {"coverage": 1.0}
    assert trace.inputs[0]["name"] == "input/topo.txt" and trace.extra["world"]["width"] == 10
    (field,) = list(trace.events(["motesim.field"]))
    assert field["world"] == {"width": 10, "height": 10}


def test_bad_trace_targets_are_usage_errors(tmp_path: Path) -> None:
    """A directory, a missing folder or a missing input file is a TraceOptionError (a MotesimError: exit 2), not a
    traceback."""
    with pytest.raises(TraceOptionError, match="is a directory"):
        start_trace(tiny_sim(), parse("--trace", str(tmp_path)))
    with pytest.raises(TraceOptionError, match="does not exist"):
        start_trace(tiny_sim(), parse("--trace", str(tmp_path / "no" / "run.mcap")))
    with pytest.raises(TraceOptionError, match="input file"):
        start_trace(tiny_sim(), parse("--trace", str(tmp_path / "x.mcap")), inputs=[tmp_path / "missing.rules"])

"""The sample traces in traces/: small, complete, and still reproduced exactly by the current code.

A change that alters the flood's behaviour makes these fail on purpose: regenerate the samples with
``traces/regenerate.sh`` in the same commit.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from motesim.trace import open_trace
from motesim.experiments.runner import record
from motesim.trace.verify import verify

TRACES = Path(__file__).resolve().parents[1] / "traces"
SAMPLES = sorted(TRACES.glob("*.mcap"))


def test_there_are_sample_traces_and_a_regeneration_script() -> None:
    """traces/ holds at least two samples and the script that makes them."""
    assert len(SAMPLES) >= 2
    script = (TRACES / "regenerate.sh").read_text()
    assert all(sample.name in script for sample in SAMPLES)


@pytest.mark.parametrize("sample", SAMPLES, ids=[s.name for s in SAMPLES])
def test_sample_replays_and_verifies(sample: Path) -> None:
    """Each sample is under 2 MB, complete, a flood on the 10 x 10 grid, and verifies against a re-run."""
    assert sample.stat().st_size < 2_000_000
    trace = open_trace(sample)
    assert trace.complete and trace.argv[0] == "flood"
    assert len({e["mote"] for e in trace.events(["mote.boot"])}) == 100
    result = verify(sample, record)
    assert result.ok, result.report

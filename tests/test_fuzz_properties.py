"""Property tests over damaged inputs (motesim.testing.fuzz): every rule file, scenario, topology file and trace
is either accepted or refused with a MotesimError, never another exception. Bounded: a few dozen inputs each."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from motesim.testing.fuzz import FORMATS, run_one

BOUNDED = settings(max_examples=25, deadline=None, derandomize=True,
                   suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@pytest.mark.parametrize("fmt", ["rules", "scenario", "mission", "topology", "noise", "trace"])
@BOUNDED
@given(seed=st.integers(min_value=0, max_value=2**32 - 1))
def test_damaged_inputs_stay_in_the_error_family(fmt: str, seed: int, tmp_path: Path) -> None:
    """A damaged input of each format gives a result or a MotesimError; anything else fails with the input."""
    escaped = run_one(fmt, random.Random(seed), tmp_path)
    assert escaped is None, f"{type(escaped).__name__}: {escaped} for {getattr(escaped, 'fuzz_input', None)!r:.500}"


def test_every_format_has_a_target() -> None:
    """The harness covers rule files, scenarios, missions, topology files, noise traces and MCAP traces."""
    assert set(FORMATS) == {"rules", "scenario", "mission", "topology", "noise", "trace"}

"""Run one :class:`~motesim.experiments.spec.RunSpec` and return its metrics as a flat row (placeholder until the
mission/flood split of issue 9 lands)."""

from __future__ import annotations

from typing import Any

from motesim.experiments.spec import RunSpec


def run_spec(spec: RunSpec) -> dict[str, Any]:
    """The metrics of one run, as a flat dict of JSON scalars."""
    if spec.kind == "mission":
        from motesim.mission import run_scenario

        return run_scenario(spec.scenario, spec.seed, spec.overrides).as_dict()
    raise NotImplementedError(f"run kind {spec.kind!r} is not implemented yet")

"""``motesim reproduce --only``: a family's name selects all of it, each of its experiments is selectable by its own
name, and an unknown name is refused (exit 2)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from motesim.cli.main import main
from motesim.experiments.beyond import EXPERIMENTS as BEYOND
from motesim.experiments.reproduce import _labelled

STEP = next(e for e in BEYOND if e.name == "beyond-step")
FLEET = next(e for e in BEYOND if e.name == "beyond-fleet")


def _planned(only: list[str]) -> set[tuple[str, str]]:
    _, labelled = _labelled(2, 1, only, ())
    return {(e.name, label) for e, label, _ in labelled}


def test_only_beyond_step_dry_run_plans_only_the_step_conditions(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """`--only beyond-step --dry-run` counts the step conditions' runs and nothing else: no fleet run, no paper run."""
    assert main(["reproduce", "--only", "beyond-step", "--seeds", "2", "--dry-run", "--json",
                 "--out", str(tmp_path)]) == 0
    assert json.loads(capsys.readouterr().out)["runs"] == 2 * len(STEP.conditions) == 20
    assert _planned(["beyond-step"]) == {("beyond-step", label) for label in STEP.conditions}


def test_beyond_means_every_part_and_parts_combine_without_repeats() -> None:
    """`beyond` plans the fleet and the step conditions; `beyond beyond-fleet` plans each once; `beyond-fleet fig6a`
    plans the fleet conditions and Fig. 6(a)'s only."""
    both = {("beyond-fleet", label) for label in FLEET.conditions} | {("beyond-step", label) for label in STEP.conditions}
    assert _planned(["beyond"]) == both
    assert len(_labelled(2, 1, ["beyond", "beyond-fleet"], ())[1]) == 2 * len(both)
    assert {name for name, _ in _planned(["beyond-fleet", "fig6a"])} == {"beyond-fleet", "fig6a"}


def test_an_unknown_part_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`--only beyond-nope` exits 2 naming the bad name and the known ones, parts of beyond among them."""
    assert main(["reproduce", "--only", "beyond-nope", "--dry-run", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown experiment 'beyond-nope'" in err and "beyond-fleet" in err and "beyond-step" in err

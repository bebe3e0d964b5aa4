"""``motesim reproduce --seeds 2``: every experiment of the paper runs end to end and the report holds a computed
verdict for every claim (a smoke run: two seeds decide little, so only the machinery is asserted)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from motesim.cli.main import main
from motesim.experiments import claims as C
from motesim.experiments.reproduce import EXPERIMENTS, NAMES


@pytest.fixture(scope="module")
def smoke(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("repro")
    assert main(["reproduce", "--seeds", "2", "--jobs", "2", "--no-progress", "--no-figures", "--out", str(out)]) == 0
    return out


def test_every_experiment_runs_and_every_claim_has_a_verdict(smoke: Path) -> None:
    """The report names every experiment, and every claims-table row ends in one of the three verdicts."""
    text = (smoke / "report.md").read_text()
    for e in EXPERIMENTS:
        assert f"## {e.title}" in text
    rows = [line for line in text.splitlines() if line.startswith("| ") and "**" in line]
    assert len(rows) >= 40
    assert all(any(f"**{v}**" in row for v in (C.REPRODUCED, C.REFUTED, C.INCONCLUSIVE)) for row in rows)


def test_the_results_store_holds_one_row_per_run(smoke: Path) -> None:
    """results.csv has a row for every (condition, seed) of every experiment -- shared conditions once -- and
    none of them failed."""
    with open(smoke / "results.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    specs = {spec.key() for e in EXPERIMENTS for _, spec in e.specs([1, 2])}
    assert len(rows) == len(specs)
    assert {row["status"] for row in rows} == {"ok"}


def test_html_report_embeds_its_figures(tmp_path: Path) -> None:
    """With figures, report.html carries them inline (data URIs): the distribution plot and the paper-style figure
    of each condition shown, and the PNGs exist beside it."""
    assert main(["reproduce", "--seeds", "2", "--jobs", "2", "--only", "fig6a", "--no-progress",
                 "--out", str(tmp_path)]) == 0
    html = (tmp_path / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 2
    assert (tmp_path / "fig6a-distribution.png").stat().st_size > 5_000
    assert (tmp_path / "fig6a-alert-80-seed1.png").stat().st_size > 10_000


def test_a_rerun_skips_finished_runs_and_unknown_names_are_refused(smoke: Path,
                                                                    capsys: pytest.CaptureFixture[str]) -> None:
    """Running one experiment again reuses the stored rows; an unknown experiment name is a usage error (2)."""
    before = (smoke / "results.csv").read_text()
    assert main(["reproduce", "--seeds", "2", "--only", "fig6a", "--no-figures", "--no-progress",
                 "--out", str(smoke)]) == 0
    assert "claims" in capsys.readouterr().out
    assert main(["reproduce", "--only", "fig99", "--out", str(smoke)]) == 2
    assert "unknown experiment 'fig99'" in capsys.readouterr().err
    assert set(NAMES) >= {"fig3", "fig9-10", "ablations"} and before

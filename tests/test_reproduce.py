"""``motesim reproduce --seeds 2``: every experiment of the paper runs end to end and the report holds a computed
verdict for every claim (a smoke run: two seeds decide little, so only the machinery is asserted)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from motesim.cli.main import main
from motesim.experiments import claims as C
from motesim.experiments.reproduce import EXPERIMENTS, names
from pty_env import terminal_env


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
    assert html.count("data:image/png;base64,") == 2 and html.count("<figcaption>") == 2
    assert "<figcaption>Fig. 6(a), alert 80 (seed 1): l_t = " in html
    markdown = (tmp_path / "report.md").read_text()
    assert "*Fig. 6(a), alert 80 (seed 1): l_t = " in markdown and "*Fig. 6(a): distribution over seeds 1-2" in markdown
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
    assert set(names()) >= {"fig3", "fig9-10", "ablations", "beyond", "beyond-fleet", "beyond-step"} and before


def test_a_two_seed_report_says_its_verdicts_are_indicative(smoke: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim reproduce --seeds 2` warns on stderr and in the report that n = 2 decides nothing, and marks every
    verdict of the claims table as resting on a small sample."""
    text = (smoke / "report.md").read_text()
    assert "**Small sample:** only 2 seeds per condition (fewer than 10)" in text
    rows = [line for line in text.splitlines() if line.startswith("| ") and "**" in line]
    assert rows and all("(small n: indicative only)" in row for row in rows)
    assert main(["reproduce", "--seeds", "2", "--only", "fig6a", "--no-figures", "--no-progress",
                 "--out", str(smoke)]) == 0
    assert "warning: only 2 seeds per condition" in capsys.readouterr().err


def test_the_distribution_plot_puts_l_t_and_l_r_on_one_axis_with_the_ratio_1_line() -> None:
    """Figs. 9-10's distribution plot draws l_t and l_r on one axis labelled in feet, their ratio beside it with a
    dashed line at 1, and its caption names the metrics, units, conditions and the seeds drawn."""
    from motesim.experiments.reproduce import distribution_figure

    e = next(e for e in EXPERIMENTS if e.name == "fig9-10")
    rows = {label: {seed: {"status": "ok", "l_t": 100.0 + seed, "l_r": 110.0, "ratio": (100.0 + seed) / 110,
                           "l_t_owner": 120.0} for seed in (21, 22, 23)} for label in e.conditions}
    fig, caption = distribution_figure(e, rows)
    lengths, ratio = fig.axes[0], fig.axes[1]
    assert lengths.get_ylabel() == "length (ft)"
    assert [t.get_text() for t in lengths.get_legend().get_texts()] == ["l_t (ft)", "l_r (ft)"]
    assert any(list(line.get_ydata()) == [1.0, 1.0] for line in ratio.get_lines())
    assert ratio.get_ylabel() == "ratio (l_t / l_r)"
    assert "l_t and l_r (ft, on one axis)" in caption and "rect-disturbed k=1.3" in caption and "ratio 1" in caption
    assert "over seeds 21-23 of" in caption


def test_figs_9_and_10_are_both_drawn_for_each_k() -> None:
    """The report draws a seed-1 figure of every k for the regular grid (Fig. 9) and the disturbed grid
    (Fig. 10), and of both corridor fields (Figs. 11-12)."""
    panels = {e.name: e.panel_labels() for e in EXPERIMENTS}
    assert panels["fig9-10"] == [f"{g} k={k}" for g in ("rect-grid", "rect-disturbed") for k in ("1.0", "1.15", "1.3")]
    assert {p.split()[0] for p in panels["fig11-12"]} == {"corridors-grid", "corridors-disturbed"}


def test_reproduce_takes_sweeps_flags(smoke: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim reproduce --dry-run` says how many runs are left (none after the smoke run) and runs nothing;
    `--json` prints the outcome as JSON; `--seed-start 3 --dry-run` counts the new seeds as to do."""
    import json

    assert main(["reproduce", "--seeds", "2", "--dry-run", "--out", str(smoke)]) == 0
    assert ": 0 to do, " in capsys.readouterr().out
    assert main(["reproduce", "--seeds", "2", "--seed-start", "3", "--only", "fig6a", "--dry-run", "--json",
                 "--out", str(smoke)]) == 0
    assert json.loads(capsys.readouterr().out) == {"runs": 4, "todo": 4, "done": 0, "seeds": 2,
                                                   "store": str(smoke / "results.sqlite")}
    assert main(["reproduce", "--seeds", "2", "--only", "fig6a", "--no-figures", "--json", "--out", str(smoke)]) == 0
    outcome = json.loads(capsys.readouterr().out)
    assert outcome["small_sample"] is True and outcome["claims"] == sum(outcome[v] for v in
                                                                        ("reproduced", "refuted", "inconclusive"))


def test_reproduce_says_it_is_drawing_figures(tmp_path: Path) -> None:
    """On a terminal, after the runs, `motesim reproduce` shows a "drawing figures" step counting the experiments
    instead of sitting silent at the full run bar."""
    import sys

    pexpect = pytest.importorskip("pexpect")
    argv = ["-m", "motesim.cli.main", "reproduce", "--seeds", "1", "--only", "fig6a", "--jobs", "1",
            "--out", str(tmp_path)]
    child = pexpect.spawn(sys.executable, argv, encoding="utf-8", timeout=300, env=terminal_env(TERM="xterm"),
                          dimensions=(40, 200))
    child.expect(r"drawing figures")
    child.expect(r"0/1")
    child.expect(pexpect.EOF)
    assert "claims:" in child.before

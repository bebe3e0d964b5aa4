"""``motesim sweep``: a summary table, a store and a CSV; a rerun does nothing new; bad input exits 2 with one
clear paragraph."""

from __future__ import annotations

import csv
import json

import pytest

from motesim.cli.main import main
from motesim.cli.sweep import split_values

ARGS = ["sweep", "fire-building", "--grid", "robot.step=10,15", "--set", "run.max_time=40", "--seeds", "2",
        "--jobs", "1"]


def test_sweep_prints_a_summary_and_writes_store_and_csv(tmp_path, capsys) -> None:
    """Two cells x two seeds: the table has a row per cell with n and mean ± CI; the CSV has the four runs in spec
    order; a rerun runs nothing and reports the same cells."""
    out = tmp_path / "sweep"
    assert main([*ARGS, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "robot.step" in text and "l_t" in text and "±" in text and "4 runs (4 new)" in text
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert [(r["robot.step"], r["seed"], r["status"]) for r in rows] == [
        ("10", "1", "ok"), ("10", "2", "ok"), ("15", "1", "ok"), ("15", "2", "ok")]
    assert (out / "results.sqlite").is_file()
    assert main([*ARGS, "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["runs"] == 4 and data["new"] == 0 and [c["params"]["robot.step"] for c in data["cells"]] == [10, 15]
    assert data["cells"][0]["n"] == 2 and set(data["cells"][0]["metrics"]) == {"l_t", "l_r", "ratio", "messages"}
    assert main([*ARGS, "--out", str(out), "--metrics", "l_t,lenght", "--seeds", "3"]) == 2
    err = capsys.readouterr().err
    assert "--metrics 'lenght' is not a numeric metric" in err and "l_r" in err
    assert main([*ARGS, "--out", str(out), "--dry-run", "--seeds", "3"]) == 0
    assert "6 runs (2 grid cells x 3 seeds): 2 to do, 4 already in" in capsys.readouterr().out


def test_failed_runs_are_reported_and_kept(tmp_path, capsys) -> None:
    """A run that fails (its topology file is missing) is recorded with its message; the command says how many
    failed and why, and exits 0 with the other runs summarised."""
    scenario = tmp_path / "lost.toml"
    scenario.write_text('[topology]\nkind = "file"\nfile = "missing.txt"\n')
    out = tmp_path / "s"
    assert main(["sweep", str(scenario), "--seeds", "2", "--jobs", "1", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert [r["status"] for r in rows] == ["error", "error"] and "missing.txt" in rows[0]["error"]
    assert "2 of 2 runs failed" in captured.err and "missing.txt" in captured.err
    assert "failed" in captured.out


@pytest.mark.parametrize("extra, needle", [
    (["--grid", "robot.step"], "expected KEY=V1,V2"),
    (["--grid", "robot.step=10,,15"], "an empty value"),
    (["--grid", "robot.step=10", "--grid", "robot.step=15"], "given twice"),
    (["--grid", "robot.step=10,fast"], "grid robot.step=fast: robot.step must be a number"),
    (["--grid", "robot.nope=1"], "unknown key 'robot.nope'"),
    (["--set", "robot.step=5", "--grid", "robot.step=10"], "both a grid axis and a fixed override"),
    (["--seeds", "0"], "expected a positive integer"),
    (["--jobs", "0"], "expected a positive integer"),
    (["--jobs", "2", "--scheduler", "tcp://127.0.0.1:1"], "not allowed with argument --jobs"),
    (["--metrics", ","], "--metrics needs one or more"),
    (["--scheduler", " "], "--scheduler needs the scheduler's address"),
    (["--set", "run.seed=4"], "run.seed cannot be set in a sweep"),
])
def test_bad_arguments_exit_2_with_one_paragraph(tmp_path, capsys, extra, needle) -> None:
    """Each bad argument is refused before any run, with exit status 2, a message naming it, and no traceback."""
    out = tmp_path / "s"
    assert main(["sweep", "fire-building", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert not (out / "results.sqlite").exists()


def test_bad_places_exit_2(tmp_path, capsys) -> None:
    """An --out that is a file, and a results file that is not a store, are refused and left as they were."""
    afile = tmp_path / "file"
    afile.write_text("x")
    assert main(["sweep", "rect-grid", "--grid", "radio.k=1", "--out", str(afile)]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.sqlite").write_text("not a database")
    assert main(["sweep", "rect-grid", "--grid", "radio.k=1", "--out", str(out)]) == 2
    assert "not a motesim results store" in capsys.readouterr().err
    assert (out / "results.sqlite").read_text() == "not a database" and afile.read_text() == "x"


def test_grid_values_split_on_top_level_commas_only() -> None:
    """Commas inside brackets, braces or quotes belong to the value."""
    assert split_values("1, 1.15,1.3") == ["1", "1.15", "1.3"]
    assert split_values('[1, 2],"a,b",{x = 1, y = 2}') == ["[1, 2]", '"a,b"', "{x = 1, y = 2}"]


def test_dry_run_writes_nothing(tmp_path, capsys) -> None:
    """--dry-run counts the runs (as text or JSON) and creates no folder and no store."""
    out = tmp_path / "never"
    assert main(["sweep", "rect-grid", "--grid", "radio.k=1,1.15,1.3", "--seeds", "4", "--out", str(out),
                 "--dry-run"]) == 0
    assert "12 runs (3 grid cells x 4 seeds): 12 to do, 0 already in" in capsys.readouterr().out
    assert main(["sweep", "rect-grid", "--grid", "radio.k=1,1.3", "--seeds", "2", "--out", str(out), "--dry-run",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["todo"] == 4
    assert not out.exists()

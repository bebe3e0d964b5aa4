"""Every command that writes into ``--out`` refuses a folder that would lie below a file: exit 2, one line naming
the command and the file, never an internal error."""

from __future__ import annotations

from pathlib import Path

import pytest

from motesim.cli.main import main


@pytest.mark.parametrize("argv", [
    ["run", "--no-plot", "--no-trace"],
    ["sweep", "rect-grid", "--seeds", "1"],
    ["reproduce", "--only", "fig6a", "--seeds", "1"],
])
def test_out_below_a_file_is_bad_input(argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--out FILE/sub`` exits 2 with "lies below the file" before any run starts."""
    blocker = tmp_path / "afile"
    blocker.write_text("not a folder")
    assert main([*argv, "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err
    assert f"motesim {argv[0]}: --out" in err and "lies below the file" in err and "internal error" not in err

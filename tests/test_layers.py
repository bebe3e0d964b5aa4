"""The import-layer contract (pyproject.toml's [tool.importlinter]), checked with import-linter."""

from __future__ import annotations

import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))

from import_layers import lint  # noqa: E402


def test_every_import_points_down_the_layers() -> None:
    """No module imports from a higher layer, nor from an independent sibling, outside TYPE_CHECKING blocks."""
    done = lint()
    assert done.returncode == 0, done.stdout + done.stderr
    assert "1 kept, 0 broken" in done.stdout, done.stdout


def test_an_upward_import_breaks_the_contract() -> None:
    """A kernel module importing the CLI fails the check, and the report names the import."""

    def import_the_cli(tree: Path) -> None:
        clock = tree / "motesim" / "kernel" / "clock.py"
        clock.write_text(clock.read_text() + "\nimport motesim.cli.main  # upward\n")

    done = lint(import_the_cli)
    assert done.returncode != 0
    assert "motesim.kernel.clock -> motesim.cli.main" in done.stdout, done.stdout


def test_no_import_points_up_even_in_annotations() -> None:
    """Counting the imports under TYPE_CHECKING too, no module imports from a higher layer: components name their
    mote by the nesc layer's ComponentMote, the energy meter its simulation by MeteredSimulation."""
    import subprocess

    script = Path(__file__).resolve().parent.parent / "benchmarks" / "import_layers.py"
    done = subprocess.run([sys.executable, str(script), "-v"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "upward arrows 0 (and 0 type-only)" in done.stdout, done.stdout

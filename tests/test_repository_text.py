"""The repository's own text files: nothing a merge left behind."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TEXT = (".py", ".md", ".toml", ".rules", ".lark", ".cfg", ".txt", ".yml", ".yaml", ".json", ".csv", ".nss")
MARKER = re.compile(r"^(<{7}|>{7})( |$)|^={7}$", re.MULTILINE)


def _tracked() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        pytest.skip("not a git checkout")
    return [ROOT / name for name in out.decode().split("\0") if name.endswith(TEXT)]


def conflict_lines(text: str) -> list[int]:
    """The 1-based line numbers of merge-conflict markers in a text."""
    return [text.count("\n", 0, m.start()) + 1 for m in MARKER.finditer(text)]


def test_conflict_markers_are_found() -> None:
    """The check sees each of a conflict's three markers, and not a Markdown rule of another length."""
    text = "a\n<<<<<<< HEAD\nb\n=======\nc\n>>>>>>> branch\n--------\n========\n"
    assert conflict_lines(text) == [2, 4, 6]


def test_no_tracked_file_holds_a_merge_conflict() -> None:
    """No tracked text file (code, docs, rules, data) still carries a merge's conflict markers."""
    found = []
    for path in _tracked():
        if path.is_file() and not path.is_symlink():
            lines = conflict_lines(path.read_text(encoding="utf-8", errors="replace"))
            found += [f"{path.relative_to(ROOT)}:{n}" for n in lines]
    assert not found, f"merge-conflict markers at {', '.join(found)}"

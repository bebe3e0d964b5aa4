"""Security: rule-file imports stay in their folder tree, nothing of a non-rule file is echoed, outputs stay in
--out, and bad file names get clean errors."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from motesim.cli.main import main
from motesim.lang import RuleImportError, check_file


def _messages(errors: list) -> str:
    return "\n".join(e.format() for e in errors)


@pytest.mark.parametrize("target", ["/proc/self/environ", "../../../../../../etc/passwd", "/etc/hostname"])
def test_imports_cannot_read_outside_the_tree(tmp_path: Path, target: str) -> None:
    """An import of a file outside the importing file's tree (or of a non-rule file) is refused unread."""
    secret = "MOTESIM_SECRET_VALUE"
    os.environ["MOTESIM_PROBE"] = secret
    try:
        path = tmp_path / "a.rules"
        path.write_text(f'import state x from "{target}".\n')
        errors = check_file(path)
    finally:
        del os.environ["MOTESIM_PROBE"]
    assert errors and all(isinstance(e, RuleImportError) for e in errors)
    text = _messages(errors)
    assert secret not in text and "root:" not in text


def test_imports_outside_the_tree_are_refused_even_when_named_rules(tmp_path: Path) -> None:
    """A .rules file next to the root file's folder (../other.rules) is outside the tree: refused with a message."""
    (tmp_path / "other.rules").write_text("integer shared := 1.\n")
    (tmp_path / "sub").mkdir()
    path = tmp_path / "sub" / "a.rules"
    path.write_text('import state shared from "../other.rules".\n')
    text = _messages(check_file(path))
    assert "imports stay inside the folder" in text


def test_imports_inside_the_tree_and_rules_dir_work(tmp_path: Path) -> None:
    """A subfolder of the root's folder and the shipped rules/ are allowed."""
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "shared.rules").write_text("integer shared := 1.\n")
    path = tmp_path / "a.rules"
    path.write_text('import state shared from "lib/shared.rules".\nimport state hopcount from "wavefront.rules".\n'
                    "defrule A : boot => shared := hopcount.\n")
    assert check_file(path) == []


def test_symlink_out_of_the_tree_is_refused(tmp_path: Path) -> None:
    """An in-tree name that is a link to a file outside the tree is refused (the target is what counts)."""
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "x.rules").write_text("integer leaked := 1.\n")
    tree = tmp_path / "tree"
    tree.mkdir()
    (tree / "x.rules").symlink_to(outside / "x.rules")
    (tree / "a.rules").write_text('import state leaked from "x.rules".\n')
    assert "imports stay inside the folder" in _messages(check_file(tree / "a.rules"))


@pytest.mark.parametrize("name", ["a\0b.rules", "x" * 5000 + ".rules", "notes.txt"])
def test_bad_import_names_are_clean_errors(tmp_path: Path, name: str) -> None:
    """NUL bytes, over-long names and non-.rules names in an import are listed as import errors, not raised."""
    path = tmp_path / "a.rules"
    path.write_text('import state x from "' + name + '".\n')
    errors = check_file(path)
    assert errors and all(isinstance(e, RuleImportError) for e in errors)


def test_check_refuses_non_rule_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim check` on a file not named .rules exits 2 without echoing its lines."""
    path = tmp_path / "secret.txt"
    path.write_text("PASSWORD=hunter2\n")
    assert main(["check", str(path)]) == 2
    captured = capsys.readouterr()
    assert "hunter2" not in captured.out + captured.err and "not a rule file" in captured.err
    assert main(["check", "a\0b.rules"]) == 2
    assert main(["check", "y" * 5000 + ".rules"]) == 2

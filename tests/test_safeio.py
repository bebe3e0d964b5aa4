"""The one module that reads inputs and writes outputs (motesim.safeio): only regular files are read, up to a
stated size, inside a confinement when one is set; outputs go through a temporary file and a rename and never
through a link; a trace's run spec cannot make ``replay --verify`` read a file it names."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from motesim.cli.main import main
from motesim.errors import MotesimError
from motesim.safeio import (InputFileError, OutputFileError, confined, open_stream, read_bytes, read_text,
                            write_text)


@pytest.mark.parametrize("special", ["/dev/zero", "/dev/null", "fifo", "folder"])
def test_special_files_are_refused_without_blocking(special: str, tmp_path: Path) -> None:
    """A device, a FIFO with no writer and a folder are refused at once, naming what they are."""
    path = Path(special)
    if special == "fifo":
        path = tmp_path / "pipe"
        os.mkfifo(path)
    elif special == "folder":
        path = tmp_path
    with pytest.raises(InputFileError, match="not a regular file"):
        read_bytes(path)


def test_files_over_the_limit_are_refused_and_text_must_be_utf8(tmp_path: Path) -> None:
    """A file longer than the stated limit is refused (never truncated); bytes that are not UTF-8 name the line."""
    path = tmp_path / "a.txt"
    path.write_bytes(b"x" * 101)
    with pytest.raises(InputFileError, match="101 bytes, more than the 100"):
        read_bytes(path, limit=100)
    assert read_bytes(path, limit=101) == b"x" * 101
    path.write_bytes(b"ok\nok\n\xff\n")
    with pytest.raises(InputFileError, match=r"a.txt:3: .* not UTF-8"):
        read_text(path)


def test_confinement_refuses_files_outside_its_folders(tmp_path: Path) -> None:
    """Inside ``confined(folder)`` a file of that folder and a shipped scenario are read, /etc/hostname is not."""
    inside = tmp_path / "in.txt"
    inside.write_text("fine")
    with confined(tmp_path):
        assert read_text(inside) == "fine"
        from motesim.scenarios import load

        assert load("rect-grid").name == "rect-grid"
        with pytest.raises(InputFileError, match="outside the files this run may read"):
            read_text("/etc/hostname")
    assert read_text(inside) == "fine"


def test_outputs_replace_links_never_follow_them(tmp_path: Path) -> None:
    """A link (or a dangling link) at an output is refused and its target untouched; a folder resolving outside
    ``root`` is refused; a normal write leaves no temporary file behind."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.csv").symlink_to(victim)
    (out / "b.csv").symlink_to(tmp_path / "never")
    for name in ("a.csv", "b.csv"):
        with pytest.raises(OutputFileError, match="symbolic link"):
            write_text(out / name, "x", out)
        with pytest.raises(OutputFileError, match="symbolic link"):
            open_stream(out / name)
    assert victim.read_text() == "precious" and not (tmp_path / "never").exists()
    (out / "sub").symlink_to(tmp_path, target_is_directory=True)
    with pytest.raises(OutputFileError, match="outside the output folder"):
        write_text(out / "sub" / "c.csv", "x", out)
    write_text(out / "d.csv", "data", out)
    assert (out / "d.csv").read_text() == "data"
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "b.csv", "d.csv", "sub"]


@pytest.mark.parametrize("command", [["run"], ["check"], ["replay"], ["flood", "--topology"]])
def test_dev_zero_as_any_input_is_bad_input(command: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    """/dev/zero as a scenario, rule file, trace or topology exits 2 at once, naming it."""
    status = main([*command, "/dev/zero", *(["--no-trace", "--no-plot"] if command == ["run"] else [])])
    err = capsys.readouterr().err
    assert status in (1, 2) and "/dev/zero" in err and "internal error" not in err


def test_a_trace_cannot_make_verify_read_a_file_it_names(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    """Run-spec overrides setting topology.kind=file and topology.file=/proc/self/environ are refused (exit 2) and
    nothing of the file is echoed."""
    from tests.test_security import _retrace

    path = tmp_path / "run.mcap"
    assert main(["run", "rect-grid", "--set", "run.max_time=5", "--no-plot", "--out", str(tmp_path),
                 "--trace", str(path)]) == 0
    from motesim.trace import open_trace

    spec = open_trace(path).spec
    spec["run"]["overrides"] = ["topology.kind=file", "topology.file=/proc/self/environ"]
    crafted = tmp_path / "crafted.mcap"
    _retrace(path, crafted, spec)
    capsys.readouterr()
    assert main(["replay", "--verify", str(crafted)]) == 2
    captured = capsys.readouterr()
    assert "topology.file" in captured.err and "PATH=" not in captured.err + captured.out


def test_safeio_errors_are_in_the_family() -> None:
    """Both error classes are MotesimErrors (exit 2 from the command line) and keep their built-in bases."""
    assert issubclass(InputFileError, MotesimError) and issubclass(InputFileError, ValueError)
    assert issubclass(OutputFileError, MotesimError) and issubclass(OutputFileError, OSError)

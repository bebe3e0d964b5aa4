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


def _retrace(source: Path, out: Path, spec: object, argv: list[str] | None = None) -> None:
    """Copy a trace with its run spec (and optionally its stored command line) replaced: a crafted file."""
    import json

    from mcap.writer import CompressionType, Writer

    from motesim.trace import open_trace

    trace = open_trace(source)
    with out.open("wb") as stream:
        writer = Writer(stream, compression=CompressionType.NONE)
        writer.start(profile=trace.profile, library=trace.library)
        for name, data in trace.metadata:
            data = dict(data)
            if name == "motesim.spec":
                data["spec"] = json.dumps(spec)
            if name == "motesim.run" and argv is not None:
                data["argv"] = json.dumps(argv)
            writer.add_metadata(name, data)
        for item in trace.attachments:
            writer.add_attachment(0, item.log_time, item.name, item.media_type, item.data)
        ids = {}
        for channel in trace.channels.values():
            sid = writer.register_schema(channel.schema_name, "jsonschema", json.dumps(channel.schema).encode())
            ids[channel.id] = writer.register_channel(channel.topic, "json", sid, channel.metadata)
        for message in trace.raw:
            writer.add_message(ids[message.channel_id], message.log_time, message.data, message.publish_time,
                               message.sequence)
        writer.finish()


@pytest.fixture(scope="module")
def small_flood(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A traced 16-mote flood."""
    path = tmp_path_factory.mktemp("flood") / "flood.mcap"
    assert main(["flood", "--motes", "16", "--seed", "3", "--limit", "10", "--trace", str(path)]) == 0
    return path


def test_verify_never_runs_the_stored_command_line(small_flood: Path, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """A trace whose stored argv asks for a figure in a folder of its choosing is re-run from its spec only:
    identical, and nothing is written there."""
    target = tmp_path / "chosen"
    target.mkdir()
    crafted = tmp_path / "crafted.mcap"
    from motesim.trace import open_trace

    _retrace(small_flood, crafted, open_trace(small_flood).spec,
             ["run", "--out", str(target), "--trace", str(target / "t.mcap")])
    assert main(["replay", "--verify", str(crafted)]) == 0
    assert "OK: identical" in capsys.readouterr().out
    assert list(target.iterdir()) == []


def _run(**change: object) -> dict[str, object]:
    """A run spec of ``motesim run fire-building`` with ``change`` made to its run."""
    run = {"scenario": "fire-building", "overrides": [], "seed": 1, "kind": "mission"} | change
    return {"run": run, "files": {}, "omit_noise": False}


@pytest.mark.parametrize("spec", [
    {"command": "flood", "options": {"out": "/tmp"}},
    _run(kind="shell"),
    _run(out="/tmp"),
    _run(scenario="../../etc/passwd"),
    _run(scenario="-h"),
    _run(seed="1; rm -rf /"),
    _run(overrides=["a\nb"]),
    _run(overrides=["sensors.rules=['/etc/passwd']"]),
    {"run": _run()["run"], "files": {"topology.file": "/etc/passwd"}},
    "not an object",
])
def test_verify_refuses_an_unusable_spec(small_flood: Path, tmp_path: Path, spec: object,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    """An older trace's command options, unknown kinds or fields, paths instead of names or attachments,
    non-integers, multi-line texts and file keys in the overrides make --verify refuse the file (exit 2) before
    anything runs."""
    crafted = tmp_path / "crafted.mcap"
    _retrace(small_flood, crafted, spec)
    assert main(["replay", "--verify", str(crafted)]) == 2
    assert "run spec" in capsys.readouterr().err


def test_shipped_inputs_are_named_package_relative(small_flood: Path) -> None:
    """The shipped rule files are stored as motesim/rules/NAME.rules with their hash, never as absolute paths (so
    the same run writes the same trace in any checkout)."""
    from motesim.trace import open_trace

    inputs = open_trace(small_flood).inputs
    assert {e["given"] for e in inputs} == {"motesim/rules/wavefront.rules", "motesim/rules/pull.rules"}
    assert all(e["name"].startswith("input/motesim/rules/") and len(e["sha256"]) == 64 for e in inputs)

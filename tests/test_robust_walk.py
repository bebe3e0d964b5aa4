"""Regression tests for the items of issue 10's list that a walk through them found still open: a trace whose run
spec the command refuses, ``motesim flood``'s backoff window given by --param or a rule file, errors of --param
and --window blamed on them, and a field description of the wrong shape."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from mcap.records import Message, Metadata

from motesim.cli.main import main
from motesim.lang import paper_rules
from motesim.testing.fuzz import encode_records, seed_records
from motesim.trace.reader import CorruptTrace, parse_trace
from motesim.trace.replay import summarize


def _seed(with_spec_of: str) -> list[Any]:
    for records in seed_records():
        for r in records:
            if isinstance(r, Metadata) and r.name == "motesim.spec" and f'"kind":"{with_spec_of}"' in \
                    r.metadata["spec"].replace(" ", ""):
                return list(records)
    raise AssertionError(f"no seed trace of motesim {with_spec_of}")


def test_verify_of_a_spec_the_command_refuses_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A run spec whose values pass the spec check but not the scenario loader (``run.max_time`` 1e300) is exit 2
    with the loader's own message, not exit 1 "DIFFERS"."""
    records = _seed("flood")
    spec = json.loads(next(r for r in records if isinstance(r, Metadata) and r.name == "motesim.spec").metadata["spec"])
    spec["run"]["overrides"].append("run.max_time=1e300")
    records = [replace(r, metadata={"spec": json.dumps(spec)}) if isinstance(r, Metadata) and r.name == "motesim.spec"
               else r for r in records]
    path = tmp_path / "crafted.mcap"
    path.write_bytes(encode_records(records))
    assert main(["replay", "--verify", str(path)]) == 2
    err = capsys.readouterr().err
    assert "crafted.mcap: the re-run of the trace's run spec was refused" in err and "run.max_time" in err


@pytest.mark.parametrize("argv, blamed", [
    (["--param", "window=0"], "--param window=0: Propagate's backoff window must be from 1 to 65535 ms, got 0"),
    (["--param", "window=-5"], "--param window=-5: Propagate's backoff window"),
    (["--param", "window=" + "9" * 50], "--param does not fit the rule files"),
    (["--param", "nope=3"], "--param does not fit the rule files"),
])
def test_flood_param_errors_name_the_param(argv: list[str], blamed: str, capsys: pytest.CaptureFixture[str]) -> None:
    """A zero, negative or unreadable window, or an unknown parameter, given by --param is exit 2 naming --param
    (not 'the rule files have problems')."""
    assert main(["flood", "--motes", "4", "--limit", "1", *argv]) == 2
    err = capsys.readouterr().err
    assert blamed in err and "the rule files have problems" not in err


def test_a_rule_file_with_a_zero_window_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A rule file of one's own whose window parameter is 0 ms is refused naming the rule files' parameter, and
    --window overriding it runs."""
    own = tmp_path / "w0.rules"
    own.write_text(paper_rules("wavefront")[0].read_text().replace("128 ms", "0 ms"))
    assert main(["flood", "--motes", "4", "--limit", "1", "--no-pull", "--rules", str(own)]) == 2
    assert "the rule files' parameter window: Propagate's backoff window" in capsys.readouterr().err
    assert main(["flood", "--motes", "4", "--limit", "1", "--no-pull", "--rules", str(own), "--window", "64"]) == 0


def test_a_field_description_of_the_wrong_shape_is_a_corrupt_trace() -> None:
    """The field message's ids must be a list of integers (a list of lists once raised TypeError: unhashable)."""
    records = _seed("flood")
    channel = next(r.id for r in records if type(r).__name__ == "Channel" and r.topic == "motesim.field")
    out = []
    for r in records:
        if isinstance(r, Message) and r.channel_id == channel:
            field = json.loads(r.data)
            field["ids"] = [[1]] * len(field["ids"])
            r = replace(r, data=json.dumps(field).encode())
        out.append(r)
    with pytest.raises(CorruptTrace, match="the field description"):
        summarize(parse_trace(encode_records(out)))

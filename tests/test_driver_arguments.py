"""TOSSIM 2 and Tython driver calls check their arguments where they enter: a bad value is a MotesimError naming
the call at the call that received it (never an AttributeError, OverflowError or silent NaN later), and the
LinkLayerModel tool's bad configurations and options exit 2 with one line."""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from motesim.errors import MotesimError
from tossim_compat.arguments import DriverArgumentError
from tossim_compat.TOSSIM import Tossim, TossimError
from tossim_compat.tython import TythonError

ODD = st.one_of(st.none(), st.text(max_size=5), st.binary(max_size=3), st.floats(), st.integers(), st.booleans(),
                st.lists(st.integers(), max_size=2))


@pytest.mark.parametrize("call", ["bootAtTime", "setPreambleLength", "setThreshold", "addChannel", "Radio.add",
                                  "setTime", "randomSeed", "Packet.setType", "addNoiseTraceReading"])
@settings(max_examples=40, deadline=None, derandomize=True)
@given(value=ODD)
def test_odd_values_are_accepted_or_refused_naming_the_call(call: str, value: Any) -> None:
    """Each call takes the value or raises a MotesimError whose message names the call; nothing else."""
    t = Tossim([], app="Blink")
    act = {"bootAtTime": lambda: t.getNode(0).bootAtTime(value),
           "setPreambleLength": lambda: t.mac().setPreambleLength(value),
           "setThreshold": lambda: t.radio().setThreshold(value),
           "addChannel": lambda: t.addChannel("Boot", value),
           "Radio.add": lambda: t.radio().add(0, 1, value),
           "setTime": lambda: t.setTime(value),
           "randomSeed": lambda: t.randomSeed(value),
           "Packet.setType": lambda: t.newPacket().setType(value),
           "addNoiseTraceReading": lambda: t.getNode(0).addNoiseTraceReading(value)}[call]
    try:
        act()
    except MotesimError as exc:
        assert call.split(".")[-1] in str(exc)


@pytest.mark.parametrize("stream", ["dbg.txt", None, io.BytesIO(), "closed"])
def test_add_channel_refuses_what_cannot_take_a_line(stream: Any) -> None:
    """A file name, None, a binary stream and a closed stream are refused at addChannel, not at the first dbg."""
    if stream == "closed":
        stream = io.StringIO()
        stream.close()
    with pytest.raises(DriverArgumentError, match="addChannel"):
        Tossim([], app="Blink").addChannel("Boot", stream)


def test_values_the_kernel_cannot_hold_are_refused_up_front() -> None:
    """10**30 ticks, an infinite boot time and a NaN threshold are refused at the call; a good call still works."""
    t = Tossim([], app="Blink")
    for act in (lambda: t.mac().setPreambleLength(10**30), lambda: t.getNode(1).bootAtTime(math.inf),
                lambda: t.radio().setThreshold(math.nan), lambda: t.setTime(2**70)):
        with pytest.raises(DriverArgumentError):
            act()
    t.radio().setThreshold(-80.0)
    assert t.radio().threshold() == -80.0


def test_driver_errors_are_in_the_family() -> None:
    """TossimError, TythonError and the argument errors are MotesimErrors and keep their Python bases."""
    assert issubclass(TossimError, MotesimError) and issubclass(TossimError, RuntimeError)
    assert issubclass(TythonError, MotesimError) and issubclass(TythonError, RuntimeError)
    assert issubclass(DriverArgumentError, ValueError) and issubclass(DriverArgumentError, TypeError)


@pytest.mark.parametrize("args", [("/tmp/none.rules", 3), ("motesim.firmware.tinyos2:BlinkAppC", 10**30),
                                  ("motesim.firmware.tinyos2:BlinkAppC", 3, "'unclosed"), (":", 3), ("", 3)])
def test_sim_exec_refuses_bad_calls_with_the_family(args: tuple[Any, ...], tmp_path: Path) -> None:
    """A missing rule file, 10**30 motes (named at once, no memory spent), an unclosed quote, an empty module and an
    empty name are MotesimErrors from sim.exec."""
    from tossim_compat import Tython

    with pytest.raises(MotesimError, match="sim.exec"):
        Tython().sim.exec(*args)


def test_sim_exec_of_a_broken_rule_file_reports_the_rule_error(tmp_path: Path) -> None:
    """A rule file with a syntax error is reported as that rule error (file:line:column), a MotesimError."""
    from tossim_compat import Tython

    path = tmp_path / "bad.rules"
    path.write_text("defrule X : x := ;\n")
    with pytest.raises(MotesimError, match=r"bad.rules:1:\d+"):
        Tython().sim.exec(str(path), 3)


@pytest.mark.parametrize("config, argv, needle", [
    ("= ;\n", [], "expected 'KEY = VALUE;'"),
    (b"NUMBER_OF_NODES = 4;\n\xff\n", [], "not UTF-8"),
    ("PL_D0 = nan;\n", [], "'nan' is not a number"),
    ("GRID_UNIT = 1e308;\n", [], "within +-1e+06"),
    ("NUMBER_OF_NODES = 100000000;\n", [], "NUMBER_OF_NODES must be"),
    ("TOPOLOGY = 4;\nTOPOLOGY_FILE = t.txt;\nNUMBER_OF_NODES = 2;\n", [], "node 1's x"),
    ("NUMBER_OF_NODES = 4;\n", ["--out", "FILE/sub"], "--out"),
    ("NUMBER_OF_NODES = 4;\n", ["--seed", "-1"], None),
])
def test_linkgain_tool_errors_exit_2_with_one_line(config: str | bytes, argv: list[str], needle: str | None,
                                                   tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Malformed configurations, an inf coordinate, --out under a file and a negative seed exit 2, naming the
    problem, without a traceback."""
    from motesim.radio.tossim2.linkgain import main

    path = tmp_path / "config.txt"
    path.write_bytes(config if isinstance(config, bytes) else config.encode())
    (tmp_path / "t.txt").write_text("0 0 0\n1 inf 5\n")
    (tmp_path / "FILE").write_text("a file")
    argv = [a.replace("FILE", str(tmp_path / "FILE")) for a in argv]
    with pytest.raises(SystemExit) if "--seed" in argv else _nothing():
        assert main([str(path), *argv, *([] if "--out" in argv else ["--out", str(tmp_path / "o")])]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and (needle is None or needle in err)


class _nothing:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> bool:
        return False


def test_a_script_with_a_nul_byte_is_named_at_its_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``shell --script`` of a file with a NUL byte exits 2 naming its line and column (not "line None")."""
    from motesim.cli.main import main

    path = tmp_path / "nul.py"
    path.write_bytes(b'print(1)\nx = "\x00"\n')
    assert main(["shell", "--script", str(path)]) == 2
    assert "line 2, column 6: a NUL byte" in capsys.readouterr().err


def test_tython_errors_keep_their_visible_class() -> None:
    """Tython's errors are MotesimErrors that a script sees as the built-in class Tython raises."""
    from tossim_compat.arguments import ScriptIndexError, ScriptKeyError, ScriptValueError

    assert repr(ScriptIndexError) == "<class 'IndexError'>" and issubclass(ScriptIndexError, IndexError)
    assert ScriptValueError.__name__ == "ValueError" and issubclass(ScriptValueError, MotesimError)
    assert str(ScriptKeyError("mote 0 has no variable 'x'")) == "mote 0 has no variable 'x'"

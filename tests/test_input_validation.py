"""Scenario and command-line values are checked at the boundary: finite, in range, of the right type, and the
message blames what gave the value (the --set, the option, the file)."""

from __future__ import annotations

from pathlib import Path

import pytest

from motesim.cli.main import main
from motesim.scenarios import ScenarioError, load


@pytest.mark.parametrize("override, words", [
    ("scenario.name=../escaped", "cannot name the output files"),
    ("robot.x=1e300", "robot.x must be from"),
    ("robot.increment=1e-300", "robot.increment must be from"),
    ("robot.speed=1e-300", "robot.speed must be from"),
    ("run.flood_start=1e300", "run.flood_start must be from"),
    ("topology.spacing=1e300", "topology.spacing must be from"),
    ("world.ambient=-300", "absolute zero"),
    ("robot.id=-5", "robot.id must be from"),
    ("topology.exclude=[1.5]", "mote ids"),
    ("topology.exclude=[[1]]", "mote ids"),
    ("phenomenon.x=500", "outside the field"),
    ("robot.y=-1", "outside the field"),
    ("topology.columns=7000", "16-bit addresses"),
    ("sensors.window_ms=0", "must be positive"),
    ("sensors.window_ms=-3", "must be positive"),
    ("topology.columns=" + "9" * 5000, "topology.columns"),
])
def test_bad_overrides_name_the_set(override: str, words: str) -> None:
    """Each nonsensical --set value is a ScenarioError that starts with that --set and says what is wrong."""
    with pytest.raises(ScenarioError) as info:
        load("fire-building", [override])
    message = str(info.value)
    assert message.startswith("--set " + override.split("=")[0]) and words in message, message


def test_deeply_nested_toml_is_a_clean_error(tmp_path: Path) -> None:
    """A TOML file nested thousands deep (tomllib recurses) is refused with a message naming the file."""
    path = tmp_path / "deep.toml"
    path.write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ScenarioError, match="deep.toml"):
        load(path)


@pytest.mark.parametrize("points", ["[[0, 0], [1]]", "[[0, 0], [1, 1]]", "[[0, 0], [1, 1], ['a', 2]]",
                                    "[[0, 0], [1, 1], [nan, 2]]", "[1, 2, 3]"])
def test_malformed_polygons_are_refused(tmp_path: Path, points: str) -> None:
    """Polygon points must be at least three [x, y] pairs of finite numbers; the message names the file."""
    path = tmp_path / "poly.toml"
    path.write_text(f"[[world.obstacles]]\nshape = 'polygon'\npoints = {points}\n")
    with pytest.raises(ScenarioError, match="poly.toml"):
        load(path)


def test_robot_in_impassable_space_is_refused() -> None:
    """A robot placed inside the fire cannot start there: a ScenarioError, not a silent run."""
    from motesim.mission import Mission

    with pytest.raises(ScenarioError, match="impassable"):
        Mission(load("fire-building", ["robot.x=50", "robot.y=50"]))


@pytest.mark.parametrize("argv", [
    ["flood", "--motes", "200000"], ["flood", "--limit", "1e300"], ["flood", "--spacing", "1e300"],
    ["flood", "--seed", "9" * 5000], ["flood", "--param", "window=" + "9" * 5000],
    ["flood", "--rules", "rules/robot.rules"],
])
def test_bad_cli_numbers_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    """Out-of-range CLI numbers and unusable rule files exit 2 with a message, never an internal error."""
    root = Path(__file__).resolve().parents[1]
    argv = [str(root / a) if a.startswith("rules/") else a for a in argv]
    assert main(argv) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_out_below_a_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--out below a regular file is an unusable argument (exit 2), found before the run."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["run", "--out", str(blocker / "sub"), "--no-plot", "--no-trace"]) == 2
    assert "below the file" in capsys.readouterr().err


def test_flood_with_own_rules_keeps_their_window(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim flood --rules FILE` runs a file without a 'window' parameter (no forced override)."""
    path = tmp_path / "mine.rules"
    path.write_text("message hopcount <integer hopcount> as AM type 0x21.\ninteger hopcount := INFINITY.\n"
                    "defrule Initiate : become an event owner => send 0 hopcount to vicinity.\n")
    assert main(["flood", "--rules", str(path), "--limit", "5"]) == 0


@pytest.mark.parametrize("text, words", [("1 0 0\n2 0 0\n", "same position"), ("1 1e300 0\n", "within"),
                                         ("9" * 5000 + " 0 0\n", "not an integer")])
def test_bad_topology_files_name_the_line(tmp_path: Path, text: str, words: str) -> None:
    """Co-located motes, far-away coordinates and unreadable ids are TopologyErrors naming file and line."""
    from motesim.topology import TopologyError, load as load_topology

    path = tmp_path / "topo.txt"
    path.write_text(text)
    with pytest.raises(TopologyError, match=words) as info:
        load_topology(path)
    assert "topo.txt:" in str(info.value)

"""The ``motesim flood`` command: output and bad input (exit status 2, one paragraph, no traceback)."""

from __future__ import annotations

from pathlib import Path

import pytest

from motesim.cli.main import main
from pty_env import terminal_env


def test_flood_prints_the_metrics(capsys: pytest.CaptureFixture[str]) -> None:
    """The default flood prints coverage, degree, messages, receptions, CRC losses, collisions and convergence."""
    assert main(["flood", "--seed", "2"]) == 0
    out = capsys.readouterr().out
    for label in ("coverage", "mean node degree", "messages sent", "receptions", "CRC losses", "collisions",
                  "time to converge", "backward links"):
        assert label in out
    assert "100.0%" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["flood", "--k", "0"], "--k: expected a positive finite number"),
        (["flood", "--k", "nan"], "--k: expected a positive finite number"),
        (["flood", "--profile", "cc1000"], "unknown radio profile 'cc1000'"),
        (["flood", "--topology", "hexagon"], "Unknown topology 'hexagon'"),
        (["flood", "--motes", "-4"], "--motes: expected a positive integer"),
        (["flood", "--owner", "5000"], "--owner 5000 is not a mote"),
        (["flood", "--seed", "x"], "--seed: expected a non-negative integer"),
        (["nonsense"], "invalid choice"),
    ],
)
def test_bad_arguments_exit_2_with_a_clear_message(argv: list[str], message: str,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """Bad arguments give exit status 2 and a one-paragraph message naming the bad value."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_bad_topology_file_names_file_and_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A malformed topology file is reported with its path and line, exit status 2."""
    path = tmp_path / "field.txt"
    path.write_text("0 0 0\n1 10 zero\n")
    assert main(["flood", "--topology", str(path)]) == 2
    assert f"{path}:2: coordinate 'zero' of mote 1 is not a finite decimal number" in capsys.readouterr().err


def test_topology_file_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A valid id x y file runs a flood over exactly its motes."""
    path = tmp_path / "line.txt"
    path.write_text("".join(f"{i} {i * 8.0} 0\n" for i in range(6)))
    assert main(["flood", "--topology", str(path), "--owner", "0"]) == 0
    assert "6 motes" in capsys.readouterr().out


def test_rules_are_the_default_and_hand_is_the_baseline(capsys: pytest.CaptureFixture[str]) -> None:
    """By default the shipped rule files run; --hand runs FloodAppC; both cover the paper's grid."""
    assert main(["flood"]) == 0
    out = capsys.readouterr().out
    assert "wavefront.rules, pull.rules" in out and "100.0%" in out
    assert main(["flood", "--hand", "--no-pull"]) == 0
    out = capsys.readouterr().out
    assert "hand-written FloodAppC" in out and "100.0%" in out


def test_bad_rule_file_is_reported_with_line_and_column(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A rule file with mistakes makes flood exit 2, listing each problem as file:line:col."""
    path = tmp_path / "bad.rules"
    path.write_text("integer x := 1.\ndefrule A : receive a hopcount => y := 2.\n")
    assert main(["flood", "--rules", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:2:13: unknown message type hopcount" in err and f"{path}:2:35:" in err


def test_bad_param_is_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    """An unknown or malformed --param is refused with exit status 2 and a hint."""
    assert main(["flood", "--param", "windoww=3"]) == 2
    assert "did you mean window" in capsys.readouterr().err
    assert main(["flood", "--param", "window"]) == 2
    assert "NAME=VALUE" in capsys.readouterr().err


def test_flood_shows_a_progress_bar_on_a_terminal_only() -> None:
    """On a pseudo-terminal motesim flood draws a progress bar of the motes reached out of all (with the quiet time
    and events/s) that ends full when the flood covered the field; piped, or with --no-progress, it prints none."""
    import subprocess
    import sys

    import pytest

    pexpect = pytest.importorskip("pexpect")
    argv = ["-m", "motesim.cli.main", "flood", "--motes", "100", "--topology", "disturbed-grid", "--limit", "20"]
    env = terminal_env(TERM="xterm")
    child = pexpect.spawn(sys.executable, argv, encoding="utf-8", timeout=120, env=env, dimensions=(40, 200))
    child.expect(r"motes reached")
    child.expect(r"100/100")
    child.expect(r"t = [\d.]+ s, quiet for [\d.]+ s, [\d,]+ events/s")
    child.expect(pexpect.EOF)
    piped = subprocess.run([sys.executable, *argv], capture_output=True, text=True, timeout=120)
    assert piped.returncode == 0 and "events/s" not in piped.stderr + piped.stdout
    quiet = pexpect.spawn(sys.executable, [*argv, "--no-progress"], encoding="utf-8", timeout=120, env=env,
                          dimensions=(40, 200))
    quiet.expect(pexpect.EOF)
    assert "events/s" not in quiet.before and "coverage" in quiet.before


def _renamed_wavefront(tmp_path: Path, name: str, leds: bool = True) -> Path:
    """The shipped wavefront.rules with its state variable and message renamed to ``name``."""
    from motesim.lang import paper_rules

    text = paper_rules("wavefront")[0].read_text().replace("hopcount", name)
    path = tmp_path / "mine.rules"
    path.write_text(text if leds else "\n".join(l for l in text.splitlines() if "leds display" not in l) + "\n")
    return path


@pytest.mark.parametrize("leds", [True, False])
def test_a_flood_of_ones_own_rules_finds_its_hop_count_variable(tmp_path: Path, leds: bool,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim flood --rules mine.rules` whose hop count is called ``hc`` (shown by ``leds display``, or only
    carried by its message) reports full coverage, a convergence time and the variable it read."""
    assert main(["flood", "--rules", str(_renamed_wavefront(tmp_path, "hc", leds)), "--motes", "25", "--json"]) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert data["coverage"] == 1.0 and data["convergence_time"] is not None and data["bfs_match"] > 0.3
    assert data["state"] == "hc" and "hop count in state hc" in data["firmware"]


def test_a_state_option_that_names_no_hop_count_is_refused(tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    """`--state window` (a parameter, not a state variable) exits 2 naming the integer state variables there are;
    a program where nothing tells which variable is the hop count asks for --state."""
    rules = _renamed_wavefront(tmp_path, "hc")
    assert main(["flood", "--rules", str(rules), "--state", "window"]) == 2
    assert "no state variable 'window'; their integer state variables: hc" in capsys.readouterr().err
    two = tmp_path / "two.rules"
    two.write_text("message a <integer x> as AM type 0x21.\nmessage b <integer y> as AM type 0x22.\n"
                   "integer x := 0.\ninteger y := 0.\ndefrule R : receive an a => send my b to vicinity.\n")
    assert main(["flood", "--rules", str(two)]) == 2
    err = capsys.readouterr().err
    assert "cannot tell which state variable" in err and "(x, y)" in err and "--state NAME" in err


def test_the_rule_network_fixture_reads_the_programs_hop_count(tmp_path: Path) -> None:
    """``rule_network(...).hopcounts()`` on a program whose hop count is ``hc`` gives every mote's ``hc``."""
    from motesim.lang import load_program
    from motesim.testing.harness import RuleNetwork

    net = RuleNetwork(load_program([_renamed_wavefront(tmp_path, "hc")]), [(0, 0.0, 0.0), (1, 8.0, 0.0)])
    counts = net.owner(0, at=0.1).run(3.0).hopcounts()
    assert counts == {0: 0, 1: 1}


def test_flood_takes_the_same_set_keys_as_run(capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim flood --set radio.k=1.3 --set rules.window=256ms` sets k and the rule file's window, as
    `--set` does in run, sweep and shell; an unknown key exits 2 listing the flood's keys."""
    import json

    assert main(["flood", "--motes", "25", "--set", "radio.k=1.3", "--set", "rules.window=256ms", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["k"] == 1.3
    assert main(["flood", "--set", "radio.range=3"]) == 2
    err = capsys.readouterr().err
    assert "--set radio.range: unknown key" in err and "radio.k" in err and "rules.NAME" in err


def test_the_flood_table_explains_the_bfs_share(capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim flood` prints, under its table, what "hop count = BFS distance" measures and that a low share is
    no failure."""
    assert main(["flood", "--motes", "25"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "hop count = BFS distance: the share of motes whose hop count equals their shortest hop distance" in out
    assert "not a failure" in out

"""`motesim run` and `motesim shell`: a table, a figure, a trace; bad input exits 2 with one clear paragraph."""

import json

from motesim.cli.main import main
from pty_env import terminal_env


def test_run_writes_table_figure_and_trace(tmp_path, capsys):
    """The default run prints the metrics table, writes the PNG and an MCAP trace with the robot's topics."""
    trace = tmp_path / "run.mcap"
    code = main(["run", "--seed", "2", "--out", str(tmp_path), "--trace", str(trace), "--set", "run.max_time=30.0"])
    out = capsys.readouterr().out
    assert code == 0
    assert "trajectory length l_t" in out and "routing path length l_r" in out
    assert (tmp_path / "fire-building-run.max_time=30.0-seed2.png").stat().st_size > 10_000
    from motesim.trace import open_trace

    opened = open_trace(trace)
    topics = opened.topics() if callable(opened.topics) else opened.topics
    assert {"robot.pose", "robot.force", "robot.guides", "mission.phase"} <= set(topics)


def test_run_json_and_no_plot(tmp_path, capsys):
    """--json prints the metrics as JSON; --no-plot writes no figure."""
    code = main(["run", "stray", "--no-plot", "--json", "--out", str(tmp_path), "--set", "run.max_time=20.0"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["scenario"] == "stray" and "l_t" in data
    assert not list(tmp_path.glob("*.png"))


def test_bad_input_exits_2_with_a_clear_message(capsys):
    """Unknown scenarios and bad --set values exit 2 with a one-paragraph message and no traceback."""
    for argv, needle in ((["run", "nowhere"], "unknown scenario 'nowhere'"),
                         (["run", "--set", "robot.step=fast"], "robot.step must be a number"),
                         (["run", "--set", "robot.nope=1"], "unknown key 'robot.nope'"),
                         (["run", "--set", "oops"], "expected KEY=VALUE"),
                         (["shell", "nowhere", "-c", "pass"], "unknown scenario")):
        code = main(argv)
        err = capsys.readouterr().err
        assert code == 2, argv
        assert needle in err and "Traceback" not in err
        assert err.strip().count("\n\n") == 0


def test_shell_binds_names(capsys):
    """`motesim shell -c` runs code with sim, motes, robot and world bound."""
    code = main(["shell", "rect-grid", "-c", "print(type(sim.simulation).__name__, len(motes), robot.id, "
                                             "world.width)"])
    assert code == 0
    assert capsys.readouterr().out.split() == ["Simulation", "101", "100", "100.0"]


def test_run_progress_follows_the_flood_then_the_robot(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """On a terminal `motesim run` shows the flood against the sensors it reached, then the robot's hop count on
    its way down to 1 (not simulated time against run.max_time); --no-progress shows none."""
    import sys

    import pytest

    pexpect = pytest.importorskip("pexpect")
    argv = ["-m", "motesim.cli.main", "run", "rect-grid", "--no-plot", "--no-trace", "--out", str(tmp_path)]
    child = pexpect.spawn(sys.executable, argv, encoding="utf-8", timeout=120, env=terminal_env(TERM="xterm"),
                          dimensions=(40, 200))
    child.expect(r"flood")
    child.expect(r"sensors reached")
    child.expect(r"robot")
    child.expect(r"hop count \d+ -> 1, \d+ steps")
    child.expect(pexpect.EOF)
    quiet = pexpect.spawn(sys.executable, [*argv, "--no-progress"], encoding="utf-8", timeout=120,
                          env=terminal_env(TERM="xterm"), dimensions=(40, 200))
    quiet.expect(pexpect.EOF)
    assert "sensors reached" not in quiet.before and "trajectory length" in quiet.before


def test_the_run_table_reads_plainly_and_keeps_the_typed_command(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """`motesim run rect-grid` (no obstacle) shows no `inf` clearance (JSON has null), says which flood-message
    count is which, and `motesim replay` of its trace shows the command as typed (no added --trace)."""
    import json

    from motesim.cli.main import main

    assert main(["run", "rect-grid", "--no-plot", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "inf" not in out and "- (nothing to hit)" in out
    assert "flood messages: whole run / before the mission" in out
    assert main(["replay", str(next(tmp_path.glob("*.mcap")))]) == 0
    summary = capsys.readouterr().out
    assert "command   motesim run rect-grid --no-plot --out " in summary and "--trace" not in summary
    assert main(["run", "rect-grid", "--no-plot", "--no-trace", "--json", "--out", str(tmp_path)]) == 0
    assert json.loads(capsys.readouterr().out)["min_clearance"] is None

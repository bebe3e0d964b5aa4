"""The interactive ``motesim shell`` driven through a pseudo-terminal: banner, tab completion, reprs, one-line
errors that leave the shell alive, Ctrl-C pausing a run, help(sim), and sim.run() returning at the mission's end."""

from __future__ import annotations

import sys

import pytest
from pty_env import terminal_env

pexpect = pytest.importorskip("pexpect")

PROMPT = ">>> "


def spawn(*args: str):  # type: ignore[no-untyped-def]
    env = terminal_env(PAGER="cat", TERM="dumb", PYTHONUNBUFFERED="1")
    child = pexpect.spawn(sys.executable, ["-m", "motesim.cli.main", "shell", *args, "--no-ipython"],
                          encoding="utf-8", timeout=60, env=env, dimensions=(50, 200))
    child.expect(PROMPT)
    return child


def ask(child, line: str) -> str:  # type: ignore[no-untyped-def]
    child.sendline(line)
    child.expect(PROMPT)
    return child.before.replace("\r", "")


def test_tython_shell_session():
    """--tython: Tython's globals; tab completes sim.getTo...; a bad exec is one line and the shell lives on;
    Ctrl-C pauses a long wait; the pause is resumable; help(sim) lists the methods; sim.run() ends at the mission's end."""
    child = spawn("rect-grid", "--tython")
    banner = child.before
    assert "motesim shell (Tython): rect-grid (seed 1), 101 motes" in banner and "sim, motes, interp" in banner
    assert "Tip:" not in banner  # no IPython tip of the day under motesim's banner
    ask(child, "from net.tinyos.sim.event import *")
    assert "Mote 0: [power=on, not booted] [pos=5,5]" in ask(child, "motes[0]")
    child.send("sim.getTo\t")
    child.expect("getTossimTime")
    assert ask(child, "").strip().endswith("0")
    out = ask(child, "sim.exec('nowhere', 3)")
    assert "error: TythonError: sim.exec: 'nowhere' is neither a firmware nor a loadable scenario" in out
    assert "Traceback" not in out
    assert "ZeroDivisionError" in ask(child, "1/0")
    child.sendline("sim.run_limit = 10**6; comm.waitFor(simtime.hrs(100))")
    child.expect("waitFor")
    import time
    time.sleep(1.5)
    child.sendintr()
    child.expect(PROMPT)
    assert "comm.waitUntil: paused at t = " in child.before and "(Ctrl-C)" in child.before
    assert "(True, <Tython sim: 101 motes, paused, t=" in ask(child, "sim.isPaused(), sim")
    out = ask(child, "sim.resume()")
    assert "sim.resume: the mission is over at t = " in out or "sim.resume: paused" in out
    out = ask(child, "h = interp.addEventHandler(lambda e: 1 / 0, InterruptEvent); comm.waitFor(simtime.onesec)")
    assert "ZeroDivisionError: division by zero" in out and "[tython] raised in <lambda> (<console>, line 1)" in out
    assert "tossim_compat" not in out
    assert "True" in ask(child, "sim.isPaused()")
    ask(child, "interp.removeEventHandler(h)")
    help_text = ask(child, "help(sim)")
    assert "sim.exec(firmware, nummotes, args)" in help_text and "isPaused(self)" in help_text
    assert "getTossimTime(self)" in help_text
    child.sendline("exit()")
    child.expect(pexpect.EOF)


def test_pythonic_shell_session():
    """Without --tython: motesim's names; motes show boot state and ∞ hop counts; a mistake in a call is one line;
    sim.run() returns at the mission's end."""
    child = spawn("rect-grid")
    assert "motesim shell: rect-grid (seed 1), 101 motes, robot 100" in child.before
    assert "Mote(17, not booted yet)" in ask(child, "motes[17]")
    ask(child, "sim.run(0.5)")
    assert "Mote(17, hopcount=∞, booted)" in ask(child, "motes[17]")
    out = ask(child, "sim.run(-1)")
    assert "Traceback" not in out and "error:" in out
    ask(child, "n = sim.run()")
    out = ask(child, "mission.arrived, sim.now < scenario['run.max_time'], robot.hopcount")
    assert "(True, True, 1)" in out
    assert "tython" in ask(child, "sorted(k for k in dir() if not k.startswith('_'))")
    child.sendline("exit()")
    child.expect(pexpect.EOF)


ANSI = r"(?:\x1b\[[0-9;?]*[A-Za-z])*"
IPY_PROMPT = rf"In \[{ANSI}\d+{ANSI}\]: "


def _plain(text: str) -> str:
    import re

    return re.sub(r"\x1b\[[0-9;?]*[A-Za-z]|\x1b\][^\x07]*\x07", "", text).replace("\r", "")


def test_ipython_shell_session(tmp_path):
    """Under IPython (the `shell` extra): the banner, Tython's names bound, IPython's tab completion, a bad call as
    one line (no traceback through motesim) while the user's own error keeps its traceback, and a clean exit."""
    pytest.importorskip("IPython")
    env = terminal_env(PAGER="cat", TERM="dumb", PYTHONUNBUFFERED="1", NO_COLOR="1", PROMPT_TOOLKIT_NO_CPR="1",
               IPYTHONDIR=str(tmp_path / "ipython"))
    child = pexpect.spawn(sys.executable, ["-m", "motesim.cli.main", "shell", "rect-grid", "--tython"],
                          encoding="utf-8", timeout=60, env=env, dimensions=(50, 200))

    def cell(line: str) -> str:
        child.send(line + "\r")
        child.expect(IPY_PROMPT)
        return _plain(child.before)

    child.expect(IPY_PROMPT)
    banner = _plain(child.before)
    assert "motesim shell (Tython): rect-grid (seed 1), 101 motes" in banner and "sim, motes, interp" in banner
    assert "Tip:" not in banner  # no IPython tip of the day under motesim's banner
    names = "sim motes interp comm radio packets sensor random simtime simutil mission".split()
    assert "missing: []" in cell(f"print('missing:', [n for n in {names!r} if n not in globals()])")
    child.send("sim.getTo\t")
    assert "Sim.getTossimTime" in cell("")  # the completed name, evaluated
    out = cell("sim.exec('nowhere', 3)")
    assert "error: TythonError: sim.exec: 'nowhere' is neither a firmware nor a loadable scenario" in out
    assert "Traceback" not in out and "tossim_compat" not in out
    out = cell("[1][5]")
    assert "IndexError: list index out of range" in out and "Traceback" in out
    assert "Mote 0: [power=on, not booted]" in cell("motes[0]")
    child.send("exit()\r")
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0

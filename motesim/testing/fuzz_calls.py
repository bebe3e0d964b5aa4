"""Mutation fuzzing of the driver APIs and of rule programs at run time: the formats ``tossim``, ``tython`` and
``program`` of :mod:`motesim.testing.fuzz`.

* ``tossim``: a TOSSIM 2 driver script as a sequence of calls (``addChannel``, ``setPreambleLength``,
  ``bootAtTime``, ``setThreshold``, ``Radio.add``, packets, noise readings ...) with odd arguments (strings,
  ``None``, closed and binary streams, NaN, infinities, 10^30, negative and fractional ticks), then a bounded number
  of ``runNextEvent`` calls. Each call must return or raise a :class:`motesim.MotesimError` at that call.
* ``tython``: ``sim.exec(firmware, nummotes, args)`` with odd firmware names, counts and option strings (a rule
  file with a syntax error among them), then a few calls on the session (``sim.run``, ``moveTo``, ``setSimDelay``,
  ``newSimObject``, ``dumpDBG`` ...) run for at most :data:`RUN_SECONDS` simulated seconds.
* ``program``: a mutated rule file (with clock-freezing loops spliced in: ``after 0 ms`` timers, self-activation,
  ``my x is updated`` rules, long activation chains, appends) that passes the checker is compiled and *run* on
  three motes for :data:`RUN_SECONDS` simulated seconds; the run ends or stops with a MotesimError (the watchdog's
  :class:`~motesim.lang.guards.RuleLoopError` among them).
"""

from __future__ import annotations

import io
import math
import random
from pathlib import Path
from typing import Any

from motesim.testing.mutation import write_input as _write

RUN_SECONDS = 2.0
"""Simulated seconds each driver session and rule program runs for at most."""
MAX_EVENTS = 3000
"""``runNextEvent`` calls per TOSSIM session at most."""


class _Closed(io.StringIO):
    def __init__(self) -> None:
        super().__init__()
        self.close()


ODD_ARGS: list[Any] = [None, "", "x", "dbg.txt", b"\x00", 0, 1, -1, 2, 7, 0.5, -0.5, 1e30, 10**30, -10**30, math.nan,
                       math.inf, -math.inf, 2**63, 2**64, 65535, 65534, 0xFFFF, True, [], [1, 2], {}, (1,), 3.0,
                       -72.0, -200.0, 1e308, "1", "0x10", object()]


def _odd(rng: random.Random) -> Any:
    value = rng.choice(ODD_ARGS)
    if isinstance(value, object) and type(value) is object:
        return rng.choice([io.StringIO(), io.BytesIO(), _Closed(), open  # noqa: SIM115 - a function, never called
                           ])
    return value


def _arg(rng: random.Random, good: Any) -> Any:
    return good if rng.random() < 0.6 else _odd(rng)


def mutate_tossim(rng: random.Random) -> list[tuple[str, tuple[Any, ...]]]:
    """A driver script: (call, arguments) pairs, mostly sensible, with odd arguments mixed in."""
    calls: list[tuple[str, tuple[Any, ...]]] = []
    nodes = rng.randint(1, 4)
    for _ in range(rng.randint(1, 14)):
        node = _arg(rng, rng.randrange(nodes))
        pick = rng.randrange(14)
        if pick == 0:
            calls.append(("addChannel", (_arg(rng, rng.choice(["Boot", "Blink", "App,Boot"])),
                                         _arg(rng, io.StringIO()))))
        elif pick == 1:
            calls.append(("mac." + rng.choice(["setPreambleLength", "setInitHigh", "setLow", "setSymbolsPerSec",
                                               "setAckTime", "setMaxIterations"]), (_arg(rng, rng.randint(0, 50)),)))
        elif pick == 2:
            calls.append(("node.bootAtTime", (node, _arg(rng, rng.randint(0, 10**10)))))
        elif pick == 3:
            calls.append(("radio.setThreshold", (_arg(rng, -72.0), *((node,) if rng.random() < 0.3 else ()))))
        elif pick == 4:
            calls.append(("radio.add", (node, _arg(rng, rng.randrange(nodes)), _arg(rng, rng.uniform(-100, -40)))))
        elif pick == 5:
            calls.append(("node.addNoiseTraceReading", (node, _arg(rng, rng.randint(-100, -90)))))
        elif pick == 6:
            calls.append(("node.createNoiseModel", (node,)))
        elif pick == 7:
            calls.append(("packet", (_arg(rng, 1), _arg(rng, 0xFFFF), _arg(rng, 6), _arg(rng, b"\x01\x02"),
                                     node, _arg(rng, 10**9))))
        elif pick == 8:
            calls.append(("setTime", (_arg(rng, 0),)))
        elif pick == 9:
            calls.append(("randomSeed", (_arg(rng, rng.randint(0, 99)),)))
        elif pick == 10:
            calls.append(("radio.setNoise", (node, _arg(rng, -98.0), _arg(rng, 4.0))))
        elif pick == 11:
            calls.append(("node.getVariable", (node, _arg(rng, "BlinkC.counter"))))
        elif pick == 12:
            calls.append(("node.turnOff" if rng.random() < 0.5 else "node.turnOn", (node,)))
        else:
            calls.append(("node.generateNoise", (node, _arg(rng, rng.randint(0, 100)))))
    calls.append(("run", (rng.choice([0, 10, 100, MAX_EVENTS]),)))
    return calls


def check_tossim(calls: list[tuple[str, tuple[Any, ...]]], folder: Path) -> None:
    """Target: make a Tossim and make the calls; a MotesimError ends the script where it was raised."""
    from tossim_compat.TOSSIM import Tossim

    t = Tossim([], app="Blink")
    for name, args in calls:
        if name == "run":
            for _ in range(args[0]):
                if not t.runNextEvent() or t.time() > RUN_SECONDS * t.ticksPerSecond():
                    break
        elif name == "packet":
            src, dest, am_type, data, node, when = args
            packet = t.newPacket()
            packet.setSource(src)
            packet.setDestination(dest)
            packet.setType(am_type)
            packet.setData(data)
            packet.deliver(node, when)
        elif name.startswith("node."):
            getattr(t.getNode(args[0]), name[5:])(*args[1:])
        elif name.startswith(("mac.", "radio.")):
            owner, method = name.split(".")
            getattr(getattr(t, owner)(), method)(*args)
        else:
            getattr(t, name)(*args)


FIRMWARE = ["motesim.firmware.tinyos2:BlinkAppC", "apps/CntToRfm/build/pc/main.exe", "rules/wavefront.rules",
            "rect-grid", "apps/Nope/build/pc/main.exe", "motesim.nope:X", "os:system", "", "fuzz.rules",
            "fuzz.rules fuzz.rules", "/dev/zero", "../../etc/passwd", ":", "x" * 300, None, 3, ["fuzz.rules"]]
NUMMOTES: list[Any] = [None, 0, 1, 3, 5, -1, 65535, 10**30, 2.5, "3", True]
ARGS: list[Any] = [None, "", "-b=0", "-grid=10", "-seed=3", "-seed=99999999999999999999", "-b=1e999", "-t=nan",
                   "-l=-1", "-r=simple", "-a=random", "'unclosed", "-k=0", "-s=2", "robot.step=12", "-x=1", 7,
                   "-grid=1_0", "-seed=-1", "\x00"]


def mutate_tython(rng: random.Random) -> tuple[Any, Any, Any, str, list[tuple[str, tuple[Any, ...]]]]:
    """(firmware, nummotes, args, a rule file's text for fuzz.rules, calls on the session)."""
    from motesim.testing.fuzz import _rule_texts, mutate_rules

    rules = mutate_rules(rng) if rng.random() < 0.5 else rng.choice(_rule_texts())
    calls: list[tuple[str, tuple[Any, ...]]] = []
    for _ in range(rng.randint(0, 5)):
        pick = rng.randrange(7)
        if pick == 0:
            calls.append(("run", (rng.choice([0, 0.5, RUN_SECONDS, -1, math.nan, math.inf, None, "1"]),)))
        elif pick == 1:
            calls.append(("moveTo", (rng.choice([0, 1, 99]), _arg(rng, 10.0), _arg(rng, 20.0))))
        elif pick == 2:
            calls.append(("setSimDelay", (_arg(rng, 0.0),)))
        elif pick == 3:
            calls.append(("newSimObject", rng.choice([(), (2, _arg(rng, 5.0), _arg(rng, 5.0)), (1, 2)])))
        elif pick == 4:
            calls.append(("dumpDBG", (rng.choice(["dbg.out", "", "/dev/null", "sub/none/x.txt", None]),)))
        elif pick == 5:
            calls.append(("run_limit", (rng.choice([1.0, -1, math.nan, 1e308]),)))
        else:
            calls.append(("pause", ()))
    return rng.choice(FIRMWARE), rng.choice(NUMMOTES), rng.choice(ARGS), rules, calls


def check_tython(case: tuple[Any, Any, Any, str, list[tuple[str, tuple[Any, ...]]]], folder: Path) -> None:
    """Target: a fresh Tython session (in the scratch folder), ``sim.exec`` then the calls; the run limit is
    RUN_SECONDS so that no call runs long."""
    import os

    from tossim_compat import Tython

    firmware, nummotes, args, rules, calls = case
    _write(folder / "fuzz.rules", rules)
    (folder / "dbg.out").unlink(missing_ok=True)
    cwd = os.getcwd()
    os.chdir(folder)
    t = Tython()
    try:
        t.sim.run_limit = RUN_SECONDS
        t.sim.exec(firmware, nummotes, args)
        t.sim.run_limit = RUN_SECONDS
        for name, call_args in calls:
            if name == "moveTo":
                index, x, y = call_args
                if index in t.motes:
                    t.motes[index].moveTo(x, y)
            elif name == "run_limit":
                t.sim.run_limit = call_args[0]
                t.sim.run_limit = RUN_SECONDS
            elif name == "run" and call_args[0] is None:
                t.sim.run(RUN_SECONDS)
            elif name == "setSimDelay":
                t.sim.setSimDelay(*call_args)
                t._delay = 0.0  # the delay is checked; the fuzz does not sleep it
            else:
                getattr(t.sim, name)(*call_args)
    finally:
        if t._dump is not None:
            t.sim.stopDBGDump()
        os.chdir(cwd)


LOOP_PIECES = [
    "timer fz.\ndefrule FzBoot : boot => start timer fz after 0 ms.\n"
    "defrule FzAgain : timer fz fires => start timer fz after 0 ms.\n",
    "integer fzn := 0.\ndefrule FzA : boot => activate rule FzLoop.\ndefrule FzLoop : fzn := fzn + 1; "
    "activate rule FzLoop.\n",
    "integer fzx := 0.\ndefrule FzB : boot => fzx := 1.\ndefrule FzUp : my fzx is updated => fzx := fzx + 1.\n",
    "list fzl of struct <integer a, integer b>.\ntimer fzt.\ndefrule FzC : boot => start timer fzt every 1 ms.\n"
    "defrule FzAdd : timer fzt fires => append <1, 2> to fzl list.\n",
]


def _chain(rng: random.Random) -> str:
    n = rng.choice([5, 40, 200])
    lines = ["defrule FzStart : boot => activate rule Fz0."]
    lines += [f"defrule Fz{i} : activate rule Fz{i + 1}." for i in range(n - 1)]
    lines.append(f"defrule Fz{n - 1} : do nothing.")
    return "\n".join(lines) + "\n"


def mutate_program(rng: random.Random) -> str:
    """A rule file to run: a shipped one, mutated half the time, with a loop or a long chain spliced in now and then."""
    from motesim.testing.fuzz import _rule_texts, mutate_rules

    text = mutate_rules(rng) if rng.random() < 0.5 else rng.choice(_rule_texts())
    roll = rng.random()
    if roll < 0.06:  # a loop runs to the watchdog's 20 000 firings: a tenth of a second each, so a few percent
        text += rng.choice(LOOP_PIECES)
    elif roll < 0.08:
        text += _chain(rng)
    return text


def check_program(text: str, folder: Path) -> None:
    """Target: a program the checker passes runs on three motes (one the event owner after 0.5 s) for RUN_SECONDS
    simulated seconds; a MotesimError may end the run."""
    from motesim import Simulation, UnitDiskChannel
    from motesim.firmware.rule_sensor import RuleSensorAppC
    from motesim.lang import load_program

    program = load_program(_write(folder / "fuzz.rules", text))  # a RuleError for a program the checker refuses
    sim = Simulation(seed=len(text), channel=UnitDiskChannel(15.0))
    firmware = RuleSensorAppC(program)
    for i in range(3):
        sim.add_mote(i, 10.0 * i, 0.0, firmware)
    sim.run(0.5)
    sim.inject(1, "owner")
    sim.run(RUN_SECONDS - 0.5)

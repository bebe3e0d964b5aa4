"""``sim.exec(firmware, nummotes, args)``: turn what a Tython script names into a motesim simulation.

``firmware`` may be

* a motesim firmware configuration: an instance or subclass of :class:`motesim.nesc.Configuration`, or the text
  ``"module:Class"`` (``"motesim.firmware.tinyos2:BlinkAppC"``), called without arguments;
* rule files: a path ending in ``.rules``, several separated by spaces, or a list of them (compiled together,
  run with :class:`motesim.firmware.rule_sensor.RuleSensorAppC`);
* a scenario: a packaged scenario name (``"fire-building"``) or a ``.toml`` path: the whole mission (its motes,
  robot and world); ``nummotes`` must then be omitted or match, and ``args`` may hold ``-seed=N`` and
  ``key=value`` overrides;
* a TinyOS 1.x application path, ``".../apps/<Name>/build/pc/main.exe"``: the motesim port of that application
  when there is one (Blink, CntToLeds, CntToRfm, CntToLedsAndRfm, RfmToLeds, SenseToLeds, SenseToRfm,
  Oscilloscope), else an error naming the known ones (so a script's fall-back to another application works).

For the first, second and last forms ``nummotes`` motes (ids 0..n-1) are placed at random in TinyViz's 100 x 100 ft
world (or on a grid, ``-grid=SPACING``) under TOSSIM 1.x's empirical radio model. ``args`` are TOSSIM's options:
``-b=SEC`` (motes boot over the first SEC seconds, default 10 as in TOSSIM), ``-l=RATE`` (run at RATE times real
time), ``-s=N`` (only motes 0..N-1 boot), ``-t=SEC`` (run limit), ``-seed=N``, ``-r=MODEL`` (``empirical``, the
default: TOSSIM's lossy model with links drawn from positions by the empirical model, as SimDriver runs TOSSIM;
``lossy``: the links of ``lossy.nss`` in the working directory, as TOSSIM 1.x's ``-r=lossy``; ``simple``: every
mote hears every other without errors), ``-rf=FILE`` (the lossy model on the links of a ``.nss`` file; motes are
placed on LossyBuilder's square grid at ``-grid=SPACING``, default 10 ft; links naming motes past ``nummotes``
are unused, as in TOSSIM), ``-a=MODEL`` (``generic``: random 10-bit readings until ``comm.setADCValue`` sets one;
``random``: always random, so setADCValue is refused), ``-gui`` and
``-nodbgout`` (accepted, no effect: motesim prints no dbg lines unless asked); and motesim's ``-k=K`` (range
scaling factor) and ``-grid=SPACING``. The options are scenario keys (:func:`network_scenario`), and the network
is built by :func:`motesim.mission.build.build_network`, the builder of every command.
"""

from __future__ import annotations

import importlib
import math
import re
import shlex
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from motesim.safeio import exists

from tossim_compat._base import TythonError


@dataclass
class Image:
    simulation: Any
    world: Any
    mission: Any
    rate: float | None
    run_limit: float | None
    adc_random: bool


def _apps() -> dict[str, Any]:
    from motesim.firmware.tinyos2 import BlinkAppC
    from motesim.firmware import tinyos1

    return {"Blink": BlinkAppC, **tinyos1.APPS}


_APP_PATH = re.compile(r"(?:^|/)apps/(?P<name>[A-Za-z0-9_]+)/build/pc/main\.exe$")


def _words(args: str | None, call: str) -> list[str]:
    try:
        return shlex.split(args or "")
    except ValueError as exc:
        raise TythonError(f"{call}: args {str(args)[:60]!r}: {exc}") from None


def _options(args: str | None, call: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for word in _words(args, call):
        if word in ("-gui", "-nodbgout"):
            continue
        m = re.fullmatch(r"-(a|b|l|s|t|seed|r|rf|k|grid)=(.+)", word)
        if not m:
            raise TythonError(f"{call}: unknown option {word!r} (TOSSIM's -a=MODEL -b=SEC -l=RATE -s=N -t=SEC -seed=N "
                              f"-r=MODEL -rf=FILE -gui -nodbgout, motesim's -k=K -grid=SPACING)")
        out[m.group(1)] = m.group(2)
    return out


MAX_MOTES = 65534


def _number(opts: dict[str, str], key: str, call: str, kind: type = float, low: float = 0.0,
            high: float = 1e9) -> Any:
    if key not in opts:
        return None
    text = opts[key]
    real = r"[-+]?([0-9]{1,30}(\.[0-9]{0,30})?|\.[0-9]{1,30})([eE][-+]?[0-9]{1,3})?"
    pattern = r"[0-9]{1,19}" if kind is int else real
    if not re.fullmatch(pattern, text):
        raise TythonError(f"{call}: -{key}={text[:40]} is not a {'whole ' if kind is int else ''}number") from None
    value = kind(text)
    if not math.isfinite(value) or not low <= value <= high:
        raise TythonError(f"{call}: -{key}={text[:40]} must be from {low:g} to {high:g}")
    return value


def _configuration(firmware: Any, call: str) -> Any:
    from motesim.nesc.component import Configuration

    if isinstance(firmware, Configuration):
        return firmware
    if isinstance(firmware, type) and issubclass(firmware, Configuration):
        return firmware()
    words = firmware.split() if isinstance(firmware, str) else []
    if isinstance(firmware, (list, tuple)) or (words and words[0].endswith(".rules")):
        from motesim.firmware.rule_sensor import RuleSensorAppC
        from motesim.lang import load_program

        paths = list(firmware) if isinstance(firmware, (list, tuple)) else firmware.split()
        for p in paths:
            if not isinstance(p, str) or not exists(p) or not Path(p).is_file():
                raise TythonError(f"{call}: rule file {p} does not exist")
        return RuleSensorAppC(load_program(paths))
    if isinstance(firmware, str):
        m = _APP_PATH.search(firmware)
        if m:
            apps = _apps()
            if m.group("name") not in apps:
                raise TythonError(f"{call}: no motesim port of the TinyOS application {m.group('name')!r} "
                                  f"(ported: {', '.join(sorted(apps))})")
            return apps[m.group("name")]()
        if ":" in firmware:
            module_name, _, cls_name = firmware.partition(":")
            try:
                module = importlib.import_module(module_name)
            except (ImportError, ValueError) as exc:
                raise TythonError(f"{call}: cannot import firmware module {module_name[:80]!r} ({exc})") from None
            cls = getattr(module, cls_name, None)
            if not (isinstance(cls, type) and issubclass(cls, Configuration)):
                raise TythonError(f"{call}: {firmware!r} does not name a firmware configuration class")
            return cls()
    return None


def _random_adc(mote: Any) -> float:
    return float(mote.rng("adc").integers(0, 1024))


def load_image(firmware: Any, nummotes: int | None, args: str | None, call: str = "sim.exec") -> Image:
    """Build the simulation ``sim.exec(firmware, nummotes, args)`` asks for (see the module docstring): TOSSIM's
    options become scenario keys (:func:`network_scenario`) and :func:`motesim.mission.build.build_network`
    builds the network, as it does for every command."""
    from motesim.mission.build import build_network
    from motesim.scenarios import ScenarioError

    if nummotes is not None and (isinstance(nummotes, bool) or not isinstance(nummotes, int)
                                 or not 0 <= nummotes <= MAX_MOTES):
        raise TythonError(f"{call}: nummotes must be a whole number from 0 to {MAX_MOTES} (16-bit mote ids), got "
                          f"{str(nummotes)[:40]}")
    if args is not None and (not isinstance(args, str) or len(args) > 10_000 or "\0" in args):
        raise TythonError(f"{call}: args must be a string of options such as '-seed=3', got {str(args)[:60]!r}")
    config = _configuration(firmware, call)
    if config is None:
        return _scenario(firmware, nummotes, args, call)
    if not nummotes:
        raise TythonError(f"{call}: say how many motes to run: sim.exec(firmware, nummotes)")
    opts = _options(args, call)
    adc = opts.get("a", "generic")
    if adc not in ("generic", "random"):
        raise TythonError(f"{call}: -a={adc}: unknown ADC model (generic, random)")
    scenario = network_scenario(opts, nummotes, call)
    try:
        network = build_network(scenario, firmware=lambda: config)  # one configuration shared by every mote
    except ScenarioError as exc:
        raise TythonError(f"{call}: {exc}") from None
    network.sim.set_sensor("photo", _random_adc)  # TOSSIM's default ADC model: uniform 10-bit readings
    rate = _number(opts, "l", call, float, 1e-9)
    limit = _number(opts, "t", call)
    return Image(network.sim, network.world, None, rate, limit, adc == "random")


def _key_number(opts: dict[str, str], option: str, key: str, call: str, kind: type = float) -> Any:
    """``-option=VALUE`` checked against the range of the scenario key it sets."""
    from motesim.scenarios import BY_KEY

    low, high = BY_KEY[key].range or (0.0, 1e9)
    return _number(opts, option, call, kind, max(low, 1e-9) if BY_KEY[key].positive else low, high)


def network_scenario(opts: dict[str, str], nummotes: int, call: str = "sim.exec") -> Any:
    """The scenario keys of ``sim.exec``'s options (the Tython network on TinyViz's 100 x 100 ft field): ``-seed``
    is ``run.seed``, ``-b`` ``run.boot_spread`` (default 10 s, as TOSSIM), ``-s`` ``run.booted``; the motes stand
    at random (``topology.kind = "random"``, ``topology.draw = "tython"``), on a grid from (0, 0) (``-grid``:
    ``topology.origin = "corner"``) or where LossyBuilder's square grid puts a ``.nss`` file's motes (``-rf``,
    ``-r=lossy``: ``topology.kind = "nss"``); ``-r=empirical`` with ``-k`` is ``radio.k``, ``-r=simple`` the unit
    disk beyond the field. No energy accounting (``energy.platform = "off"``)."""
    from motesim.radio.lossybuilder import square_grid_shape
    from motesim.scenarios import ScenarioError, from_dict
    from motesim.scenarios.schema import EVERYWHERE

    seed = _key_number(opts, "seed", "run.seed", call, int) or 0
    spread = _key_number(opts, "b", "run.boot_spread", call)
    k = _key_number(opts, "k", "radio.k", call) or 1.0
    spacing = _key_number(opts, "grid", "topology.spacing", call)
    booting = _number(opts, "s", call, int)
    # without -r, SimDriver's way: TOSSIM's lossy model with links drawn from positions (the empirical model)
    model = opts.get("r", "lossy" if "rf" in opts else "empirical")
    if model not in ("lossy", "empirical", "simple"):
        raise TythonError(f"{call}: -r={model}: unknown radio model (lossy, empirical, simple)")
    if "rf" in opts and model != "lossy":
        raise TythonError(f"{call}: -rf={opts['rf']} selects the lossy model, but -r={model} asks for another")
    run = {"seed": seed, "boot_spread": 10.0 if spread is None else float(spread),
           "booted": -1 if booting is None else min(booting, nummotes)}
    radio: dict[str, Any] = {"model": "empirical", "k": 1.0}
    topology: dict[str, Any] = {"motes": nummotes}
    source = f"args {' '.join(f'-{o}={v}' for o, v in opts.items())!r}"
    if model == "lossy":  # TOSSIM 1.x's lossy model: the links of a .nss file (-rf=FILE, else lossy.nss)
        columns, rows = square_grid_shape(nummotes)  # LossyBuilder's square grid
        topology.update(kind="nss", file=opts.get("rf", "lossy.nss"), spacing=spacing or 10.0, columns=columns,
                        rows=rows)
        radio["unnamed"] = "none"
        source = f"-rf={opts['rf']}" if "rf" in opts else "-r=lossy reads lossy.nss in the working directory"
    elif spacing:
        side = math.ceil(math.sqrt(nummotes))
        topology.update(kind="grid", spacing=spacing, origin="corner", columns=side, rows=-(-nummotes // side))
    else:
        topology.update(kind="random", draw="tython")
    if model == "empirical":
        radio["k"] = k
    elif model == "simple":  # TOSSIM's simple model: every mote hears every other, without errors
        radio.update(model="unit-disk", radius=EVERYWHERE)
    try:
        return from_dict({"run": run, "topology": topology, "radio": radio, "energy": {"platform": "off"}},
                         "tython", source)
    except ScenarioError as exc:
        raise TythonError(f"{call}: {exc}") from None


def _scenario(name: Any, nummotes: int | None, args: str | None, call: str) -> Image:
    from motesim.mission import Mission
    from motesim.scenarios import ScenarioError, load

    if not isinstance(name, (str, Path)):
        raise TythonError(f"{call}: {name!r} is not a firmware: give a configuration, 'module:Class', rule files, "
                          f"a scenario or a TinyOS app path")
    seed = None
    overrides = []
    for word in _words(args, call):
        m = re.fullmatch(r"-seed=([0-9]{1,18})", word)
        if m:
            seed = int(m.group(1))
        elif "=" in word and not word.startswith("-"):
            overrides.append(word)
        else:
            raise TythonError(f"{call}: scenario option {word!r}: give -seed=N or key=value overrides")
    try:
        mission = Mission(load(str(name), overrides), seed)
    except ScenarioError as exc:
        raise TythonError(f"{call}: {name!r} is neither a firmware nor a loadable scenario: {exc}") from None
    if nummotes and nummotes != len(mission.sim):
        raise TythonError(f"{call}: scenario {mission.scenario.name} has {len(mission.sim)} motes, not {nummotes}")
    return Image(mission.sim, mission.world, mission, None, None, False)

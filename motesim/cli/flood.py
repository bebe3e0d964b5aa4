"""``motesim flood``: flood hop counts from an event owner through a static network and report how it went."""

from __future__ import annotations

import argparse
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator

from motesim.cli.arguments import at_most, positive_float, positive_int, seed
from motesim.scenarios import MAX_MOTES
from motesim.cli.errors import UsageError
from motesim.radio.models import POSITION_MODELS
from motesim.radio.profiles import PROFILES
from motesim.radio.lossybuilder import square_grid_shape
from motesim.radio.nss import NssError, read_nss
from motesim.experiments.flood import TOPOLOGIES, topology_overrides
from motesim.topology import TopologyError
from motesim.trace.cli import add_trace_argument, start_trace


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "flood", help="flood hop counts from an event owner (the paper's distributed wavefront)",
        description="Flood hop counts from an event owner through a network of static sensors and report "
                    "coverage, mean node degree, radio counters, time to converge, backward links and agreement "
                    "with the true BFS hop distance. Defaults: the paper's 10 x 10 grid at 10 ft spacing, k = 1, "
                    "TOSSIM 1.x's mica radio, the paper's rule files (Table I + Table II's Pull).")
    parser.add_argument("--motes", type=at_most(positive_int, MAX_MOTES, "motes (16-bit addresses)"), default=None,
                        help="number of motes (default 100, or the --nss file's)")
    parser.add_argument("--topology", default="grid",
                        help="grid, disturbed-grid, random, or a file of 'id x y' lines in feet (default grid)")
    parser.add_argument("--nss", type=Path, default=None, metavar="FILE",
                        help="TOSSIM 1.x lossy topology (src:dst:BER lines): the links and their bit-error rates "
                             "come from the file; positions from --topology FILE, else LossyBuilder's square grid "
                             "at --spacing")
    parser.add_argument("--spacing", type=at_most(positive_float, 1e5, "ft"), default=10.0, help="grid spacing in feet (default 10)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="a scenario parameter, as in run/sweep/shell (repeatable; every key of "
                             "docs/scenarios.md, applied after the options, e.g. radio.k=1.3 or "
                             "topology.disturbance=0.2), or rules.NAME=VALUE (a rule-file parameter, e.g. "
                             "rules.window=256ms)")
    parser.add_argument("--k", type=at_most(positive_float, 1e3, "(range scaling)"), default=1.0,
                        help=argparse.SUPPRESS)  # --set radio.k=K
    parser.add_argument("--seed", type=seed, default=1, help="random seed fixing the whole run (default 1)")
    parser.add_argument("--profile", default="mica", help=argparse.SUPPRESS)  # --set radio.profile=NAME
    parser.add_argument("--model", default="auto", choices=("auto", *POSITION_MODELS),
                        help=argparse.SUPPRESS)  # --set radio.model=NAME
    parser.add_argument("--radius", type=at_most(positive_float, 1e5, "ft"), default=15.0,
                        help=argparse.SUPPRESS)  # --set radio.radius=FT
    parser.add_argument("--owner", type=int, default=None,
                        help="id of the event owner (default: the mote farthest from the bottom-left corner)")
    firmware = parser.add_argument_group("firmware")
    firmware.add_argument("--rules", nargs="+", type=Path, default=None, metavar="FILE",
                          help="rule files to run on every mote (default: the shipped wavefront.rules + pull.rules)")
    firmware.add_argument("--state", default=None, metavar="NAME",
                          help="the rule files' state variable holding the hop count (default: the one 'leds "
                               "display' shows, else the one a message carries, else hopcount)")
    firmware.add_argument("--hand", action="store_true",
                          help="run the hand-written FloodAppC instead of rule files (the reference baseline)")
    firmware.add_argument("--pull", action=argparse.BooleanOptionalAction, default=True,
                          help="include Table II's Pull rule (default: yes; --no-pull runs Table I alone)")
    firmware.add_argument("--window", type=at_most(positive_int, 65535, "ms"), default=None,
                          help=argparse.SUPPRESS)  # --set sensors.window_ms=MS
    firmware.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                          help=argparse.SUPPRESS)  # --set rules.NAME=VALUE
    parser.add_argument("--limit", type=at_most(positive_float, 1e7, "simulated seconds"), default=120.0,
                        help="stop after this many simulated seconds if the network is still busy (default 120)")
    parser.add_argument("--doi", type=float, default=0.0, help=argparse.SUPPRESS)  # --set radio.doi=D
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (it is off when not a terminal)")
    parser.add_argument("--json", action="store_true",
                        help="print the results as JSON (every measure, plus the hop count and parent of each mote)")
    add_trace_argument(parser)
    parser.set_defaults(handler=run)


SET_KEYS: dict[str, tuple[str, str]] = {
    "radio.k": ("k", "range scaling, default 1"), "radio.doi": ("doi", "radio irregularity in [0, 1), default 0"),
    "radio.profile": ("profile", f"{' or '.join(sorted(PROFILES))}, default mica"),
    "radio.model": ("model", f"auto (the profile's own) or {' or '.join(POSITION_MODELS)}, default auto"),
    "radio.radius": ("radius", "unit-disk radius in feet, default 15"),
    "sensors.window_ms": ("window", "Propagate's backoff window, default 128 or the rule files' own"),
    "sensors.pull": ("pull", "Table II's Pull rule, default true"),
}
"""``--set`` keys of ``motesim flood`` that an option of its own also sets (and the option); every other scenario
key goes to the scenario the network is built from (:func:`scenario_overrides`)."""


def apply_set(args: argparse.Namespace) -> None:
    """Fold ``--set KEY=VALUE`` into the options they name (so the run spec and traces are as before)."""
    from motesim.cli.arguments import at_most, positive_float, positive_int

    parse: dict[str, Callable[[str], Any]] = {
        "k": at_most(positive_float, 1e3, "(range scaling)"), "doi": float, "profile": str,
        "window": at_most(positive_int, 65535, "ms"), "pull": _boolean, "model": _model,
        "radius": at_most(positive_float, 1e5, "ft"),
    }
    for item in args.overrides:
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not key:
            raise UsageError(f"motesim flood: --set expects KEY=VALUE, got {item!r}")
        if key.startswith("rules."):
            args.param.append(f"{key.removeprefix('rules.')}={value}")
            args.set_params = [*getattr(args, "set_params", []), args.param[-1]]
            continue
        if key not in SET_KEYS:  # any other scenario key: checked by the scenario loader
            args.scenario_sets = [*getattr(args, "scenario_sets", []), f"{key}={value}"]
            continue
        option = SET_KEYS[key][0]
        try:
            setattr(args, option, parse[option](value))
        except (ValueError, argparse.ArgumentTypeError) as exc:
            raise UsageError(f"motesim flood: --set {key}={value}: {exc}") from None


def _model(text: str) -> str:
    if text not in ("auto", *POSITION_MODELS):
        raise ValueError(f"unknown radio model {text!r} (known: auto, {', '.join(POSITION_MODELS)})")
    return text


def _boolean(text: str) -> bool:
    if text.lower() in ("true", "yes", "1"):
        return True
    if text.lower() in ("false", "no", "0"):
        return False
    raise ValueError(f"expected true or false, got {text!r}")


def scenario_overrides(args: argparse.Namespace) -> list[str]:
    """``motesim flood``'s options as scenario keys (``--set`` style overrides of the empty scenario): the network
    the scenario builder makes from them is the one the options describe. The ``--set`` keys the options do not
    cover come last, so they win."""
    import json

    spacing = float(args.spacing)
    items = ["run.boot_spread=0.1", "run.flood_start=0.5",
             f"run.max_time={float(args.limit)!r}", f"radio.k={float(args.k)!r}", f"radio.doi={float(args.doi)!r}",
             f"radio.profile={json.dumps(args.profile)}", f"radio.model={json.dumps(args.model)}",
             f"radio.radius={float(args.radius)!r}", "robot.x=0", "robot.y=0"]
    if args.nss is not None:
        count = read_nss(args.nss).n if args.motes is None else args.motes
        columns, side = square_grid_shape(count)
        items += ["topology.kind=\"nss\"", f"topology.file={json.dumps(str(args.nss))}", f"topology.motes={count}",
                  f"topology.spacing={spacing!r}",
                  f"topology.columns={columns}", f"topology.rows={side}", "radio.unnamed=\"none\""]
        if args.topology != "grid":
            if args.topology in TOPOLOGIES:
                raise UsageError(f"motesim flood: --nss places its motes on LossyBuilder's grid or where --topology "
                                 f"FILE says, not on a {args.topology} topology")
            items.append(f"topology.positions={json.dumps(str(args.topology))}")
        width = height = max(1.0, (10 + (side - 1) * spacing) + 10)
    else:
        try:
            items += topology_overrides(args.topology, 100 if args.motes is None else args.motes, spacing)
        except TopologyError as exc:
            raise UsageError(f"motesim flood: {exc}") from None
        return [*items, "phenomenon.x=0", "phenomenon.y=0", *firmware_overrides(args),
                *getattr(args, "scenario_sets", [])]
    items += [f"field.width={width!r}", f"field.height={height!r}", f"phenomenon.x={width!r}",
              f"phenomenon.y={height!r}"]
    return [*items, *firmware_overrides(args), *getattr(args, "scenario_sets", [])]


def flood_scenario(args: argparse.Namespace, extra: list[str] | None = None) -> Any:
    """The scenario of a ``motesim flood`` command line (:func:`scenario_overrides` on the ``defaults``
    scenario, then ``extra``)."""
    from motesim.scenarios import EMPTY, ScenarioError, load

    try:
        return load(EMPTY, [*scenario_overrides(args), *(extra or [])])
    except ScenarioError as exc:
        message = str(exc).removeprefix("motesim flood: ")
        if "unknown key" in message:
            message += "; motesim flood also takes rules.NAME=VALUE (a rule-file parameter)"
        raise UsageError(f"motesim flood: {message}") from None


def run(args: argparse.Namespace) -> int:
    from motesim.experiments.runner import flood_network, run_flood_spec
    from motesim.experiments.flood import FloodFirmwareError, default_owner
    from motesim.mission.build import build_topology
    from motesim.scenarios import EMPTY, ScenarioError

    apply_set(args)

    if args.profile not in PROFILES:
        raise UsageError(f"motesim flood: unknown radio profile {args.profile!r} (known: {', '.join(sorted(PROFILES))})")
    if not 0.0 <= args.doi < 1.0:
        raise UsageError(f"motesim flood: --doi must be in [0, 1), got {args.doi}")
    if args.doi and args.profile == "cc2420":
        raise UsageError("motesim flood: --doi (radio irregularity) is an option of the mica profile's empirical "
                         "model, not of the cc2420 model")
    if args.nss is not None and (args.k != 1.0 or args.doi != 0.0):
        raise UsageError("motesim flood: --nss fixes every link's bit-error rate; --k and --doi do not apply")
    try:
        scenario = flood_scenario(args)
        topology = build_topology(scenario, seed=args.seed)
        owner = default_owner(topology) if args.owner is None else args.owner
        if owner not in topology.ids:
            raise UsageError(f"motesim flood: --owner {owner} is not a mote of the topology")
        scenario = flood_scenario(args, [f"phenomenon.owner={owner}"])
        network, rule_files, state = flood_network(scenario, args.seed, FIRMWARE_OPTIONS)
    except (NssError, TopologyError, FloodFirmwareError) as exc:
        raise UsageError(f"motesim flood: {exc}") from None
    except ScenarioError as exc:
        raise UsageError(f"motesim flood: {str(exc).removeprefix(EMPTY + ': ')}") from None
    sim = network.sim
    run_spec = {"scenario": EMPTY, "overrides": list(scenario.overrides), "seed": args.seed, "kind": "flood"}
    recorder = _start_trace(sim, args, rule_files, run_spec)
    with _progress_bar(len(topology), not args.no_progress) as progress:
        result = run_flood_spec(scenario, network, state, progress)
    if recorder is not None:
        recorder.close(metrics=result.metrics())
    kind = "hand-written FloodAppC" if args.hand else f"rules: {', '.join(p.name for p in rule_files)}" + \
        ("" if state == "hopcount" else f" (hop count in state {state})")
    if getattr(args, "json", False):
        import json

        data = {"firmware": kind, "state": state, "topology": args.topology, "nss": None if args.nss is None else str(args.nss), "k": args.k, "profile": args.profile,
                "seed": args.seed, **result.metrics(), "rejected": sim.stats()["rejected"],
                "hopcounts": {str(i): h for i, h in result.hopcounts.items()},
                "parents": {str(i): p for i, p in result.parents.items()}}
        print(json.dumps(data, indent=2))
        return 0
    where = f"{args.nss}" if args.nss is not None else f"{args.topology}, k={args.k:g}"
    _print_table(f"flood on {len(topology)} motes ({where}, {args.profile})",
                 [("firmware", kind)] + result.table(), result.NOTE if result.bfs_match is not None else None)
    return 0


FIRMWARE_OPTIONS = {"sensors.rules": "--rules", "sensors.params": "--param", "sensors.state": "--state",
                    "sensors.firmware": "--hand"}
"""How :func:`motesim.experiments.flood.flood_firmware`'s errors name the keys on this command line."""


def firmware_overrides(args: argparse.Namespace) -> list[str]:
    """The firmware options as scenario keys: ``--hand`` (``sensors.firmware``), ``--rules``, ``--param`` and
    ``--set rules.NAME`` (``sensors.params``), ``--state``, ``--pull`` and ``--window``."""
    import json

    params = list(args.param)
    items = ["sensors.firmware=" + json.dumps("reference" if args.hand else "rules"),
             "sensors.pull=" + ("true" if args.pull else "false")]
    if args.rules:
        items.append(f"sensors.rules={json.dumps([str(p) for p in args.rules])}")
        if args.window is not None:  # one's own rule files keep their window unless it is given
            params.insert(0, f"window={args.window} ms")
    else:
        items.append(f"sensors.window_ms={128 if args.window is None else args.window}")
    if params:
        items.append(f"sensors.params={json.dumps(params)}")
    if args.state:
        items.append(f"sensors.state={json.dumps(args.state)}")
    return items


@contextmanager
def _progress_bar(motes: int, show: bool) -> Iterator[Callable[[float, int, int], None] | None]:
    """A rich progress bar on stderr when ``show`` and stderr is a terminal: the motes reached against all motes,
    and how long the network has been quiet (no new mote reached) in simulated time; None (no slicing, no output)
    otherwise."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    console = Console(stderr=True)
    if not show or not console.is_terminal:
        yield None
        return
    wall0 = time.perf_counter()
    last = {"reached": -1, "since": 0.0}
    with Progress(TextColumn("[bold]flood[/bold] motes reached"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("{task.fields[status]}"), TimeElapsedColumn(), console=console,
                  transient=True) as bar:
        task = bar.add_task("flood", total=motes, status="")

        def update(now: float, events: int, reached: int) -> None:
            if reached != last["reached"]:
                last["reached"], last["since"] = reached, now
            rate = events / max(1e-9, time.perf_counter() - wall0)
            bar.update(task, completed=reached, status=f"t = {now:.2f} s, quiet for {now - last['since']:.2f} s, "
                                                       f"{rate:,.0f} events/s")

        yield update


def _start_trace(sim: Any, args: argparse.Namespace, rule_files: list[Path], run_spec: dict[str, Any]) -> Any:
    inputs = [Path(args.topology)] if Path(args.topology).is_file() else []
    inputs += [args.nss] if args.nss is not None else []
    return start_trace(sim, args, inputs=inputs + rule_files, run=run_spec)


def _print_table(title: str, rows: list[tuple[str, str]], note: str | None = None) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title, show_header=False, caption=note, caption_justify="left")
    table.add_column("metric", style="bold")
    table.add_column("value")
    for name, value in rows:
        table.add_row(name, value)
    Console().print(table)

"""``motesim run [SCENARIO]``: the rescue mission end to end (flood, then navigation), with metrics, figure, trace.

    motesim run                                   # fire-building, seed 1
    motesim run rect-disturbed --set radio.k=1.3 --seed 4 --out results/
    motesim run corridors-grid --trace run.mcap --no-plot
"""

from __future__ import annotations

import argparse
import io
import json
import math
import sys
import time
from importlib import resources
from pathlib import Path
from typing import Any

from motesim.cli.errors import UsageError
from motesim.cli.arguments import check_out_dir, seed
from motesim.plot import write_figure
from motesim.scenarios import ScenarioError, load, packaged
from motesim.trace.cli import add_trace_argument, start_trace


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "run", help="run a scenario's mission: flood, navigation, metrics, figure and trace",
        description="Run the rescue mission of a scenario: the owner floods hop counts (Tables I-II), the robot "
                    "navigates by the reversed gradient and escapes fires (Tables III-IV). Prints the metrics, "
                    "writes a PNG figure and an MCAP trace to --out (default ./out). Scenarios: "
                    + ", ".join(packaged()))
    parser.add_argument("scenario", nargs="?", default="fire-building",
                        help="a packaged scenario name or a path to a .toml file (default: fire-building)")
    parser.add_argument("--seed", type=seed, default=None, help="random seed (default: the scenario's run.seed)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario parameter, e.g. --set robot.step=15 --set radio.k=1.3 (repeatable)")
    parser.add_argument("--out", type=Path, default=Path("out"), metavar="DIR",
                        help="folder for the figure and the trace, named SCENARIO[-KEY=VALUE...]-seedN.png/.mcap (default: ./out)")
    parser.add_argument("--no-plot", action="store_true", help="do not write the PNG figure")
    parser.add_argument("--no-trace", action="store_true", help="do not write the MCAP trace")
    parser.add_argument("--json", action="store_true", help="print the metrics as JSON instead of a table")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (it is off when not a terminal)")
    add_trace_argument(parser)
    parser.set_defaults(handler=run)


def _scenario_file(scenario: Any) -> Path | None:
    source = Path(scenario.source)
    if source.is_file():
        return source
    try:
        candidate = Path(str(resources.files("motesim.scenarios") / f"{scenario.name}.toml"))
    except (TypeError, ModuleNotFoundError):
        return None
    return candidate if candidate.is_file() else None


def run(args: argparse.Namespace) -> int:
    from motesim.mission import Mission

    try:
        scenario = load(args.scenario, args.overrides)
        mission = Mission(scenario, args.seed)
    except ScenarioError as exc:
        raise UsageError(f"motesim run: {exc}") from None
    check_out_dir(args.out, "motesim run")
    stem = output_stem(scenario.name, scenario.overrides, mission.seed)  # nothing in it can leave --out
    if args.trace is None and not args.no_trace:
        args.out.mkdir(parents=True, exist_ok=True)
        args.trace = args.out / f"{stem}.mcap"  # the trace keeps the command line as the user typed it
    recorder = None
    if args.trace is not None and not args.no_trace:
        source = _scenario_file(scenario)
        from motesim.experiments.runner import mission_metadata

        run_spec = {"scenario": str(args.scenario), "overrides": list(scenario.overrides), "seed": mission.seed,
                    "kind": "mission"}
        recorder = start_trace(mission.sim, args, inputs=[source] if source is not None else [],
                               extra_metadata=mission_metadata(mission), run=run_spec)
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    console = Console(stderr=True)
    wall0 = time.perf_counter()
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.fields[status]}"),
                  TimeElapsedColumn(), console=console, transient=True,
                  disable=not console.is_terminal or args.no_progress) as progress:
        task = progress.add_task("flood", total=len(mission.static_ids), status="")
        first: list[int] = []  # the robot's hop count when it first heard the flood
        last: list[Any] = [None]  # the hop count it showed last

        def update(now: float, total: float) -> None:
            """The flood against the sensors it reached, then the robot's hop count against the way down to 1."""
            obs, hop = mission.observer, mission.robot.hopcount
            if first and hop in (None, 0x7FFF):  # between steps the robot's count is reset while it collects
                hop = last[0]
            if not first and (obs.start_time is None or hop in (None, 0x7FFF)):
                reached = sum(1 for i in mission.static_ids
                              if mission.sim.motes[i].state.get("hopcount", 0x7FFF) not in (None, 0x7FFF))
                progress.update(task, completed=reached, status=f"sensors reached, t = {now:.0f} s")
                return
            if not first:
                first.append(max(2, int(hop)))
            last[:] = [hop]
            progress.update(task, description="robot", total=first[0] - 1, completed=first[0] - int(hop),
                            status=f"hop count {hop} -> 1, {len(obs.mission_steps())} steps, t = {now:.0f} s")

        metrics = mission.run(progress=update)
    wall = time.perf_counter() - wall0
    if recorder is not None:
        recorder.close(metrics=metrics.as_dict())
    figure = None
    if not args.no_plot:
        args.out.mkdir(parents=True, exist_ok=True)
        figure = args.out / f"{stem}.png"
        write_figure(mission, figure)
        if mission.sim.energy_meter is not None:
            write_energy_figure(mission, args.out / f"{stem}-energy.png")
    fleet: dict[str, Any] = {}
    if len(mission.robots) > 1 or len(mission.owners) > 1:
        from motesim.mission.anycast import fleet_row

        fleet = fleet_row(mission)
    if getattr(args, "json", False):
        data = metrics.as_dict() | fleet | {"wall_seconds": round(wall, 3)}
        if mission.sim.energy_meter is not None:  # every mote's account: seconds per state and joules
            data["energy"] = {str(node): e.as_dict() for node, e in sorted(mission.sim.energy().items())}
        print(json.dumps(data, indent=2, default=_json_default))
    else:
        print_table(metrics, wall, figure, None if recorder is None else args.trace, fleet)
    return 0


def write_energy_figure(mission: Any, path: Path) -> None:
    """The energy heat map of the static sensors (:func:`motesim.plot.plot_energy`)."""
    from motesim.plot import plot_energy
    from motesim.plot import field_from_simulation

    figure = field_from_simulation(mission.sim, mission.world, trajectory=mission.trajectory(),
                                   title=f"{mission.scenario.name}, seed {mission.seed}", robots=[mission.robot.id])
    plot_energy(figure, {node: e.joules for node, e in mission.sim.energy().items()}, path)


def output_stem(name: str, overrides: Any, seed: int) -> str:
    """The file stem of a run's figure and trace: the scenario, its overrides and the seed, e.g.
    ``rect-grid-radio.k=1.3-robot.step=15-seed4``, so runs with different settings never overwrite each other.
    Only letters, digits and ``.-_=`` survive (nothing can name another folder); a long list of overrides is
    shortened to a hash."""
    import hashlib
    import re

    def clean(text: str) -> str:
        return re.sub(r"[^A-Za-z0-9._=-]+", "_", text).strip("._") or "scenario"

    parts = [clean(name)] + [clean(o.replace(" ", "")) for o in overrides]
    stem = "-".join(parts)
    if len(stem) > 100:
        digest = hashlib.sha256("\n".join(overrides).encode()).hexdigest()[:10]
        stem = f"{parts[0][:60]}-{len(parts) - 1}overrides-{digest}"
    return f"{stem}-seed{seed}"


def _json_default(value: Any) -> Any:
    if isinstance(value, float) and math.isinf(value):
        return None
    return str(value)


def metrics_table(metrics: Any, extra: list[tuple[str, str]] = []) -> Any:  # noqa: B006 - read only
    """The metrics as a rich table (``extra``: rows after them)."""
    from rich.table import Table

    table = Table(title=f"motesim run {metrics.scenario} (seed {metrics.seed})", show_header=True)
    table.add_column("metric")
    table.add_column("value", justify="right")
    for name, value in [*metrics.rows(), *extra]:
        table.add_row(name, value)
    return table


def render_table(metrics: Any) -> str:
    """The metrics table as text (what the shell shows for ``sim.metrics()``)."""
    from rich.console import Console

    console = Console(width=100, record=True, file=io.StringIO(), color_system=None)
    console.print(metrics_table(metrics))
    return console.export_text()


def print_table(metrics: Any, wall: float, figure: Path | None, trace: Path | None,
                fleet: dict[str, Any] | None = None) -> None:
    """The metrics (of the first robot), then one row per robot of a ``fleet`` (:func:`fleet_row`'s columns)."""
    from rich.console import Console

    extra = [("wall time", f"{wall:.2f} s"), *([("figure", str(figure))] if figure is not None else []),
             *([("trace", str(trace))] if trace is not None else [])]
    for i in range(int((fleet or {}).get("robots", 0))):
        f = fleet or {}
        done = f"arrived at owner {f[f'r{i}_owner']} in {f[f'r{i}_time_to_arrive']:.1f} s" \
            if f[f"r{i}_arrived"] else "not arrived"
        extra.append((f"robot {f[f'r{i}_id']}", f"{done}, l_t {f[f'r{i}_l_t']:.1f} ft, {f[f'r{i}_steps']} steps"))
    Console(file=sys.stdout, width=100).print(metrics_table(metrics, extra))

"""Tracing glue shared by every CLI command that runs a simulation, and the run spec a trace stores.

    def register(subparsers):
        parser = subparsers.add_parser("flood", ...)
        add_trace_argument(parser)                    # --trace FILE.mcap [--trace-omit-noise]
        parser.set_defaults(handler=run)

    def run(args):
        sim = ...
        recorder = start_trace(sim, args, inputs=[...], run=spec.as_run())   # None without --trace
        ...
        if recorder is not None:
            recorder.close(metrics=result.metrics())

The command line (``args.argv``, set by ``motesim.cli.main``, shown by ``replay``), the seed, the motesim version,
the bytes of every input file and the *run spec* go into the trace. The run spec is the experiment's
:class:`~motesim.experiments.spec.RunSpec` (scenario, overrides, seed, kind) as a plain object, with every input
file referred to by its attachment name (:func:`trace_spec`): the scenario when it is a file, and the values of the
scenario keys that name files (``FILE_KEYS`` of the schema: ``topology.file``, ``topology.positions``,
``sensors.rules``). ``motesim replay --verify`` checks every value (:func:`read_spec`) and re-runs it through the
experiment runner; it never runs the stored command line.
"""

from __future__ import annotations

import argparse
import json
import re
import tomllib
from pathlib import Path
from typing import Any, Iterable, Mapping

from motesim.errors import MotesimError
from motesim.scenarios.schema import FILE_KEYS
from motesim.trace.recorder import Recorder, _attachment_names

KINDS = ("mission", "flood")
"""The run kinds a trace's spec may name (those of :class:`motesim.experiments.spec.RunSpec`)."""
SCENARIO_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,99}")
"""A packaged scenario's name (or ``defaults``): a spec's scenario is that, or an attached file."""
MAX_TEXT = 10_000
MAX_SEED = 2**63 - 1
RUN_FIELDS = ("scenario", "overrides", "seed", "kind")


class TraceOptionError(MotesimError, ValueError):
    """``--trace`` cannot be written as asked (a folder, a missing folder, a missing input)."""


def add_trace_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--trace FILE.mcap`` and ``--trace-omit-noise`` to a command's parser."""
    group = parser.add_argument_group("tracing")
    group.add_argument("--trace", type=Path, default=None, metavar="FILE.mcap",
                       help="record the run as an MCAP trace (every bus topic plus Foxglove's visual topics)")
    group.add_argument("--trace-omit-noise", action="store_true",
                       help="leave out of the trace the radio.rx records of outcome 'noise' (frames heard only as "
                            "energy: most receptions of a dense network); the trace says how many were left out")


def start_trace(sim: Any, args: argparse.Namespace, inputs: Iterable[str | Path] = (),
                extra_metadata: Mapping[str, Any] | None = None, world: Any = None,
                run: Mapping[str, Any] | None = None) -> Recorder | None:
    """Start recording ``sim`` to ``args.trace`` (None when the option is unset).

    ``inputs`` are the files the command read (rule, topology, scenario files): their bytes are attached to the
    trace. ``run`` is the run's spec (``RunSpec.as_run()``: scenario, overrides, seed, kind), stored for
    ``replay --verify``. ``extra_metadata`` (JSON-friendly values: the scenario text, parameters ...) is stored as
    metadata; a ``"world"`` entry (a :class:`motesim.world.World` or its ``describe()``) also draws obstacles and
    fires. Call before the simulation runs; finish with ``recorder.close(metrics)``.
    """
    target = getattr(args, "trace", None)
    if target is None:
        return None
    path = Path(target)
    if path.is_dir():
        raise TraceOptionError(f"--trace {path}: is a directory; give a file name such as run.mcap")
    if not path.parent.exists():
        raise TraceOptionError(f"--trace {path}: the folder {path.parent} does not exist")
    extra = dict(extra_metadata or {})
    if world is None and "world" in extra:
        world = extra["world"]
    if world is not None and not isinstance(world, Mapping) and callable(getattr(world, "describe", None)):
        extra["world"] = world.describe()
    argv = getattr(args, "argv", None)
    if argv is None:
        argv = [getattr(args, "command", "") or ""]
    for given in inputs:
        if not Path(given).is_file():
            raise TraceOptionError(f"--trace: input file {given} does not exist")
    input_paths = [Path(p) for p in inputs]
    omit_noise = bool(getattr(args, "trace_omit_noise", False))
    spec = None if run is None else trace_spec(run, input_paths, omit_noise)
    try:
        return Recorder(sim, path, argv=list(argv), inputs=input_paths, metadata=extra, world=world,
                        omit_noise=omit_noise, spec=spec)
    except OSError as exc:
        raise TraceOptionError(f"--trace {path}: cannot write the trace: {exc.strerror or exc}") from None


def trace_spec(run: Mapping[str, Any], inputs: list[Path], omit_noise: bool = False) -> dict[str, Any]:
    """The run spec as a trace stores it: ``{"run": {scenario, overrides, seed, kind}, "files": {key: input},
    "omit_noise": bool}``. A scenario file and the values of file keys become ``{"input": attachment name}``
    (each must be one of ``inputs``); the file keys leave the overrides for ``files``."""
    names = {path.resolve(): f"input/{name}" for path, name in zip(inputs, _attachment_names(inputs))}

    def attached(value: str) -> dict[str, str]:
        path = Path(value).resolve()
        if path not in names:
            raise TraceOptionError(f"--trace: the run reads {value}, which is not among the trace's inputs")
        return {"input": names[path]}

    scenario = str(run["scenario"])
    stored: Any = attached(scenario) if Path(scenario).is_file() and Path(scenario).resolve() in names else scenario
    overrides: list[str] = []
    files: dict[str, Any] = {}
    for item in run["overrides"]:
        key, _, raw = str(item).partition("=")
        key = key.strip()
        if key not in FILE_KEYS:
            overrides.append(str(item))
            continue
        value = _toml_value(raw)
        if isinstance(value, list):
            files[key] = [attached(str(v)) for v in value]
        elif value:
            files[key] = attached(str(value))
        else:
            files.pop(key, None)
    return {"run": {"scenario": stored, "overrides": overrides, "seed": int(run["seed"]), "kind": str(run["kind"])},
            "files": files, "omit_noise": bool(omit_noise)}


def _toml_value(raw: str) -> Any:
    try:
        return tomllib.loads(f"v = {raw.strip()}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError, ValueError):
        return raw.strip()


def read_spec(spec: Any, files: Mapping[str, Path]) -> tuple[dict[str, Any], bool]:
    """The run (scenario, overrides, seed, kind) and omit-noise flag of a trace's run spec (untrusted), with the
    attached inputs at the paths ``files`` gives (by attachment name). Raises ValueError naming the first value
    that is not what a run accepts, or what an older trace's spec lacks."""
    if isinstance(spec, dict) and "command" in spec and "run" not in spec:
        raise ValueError(f"the run spec holds the options of the {str(spec.get('command'))[:20]!r} command (the "
                         "form of an older motesim), not the run's RunSpec (scenario, overrides, seed, kind) that "
                         "replay --verify re-runs; record the trace again to verify it")
    if not isinstance(spec, dict) or not isinstance(spec.get("run"), dict):
        raise ValueError("the run spec is not an object with a run")
    run = spec["run"]
    if sorted(run) != sorted(RUN_FIELDS):
        raise ValueError(f"the run spec's run must have exactly {', '.join(RUN_FIELDS)}, got "
                         f"{', '.join(map(str, run))[:100]}")

    def bad(where: str, what: str, value: Any) -> ValueError:
        return ValueError(f"the run spec's {where} {what}, got {json.dumps(value, default=str)[:60]}")

    def text(where: str, item: Any) -> str:
        if not isinstance(item, str) or len(item) > MAX_TEXT or "\0" in item or "\n" in item:
            raise bad(where, "must be a short one-line string", item)
        return item

    def attachment(where: str, item: Any) -> str:
        if isinstance(item, dict) and set(item) == {"input"} and item["input"] in files:
            return str(files[item["input"]])
        raise bad(where, "must be an attached input", item)

    scenario = run["scenario"]
    if isinstance(scenario, dict):
        scenario_text = attachment("scenario", scenario)
    elif not isinstance(scenario, str) or not SCENARIO_NAME.fullmatch(scenario):
        raise bad("scenario", "must be an attached input or a packaged scenario's name", scenario)
    else:
        scenario_text = scenario
    overrides = run["overrides"]
    if not isinstance(overrides, list) or len(overrides) > 1000:
        raise bad("overrides", "must be a list of strings", overrides)
    items = [text("overrides", item) for item in overrides]
    for item in items:
        key = item.split("=", 1)[0].strip()
        if key in FILE_KEYS:
            raise ValueError(f"the run spec's overrides set {key}, a file name: a trace's inputs come only from its "
                             f"attachments, got {json.dumps(item)[:60]}")
    seed = run["seed"]
    if type(seed) is not int or not 0 <= seed <= MAX_SEED:
        raise bad("seed", "must be an integer from 0 to 2**63 - 1", seed)
    if run["kind"] not in KINDS:
        raise bad("kind", f"must be one of {', '.join(KINDS)}", run["kind"])
    given = spec.get("files", {})
    if not isinstance(given, dict):
        raise bad("files", "must be an object", given)
    for key, value in given.items():
        if key not in FILE_KEYS:
            raise bad("files", f"may name only {', '.join(sorted(FILE_KEYS))}", key)
        if isinstance(value, list) and len(value) <= 100:
            paths: Any = [attachment(f"files {key}", v) for v in value]
        else:
            paths = attachment(f"files {key}", value)
        items.append(f"{key}={json.dumps(paths)}")
    omit_noise = spec.get("omit_noise", False)
    if type(omit_noise) is not bool:
        raise bad("omit_noise", "must be true or false", omit_noise)
    return {"scenario": scenario_text, "overrides": items, "seed": seed, "kind": run["kind"]}, omit_noise

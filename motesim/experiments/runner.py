"""One run of a sweep: a :class:`~motesim.experiments.spec.RunSpec` in, a flat row of metrics out.

``run_spec`` is a plain top-level function of a small picklable spec, so the same code serves ``motesim run``,
``motesim sweep`` (in-process, in a process pool or on a Dask cluster) and the tests. Rows hold only JSON scalars
(None, bool, int, float, str); the same spec gives the same row wherever it runs.

* ``kind = "mission"``: the scenario's flood and mission; the row is :class:`motesim.mission.Metrics` (every field;
  of the first robot, with :func:`motesim.mission.anycast.fleet_row`'s per-robot columns after it when there are
  several robots or owners)
  plus the kernel's event count and the simulated time.
* ``kind = "flood"``: the scenario's static field alone (no robot), flooded from the owner until quiet (or
  ``run.max_time``): coverage, backward links, mean node degree (all powered motes, and the interior ones at least
  25 ft from the border; out-links, and symmetric links), BFS agreement, messages, convergence time.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np


if TYPE_CHECKING:
    from motesim.experiments.spec import RunSpec


def run_spec(spec: "RunSpec") -> dict[str, Any]:
    """Run one spec; its row (see the module docstring). Bad scenarios raise :class:`ScenarioError`."""
    if spec.kind == "mission":
        return mission_row(spec)
    if spec.kind == "flood":
        return flood_row(spec)
    raise ValueError(f"Unknown run kind {spec.kind!r}: use 'mission' or 'flood'")


def _scalar(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def mission_row(spec: "RunSpec") -> dict[str, Any]:
    from motesim.mission import Mission
    from motesim.scenarios import load

    mission = Mission(load(spec.scenario, list(spec.overrides)), spec.seed)
    metrics = mission.run()
    row = {k: _scalar(v) for k, v in metrics.as_dict().items()}
    if len(mission.robots) > 1 or len(mission.owners) > 1:  # several robots or owners: docs/anycast.md
        from motesim.mission.anycast import fleet_row

        row.update({k: _scalar(v) for k, v in fleet_row(mission).items()})
    row["events"] = mission.sim.kernel.events_run
    row["sim_time"] = round(mission.sim.now, 6)
    return row


INTERIOR_MARGIN = 25.0
"""Feet from the field's border beyond which a mote's degree has no edge effect (the formula d = πr²D has none)."""


def _interior(position: tuple[float, float], scenario: Any) -> bool:
    x, y = position
    width, height = scenario["field.width"], scenario["field.height"]
    m = INTERIOR_MARGIN
    return m <= x <= width - m and m <= y <= height - m


def symmetric_degree(channel: Any, count: int, min_prr: float = 0.5) -> np.ndarray | None:
    """Per radio, the links with a drawn PRR of at least ``min_prr`` both ways (the paper's "symmetric topology");
    None for a channel that cannot list its links."""
    if not hasattr(channel, "prr_links"):
        return None
    src, dst, prr = channel.prr_links()
    good = prr >= min_prr
    src, dst = src[good].astype(np.int64), dst[good].astype(np.int64)
    keys = src * count + dst
    both = np.isin(dst * count + src, keys)
    return np.bincount(src[both], minlength=count)


def flood_network(scenario: Any, seed: int, spelled: Mapping[str, str] | None = None) -> tuple[Any, list[Any], str]:
    """The network of a flood run (:func:`motesim.mission.build.build_network` with the firmware of the scenario's
    ``sensors`` keys, :func:`motesim.experiments.flood.flood_firmware`, whose errors name the keys as ``spelled``), the rule
    files it runs and its hop-count variable."""
    from motesim.experiments.flood import SPELLED, flood_firmware
    from motesim.mission.build import build_network

    firmware, rule_files, state = flood_firmware(scenario, dict(spelled or SPELLED))
    return build_network(scenario, seed, firmware), rule_files, state


def run_flood_spec(scenario: Any, network: Any, state: str, progress: Any = None) -> Any:
    """Flood ``network`` from its owner at ``run.flood_start`` until quiet or ``run.max_time``: the
    :class:`motesim.experiments.flood.FloodResult`."""
    from motesim.experiments.flood import run_flood

    return run_flood(network.sim, network.owner, start=scenario["run.flood_start"], limit=scenario["run.max_time"],
                     progress=progress, state=state)


def flood_row(spec: "RunSpec") -> dict[str, Any]:
    from motesim.energy.accounting import energy_columns
    from motesim.experiments.flood import backward_links, hopcount_report
    from motesim.scenarios import load

    scenario = load(spec.scenario, list(spec.overrides))
    network, _, state = flood_network(scenario, spec.seed)
    sim, owner = network.sim, network.owner
    result = run_flood_spec(scenario, network, state)
    on = [m for m in sim.motes.values() if m.on]
    report = hopcount_report(sim, owner, name=state)
    degree = np.asarray(getattr(sim.channel, "degree")(0.5))
    symmetric = symmetric_degree(sim.channel, len(degree))
    powered = [m.index for m in on]
    interior = [m.index for m in on if _interior(m.position, scenario)]
    stats = sim.stats()
    return {
        "scenario": scenario.name, "seed": spec.seed, "motes": len(sim), "powered": len(on), "owner": owner,
        "coverage": report["coverage"], "bfs_match": report["bfs_match"],
        "backward_links": len([i for i in backward_links(sim, name=state) if sim.motes[i].on]),
        "mean_degree": float(degree[powered].mean()) if powered else 0.0,
        "mean_degree_interior": float(degree[interior].mean()) if interior else None,
        "mean_degree_symmetric": float(symmetric[powered].mean()) if symmetric is not None and powered else None,
        "mean_degree_symmetric_interior": (float(symmetric[interior].mean())
                                           if symmetric is not None and interior else None),
        "messages": stats["transmissions"], "receptions": stats["ok"], "collisions": stats["collision"],
        "crc_losses": stats["crc"] + stats["sync"], "rejected": stats["rejected"],
        "convergence_time": result.convergence_time, "events": result.events, "sim_time": result.sim_time,
        **(energy_columns(sim.energy(), [m.id for m in sim.motes.values()]) if sim.energy_meter is not None else {}),
    }


def mission_metadata(mission: Any) -> dict[str, Any]:
    """What a mission's trace stores beside its messages: the scenario, the world, the owner and the robot."""
    return {"scenario": mission.scenario.data, "world": mission.world.describe(), "owner": mission.owner,
            "robot": mission.robot.id}


def record(run: Mapping[str, Any], path: Path, omit_noise: bool = False) -> None:
    """Run ``run`` (a trace's run spec: scenario, overrides, seed, kind, as :class:`RunSpec` takes them) recording
    a trace at ``path``: what ``motesim replay --verify`` re-runs. The mission and the flood are built and run as
    ``motesim run`` and ``motesim flood`` build and run them."""
    from motesim.experiments.spec import RunSpec
    from motesim.mission import Mission
    from motesim.scenarios import load
    from motesim.trace.recorder import Recorder

    spec = RunSpec(str(run["scenario"]), tuple(run["overrides"]), run["seed"], str(run["kind"]))
    scenario = load(spec.scenario, list(spec.overrides))
    argv = ["record", spec.label()]
    if spec.kind == "mission":
        mission = Mission(scenario, spec.seed)
        metadata = mission_metadata(mission)
        recorder = Recorder(mission.sim, path, argv=argv, metadata=metadata, world=metadata["world"],
                            omit_noise=omit_noise)
        recorder.close(metrics=mission.run().as_dict())
        return
    network, _, state = flood_network(scenario, spec.seed)
    recorder = Recorder(network.sim, path, argv=argv, omit_noise=omit_noise)
    recorder.close(metrics=run_flood_spec(scenario, network, state).metrics())

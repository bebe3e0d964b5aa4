"""Several owners and robots (docs/anycast.md): the build of an anycast mission and its per-robot results.

A scenario that lists ``[[anycast.owners]]`` or ``[[anycast.robots]]`` is built here: the static sensors run
rules/anycast.rules, every robot runs Table III (+ IV) with rules/anycast-robot.rules after it; with
``anycast.assign = "claims"`` the sensors run rules/anycast-assign.rules and the robots load
rules/anycast-assign-robot.rules first (a field per owner, robots' claims; docs/anycast.md, "Assignment"). Each
owner is a phenomenon with a start time, an optional end time and an optional straight motion at ``speed`` ft/s
towards ``(to_x, to_y)``; the mote that owns it is the powered passable static sensor nearest to it (or ``id``),
and the owners' schedule (:class:`OwnerPlan`) turns into external events: ``owner`` when a mote starts to own a
phenomenon, ``unowned`` when it owns none any more (the phenomenon ended or moved on to a nearer sensor). Each
robot is a mote with its own start pose, start and end time (kept off until the start, switched off at the end),
step, Eq., alert and step rule. Nothing here is random: the schedule is a function of the scenario and the
static positions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from motesim.mission.build import Built, _bind_ids, _static_field
from motesim.mission.firmware_choice import is_anycast, robot_firmware, robot_settings
from motesim.robot.robot import Robot
from motesim.scenarios import Scenario, ScenarioError
from motesim.topology import Topology
from motesim.world import World

if TYPE_CHECKING:
    from motesim.mission.mission import Mission

__all__ = ["OwnerPlan", "build_anycast", "fleet_row", "is_anycast", "owner_items", "plan_owners", "robot_items"]

TRACK_STEP = 0.25
"""Feet between the points at which a moving phenomenon's nearest sensor is looked up."""


@dataclass(frozen=True)
class OwnerPlan:
    """The owners' schedule: ``events`` are (seconds, mote, ``"owner"`` | ``"unowned"``) in time order;
    ``motes`` every mote that owns a phenomenon at some time, first come first."""

    events: tuple[tuple[float, int, str], ...]
    motes: tuple[int, ...]


def owner_items(scn: Scenario) -> list[dict[str, Any]]:
    """``[[anycast.owners]]``, or ``[phenomenon]`` as the one owner (starting at ``run.flood_start``)."""
    items = list(scn["anycast.owners"])
    if items:
        return items
    ph = scn.section("phenomenon")
    return [{"name": "phenomenon", "x": ph["x"], "y": ph["y"], "start": scn["run.flood_start"], "end": -1.0,
             "to_x": ph["x"], "to_y": ph["y"], "speed": 0.0, "id": ph["owner"]}]


def robot_items(scn: Scenario) -> list[dict[str, Any]]:
    """``[[anycast.robots]]``, or ``[robot]`` as the one robot (starting at 0)."""
    items = list(scn["anycast.robots"])
    if items:
        return items
    r = scn.section("robot")
    keys = ("id", "x", "y", "heading", "step", "escape_step", "alert", "gradient", "firmware", "step_rule")
    return [{"name": "robot", "start": 0.0, "end": -1.0, **{k: r[k] for k in keys}}]


def _nearest(x: float, y: float, topology: Topology, world: World, off: set[int]) -> int | None:
    best: tuple[float, int] | None = None
    for node_id, mx, my in topology:
        if node_id in off or world.is_impassable(mx, my):
            continue
        d = math.hypot(mx - x, my - y)
        if best is None or d < best[0]:
            best = (d, node_id)
    return None if best is None else best[1]


def plan_owners(scn: Scenario, topology: Topology, world: World, switched_off: list[int]) -> OwnerPlan:
    """Who owns what when: each phenomenon's track (still, or moving at ``speed`` until it reaches ``to``) sampled
    every :data:`TRACK_STEP` ft; a mote owns while at least one phenomenon is its."""
    off = set(switched_off)
    changes: list[tuple[float, int, int]] = []  # (time, mote, +1 / -1)
    for i, item in enumerate(owner_items(scn)):
        where = f"anycast.owners.{i}" if scn["anycast.owners"] else "phenomenon"
        if item["id"] >= 0:
            if item["id"] not in topology.ids:
                raise ScenarioError(f"{where}.id {item['id']} is not a static sensor's id")
            track = [(item["start"], int(item["id"]))]
        else:
            track = _track(item, topology, world, off)
            if not track:
                raise ScenarioError(f"{where}: no static sensor can own the phenomenon: all are off or in "
                                    "impassable space")
        for (t, mote), (t_next, _) in zip(track, track[1:] + [(item["end"], -1)]):
            changes.append((t, mote, +1))
            if t_next >= 0:
                changes.append((t_next, mote, -1))
    changes.sort(key=lambda c: (c[0], c[2]))  # at the same time the phenomenon leaves, then arrives
    count: dict[int, int] = {}
    events: list[tuple[float, int, str]] = []
    motes: list[int] = []
    for t, mote, delta in changes:
        before = count.get(mote, 0)
        count[mote] = before + delta
        if before == 0 and delta > 0:
            events.append((t, mote, "owner"))
            if mote not in motes:
                motes.append(mote)
        elif before == 1 and delta < 0:
            events.append((t, mote, "unowned"))
    return OwnerPlan(tuple(events), tuple(motes))


def _track(item: dict[str, Any], topology: Topology, world: World, off: set[int]) -> list[tuple[float, int]]:
    """(time, owning mote) at the start and at every change of the nearest sensor along the phenomenon's path."""
    first = _nearest(item["x"], item["y"], topology, world, off)
    if first is None:
        return []
    track = [(float(item["start"]), first)]
    length = math.hypot(item["to_x"] - item["x"], item["to_y"] - item["y"]) if item["speed"] > 0 else 0.0
    samples = math.ceil(length / TRACK_STEP)
    for k in range(1, samples + 1):
        f = k / samples
        t = item["start"] + f * length / item["speed"]
        if 0 <= item["end"] <= t:
            break
        mote = _nearest(item["x"] + f * (item["to_x"] - item["x"]), item["y"] + f * (item["to_y"] - item["y"]),
                        topology, world, off)
        if mote is not None and mote != track[-1][1]:
            track.append((t, mote))
    return track


def build_anycast(scenario: Scenario, seed: int | None) -> Built:
    """The anycast mission's simulation, not yet run (see the module docstring)."""
    seed, sim, world, topology, cache = _static_field(scenario, seed)
    static_ids = list(topology.ids)
    if not static_ids:
        raise ScenarioError(f"{scenario.source or scenario.name}: the topology has no static sensor left")
    robots: list[Robot] = []
    taken = set(static_ids)
    next_id = max(static_ids) + 1
    items = robot_items(scenario)
    for i, item in enumerate(items):
        where = f"anycast.robots.{i}" if scenario["anycast.robots"] else "robot"
        if world.is_impassable(item["x"], item["y"]):
            raise ScenarioError(f"{where}.x, {where}.y = ({item['x']:g}, {item['y']:g}) is in impassable space: "
                                "a robot must start where it may stand")
        if item["id"] >= 0:
            robot_id = int(item["id"])
            if robot_id in taken:
                raise ScenarioError(f"{where}.id {robot_id} is already a mote's id")
        else:
            while next_id in taken:
                next_id += 1
            robot_id = next_id
        taken.add(robot_id)
        r = robot_settings(scenario, item)
        robot = Robot(sim, world, robot_id, item["x"], item["y"], robot_firmware(scenario, cache, item),
                      heading=math.radians(item["heading"]), speed=r["speed"], increment=r["increment"],
                      link_step=r["link_step"], aoa_error=r["aoa_error"], detector_error=r["detector_error"],
                      thermometer_error=r["thermometer_error"])
        robot.mote.tags["name"] = item["name"]
        if item["start"] > 0:
            sim.keep_off(robot_id)
            sim.call_at(item["start"], robot.mote.turn_on)
        if item["end"] >= 0:
            sim.call_at(item["end"], robot.mote.turn_off)
        robots.append(robot)
    _bind_ids(sim)
    switched_off = list(world.install(sim, static_ids))
    plan = plan_owners(scenario, topology, world, switched_off)
    for t, mote, name in plan.events:
        sim.inject(mote, name, at=t)
    owner = plan.motes[0]
    sim.metadata.update({"scenario": scenario.name, "overrides": list(scenario.overrides),
                         "robot": robots[0].id, "owner": owner, "robots": [r.id for r in robots],
                         "owners": list(plan.motes), "world": world.describe()})
    return Built(scenario, seed, sim, world, topology, static_ids, robots[0], owner, switched_off,
                 robots=robots, owners=list(plan.motes), plan=plan)


def fleet_row(mission: "Mission") -> dict[str, Any]:
    """The per-robot columns of an anycast mission's result row: ``robots``, ``robots_arrived``, ``all_arrived``,
    ``owners_reached`` (distinct owners reached), ``shared_owner`` (some owner reached by two robots), and per
    robot ``r<i>_id``, ``r<i>_arrived``, ``r<i>_time_to_arrive`` (s from its mission start), ``r<i>_l_t`` (ft),
    ``r<i>_owner`` (the mote it reached: its parent when its count became one; None if it did not arrive),
    ``r<i>_steps``, ``r<i>_collisions``, ``r<i>_mission_start`` (s)."""
    row: dict[str, Any] = {}
    reached: list[int] = []
    for i, (robot, metrics) in enumerate(zip(mission.robots, mission.robot_metrics())):
        obs = mission.observers[i]
        row.update({f"r{i}_id": robot.id, f"r{i}_arrived": metrics.arrived,
                    f"r{i}_time_to_arrive": metrics.time_to_arrive, f"r{i}_l_t": metrics.l_t,
                    f"r{i}_owner": obs.owner_reached, f"r{i}_steps": metrics.steps,
                    f"r{i}_collisions": metrics.collisions, f"r{i}_mission_start": metrics.mission_start})
        if obs.owner_reached is not None:
            reached.append(obs.owner_reached)
    arrived = sum(1 for i in range(len(mission.robots)) if row[f"r{i}_arrived"])
    return {"robots": len(mission.robots), "robots_arrived": arrived, "all_arrived": arrived == len(mission.robots),
            "owners_reached": len(set(reached)), "shared_owner": len(set(reached)) < len(reached), **row}

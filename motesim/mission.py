"""The rescue mission end to end: build a simulation from a scenario, run the flood then the navigation, measure.

    from motesim.mission import Mission
    mission = Mission.from_scenario("fire-building", seed=3, overrides=["robot.step=15"])
    metrics = mission.run()
    print(metrics.l_t, metrics.l_r, metrics.arrived)

The owner (the static sensor nearest the phenomenon) is told ``owner`` at ``run.flood_start``; the mission starts when
the robot first hears the flood (its hop count becomes finite) and ends when its hop count becomes one (it heard the
owner directly), or at ``run.max_time``.

Metrics (all lengths in feet, times in seconds):

* ``l_t``: length of the robot's trajectory from mission start to its end.
* ``l_r``: length of the reversed shortest routing path: from the robot's start position along the chain of parent
  links (the robot's parent when it first heard the flood, then each sensor's parent at the end of the run) to the
  owner -- the blue dotted polyline of Figs. 9-12. ``ratio`` = l_t / l_r.
* ``steps``: motor steps driven (``escapes`` of them Escape steps); ``arrived`` and ``time_to_arrive``.
* ``collisions``: entries into impassable space (from passable to impassable, sampled every motor increment) and
  wall contacts; ``min_clearance``: smallest :meth:`World.clearance` along the trajectory (negative: inside).
* ``out_of_field``: steps taken with no guide heard (the robot drove its previous force) plus steps ending where no
  powered static sensor has a link to the robot with a drawn PRR of at least 0.1.
* ``oscillation``: the oscillation index, total absolute heading change between consecutive steps (degrees) per foot
  travelled; 0 for a straight line, about 18 deg/ft for a 10-ft step zig-zag of +-90 degrees.
* ``messages`` / ``bytes``: frames (and their bytes, header and CRC included) sent by static sensors between mission
  start and end: the static sensors' energy spent on navigation.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Iterable

from motesim.kernel.clock import ticks_to_seconds
from motesim.nesc.component import Configuration
from motesim.radio.channel import EmpiricalChannel, UnitDiskChannel
from motesim.robot.robot import Robot, wrap
from motesim.scenarios import Scenario, ScenarioError, load
from motesim.simulation import Simulation
from motesim.topology import Topology, TopologyError, disturbed_grid, grid, load as load_topology, uniform_random
from motesim.world import World, WorldError
from motesim.world.channel import ObstructedEmpiricalChannel, ObstructedUnitDiskChannel, blockers_of

INFINITY = 0x7FFF

EVENTS = {"packet": "radio.tx", "reception": "radio.rx", "rule": "rule.fired", "moved": "mote.moved",
          "robot": "robot.pose", "state": "mote.state", "dbg": "mote.dbg", "force": "robot.force",
          "guides": "robot.guides", "escape": "robot.escape", "collision": "robot.collision",
          "mission": "mission.phase"}
"""Short names for :meth:`Mission.on` (any bus topic name works too)."""


@dataclass
class Metrics:
    """One mission's measurements (see the module docstring)."""

    scenario: str
    seed: int
    arrived: bool
    steps: int
    escapes: int
    l_t: float
    l_r: float
    ratio: float
    time_to_arrive: float | None
    mission_start: float | None
    collisions: int
    min_clearance: float
    out_of_field: int
    oscillation: float
    messages: int
    bytes: int
    flood_messages: int
    owner: int
    gradient: int
    guide: str
    final_distance: float
    firmware: str = ""

    def as_dict(self) -> dict[str, Any]:
        """The metrics as a dict; infinite values (no obstacle: clearance inf) become None, for strict JSON."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}

    def rows(self) -> list[tuple[str, str]]:
        """(name, formatted value) pairs for tables."""
        def f(v: float | None, unit: str = "", digits: int = 1) -> str:
            if v is None:
                return "-"
            if isinstance(v, float) and math.isinf(v):
                return "inf"
            return f"{v:.{digits}f}{unit}"
        return [
            ("scenario", self.scenario), ("seed", str(self.seed)),
            ("arrived (hop count 1)", "yes" if self.arrived else "no"),
            ("time to arrive", f(self.time_to_arrive, " s")),
            ("steps (escapes)", f"{self.steps} ({self.escapes})"),
            ("trajectory length l_t", f(self.l_t, " ft")),
            ("routing path length l_r", f(self.l_r, " ft")),
            ("l_t / l_r", f(self.ratio, "", 2)),
            ("collisions", str(self.collisions)),
            ("minimum clearance", f(self.min_clearance, " ft")),
            ("out-of-field events", str(self.out_of_field)),
            ("oscillation index", f(self.oscillation, " deg/ft", 2)),
            ("static msgs / bytes in mission", f"{self.messages} / {self.bytes}"),
            ("flood messages", str(self.flood_messages)),
            ("gradient / guide", f"Eq. ({self.gradient}) / {self.guide}"),
            ("robot / sensor firmware", self.firmware),
            ("distance to owner at end", f(self.final_distance, " ft")),
        ]


def build_topology(scn: Scenario, sim: Simulation) -> Topology:
    topo = scn.section("topology")
    rng = sim.kernel.random.for_model("topology")
    kind = topo["kind"]
    if kind == "grid":
        result = grid(topo["columns"], topo["rows"], topo["spacing"])
    elif kind == "disturbed":
        result = disturbed_grid(topo["columns"], topo["rows"], topo["spacing"], topo["disturbance"], rng=rng)
    elif kind == "random":
        fld = scn.section("field")
        result = uniform_random(topo["columns"] * topo["rows"], fld["width"], fld["height"], rng=rng)
    else:
        path = Path(topo["file"])
        if not path.is_absolute() and scn.source and Path(scn.source).exists():
            path = Path(scn.source).parent / path  # relative to the scenario file
        result = load_topology(path)
    exclude = set(int(i) for i in topo["exclude"])
    if exclude:
        keep = [i for i, node in enumerate(result.ids) if node not in exclude]
        result = Topology(tuple(result.ids[i] for i in keep), result.positions[keep])
    return result


def build_world(scn: Scenario) -> World:
    w = scn.section("world")
    fld = scn.section("field")
    world = World(fld["width"], fld["height"], w["ambient"], w["impassable"])
    for fire in w["fires"]:
        world.add_fire(fire["x"], fire["y"], fire["peak"], fire["scale"], fire["name"])
    for o in w["obstacles"]:
        params = dict(o)
        params["temperature"] = o["temperature"] if o["temperature"] > w["ambient"] else None
        world.add_obstacle(**params)
    for wall in w["walls"]:
        world.add_wall(wall["x0"], wall["y0"], wall["x1"], wall["y1"])
    return world


def _rules_error(what: str, exc: Exception) -> ScenarioError:
    return ScenarioError(f"{what} firmware 'rules' could not be built ({type(exc).__name__}: {exc}); "
                         f"use the hand-written 'reference' firmware")


def sensor_firmware(scn: Scenario, cache: dict[str, Any] | None = None) -> Configuration:
    """The static sensors' firmware: ``reference`` = :class:`firmware.flood.FloodAppC` (Tables I + II by hand),
    ``rules`` = the rule-compiled wavefront.rules + pull.rules."""
    s = scn.section("sensors")
    if s["firmware"] == "rules":
        cache = {} if cache is None else cache
        try:
            if "sensor" not in cache:
                from firmware.rule_sensor import RuleSensorAppC
                from motesim.lang import load_program, paper_rules

                program = load_program(paper_rules("wavefront", "pull"), {"window": f"{s['window_ms']} ms"})
                cache["sensor"] = RuleSensorAppC(program)
            return cache["sensor"]
        except ScenarioError:
            raise
        except Exception as exc:  # the rule language reports its own errors; say which firmware failed
            raise _rules_error("sensors", exc) from None
    from firmware.flood import FloodAppC

    return FloodAppC(pull=True, window_ms=s["window_ms"])


def robot_firmware_name(scn: Scenario) -> str:
    """``robot.firmware`` resolved: ``auto`` is ``rules`` unless the scenario asks for what the rule files do not
    express (Eq. (1), the navigation band, ``max_steps``-style give-up is the same), then ``reference``."""
    r = scn.section("robot")
    if r["firmware"] != "auto":
        return r["firmware"]
    if r["gradient"] != 2 or scn["navigation.guide"] != "field":
        return "reference"
    return "rules"


def robot_firmware(scn: Scenario, cache: dict[str, Any] | None = None) -> Configuration:
    """The robot's firmware: ``rules`` = the rule-compiled robot.rules + escape.rules (Eq. (2) only),
    ``reference`` = :class:`firmware.robot_reference.RobotReferenceAppC` (Tables III + IV by hand); ``auto``
    (default) picks by :func:`robot_firmware_name`."""
    r = scn.section("robot")
    name = robot_firmware_name(scn)
    if name == "rules" and scn["navigation.guide"] != "field":
        raise ScenarioError("navigation.guide = 'band' needs robot.firmware = 'reference' (or 'auto'): the band "
                            "filter is part of the hand-written robot")
    if name == "rules":
        if r["gradient"] != 2:
            raise ScenarioError("robot.gradient = 1 (Eq. 1) needs robot.firmware = 'reference': robot.rules "
                                "computes the gradient by equation 2")
        try:
            from firmware.rule_robot import RuleRobotAppC, robot_program

            program = robot_program(True, {
                "step_size": f"{r['step']} ft", "escaping_step_size": f"{r['escape_step']} ft",
                "alert_threshold": r["alert"], "converge_quiet": f"{r['converge']} s",
                "collect_period": f"{r['collect']} s"})
            return RuleRobotAppC(program)
        except Exception as exc:
            raise _rules_error("robot", exc) from None
    from firmware.robot_reference import RobotReferenceAppC

    return RobotReferenceAppC(step=r["step"], escape_step=r["escape_step"], alert=r["alert"],
                              equation=r["gradient"], converge_ms=round(r["converge"] * 1024),
                              collect_ms=round(r["collect"] * 1024), sample_ms=max(1, round(r["sample"] * 1024)),
                              window_ms=scn["sensors.window_ms"], max_steps=r["max_steps"])


class Mission:
    """A simulation built from a scenario: ``sim``, ``world``, ``robot``, ``owner``; :meth:`run` returns Metrics."""

    def __init__(self, scenario: Scenario, seed: int | None = None) -> None:
        try:
            self._build(scenario, seed)
        except ScenarioError:
            raise
        except (TopologyError, WorldError, ValueError) as exc:  # a parameter the physics refuses: name the file
            given = "".join(f" --set {item}" for item in scenario.overrides)  # and the overrides, which may be it
            raise ScenarioError(f"{scenario.source or scenario.name}{' with' + given if given else ''}: {exc}") \
                from None

    def _build(self, scenario: Scenario, seed: int | None) -> None:
        self.scenario = scenario
        self.seed = int(scenario["run.seed"] if seed is None else seed)
        radio = scenario.section("radio")
        self.world = build_world(scenario)
        blockers = blockers_of(self.world)
        channel: EmpiricalChannel
        if radio["model"] == "unit-disk":
            channel = ObstructedUnitDiskChannel(blockers, radio["radius"] / radio["k"]) if blockers else \
                UnitDiskChannel(radio["radius"] / radio["k"])
        elif blockers:
            channel = ObstructedEmpiricalChannel(blockers, k=radio["k"], doi=radio["doi"])
        else:
            channel = EmpiricalChannel(k=radio["k"], doi=radio["doi"])
        self.sim = Simulation(seed=self.seed, channel=channel, profile=radio["profile"])
        self.topology = build_topology(scenario, self.sim)
        self.static_ids = list(self.topology.ids)
        cache: dict[str, Any] = {}
        for node_id, x, y in self.topology:
            self.sim.add_mote(node_id, x, y, sensor_firmware(scenario, cache))
        r = scenario.section("robot")
        if self.world.is_impassable(r["x"], r["y"]):
            raise ScenarioError(f"robot.x, robot.y = ({r['x']:g}, {r['y']:g}) is in impassable space (inside a fire "
                                "or a solid obstacle): the robot must start where it may stand")
        if not self.static_ids:
            raise ScenarioError("the topology has no static sensor left (all excluded?)")
        robot_id = r["id"] if r["id"] >= 0 else max(self.static_ids) + 1
        if robot_id in self.sim.motes:
            raise ScenarioError(f"robot.id {robot_id} is already a static sensor's id")
        self.robot = Robot(self.sim, self.world, robot_id, r["x"], r["y"], robot_firmware(scenario, cache),
                           heading=math.radians(r["heading"]), speed=r["speed"], increment=r["increment"], link_step=r["link_step"],
                           aoa_error=r["aoa_error"], detector_error=r["detector_error"],
                           thermometer_error=r["thermometer_error"])
        self.switched_off = self.world.install(self.sim, self.static_ids)
        self.owner = self._choose_owner()
        self.sim.inject(self.owner, "owner", at=scenario["run.flood_start"])
        self.sim.metadata.update({"scenario": scenario.name, "overrides": list(scenario.overrides),
                                  "robot": robot_id, "owner": self.owner, "world": self.world.describe()})
        # observers
        self.parents: dict[int, int | None] = {}
        self.hopcounts: dict[int, Any] = {}
        self.start_time: int | None = None
        self.end_time: int | None = None
        self.robot_first_parent: int | None = None
        self.start_xy: tuple[float, float] = self.robot.position
        self.arrived = False
        self.messages = 0
        self.bytes = 0
        self.flood_messages = 0
        self.out_of_range_steps = 0
        self.band: set[int] | None = None
        bus = self.sim.bus
        bus.subscribe("mote.state", self._on_state)
        bus.subscribe("radio.tx", self._on_tx)
        bus.subscribe("robot.force", self._on_force)
        self._rule_guides: list[tuple[int, int, float]] = []
        if robot_firmware_name(scenario) == "rules":  # the rule firmware's CollectGuide -> robot.guides records
            bus.subscribe("rule.fired", self._on_rule)
        self._phase = bus.topic("mission.phase")
        self._stray_done = False
        self._paused = False
        if self.scenario["robot.stray_step"] > 0:
            self.robot.on_step(self._maybe_stray)

    @classmethod
    def from_scenario(cls, name: str = "fire-building", seed: int | None = None,
                      overrides: Iterable[str] = ()) -> "Mission":
        return cls(load(name, overrides), seed)

    # -- set-up helpers ------------------------------------------------------------------------------------
    def _choose_owner(self) -> int:
        ph = self.scenario.section("phenomenon")
        if ph["owner"] >= 0:
            if ph["owner"] not in self.static_ids:
                raise ScenarioError(f"phenomenon.owner {ph['owner']} is not a static sensor's id")
            return int(ph["owner"])
        off = set(self.switched_off)
        best = None
        for node_id, x, y in self.topology:
            if node_id in off or self.world.is_impassable(x, y):
                continue
            d = math.hypot(x - ph["x"], y - ph["y"])
            if best is None or d < best[0]:
                best = (d, node_id)
        if best is None:
            raise ScenarioError("no static sensor can own the phenomenon: all are off or in impassable space")
        return best[1]

    # -- observers -----------------------------------------------------------------------------------------
    def _on_state(self, rec: Any) -> None:
        if rec.name != "hopcount":
            return
        if rec.mote != self.robot.id:
            self.hopcounts[rec.mote] = rec.value
            if rec.parent is not None:
                self.parents[rec.mote] = rec.parent
            return
        if rec.value is None or rec.value == INFINITY:
            return
        if self.start_time is None:
            self.start_time = rec.time
            self.robot_first_parent = rec.parent
            self.start_xy = self.robot.position
            self._publish("start", f"hopcount {rec.value}")
            if self.scenario["navigation.guide"] == "band":
                converge = self.scenario["robot.converge"]
                self.sim.call_in(converge * 0.9, self._make_band)
        elif rec.value == 1 and not self.arrived:
            self.arrived = True
            self.end_time = rec.time
            self._publish("done", f"{len(self.robot.steps)} steps")
            self.sim.kernel.stop()

    def _on_tx(self, rec: Any) -> None:
        if rec.mote == self.robot.id:
            return
        if self.start_time is not None and self.end_time is None:
            self.messages += 1
            self.bytes += rec.frame_length
        elif self.start_time is None:
            self.flood_messages += 1

    def _on_rule(self, rec: Any) -> None:
        if rec.mote == self.robot.id and rec.rule == "CollectGuide":
            b = rec.bindings
            if b.get("aoa") is not None:
                self._rule_guides.append((int(b.get("nbr", b.get("sender", -1))), int(b["hopcount"]), float(b["aoa"])))

    def _on_force(self, rec: Any) -> None:
        if self._rule_guides or robot_firmware_name(self.scenario) == "rules":
            from motesim.robot.gradient import dedupe

            hop = self.robot.mote.state.get("hopcount", INFINITY)
            self.robot.report_guides(hop if isinstance(hop, int) else INFINITY, dedupe(self._rule_guides))
            self._rule_guides.clear()
        steps = len(self.robot.steps)
        if steps > 1 and not self._covered():
            self.out_of_range_steps += 1

    def _maybe_stray(self, robot: Robot, status: Any) -> None:
        """Fig. 6(b): after step ``robot.stray_step`` the robot is carried off course to (stray_x, stray_y)."""
        r = self.scenario.section("robot")
        if self._stray_done or len(robot.steps) < r["stray_step"]:
            return
        self._stray_done = True
        self.sim.call_in(0.0, robot.move_to, r["stray_x"], r["stray_y"])

    def _covered(self) -> bool:
        if not self.sim._started:
            return True
        channel = self.sim.channel
        ri = self.robot.mote.index
        for node_id in self.static_ids:
            mote = self.sim.motes[node_id]
            if mote.on and channel.link_prr(mote.index, ri) >= 0.1:
                return True
        return False

    def _publish(self, phase: str, detail: str = "") -> None:
        if self._phase.active:
            from motesim.events import MissionPhase

            self._phase.publish(MissionPhase(self.sim.kernel.now, self.robot.id, phase, detail))

    def _make_band(self) -> None:
        path = self.routing_path()
        pts = [(x, y) for _, x, y in path]
        width = self.scenario["navigation.band_width"]
        band = set()
        for node_id, x, y in self.topology:
            if any(_seg_dist(x, y, a, b) <= width for a, b in zip(pts, pts[1:])) or (len(pts) == 1):
                band.add(node_id)
        self.band = band
        nav = self._robot_component()
        if nav is not None and hasattr(nav, "accept"):
            nav.accept = frozenset(band)

    def _robot_component(self) -> Any:
        wiring = self.robot.mote.wiring
        if wiring is None:
            return None
        for component in wiring.components:
            if type(component).__name__ == "RobotNavC":
                return component
        return None

    # -- scripting -----------------------------------------------------------------------------------------
    def on(self, kind: str, listener: Callable[[Any], None]) -> Callable[[], None]:
        """Subscribe ``listener(record)`` to ``kind``: a short name of :data:`EVENTS` (``packet``, ``rule``,
        ``robot``, ``moved``, ``escape`` ...) or any bus topic; returns the unsubscribe function."""
        return self.sim.bus.subscribe(EVENTS.get(kind, kind), listener)

    def pause(self) -> None:
        """Stop :meth:`run` after the current event (call it from a listener); :meth:`run` again resumes."""
        self._paused = True
        self.sim.kernel.stop()

    def run_until(self, condition: Callable[[], bool], timeout: float) -> bool:
        """Run until ``condition()`` holds or ``timeout`` simulated seconds pass (checked every 0.1 s)."""
        return self.sim.run_until(condition, timeout)

    # -- running -------------------------------------------------------------------------------------------
    def run(self, progress: Callable[[float, float], None] | None = None, chunk: float = 2.0) -> Metrics:
        """Run the flood and the mission until arrival (or ``run.max_time``, or :meth:`pause`); returns the
        metrics so far."""
        max_time = self.scenario["run.max_time"]
        sim = self.sim
        self._paused = False
        while not self.arrived and sim.now < max_time:
            sim.run(until=min(max_time, sim.now + chunk))
            if self._paused:
                return self.metrics()
            if progress is not None:
                progress(sim.now, max_time)
            nav = self._robot_component()
            if nav is not None and getattr(nav, "phase", None) == "done" and not self.arrived:
                break
        if not self.arrived:
            self._publish("timeout", f"t={sim.now:.1f} s")
        if progress is not None:
            progress(max_time, max_time)
        return self.metrics()

    # -- results -------------------------------------------------------------------------------------------
    def routing_path(self) -> list[tuple[int, float, float]]:
        """The reversed routing path: robot start, then the parent chain to the owner, as (id, x, y)."""
        x0, y0 = self.start_xy
        path: list[tuple[int, float, float]] = [(self.robot.id, x0, y0)]
        node = self.robot_first_parent
        seen: set[int] = set()
        while node is not None and node not in seen and node in self.sim.motes:
            seen.add(node)
            path.append((node, *self._xy(node)))
            if node == self.owner:
                break
            node = self.parents.get(node)
        return path

    def _xy(self, node_id: int) -> tuple[float, float]:
        mote = self.sim.motes[node_id]
        return mote.position if self.sim._started else mote._start_xy

    def trajectory(self) -> list[tuple[float, float]]:
        since = self.start_time or 0
        until = self.end_time
        return [(x, y) for t, x, y in self.robot.trajectory if t >= since and (until is None or t <= until)] or \
            [self.robot.position]

    def metrics(self) -> Metrics:
        since = self.start_time or 0
        l_t = self.robot.path_length(since, self.end_time)
        path = self.routing_path()
        l_r = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(path, path[1:]))
        steps = [s for s in self.robot.steps if s["time"] >= since and (self.end_time is None or s["time"] <= self.end_time)]
        turning = 0.0
        moving = [st for st in steps if math.hypot(st["gx"], st["gy"]) > 1e-9]  # a zero force turns nothing
        for a, b in zip(moving, moving[1:]):
            turning += abs(wrap(math.atan2(b["gy"], b["gx"]) - math.atan2(a["gy"], a["gx"])))
        oscillation = math.degrees(turning) / l_t if l_t > 0 else 0.0
        inertia = sum(1 for s in steps if s["kind"] == "inertia")
        end_range = 0 if self._covered() else 1
        owner = self.sim.motes[self.owner]
        mission_start = ticks_to_seconds(self.start_time) if self.start_time is not None else None
        tta = ticks_to_seconds(self.end_time - self.start_time) if self.arrived and self.start_time is not None else None
        return Metrics(
            scenario=self.scenario.name, seed=self.seed, arrived=self.arrived, steps=len(steps),
            escapes=sum(1 for s in steps if s["kind"] == "escape"), l_t=l_t, l_r=l_r,
            ratio=l_t / l_r if l_r > 0 else math.inf, time_to_arrive=tta, mission_start=mission_start,
            collisions=len(self.robot.collisions), min_clearance=self.robot.min_clearance,
            out_of_field=inertia + self.out_of_range_steps + (end_range if steps else 0), oscillation=oscillation,
            messages=self.messages, bytes=self.bytes, flood_messages=self.flood_messages, owner=self.owner,
            gradient=self.scenario["robot.gradient"], guide=self.scenario["navigation.guide"],
            firmware=f"{robot_firmware_name(self.scenario)} / {self.scenario['sensors.firmware']}",
            final_distance=math.hypot(self.robot.x - self._xy(owner.id)[0], self.robot.y - self._xy(owner.id)[1]),
        )

    def __repr__(self) -> str:
        return (f"Mission({self.scenario.name!r}, seed={self.seed}, {len(self.static_ids)} sensors, owner "
                f"{self.owner}, robot {self.robot.id}, t={self.sim.now:.1f} s, "
                f"{'arrived' if self.arrived else 'not arrived'})")


def _seg_dist(x: float, y: float, a: tuple[float, float], b: tuple[float, float]) -> float:
    ax, ay = a
    bx, by = b
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / length2))
    return math.hypot(x - ax - t * dx, y - ay - t * dy)


def run_scenario(name: str = "fire-building", seed: int | None = None, overrides: Iterable[str] = ()) -> Metrics:
    """Build and run one mission; the metrics."""
    return Mission.from_scenario(name, seed, overrides).run()


__all__ = ["EVENTS", "Metrics", "Mission", "build_topology", "build_world", "run_scenario"]


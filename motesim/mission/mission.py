"""The mission runner: a built simulation, its observer, and the loop that runs the flood then the navigation until
the robot arrives, ``run.max_time`` passes or a script pauses it. Scripting hooks (``on``, ``pause``,
``run_until``) live here too."""

from __future__ import annotations

import math
from typing import Any, Callable, Iterable

from motesim.mission.build import Built, build
from motesim.mission.metrics import Metrics, measure, routing_path
from motesim.mission.observer import MissionObserver
from motesim.robot.robot import Robot
from motesim.scenarios import Scenario, load

EVENTS = {"packet": "radio.tx", "reception": "radio.rx", "rule": "rule.fired", "moved": "mote.moved",
          "robot": "robot.pose", "state": "mote.state", "dbg": "mote.dbg", "force": "robot.force",
          "guides": "robot.guides", "escape": "robot.escape", "collision": "robot.collision",
          "mission": "mission.phase"}
"""Short names for :meth:`Mission.on` (any bus topic name works too)."""


class Mission:
    """A simulation built from a scenario: ``sim``, ``world``, ``robot``, ``owner``; :meth:`run` returns Metrics."""

    def __init__(self, scenario: Scenario, seed: int | None = None) -> None:
        self.built: Built = build(scenario, seed)
        self.observer = MissionObserver(self.built)
        self.observer.on_start.append(self._started)
        self.observer.on_done.append(self._done)
        self.observers = [self.observer]
        """One observer per robot, the first being ``observer`` (several robots: docs/anycast.md)."""
        for robot in self.built.robots[1:]:
            obs = MissionObserver(self.built, robot)
            obs.on_start.append(lambda rec, r=robot: self._publish("start", f"hopcount {rec.value}", r))
            obs.on_done.append(lambda rec, r=robot: self._done(rec, r))
            self.observers.append(obs)
        self._phase = self.sim.bus.topic("mission.phase")
        self._stray_done = False
        self._paused = False
        if scenario["robot.stray_step"] > 0:
            self.robot.on_step(self._maybe_stray)
        if scenario["robot.guide_range"] > 0:
            limit = scenario["robot.guide_range"]

            def on_boot(rec: Any) -> None:
                if rec.mote == self.robot.id:
                    self._install_guide_range(limit)

            self.sim.bus.subscribe("mote.boot", on_boot)

    def _install_guide_range(self, limit: float) -> None:
        """The ``robot.guide_range`` ablation: the robot hears only sensors within ``limit`` feet (an oracle)."""
        nav = self._robot_component()
        if nav is None:
            return
        sim, robot = self.sim, self.robot

        def near(src: int) -> bool:
            mote = sim.motes.get(src)
            return mote is not None and math.hypot(mote.x - robot.x, mote.y - robot.y) <= limit

        nav.guide_filter = near

    @classmethod
    def from_scenario(cls, name: str = "fire-building", seed: int | None = None,
                      overrides: Iterable[str] = ()) -> "Mission":
        return cls(load(name, overrides), seed)

    # -- what was built ------------------------------------------------------------------------------------
    @property
    def scenario(self) -> Scenario:
        return self.built.scenario

    @property
    def seed(self) -> int:
        return self.built.seed

    @property
    def sim(self) -> Any:
        return self.built.sim

    @property
    def world(self) -> Any:
        return self.built.world

    @property
    def robot(self) -> Robot:
        return self.built.robot

    @property
    def owner(self) -> int:
        return self.built.owner

    @property
    def robots(self) -> list[Robot]:
        """Every robot, the first being ``robot``."""
        return self.built.robots

    @property
    def owners(self) -> list[int]:
        """Every mote that owns a phenomenon at some time, the first being ``owner``."""
        return self.built.owners

    @property
    def topology(self) -> Any:
        return self.built.topology

    @property
    def static_ids(self) -> list[int]:
        return self.built.static_ids

    @property
    def switched_off(self) -> list[int]:
        return self.built.switched_off

    @property
    def band(self) -> set[int] | None:
        """The navigation band's sensors (``navigation.guide = 'band'``), once made."""
        return self.observer.band

    @property
    def start_xy(self) -> tuple[float, float]:
        """Where the robot stood when the mission started (it first heard the flood)."""
        return self.observer.start_xy

    @property
    def arrived(self) -> bool:
        """Every robot arrived, or left the run (its ``end`` passed)."""
        if len(self.observers) == 1:
            return self.observer.arrived
        ends = [item["end"] for item in self.scenario["anycast.robots"]]
        return all(o.arrived or 0 <= end <= self.sim.now for o, end in zip(self.observers, ends))

    # -- mission phases ------------------------------------------------------------------------------------
    def _started(self, rec: Any) -> None:
        self._publish("start", f"hopcount {rec.value}")
        if self.scenario["navigation.guide"] == "band":
            self.sim.call_in(self.scenario["robot.converge"] * 0.9, self._make_band)

    def _done(self, rec: Any, robot: Robot | None = None) -> None:
        robot = self.robot if robot is None else robot
        self._publish("done", f"{len(robot.steps)} steps", robot)
        if self.arrived:
            self.sim.kernel.stop()

    def _maybe_stray(self, robot: Robot, status: Any) -> None:
        """Fig. 6(b): after step ``robot.stray_step`` the robot is carried off course to (stray_x, stray_y)."""
        r = self.scenario.section("robot")
        if self._stray_done or len(robot.steps) < r["stray_step"]:
            return
        self._stray_done = True
        self.sim.call_in(0.0, robot.move_to, r["stray_x"], r["stray_y"])

    def _publish(self, phase: str, detail: str = "", robot: Robot | None = None) -> None:
        if self._phase.active:
            from motesim.events import MissionPhase

            mote = (self.robot if robot is None else robot).id
            self._phase.publish(MissionPhase(self.sim.kernel.now, mote, phase, detail))

    def _make_band(self) -> None:
        """The navigation-band baseline [5]: only sensors within band_width of the routing path guide the robot."""
        pts = [(x, y) for _, x, y in self.routing_path()]
        width = self.scenario["navigation.band_width"]
        band = set()
        for node_id, x, y in self.topology:
            if len(pts) == 1 or any(_seg_dist(x, y, a, b) <= width for a, b in zip(pts, pts[1:])):
                band.add(node_id)
        self.observer.band = band
        nav = self._robot_component()
        if nav is not None and hasattr(nav, "accept"):
            nav.accept = frozenset(band)

    def _robot_component(self, robot: Robot | None = None) -> Any:
        wiring = (self.robot if robot is None else robot).mote.wiring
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
        return bool(self.sim.run_until(condition, timeout))

    # -- running -------------------------------------------------------------------------------------------
    def run(self, progress: Callable[[float, float], None] | None = None, chunk: float = 2.0) -> Metrics:
        """Run the flood and the mission until arrival (or ``run.max_time``, or :meth:`pause`); returns the
        metrics so far."""
        max_time = self.scenario["run.max_time"]
        sim = self.sim
        self._paused = False
        if progress is not None:
            progress(sim.now, max_time)
        meter = sim.energy_meter
        while not self.arrived and sim.now < max_time:
            sim.run(until=min(max_time, sim.now + chunk))
            if meter is not None:
                meter.publish()  # the trace's energy topic: one record per mote per slice, no kernel event
            if self._paused:
                return self.metrics()
            if progress is not None:
                progress(sim.now, max_time)
            navs = [self._robot_component(robot) for robot in self.robots]  # hand-written robots that gave up
            if all(nav is not None and getattr(nav, "phase", None) == "done" for nav in navs) and not self.arrived:
                break
        if not self.arrived:
            self._publish("timeout", f"t={sim.now:.1f} s")
        if progress is not None:
            progress(sim.now, max_time)
        return self.metrics()

    # -- results -------------------------------------------------------------------------------------------
    def routing_path(self) -> list[tuple[int, float, float]]:
        """The reversed routing path: robot start, then the parent chain to the owner, as (id, x, y)."""
        return routing_path(self.built, self.observer)

    def trajectory(self) -> list[tuple[float, float]]:
        return self.robot_trajectory(0)

    def metrics(self) -> Metrics:
        return measure(self.built, self.observer)

    def robot_metrics(self) -> list[Metrics]:
        """One robot's metrics each (``metrics()`` is the first's)."""
        return [measure(self.built, obs) for obs in self.observers]

    def robot_trajectory(self, index: int) -> list[tuple[float, float]]:
        """The ``index``-th robot's trajectory within its mission (``trajectory()`` is the first's)."""
        obs, robot = self.observers[index], self.robots[index]
        since, until = obs.start_time or 0, obs.end_time
        return [(x, y) for t, x, y in robot.trajectory if t >= since and (until is None or t <= until)] or \
            [robot.position]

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
